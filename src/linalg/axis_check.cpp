#include "linalg/axis_check.hpp"

#include "linalg/lapack.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>

namespace sdre::detail {

namespace {
constexpr double kEps = std::numeric_limits<double>::epsilon();  // 2^-52
}  // namespace

Eigen::MatrixXd BalanceFrobenius(Eigen::MatrixXd M) {
  Eigen::VectorXd t;
  BalanceFrobenius(M, t);
  return M;
}

Eigen::VectorXd BalancingOf(Eigen::MatrixXd M) {
  Eigen::VectorXd t;
  BalanceFrobenius(M, t);
  return t;
}

void BalanceFrobenius(Eigen::MatrixXd& M, Eigen::VectorXd& t) {
  const Eigen::Index N = M.rows();
  t = Eigen::VectorXd::Ones(N);
  // Scaling row i by 1/f and column i by f changes the off-diagonal squares of that row and
  // column from r2 + c2 to r2 / f^2 + c2 f^2, least at f^4 = r2 / c2.
  for (int sweep = 0; sweep < 32; ++sweep) {
    bool changed = false;
    for (Eigen::Index i = 0; i < N; ++i) {
      const double c2 = M.col(i).squaredNorm() - M(i, i) * M(i, i);
      const double r2 = M.row(i).squaredNorm() - M(i, i) * M(i, i);
      if (!(c2 > 0.0) || !(r2 > 0.0) || !std::isfinite(c2) || !std::isfinite(r2)) continue;
      const int k = static_cast<int>(std::lround(0.25 * std::log2(r2 / c2)));
      if (k == 0) continue;
      const double f = std::ldexp(1.0, k);
      if (!(r2 / (f * f) + c2 * f * f < 0.95 * (r2 + c2))) continue;
      M.row(i) /= f;
      M.col(i) *= f;
      t(i) *= f;
      changed = true;
    }
    if (!changed) break;
  }
}

AxisMargin AxisMarginOf(const Eigen::MatrixXd& M, double factor) {
  AxisMargin out;
  if (M.size() == 0) return out;
  const Eigen::MatrixXd Mb = BalanceFrobenius(M);
  const double norm = Mb.norm();
  if (Mb.rows() >= kLapackFromOrder) {  // LAPACK: both eigenvector sets, no inverse
    Eigen::VectorXcd lambda;
    Eigen::VectorXd kappa;
    if (LapackEigenConditions(Mb, lambda, kappa)) {
      double best = std::numeric_limits<double>::infinity();
      for (Eigen::Index j = 0; j < lambda.size(); ++j) {
        const double radius = factor * kappa(j) * kEps * norm;
        const double ratio = radius > 0.0 ? std::abs(lambda(j).real()) / radius : std::numeric_limits<double>::infinity();
        if (ratio < best || j == 0) {
          best = ratio;
          out.eigenvalue = lambda(j);
          out.radius = radius;
        }
      }
      out.within = best <= 1.0;
      return out;
    }
  }
  Eigen::EigenSolver<Eigen::MatrixXd> es(Mb, /*computeEigenvectors=*/true);
  if (es.info() != Eigen::Success) {
    out.decided = false;
    return out;
  }
  const Eigen::MatrixXcd& V = es.eigenvectors();
  // Rows of V^-1 are the left eigenvectors y_j with y_j x_j = 1, so kappa_j = ||x_j|| ||y_j||. A
  // singular V (a defective eigenvalue) gives non-finite rows: kappa = infinity.
  const Eigen::MatrixXcd W = V.partialPivLu().inverse();
  double best = std::numeric_limits<double>::infinity();
  for (Eigen::Index j = 0; j < V.cols(); ++j) {
    double kappa = V.col(j).norm() * W.row(j).norm();
    if (!std::isfinite(kappa)) kappa = std::numeric_limits<double>::infinity();
    const double radius = factor * kappa * kEps * norm;
    const std::complex<double> mu = es.eigenvalues()(j);
    const double ratio = radius > 0.0 ? std::abs(mu.real()) / radius : std::numeric_limits<double>::infinity();
    if (ratio < best || j == 0) {
      best = ratio;
      out.eigenvalue = mu;
      out.radius = radius;
    }
  }
  out.within = best <= 1.0;
  return out;
}

double LogConditionBound(const std::complex<double>* spectrum, std::size_t count, std::size_t i, double departure) {
  if (count < 2) return 0.0;
  double delta = std::numeric_limits<double>::infinity();
  for (std::size_t j = 0; j < count; ++j)
    if (j != i) delta = std::min(delta, std::abs(spectrum[i] - spectrum[j]));
  if (!(delta > 0.0)) return std::numeric_limits<double>::infinity();
  const double k = static_cast<double>(count - 1);
  const double x = departure / delta;
  return 0.5 * k * std::log1p(x * x / k);
}

bool ClearOfAxisByBound(const std::complex<double>* spectrum, std::size_t count, double norm_f, double factor) {
  if (!(factor > 0.0)) return true;
  if (!std::isfinite(norm_f) || count == 0) return false;
  double sum = 0.0;
  for (std::size_t i = 0; i < count; ++i) sum += std::norm(spectrum[i]);
  // Computed eigenvalues carry rounding: the departure is taken a little larger than the
  // difference of squares says (a relative 1e-8 of ||M||_F^2).
  const double departure2 = std::max(0.0, norm_f * norm_f - sum) + 1e-8 * norm_f * norm_f;
  const double floor = factor * kEps * norm_f;
  const std::size_t k = count - 1;
  // One bound for all: the smallest |Re mu| against the largest kappa bound (from the smallest
  // distance between two eigenvalues), in linear form t^(k/2), t = 1 + departure^2 / (k delta^2),
  // by products and one square root (no logarithms: this runs at every SDRE step). Weaker than
  // eigenvalue by eigenvalue, still sufficient; overflow to inf only fails the test.
  double re_min = std::numeric_limits<double>::infinity(), delta2 = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < count; ++i) {
    re_min = std::min(re_min, std::abs(spectrum[i].real()));
    for (std::size_t j = i + 1; j < count; ++j) delta2 = std::min(delta2, std::norm(spectrum[i] - spectrum[j]));
  }
  if (!(re_min > floor)) return false;
  if (k == 0) return true;
  if (!(delta2 > 0.0)) return false;
  const double t = 1.0 + departure2 / (static_cast<double>(k) * delta2);
  double kappa = (k % 2 == 1) ? std::sqrt(t) : 1.0;
  for (std::size_t p = 0; p < k / 2; ++p) kappa *= t;
  if (!(re_min > floor * kappa)) return false;
  return true;
}

}  // namespace sdre::detail
