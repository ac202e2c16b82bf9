#pragma once
/// @file
/// The policy-iteration core shared by every learner of the library: the paper's on-policy IRL
/// (IrlSolver: Vrabie, Pastravanu, Abu-Khalaf & Lewis, Automatica 45(2), 2009, Algorithm 2), the
/// off-policy learners on interval data (KnownBLearner, ModelFreeLearner: Jiang & Jiang,
/// Automatica 48(10), 2012) and the real-time known_b fast path in fixed-size storage.
///
/// Each iteration k, from the gain K_k:
///   1. evaluation: a least-squares problem  theta_k w = xi_k  for the unknowns w (the n(n+1)/2
///      entries of P_k, and for the model-free learner the mn of K_{k+1}), solved by
///      LeastSquares, whose rank is the ONE rank test (NumericalRank);
///   2. improvement: K_{k+1} = R^-1 B' P_k (or read from w);
///   3. the ONE stopping rule (StopRule::Decide) on ||K_{k+1} - K_k||.
/// What the learners differ in is only the rows they build (theta_k, xi_k) and what they solve
/// for: a learner is a Problem of PolicyIterate. Implementation detail of the library (namespace
/// detail); public only because the learners' classes hold its workspace.

#include <Eigen/Dense>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>

namespace sdre::detail {

/// How a policy iteration ended (each learner maps it onto its own status enum).
enum class PiEnd {
  kContinue,             ///< not ended (the rule's answer while iterating)
  kConverged,            ///< ||dK|| <= tolerance x scale
  kStalled,              ///< the change stopped halving below stall x scale (the data's floor)
  kCompleted,            ///< exactly StopRule::iterations were done (the real-time mode)
  kMaxIterations,        ///< the cap without any of the above
  kRankDeficient,        ///< an evaluation's least-squares matrix is rank deficient
  kNonFinite,            ///< the data, P or K is not finite
  kNotPositiveDefinite,  ///< a learned P_k is not positive definite
};

/// The stopping rule of every learner, on c_k = ||K_{k+1} - K_k|| and s = the scale:
///   converged  when c_k <= tolerance * s,
///   stalled    when k >= 1, c_k <= stall * s and c_k > c_{k-1} / 2 (no longer halving: Kleinman's
///              iteration converges quadratically on exact data, so a change that stops halving is
///              the floor of the data, docs/learning.md),
///   completed  when iterations > 0 and k + 1 == iterations.
/// s = max(1, ||K_{k+1}||_F) (kRelative, the off-policy learners) or 1 (kAbsolute: the paper's
/// ||K_{j+1} - K_j|| < epsilon, Vrabie et al. 2009, Section V-B, whose tolerance is absolute).
/// stall = 0 and iterations = 0 switch those rules off (the paper's learner).
struct StopRule {
  enum class Scale { kRelative, kAbsolute };
  double tolerance = 0.0;
  double stall = 0.0;
  int iterations = 0;       ///< > 0: exactly this many (the tolerance still stops earlier)
  int max_iterations = 1;   ///< the cap when iterations == 0
  Scale scale = Scale::kRelative;

  int Cap() const { return iterations > 0 ? iterations : max_iterations; }
  /// kContinue or the end at iteration k (0-based); previous = c_{k-1} (infinity at k = 0).
  /// Inline: the fast path asks it after every one of its few-nanosecond iterations.
  PiEnd Decide(int k, double change, double next_norm, double previous) const {
    const double s = scale == Scale::kRelative ? std::max(1.0, next_norm) : 1.0;
    if (change <= tolerance * s) return PiEnd::kConverged;
    if (k >= 1 && change <= stall * s && change > 0.5 * previous) return PiEnd::kStalled;
    if (iterations > 0 && k + 1 == iterations) return PiEnd::kCompleted;
    return PiEnd::kContinue;
  }
};

/// The rank test of every learner: the number of magnitudes d_i (singular values, |R_ii| of a
/// column-pivoting QR, or |U_ii| of a partial-pivoting elimination) above rank_tolerance * max_i
/// d_i, and the condition figure max d_i / min d_i (infinite when one is zero).
struct RankReport {
  int rank = 0;
  double condition = 0.0;
};

/// 1 / 2^floor(log2 c) for a positive normal c, computed from the bits (exact, no division); 1
/// for zero, non-finite or extreme c. Scaling by it removes a scale without rounding.
inline double InversePowerOfTwo(double c);

/// How LeastSquares solves (the learners' choices; each is what that learner did before the core).
enum class LsMethod {
  kSvd,        ///< Jacobi SVD; condition = s_max / s_min
  kPivotedQr,  ///< column-pivoting Householder QR; rank from |R_ii|, condition not computed (0)
  kSquareLu,   ///< square systems: Gaussian elimination with partial pivoting; condition = the
               ///< pivots' max / min (a lower bound of the condition number)
};
/// The scaling applied before the solve (the solution is scaled back).
enum class LsScaling {
  kNone,
  kUnitRowsAndColumns,  ///< rows and then columns to unit 2-norm (interval data: a row of large
                        ///< states no longer outweighs the rest, docs/learning.md)
  kPowerOfTwoColumns,   ///< columns by powers of two to max |entry| in [1, 2): exact, so the
                        ///< solution keeps its bits and only the pivots' ratio changes
};

/// The evaluation step's least squares  min ||theta w - xi||, for a problem of Rows x Cols (fixed
/// sizes of the fast path or Eigen::Dynamic). Its workspace lives here; theta and xi are scaled
/// in place. Explicitly instantiated in policy_iteration.cpp for the sizes the library uses.
template <int Rows, int Cols>
class LeastSquares {
 public:
  using Matrix = Eigen::Matrix<double, Rows, Cols>;
  using Rhs = Eigen::Matrix<double, Rows, 1>;
  using Solution = Eigen::Matrix<double, Cols, 1>;

