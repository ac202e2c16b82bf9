// The policy-iteration core (policy_iteration.hpp) and its explicit instantiations: every fixed
// size the library's fast path uses is instantiated here, once, and nowhere else.
#include <sdre/control/policy_iteration.hpp>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>

namespace sdre::detail {

PiEnd StopRule::Decide(int k, double change, double next_norm, double previous) const {
  const double s = scale == Scale::kRelative ? std::max(1.0, next_norm) : 1.0;
  if (change <= tolerance * s) return PiEnd::kConverged;
  if (k >= 1 && change <= stall * s && change > 0.5 * previous) return PiEnd::kStalled;
  if (iterations > 0 && k + 1 == iterations) return PiEnd::kCompleted;
  return PiEnd::kContinue;
}

RankReport NumericalRank(const Eigen::Ref<const Eigen::VectorXd>& magnitudes, double rank_tolerance) {
  RankReport r;
  if (magnitudes.size() == 0) return r;
  const double dmax = magnitudes.maxCoeff(), dmin = magnitudes.minCoeff();
  for (Eigen::Index i = 0; i < magnitudes.size(); ++i)
    if (magnitudes(i) > rank_tolerance * dmax) ++r.rank;
  r.condition = dmin > 0.0 ? dmax / dmin : std::numeric_limits<double>::infinity();
  return r;
}

double InversePowerOfTwo(double c) {
  constexpr std::uint64_t kExponent = 0x7FF0000000000000ULL;
  const std::uint64_t e = std::bit_cast<std::uint64_t>(c) & kExponent;
  if (!(c > 0.0) || e == 0 || e >= 0x7FE0000000000000ULL) return 1.0;
  return std::bit_cast<double>(0x7FE0000000000000ULL - e);
}

namespace {

// Rows (of a non-zero finite norm) to unit 2-norm, then columns (a zero column left alone);
// scale holds the columns' norms, by which the scaled problem's solution is divided.
template <typename Matrix, typename Rhs, typename Solution>
void UnitRowsAndColumns(Matrix& theta, Rhs& xi, Solution& scale) {
  for (Eigen::Index i = 0; i < theta.rows(); ++i) {
    const double r = theta.row(i).norm();
    if (r > 0.0 && std::isfinite(r)) {
      theta.row(i) /= r;
      xi(i) /= r;
    }
  }
  scale.resize(theta.cols());
  for (Eigen::Index j = 0; j < theta.cols(); ++j) {
    const double s = theta.col(j).norm();
    scale(j) = s > 0.0 ? s : 1.0;
    theta.col(j) /= scale(j);
  }
}

}  // namespace

template <int Rows, int Cols>
RankReport LeastSquares<Rows, Cols>::Solve(Matrix& theta, Rhs& xi, LsMethod method, LsScaling scaling,
                                           double rank_tolerance, Solution& sol) {
  const bool divide = scaling == LsScaling::kUnitRowsAndColumns;
  if (divide) {
    UnitRowsAndColumns(theta, xi, scale_);
  } else if (scaling == LsScaling::kPowerOfTwoColumns) {
    scale_.resize(theta.cols());
    for (Eigen::Index j = 0; j < theta.cols(); ++j) {
      scale_(j) = InversePowerOfTwo(theta.col(j).cwiseAbs().maxCoeff());
      theta.col(j) *= scale_(j);
    }
  }
  RankReport r;
  switch (method) {
    case LsMethod::kSvd: r = SolveSvd(svd_, theta, xi, rank_tolerance, sol); break;
    case LsMethod::kPivotedQr: r = Qr(theta, xi, rank_tolerance, sol); break;
    case LsMethod::kSquareLu: r = Lu(theta, xi, rank_tolerance, sol); break;
  }
  if (r.rank < theta.cols() || scaling == LsScaling::kNone) return r;
  if (divide) sol.array() /= scale_.array();
  else sol.array() *= scale_.array();
  return r;
}

template <int Rows, int Cols>
RankReport LeastSquares<Rows, Cols>::SolveSvd(Eigen::JacobiSVD<Matrix>& svd, const Matrix& theta, const Rhs& xi,
                                              double rank_tolerance, Solution& sol) {
  // Thin factors for a dynamic (rectangular) problem; a fixed one is square, where full = thin.
  constexpr unsigned kFactors = Cols == Eigen::Dynamic ? (Eigen::ComputeThinU | Eigen::ComputeThinV)
                                                       : (Eigen::ComputeFullU | Eigen::ComputeFullV);
  svd.compute(theta, kFactors);
  svd.setThreshold(rank_tolerance);
  const RankReport r = NumericalRank(svd.singularValues(), rank_tolerance);
  // At full rank every singular value is above rank_tolerance * s_max, so the pseudo-inverse
  // uses them all: the plain least-squares solution.
  if (r.rank == theta.cols()) sol = svd.solve(xi);
  return r;
}

template <int Rows, int Cols>
RankReport LeastSquares<Rows, Cols>::Qr(const Matrix& theta, const Rhs& xi, double rank_tolerance, Solution& sol) {
  qr_.compute(theta);
  magnitudes_ = qr_.matrixQR().diagonal().cwiseAbs();
  RankReport r = NumericalRank(magnitudes_, rank_tolerance);
  r.condition = 0.0;  // |R_ii| bound the condition number only loosely: not reported
  if (r.rank == theta.cols()) sol = qr_.solve(xi);
  return r;
}

// Gaussian elimination with partial pivoting on a square system; xi becomes the solution (at
// full rank). A zero pivot (its column is zero from the diagonal down) is skipped, so the rank
// counts the non-zero pivots above the tolerance; a non-finite one ends the elimination with
// the pivots so far. One division per pivot.
template <int Rows, int Cols>
RankReport LeastSquares<Rows, Cols>::Lu(Matrix& a, Rhs& b, double rank_tolerance, Solution& sol) {
  const Eigen::Index n = a.cols();
  magnitudes_.resize(n);
  magnitudes_.setZero();
  Solution inverse_pivot(n);
  for (Eigen::Index k = 0; k < n; ++k) {
    Eigen::Index p = k;
    for (Eigen::Index i = k + 1; i < n; ++i)
      if (std::abs(a(i, k)) > std::abs(a(p, k))) p = i;
    if (p != k) {
      a.row(k).swap(a.row(p));
      std::swap(b(k), b(p));
    }
    const double u = std::abs(a(k, k));
    if (!std::isfinite(u)) return RankReport{NumericalRank(magnitudes_.head(k), rank_tolerance).rank,
                                             std::numeric_limits<double>::infinity()};
    magnitudes_(k) = u;
    if (!(u > 0.0)) continue;
    inverse_pivot(k) = 1.0 / a(k, k);
    for (Eigen::Index i = k + 1; i < n; ++i) {
      const double f = a(i, k) * inverse_pivot(k);
      for (Eigen::Index j = k + 1; j < n; ++j) a(i, j) -= f * a(k, j);
      b(i) -= f * b(k);
    }
  }
  const RankReport r = NumericalRank(magnitudes_, rank_tolerance);
  if (r.rank < n) return r;
  for (Eigen::Index k = n - 1; k >= 0; --k) {
    double v = b(k);
    for (Eigen::Index j = k + 1; j < n; ++j) v -= a(k, j) * b(j);
    b(k) = v * inverse_pivot(k);
  }
  sol = b;
  return r;
}

template <int N>
bool PositiveDefinite(const Eigen::Matrix<double, N, N>& P) {
  return Eigen::LLT<Eigen::Matrix<double, N, N>>(P).info() == Eigen::Success;
}

// The sizes: the general (dynamic) learners, and the fast path's N1 x N1 systems of
// (n, m) = (2, 1), (3, 1), (4, 1), (4, 2) with N1 = n(n+1)/2 = 3, 6, 10, 10.
template class LeastSquares<Eigen::Dynamic, Eigen::Dynamic>;
template class LeastSquares<3, 3>;
template class LeastSquares<6, 6>;
template class LeastSquares<10, 10>;
template bool PositiveDefinite<Eigen::Dynamic>(const Eigen::MatrixXd&);
template bool PositiveDefinite<2>(const Eigen::Matrix<double, 2, 2>&);
template bool PositiveDefinite<3>(const Eigen::Matrix<double, 3, 3>&);
template bool PositiveDefinite<4>(const Eigen::Matrix<double, 4, 4>&);

}  // namespace sdre::detail
