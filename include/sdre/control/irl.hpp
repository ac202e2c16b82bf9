#pragma once
/// @file
/// Integral reinforcement learning for the LQR problem (Vrabie, Pastravanu, Abu-Khalaf & Lewis,
/// Automatica 45(2), 2009; the paper's Algorithm 2): policy iteration that learns the CARE
/// solution P from trajectory data, with B, Q, R known and the drift matrix A unknown.
///
/// Iteration j evaluates the policy u = -K_j x from M rollouts of length T through
///     x(0)'P x(0) - x(T)'P x(T) = integral_0^T (x'Qx + u'Ru) dt,
/// a least-squares problem in the n(n+1)/2 entries of P, then improves K_{j+1} = R^-1 B' P.

#include <sdre/control/data_source.hpp>
#include <sdre/control/random.hpp>

#include <sdre/util/enum_names.hpp>

#include <Eigen/Dense>
#include <string>

namespace sdre {

/// Options of SolveIrl(). Defaults are the paper's (Section V-B).
struct IrlOptions {
  /// Limits that keep one request's work bounded (IsValid refuses larger values by name).
  static constexpr int kMaxRollouts = 100000;
  static constexpr double kMaxDataPoints = 1e6;  ///< rollouts x window / sample_time
  static constexpr int kMaxIterations = 100000;
  int max_iterations = 100;   ///< N, policy iterations at most
  int rollouts = 15;          ///< M, rollouts (least-squares rows) per iteration, >= n(n+1)/2
  double sample_time = 1e-3;  ///< Ts
  double window = 0.1;        ///< T, the length of one rollout; Nt = round(T / Ts) + 1 samples
  double noise = 0.01;        ///< standard deviation of the Gaussian exploration added to u
  double tolerance = 1e-4;    ///< stop when ||K_{j+1} - K_j||_2 < tolerance
  IrlQuadrature quadrature = IrlQuadrature::kPaperTrapz;
  /// Singular values below rank_tolerance * s_max count as zero in the least-squares problem.
  double rank_tolerance = 1e-10;

  /// True when usable for n states; otherwise false and a message in *why (if not null).
  bool IsValid(int n, std::string* why) const;
  /// Nt, the number of samples per rollout.
  int Samples() const;
};

/// How SolveIrl() ended.
enum class IrlStatus {
  kNotRun,         ///< no solve has filled the result in
  kConverged,      ///< ||K_{j+1} - K_j|| < tolerance
  kMaxIterations,  ///< max_iterations reached; P, K are the last iterate (the paper uses them)
  kRankDeficient,  ///< the least-squares problem cannot identify P (too little excitation)
  kNonFinite,      ///< a rollout or the learned P is not finite (a destabilizing policy)
  /// IRL-SDRE (not SolveIrl): the run's learning budget (IrlSdreSpec::max_rollout_samples) is spent
  kLearningBudget,
};

template <>
struct EnumNames<IrlStatus> {
  static constexpr std::pair<IrlStatus, std::string_view> kNames[] = {
      {IrlStatus::kNotRun, "not_run"},
      {IrlStatus::kConverged, "converged"},
      {IrlStatus::kMaxIterations, "max_iterations"},
      {IrlStatus::kRankDeficient, "rank_deficient"},
      {IrlStatus::kNonFinite, "non_finite"},
      {IrlStatus::kLearningBudget, "learning_budget"},
  };
};

/// Short snake_case name of a status.
inline const char* ToString(IrlStatus status) { return NameOf(status).data(); }

/// Result of SolveIrl().
struct IrlResult {
  IrlStatus status = IrlStatus::kNotRun;
  Eigen::MatrixXd P;        ///< n x n symmetric, the last policy evaluation
  Eigen::MatrixXd K;        ///< m x n, R^-1 B' P
  int iterations = 0;       ///< policy evaluations performed
  int rank = 0;             ///< rank of the last least-squares matrix (full: n(n+1)/2)
  double condition_number = 0.0;  ///< its 2-norm condition number s_max / s_min
  double last_change = 0.0;       ///< ||K_{j+1} - K_j||_2 of the last iteration
  std::string message;
  bool usable() const { return status == IrlStatus::kConverged || status == IrlStatus::kMaxIterations; }
};

/// SolveIrl() for many problems of one size (IRL-SDRE's gain requests): the options are checked
/// once and the rollouts, the least-squares problem and the result live in the solver, reused by
/// every call.
class IrlSolver {
 public:
  /// @throws std::invalid_argument on invalid options for n states, or m < 1.
  IrlSolver(Eigen::Index n, Eigen::Index m, const IrlOptions& options);
  /// As SolveIrl(); the result is valid until the next call.
  const IrlResult& Solve(const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R,
                         const Eigen::MatrixXd& K0, const DataSource& source, NormalRng& rng);

 private:
  Eigen::Index n_, m_;
  IrlOptions options_;
  RolloutBatch batch_;
  Eigen::MatrixXd phi_;
  Eigen::VectorXd sai_, pbar_;
  Eigen::JacobiSVD<Eigen::MatrixXd> svd_;
  Eigen::LLT<Eigen::MatrixXd> r_chol_;
  Eigen::MatrixXd K_next_;
  IrlResult result_;
};

/// Policy iteration from data. B (n x m), Q (n x n), R (m x m, positive definite), K0 (m x n)
/// a stabilizing initial gain, source the experiment, rng the exploration and initial-state
/// draws (per rollout: n draws for x(0), then m per sample for the noise, in time order).
/// @throws std::invalid_argument on wrong sizes, non-finite input, R not positive definite,
///   or invalid options.
IrlResult SolveIrl(const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R,
                   const Eigen::MatrixXd& K0, const DataSource& source, const IrlOptions& options,
                   NormalRng& rng);

}  // namespace sdre
