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
  PiEnd Decide(int k, double change, double next_norm, double previous) const;
};

/// The rank test of every learner: the number of magnitudes d_i (singular values, |R_ii| of a
/// column-pivoting QR, or |U_ii| of a partial-pivoting elimination) above rank_tolerance * max_i
/// d_i, and the condition figure max d_i / min d_i (infinite when one is zero).
struct RankReport {
  int rank = 0;
  double condition = 0.0;
};
RankReport NumericalRank(const Eigen::Ref<const Eigen::VectorXd>& magnitudes, double rank_tolerance);

/// 1 / 2^floor(log2 c) for a positive normal c, computed from the bits (exact, no division); 1
/// for zero, non-finite or extreme c. Scaling by it removes a scale without rounding.
double InversePowerOfTwo(double c);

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

extern template class LeastSquares<Eigen::Dynamic, Eigen::Dynamic>;
extern template class LeastSquares<3, 3>;
extern template class LeastSquares<6, 6>;
extern template class LeastSquares<10, 10>;

/// Whether the symmetric P is positive definite (its Cholesky factorization exists).
template <int N>
bool PositiveDefinite(const Eigen::Matrix<double, N, N>& P);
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