  /// rank (NumericalRank of the method's magnitudes) and condition; sol is written only when the
  /// rank is full (== cols).
  RankReport Solve(Matrix& theta, Rhs& xi, LsMethod method, LsScaling scaling, double rank_tolerance,
                   Solution& sol);
  /// The kSvd solve (no scaling) in a caller's SVD workspace (one preallocated for its sizes).
  static RankReport SolveSvd(Eigen::JacobiSVD<Matrix>& svd, const Matrix& theta, const Rhs& xi,
                             double rank_tolerance, Solution& sol);

 private:
  RankReport Qr(const Matrix& theta, const Rhs& xi, double rank_tolerance, Solution& sol);
  RankReport Lu(Matrix& theta, Rhs& xi, double rank_tolerance, Solution& sol);

  Eigen::JacobiSVD<Matrix> svd_;
  Eigen::ColPivHouseholderQR<Matrix> qr_;
  Solution scale_;
  Eigen::Matrix<double, Cols, 1> magnitudes_;
};

// The solves are defined here, inline, so that the fast path's fixed sizes are inlined into its
// iteration (out of line they cost the known_b paper row a third: 74 -> 101 us); the explicit
// instantiations below still give one out-of-line copy of each size, in policy_iteration.cpp.
// The rank test is one template for every vector of magnitudes: through an Eigen::Ref it was a
// call with dynamic-size loops in the fast path's every iteration (6 % of the known_b row).
template <typename Derived>
inline RankReport NumericalRank(const Eigen::MatrixBase<Derived>& magnitudes, double rank_tolerance) {
  RankReport r;
  if (magnitudes.size() == 0) return r;
  const double dmax = magnitudes.maxCoeff(), dmin = magnitudes.minCoeff();
  for (Eigen::Index i = 0; i < magnitudes.size(); ++i)
    if (magnitudes(i) > rank_tolerance * dmax) ++r.rank;
  r.condition = dmin > 0.0 ? dmax / dmin : std::numeric_limits<double>::infinity();
  return r;
}

inline double InversePowerOfTwo(double c) {
  constexpr std::uint64_t kExponent = 0x7FF0000000000000ULL;
  const std::uint64_t e = std::bit_cast<std::uint64_t>(c) & kExponent;
  if (!(c > 0.0) || e == 0 || e >= 0x7FE0000000000000ULL) return 1.0;
  return std::bit_cast<double>(0x7FE0000000000000ULL - e);
}

namespace ls_detail {

// Rows (of a non-zero finite norm) to unit 2-norm, then columns (a zero column left alone);
// scale holds the columns' norms, by which the scaled problem's solution is divided.
template <typename Matrix, typename Rhs, typename Solution>
inline void UnitRowsAndColumns(Matrix& theta, Rhs& xi, Solution& scale) {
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

}  // namespace ls_detail

template <int Rows, int Cols>
inline RankReport LeastSquares<Rows, Cols>::Solve(Matrix& theta, Rhs& xi, LsMethod method, LsScaling scaling,
                                           double rank_tolerance, Solution& sol) {
  const bool divide = scaling == LsScaling::kUnitRowsAndColumns;
  if (divide) {
    ls_detail::UnitRowsAndColumns(theta, xi, scale_);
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
inline RankReport LeastSquares<Rows, Cols>::SolveSvd(Eigen::JacobiSVD<Matrix>& svd, const Matrix& theta, const Rhs& xi,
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
inline RankReport LeastSquares<Rows, Cols>::Qr(const Matrix& theta, const Rhs& xi, double rank_tolerance, Solution& sol) {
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
inline RankReport LeastSquares<Rows, Cols>::Lu(Matrix& a, Rhs& b, double rank_tolerance, Solution& sol) {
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

extern template class LeastSquares<Eigen::Dynamic, Eigen::Dynamic>;
extern template class LeastSquares<3, 3>;
extern template class LeastSquares<6, 6>;
extern template class LeastSquares<10, 10>;

/// Whether the symmetric P is positive definite (its Cholesky factorization exists). Inline and
/// flattened (Eigen's LLT inlined into it, its unused norm dropped): the fast path asks it at
/// every iteration, and as calls the 2 x 2 LLT was a tenth of the known_b paper row.
template <int N>
[[gnu::flatten]] inline bool PositiveDefinite(const Eigen::Matrix<double, N, N>& P) {
  return Eigen::LLT<Eigen::Matrix<double, N, N>>(P).info() == Eigen::Success;
}
extern template bool PositiveDefinite<Eigen::Dynamic>(const Eigen::MatrixXd&);
extern template bool PositiveDefinite<2>(const Eigen::Matrix<double, 2, 2>&);
extern template bool PositiveDefinite<3>(const Eigen::Matrix<double, 3, 3>&);
extern template bool PositiveDefinite<4>(const Eigen::Matrix<double, 4, 4>&);

/// P (n x n, symmetric) from its vech entries w (VechIndex order): P(a, a) = w_aa and P(a, b) =
/// P(b, a) = off_diagonal * w_ab (the paper's basis x_a x_b carries the off-diagonal twice: 0.5;
/// the off-policy rows carry the factor 2 themselves: 1).
template <typename Vec, typename MatP>
void UnpackVech(const Vec& w, double off_diagonal, MatP& P) {
  const Eigen::Index n = P.rows();
  Eigen::Index c = 0;
  for (Eigen::Index a = 0; a < n; ++a)
    for (Eigen::Index b = a; b < n; ++b) {
      const double v = w(c++);
      if (a == b) P(a, a) = v;
      else P(a, b) = P(b, a) = off_diagonal == 1.0 ? v : off_diagonal * v;
    }
}

/// What PolicyIterate leaves behind (the learner copies it into its result).
struct PiTrace {
  int iterations = 0;       ///< evaluations performed
  RankReport ls;            ///< the last evaluation's least-squares rank and condition
  double change = 0.0;      ///< ||K_{k+1} - K_k|| of the last improvement
  double previous = std::numeric_limits<double>::infinity();  ///< of the one before
};

/// Whether PolicyIterate checks that each learned P_k is positive definite (the off-policy
/// learners: a P_k that is not says K_k does not stabilize, or the data are inconsistent; the
/// paper's learner does not check, as the paper).
enum class Definiteness { kChecked, kUnchecked };

/// The iteration. A Problem provides:
///   PiEnd Evaluate(int k, RankReport& ls)  builds and solves the least squares of iteration k
///       under its current gain: kContinue, or kNonFinite when the data are not finite;
///   int Unknowns() const                  full rank;
///   bool Improve()                         P_k and K_{k+1} from the solution: false if not finite;
///   const auto& P() const                  P_k;
///   double Change() const                  ||K_{k+1} - K_k|| (Frobenius; the paper's learner keeps
///                                          its 2-norm), and Next() the matrix K_{k+1};
///   void Record(int k, double change, const RankReport& ls)   after each improvement;
///   void Advance()                         K_k <- K_{k+1}.
template <class Problem>
PiEnd PolicyIterate(const StopRule& rule, Definiteness definiteness, Problem& p, PiTrace& trace) {
  trace = PiTrace{};
  const int cap = rule.Cap();
  for (int k = 0; k < cap; ++k) {
    trace.iterations = k + 1;
    const PiEnd evaluated = p.Evaluate(k, trace.ls);
    if (evaluated != PiEnd::kContinue) return evaluated;
    if (trace.ls.rank < p.Unknowns()) return PiEnd::kRankDeficient;
    if (!p.Improve()) return PiEnd::kNonFinite;
    if (definiteness == Definiteness::kChecked && !PositiveDefinite(p.P())) return PiEnd::kNotPositiveDefinite;
    trace.change = p.Change();
    p.Record(k, trace.change, trace.ls);
    const PiEnd end = rule.Decide(k, trace.change, p.Next().norm(), trace.previous);
    if (end != PiEnd::kContinue) return end;
    trace.previous = trace.change;
    p.Advance();
  }
  return PiEnd::kMaxIterations;
}

}  // namespace sdre::detail
