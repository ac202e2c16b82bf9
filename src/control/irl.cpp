#include <sdre/control/irl.hpp>

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include <sdre/control/controller_option_keys.hpp>
#include <sdre/control/policy_iteration.hpp>

#include "detail/checks.hpp"

namespace sdre {

int IrlOptions::Samples() const { return static_cast<int>(std::lround(window / sample_time)) + 1; }

// The library's text form (CheckIrlOptions, controller_option_keys.hpp): "irl: " + the reason.
bool IrlOptions::IsValid(int n, std::string* why) const {
  const std::optional<OptionError> e = CheckIrlOptions(*this, n);
  if (e && why != nullptr) *why = "irl: " + e->Message();
  return !e;
}

IrlSolver::IrlSolver(Eigen::Index n, Eigen::Index m, const IrlOptions& options)
    // r_chol_ is sized here, not assigned: Eigen's LLT(size) leaves its info member unset, and
    // moving it would read that (UBSan: not a valid value for type 'ComputationInfo').
    : n_(n), m_(m), options_(options), r_chol_(m > 0 ? m : 1) {
  if (n < 1 || m < 1)
    throw std::invalid_argument("IrlSolver: n and m must be >= 1, got n = " + std::to_string(n) +
                                ", m = " + std::to_string(m));
  std::string why;
  if (!options.IsValid(static_cast<int>(n), &why)) throw std::invalid_argument("SolveIrl: " + why);
  const Eigen::Index rows = options.rollouts, unknowns = n * (n + 1) / 2, nt = options.Samples();
  batch_.x0.resize(n, rows);
  batch_.noise.resize(m, rows * (nt - 1));
  batch_.x_end.resize(n, rows);
  batch_.cost.resize(rows);
  phi_.resize(rows, unknowns);
  sai_.resize(rows);
  pbar_.resize(unknowns);
  svd_ = Eigen::JacobiSVD<Eigen::MatrixXd>(rows, unknowns, Eigen::ComputeThinU | Eigen::ComputeThinV);
  K_next_.resize(m, n);
  result_.P.resize(n, n);
  result_.K.resize(m, n);
}

namespace {

// Vrabie et al.'s Algorithm 2 as a Problem of detail::PolicyIterate: on-policy, so every
// evaluation draws and collects fresh rollouts under the current gain; the least squares are the
// plain SVD of [xbar(x0) - xbar(x(T))] (the paper's), the improvement K = R^-1 B' P by R's
// Cholesky factor. The references are IrlSolver's workspace.
struct PaperIteration {
  const IrlOptions& o;
  Eigen::Index n, m;
  const Eigen::MatrixXd& B;
  const Eigen::MatrixXd& Q;
  const Eigen::MatrixXd& R;
  const DataSource& source;
  NormalRng& rng;
  RolloutBatch& batch;
  Eigen::MatrixXd& phi;
  Eigen::VectorXd& sai;
  Eigen::VectorXd& pbar;
  Eigen::JacobiSVD<Eigen::MatrixXd>& svd;
  const Eigen::LLT<Eigen::MatrixXd>& r_chol;
  Eigen::MatrixXd& K_next;
  IrlResult& result;

  int Unknowns() const { return static_cast<int>(n * (n + 1) / 2); }
  const Eigen::MatrixXd& P() const { return result.P; }
  // The paper's ||K_{j+1} - K_j||_2 (IrlOptions::tolerance): the Frobenius norm of a vector.
  double Change() const {
    if (m == 1 || n == 1) return (K_next - result.K).norm();
    const Eigen::MatrixXd dK = K_next - result.K;
    return Eigen::JacobiSVD<Eigen::MatrixXd>(dK).singularValues()(0);
  }
  const Eigen::MatrixXd& Next() const { return K_next; }
  void Record(int, double, const detail::RankReport&) {}
  void Advance() { result.K = K_next; }

  detail::PiEnd Evaluate(int j, detail::RankReport& ls) {
    const Eigen::Index steps = o.Samples() - 1;
    // The draws in the documented order: per rollout n for x(0), then m per sample.
    for (int i = 0; i < o.rollouts; ++i) {
      for (Eigen::Index a = 0; a < n; ++a) batch.x0(a, i) = rng();
      double* noise = batch.noise.data() + static_cast<Eigen::Index>(i) * steps * m;
      for (Eigen::Index k = 0; k < steps * m; ++k) noise[k] = o.noise * rng();
    }
    if (!source.CollectBatch(result.K, o.sample_time, Q, R, o.quadrature, batch))
      throw std::invalid_argument("SolveIrl: quadrature = source, but the data source measures no integral");
    for (int i = 0; i < o.rollouts; ++i) {
      // xbar(x0) - xbar(x(T)), xbar = [x_a x_b, a <= b] (row-major upper triangle).
      Eigen::Index c = 0;
      for (Eigen::Index a = 0; a < n; ++a)
        for (Eigen::Index b = a; b < n; ++b, ++c)
          phi(i, c) = batch.x0(a, i) * batch.x0(b, i) - batch.x_end(a, i) * batch.x_end(b, i);
      sai(i) = batch.cost(i);
    }
    if (!phi.allFinite() || !sai.allFinite()) {
      std::ostringstream os;
      os << "irl: the rollouts of iteration " << j + 1 << " are not finite (the policy K = "
         << detail::Show(result.K) << " may be destabilizing)";
      result.message = os.str();
      return detail::PiEnd::kNonFinite;
    }
    ls = detail::LeastSquares<Eigen::Dynamic, Eigen::Dynamic>::SolveSvd(svd, phi, sai, o.rank_tolerance, pbar);
    return detail::PiEnd::kContinue;
  }

