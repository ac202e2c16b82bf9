#pragma once
/// @file
/// Off-policy policy iteration from interval data: the learners that need no drift matrix A
/// (KnownBLearner, the paper's assumptions with the data reused by every iteration) and neither
/// A nor B (ModelFreeLearner: Jiang & Jiang, "Computational adaptive optimal control for
/// continuous-time linear systems with completely unknown dynamics", Automatica 48(10), 2012).
///
/// Both reproduce Kleinman's iteration from a stabilizing K0 when the data are exact:
///   P_k solves (A - B K_k)' P_k + P_k (A - B K_k) + Q + K_k' R K_k = 0,  K_{k+1} = R^-1 B' P_k,
/// so P_k decreases to the stabilizing CARE solution quadratically. docs/learning.md has the
/// row identities, the index conventions and the accuracy to expect.
///
/// The only thing a learner sees is IntervalData: per interval [t_{i-1}, t_i] the states at its
/// ends and the integrals of x x' and x u' (u the input actually applied). The model-free learner
/// takes nothing else but Q, R and K0: its signature cannot receive A or B.

#include <sdre/util/enum_names.hpp>

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace sdre {

/// n(n+1)/2, the number of distinct entries of a symmetric n x n matrix.
constexpr Eigen::Index VechSize(Eigen::Index n) { return n * (n + 1) / 2; }
/// Position of entry (a, b), a <= b, in the row-major upper triangle (0,0), (0,1), ..., (n-1,n-1).
constexpr Eigen::Index VechIndex(Eigen::Index n, Eigen::Index a, Eigen::Index b) {
  return a * n - a * (a - 1) / 2 + (b - a);
}

/// Interval data (l rows), the learners' only input. Row i describes [t_{i-1}, t_i]:
/// x0.col(i) = x(t_{i-1}), x1.col(i) = x(t_i), S.col(i) = vech of the integral of x x' (VechIndex
/// order), W.col(i) = the integral of x u' (n x m, column major: entry (d, c) at d + n c).
/// Rows may come from one trajectory cut into intervals or from separate rollouts, in any order.
struct IntervalData {
  IntervalData() = default;
  IntervalData(Eigen::Index n, Eigen::Index m, Eigen::Index rows)
      : n(n), m(m), x0(n, rows), x1(n, rows), S(VechSize(n), rows), W(n * m, rows) {}
  Eigen::Index n = 0, m = 0;
  Eigen::MatrixXd x0, x1, S, W;

  Eigen::Index rows() const { return x0.cols(); }
  /// The integral of x x' of row i as a full symmetric matrix.
  Eigen::MatrixXd SMatrix(Eigen::Index i) const;
  /// The integral of x u' of row i (n x m).
  Eigen::MatrixXd WMatrix(Eigen::Index i) const;
  /// @throws std::invalid_argument naming the member and the row when the sizes disagree or an
  ///   entry is not finite.
  void Check() const;
};

/// Options of the learners. Defaults are the offline ones of docs/learning.md (section 7).
struct LearnOptions {
  /// Converged when ||K_{k+1} - K_k||_F <= tolerance * max(1, ||K_{k+1}||_F).
  double tolerance = 1e-12;
  /// Stalled (the data or rounding floor) when, from the second iteration on, the change is below
  /// stall * max(1, ||K||_F) and no longer halves.
  double stall = 1e-6;
  int max_iterations = 50;
  /// > 0: exactly this many iterations (the real-time mode; the tolerance still stops earlier),
  /// ending with LearnStatus::kCompleted.
  int iterations = 0;
  /// Singular values <= rank_tolerance * s_max (columns equilibrated) count as zero.
  double rank_tolerance = 1e-10;
  /// Record ||dK|| and the condition number per iteration in LearnResult::history. The condition
  /// number costs a singular value decomposition per iteration; without it the least squares are
  /// solved by column-pivoting QR and LearnResult::condition is the rank test's.
  bool condition_per_iteration = true;

  /// True when usable; otherwise false and a message naming the option in *why (if not null).
  bool IsValid(std::string* why) const;
};

/// How a learner ended.
enum class LearnStatus {
  kNotRun,               ///< nothing has been learned yet
  kConverged,            ///< the change in K fell below the tolerance
  kCompleted,            ///< LearnOptions::iterations iterations were done (real-time mode)
  kStalled,              ///< the change stopped shrinking at the data's floor (conditioning)
  kMaxIterations,        ///< max_iterations without converging
  kRankDeficient,        ///< the data do not determine the unknowns (too little excitation or too few rows)
  kNotPositiveDefinite,  ///< a learned P_k is not positive definite: K_k did not stabilize, or the data are inconsistent
  kNonFinite,            ///< a learned entry is not finite
};

template <>
struct EnumNames<LearnStatus> {
  static constexpr std::pair<LearnStatus, std::string_view> kNames[] = {
      {LearnStatus::kNotRun, "not_run"},
      {LearnStatus::kConverged, "converged"},
      {LearnStatus::kCompleted, "completed"},
      {LearnStatus::kStalled, "stalled"},
      {LearnStatus::kMaxIterations, "max_iterations"},
      {LearnStatus::kRankDeficient, "rank_deficient"},
      {LearnStatus::kNotPositiveDefinite, "not_positive_definite"},
      {LearnStatus::kNonFinite, "non_finite"},
  };
};

inline const char* ToString(LearnStatus status) { return NameOf(status).data(); }

/// One iteration's record.
struct LearnIteration {
  int k = 0;               ///< iteration index (P_k evaluated, K_{k+1} formed)
  double change = 0.0;     ///< ||K_{k+1} - K_k||_F
  double condition = 0.0;  ///< cond of the equilibrated least-squares matrix (0 when not computed)
};

/// What a learner produced.
struct LearnResult {
  LearnStatus status = LearnStatus::kNotRun;
  Eigen::MatrixXd P;  ///< n x n: P_k of the last evaluation
  Eigen::MatrixXd K;  ///< m x n: K_{k+1}
  int iterations = 0;
  int rank = 0;        ///< rank of the data matrix of the rank test
  int unknowns = 0;    ///< what full rank is: n(n+1)/2 (B known) or n(n+1)/2 + mn (model-free)
  double condition = 0.0;  ///< of the rank test's equilibrated data matrix
  std::vector<LearnIteration> history;
  std::string message;  ///< one line: what happened and, on failure, what to change

  /// A gain to use: converged, completed or stalled (the floor of the data is reached).
  bool usable() const {
    return status == LearnStatus::kConverged || status == LearnStatus::kCompleted || status == LearnStatus::kStalled;
  }
};

/// Algorithm KB: off-policy policy iteration with B known. Unknowns: the n(n+1)/2 entries of P_k;
/// K_{k+1} = R^-1 B' P_k. Needs rank[vech S_i] = n(n+1)/2 and no exploration. One learner per
/// size (n, m); its workspace is reused by every call.
class KnownBLearner {
 public:
  /// @throws std::invalid_argument on n, m < 1 or invalid options.
  KnownBLearner(Eigen::Index n, Eigen::Index m, const LearnOptions& options = {});
  /// @throws std::invalid_argument on wrong sizes, non-finite input, Q or R not symmetric, R not
  ///   positive definite. The result is valid until the next call.
  const LearnResult& Learn(const IntervalData& data, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                           const Eigen::MatrixXd& R, const Eigen::MatrixXd& K0);
  const LearnOptions& options() const { return options_; }

 private:
  Eigen::Index n_, m_;
  LearnOptions options_;
  Eigen::MatrixXd theta_, scaled_, Qk_, Kk_, Knext_, BtRinv_;
  Eigen::VectorXd xi_, sol_, scale_;
  LearnResult result_;
};

/// Algorithm J (Jiang & Jiang 2012): neither A nor B. Unknowns: the n(n+1)/2 entries of P_k and
/// the mn entries of K_{k+1}. Needs rank[I_xx, I_xu] = n(n+1)/2 + mn: exploration in the input.
class ModelFreeLearner {
 public:
  /// @throws std::invalid_argument on n, m < 1 or invalid options.
  ModelFreeLearner(Eigen::Index n, Eigen::Index m, const LearnOptions& options = {});
  /// @throws std::invalid_argument as KnownBLearner::Learn (there is no B to check).
  const LearnResult& Learn(const IntervalData& data, const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R,
                           const Eigen::MatrixXd& K0);
  const LearnOptions& options() const { return options_; }

 private:
  Eigen::Index n_, m_;
  LearnOptions options_;
  Eigen::MatrixXd theta_, scaled_, Qk_, Kk_, Knext_, H_;
  Eigen::VectorXd xi_, sol_, scale_;
  LearnResult result_;
};

/// Convenience forms (a learner made for one call).
LearnResult LearnKnownB(const IntervalData& data, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                        const Eigen::MatrixXd& R, const Eigen::MatrixXd& K0, const LearnOptions& options = {});
LearnResult LearnModelFree(const IntervalData& data, const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R,
                           const Eigen::MatrixXd& K0, const LearnOptions& options = {});

/// rho(M) = max |lambda_i(M)| of a square matrix, the fastest rate of x' = M x (1/s). A closed
/// form for n <= 2, the eigenvalues of the real Schur form beyond (no eigenvectors; fixed-size
/// storage for a fixed-size M, so the known_b fast path allocates nothing). NaN when M is not
/// finite; the bound max_i sum_j |m_ij| >= rho if the Schur iteration fails.
template <typename Derived>
double FastestRate(const Eigen::MatrixBase<Derived>& M_in) {
  using Mat = Eigen::Matrix<double, Derived::RowsAtCompileTime, Derived::ColsAtCompileTime>;
  const Mat M(M_in);
  if (!M.allFinite()) return std::numeric_limits<double>::quiet_NaN();
  if (M.rows() == 1) return std::abs(M(0, 0));
  if (M.rows() == 2) {
    const double half = 0.5 * (M(0, 0) + M(1, 1)), det = M(0, 0) * M(1, 1) - M(0, 1) * M(1, 0);
    const double disc = half * half - det;
    return disc >= 0.0 ? std::abs(half) + std::sqrt(disc) : std::sqrt(det);  // complex pair: |lambda|^2 = det
  }
  const Eigen::EigenSolver<Mat> es(M, false);
  if (es.info() != Eigen::Success) return M.cwiseAbs().rowwise().sum().maxCoeff();
  return es.eigenvalues().cwiseAbs().maxCoeff();
}

/// The data window of a request of the real-time known_b learner (docs/learning.md, "The data
/// window"): a fixed fraction of the fastest time constant of the closed loop the data are
/// collected under, x' = Acl x with Acl = A - B K_start, capped at the window of a slow loop:
///     T = min(max_window, time_constants / rho(Acl)),   rho = max |lambda_i(Acl)|.
/// Why: the data are RK4 steps of h = T / steps, whose relative error is about (h rho)^4 / 120
/// and which diverge beyond h rho = 2.8; with 2 steps and 0.05 time constants h rho = 0.025
/// (error about 3e-9) whatever the loop's speed. A fixed 0.01 s gave h rho = 10 on a maglev's
/// -2000 rad/s electrical pole: its requests failed (P not positive definite). Shorter windows cost no accuracy
/// down to the rounding of x(T) - x(0), eps / (T rho_slow), far below the RK4 error here.
struct DataWindowRule {
  double max_window = 0.01;     ///< s; the window of a loop slower than time_constants / max_window (5 rad/s)
  double time_constants = 0.05; ///< T rho(Acl) of a fast loop
  /// The window for a closed loop whose fastest eigenvalue has modulus `rate` (1/s); max_window
  /// for rate <= 0 or not finite (no time scale to follow).
  double Window(double rate) const;
  /// The window for data collected under x' = Acl x. The bound max_i sum_j |a_ij| >= rho decides
  /// a slow loop without eigenvalues (most requests of a slow system).
  template <typename Derived>
  double WindowFor(const Eigen::MatrixBase<Derived>& Acl_in) const {
    using Mat = Eigen::Matrix<double, Derived::RowsAtCompileTime, Derived::ColsAtCompileTime>;
    const Mat Acl(Acl_in);
    const double bound = Acl.cwiseAbs().rowwise().sum().maxCoeff();
    if (!(bound * max_window > time_constants)) return max_window;  // slow, or not finite
    return Window(FastestRate(Acl));
  }
};

/// Why a learner may have failed on data of a window `window` long, when that window is long for
/// the loop: "the data window 0.01 s is 20x the closed loop's time constant 0.0005 s (fastest
/// eigenvalue modulus 2000 rad/s of A - B K): RK4 data over it are inaccurate or diverge; leave
/// window automatic (0.05 time constants) or set window <= 2.5e-05". Empty when window * rate <=
/// kLongWindow (10 times the rule's 0.05: accurate enough not to be the cause).
std::string WindowHint(double window, double rate);
constexpr double kLongWindow = 0.5;

/// Kleinman's model-based iteration from K0 (the reference the learners reproduce with exact
/// data): K_1 .. K_count and the P_0 .. P_{count-1} they come from.
struct KleinmanIterates {
  std::vector<Eigen::MatrixXd> P, K;
};
/// @throws std::invalid_argument on wrong sizes.
KleinmanIterates Kleinman(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                          const Eigen::MatrixXd& R, const Eigen::MatrixXd& K0, int count);

}  // namespace sdre