  bool Improve() {
    detail::UnpackVech(pbar, 0.5, result.P);
    K_next.noalias() = B.transpose() * result.P;
    r_chol.solveInPlace(K_next);
    return K_next.allFinite();
  }
};

void CheckIrlArguments(Eigen::Index n, Eigen::Index m, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                       const Eigen::MatrixXd& R, const Eigen::MatrixXd& K0) {
  detail::CheckSize("SolveIrl: B", B, n, m);
  detail::CheckSquare("SolveIrl: Q", Q, n);
  detail::CheckSquare("SolveIrl: R", R, m);
  detail::CheckSize("SolveIrl: K0", K0, m, n);
  detail::CheckFinite("SolveIrl: B", B);
  detail::CheckFinite("SolveIrl: Q", Q);
  detail::CheckFinite("SolveIrl: R", R);
  detail::CheckFinite("SolveIrl: K0", K0);
  detail::CheckSymmetric("SolveIrl: Q", Q);
  detail::CheckSymmetric("SolveIrl: R", R);
}

// The core's end as the paper learner's status and message.
void FinishIrl(detail::PiEnd end, const detail::PiTrace& trace, const IrlOptions& o, Eigen::Index n,
               const Eigen::MatrixXd& K_next, IrlResult& result) {
  result.iterations = trace.iterations;
  result.rank = trace.ls.rank;
  result.condition_number = trace.ls.condition;
  result.last_change = trace.change;
  std::ostringstream os;
  switch (end) {
    case detail::PiEnd::kConverged:
      result.K = K_next;
      result.status = IrlStatus::kConverged;
      return;
    case detail::PiEnd::kRankDeficient:
      result.status = IrlStatus::kRankDeficient;
      os << "irl: the least-squares problem of iteration " << trace.iterations << " has rank " << result.rank << " < "
         << n * (n + 1) / 2 << " (condition number " << result.condition_number << "): too little excitation";
      result.message = os.str();
      return;
    case detail::PiEnd::kNonFinite:
      result.status = IrlStatus::kNonFinite;
      if (result.message.empty())  // (Evaluate names rollouts that are not finite)
        result.message = "irl: the learned P is not finite at iteration " + std::to_string(trace.iterations);
      return;
    default:  // kMaxIterations: the paper's rule has neither stall nor a fixed count
      result.status = IrlStatus::kMaxIterations;
      os << "irl: not converged after " << o.max_iterations << " iterations (||K_{j+1} - K_j|| = "
         << result.last_change << " >= " << o.tolerance << ")";
      result.message = os.str();
      return;
  }
}

}  // namespace

const IrlResult& IrlSolver::Solve(const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R,
                                  const Eigen::MatrixXd& K0, const DataSource& source, NormalRng& rng) {
  CheckIrlArguments(n_, m_, B, Q, R, K0);
  r_chol_.compute(R);
  if (r_chol_.info() != Eigen::Success)
    throw std::invalid_argument("SolveIrl: R must be positive definite, got R = " + detail::Show(R));
  result_.status = IrlStatus::kNotRun;
  result_.message.clear();
  result_.K = K0;
  result_.P.setZero();
  // The paper's rule: ||K_{j+1} - K_j|| below an absolute tolerance, no stall test.
  detail::StopRule rule;
  rule.tolerance = options_.tolerance;
  rule.max_iterations = options_.max_iterations;
  rule.scale = detail::StopRule::Scale::kAbsolute;
  PaperIteration iteration{options_, n_, m_,   B,    Q,   R,       source, rng, batch_, phi_, sai_,
                           pbar_,    svd_, r_chol_, K_next_, result_};
  detail::PiTrace trace;
  const detail::PiEnd end = detail::PolicyIterate(rule, detail::Definiteness::kUnchecked, iteration, trace);
  FinishIrl(end, trace, options_, n_, K_next_, result_);
  return result_;
}

IrlResult SolveIrl(const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R,
                   const Eigen::MatrixXd& K0, const DataSource& source, const IrlOptions& options,
                   NormalRng& rng) {
  const Eigen::Index n = B.rows(), m = B.cols();
  if (n == 0 || m == 0)
    throw std::invalid_argument("SolveIrl: B must be n x m with n, m >= 1, got " + std::to_string(n) + " x " +
                                std::to_string(m));
  IrlSolver solver(n, m, options);
  return solver.Solve(B, Q, R, K0, source, rng);
}

}  // namespace sdre
