#include <sdre/control/irl.hpp>

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "detail/checks.hpp"

namespace sdre {

int IrlOptions::Samples() const { return static_cast<int>(std::lround(window / sample_time)) + 1; }

bool IrlOptions::IsValid(int n, std::string* why) const {
  auto fail = [&](const std::string& msg) {
    if (why != nullptr) *why = msg;
    return false;
  };
  const int unknowns = n * (n + 1) / 2;
  if (max_iterations < 1) return fail("irl: max_iterations must be >= 1, got " + std::to_string(max_iterations));
  if (rollouts < unknowns)
    return fail("irl: rollouts must be >= n(n+1)/2 = " + std::to_string(unknowns) + " to identify P, got " +
                std::to_string(rollouts));
  if (!(sample_time > 0.0) || !std::isfinite(sample_time))
    return fail("irl: sample_time must be finite and > 0, got " + std::to_string(sample_time));
  if (!(window >= sample_time) || !std::isfinite(window))
    return fail("irl: window must be finite and >= sample_time, got " + std::to_string(window));
  if (std::abs(window / sample_time - std::round(window / sample_time)) > 1e-9 * (window / sample_time))
    return fail("irl: window must be a whole number of sample_time, got window = " + std::to_string(window) +
                ", sample_time = " + std::to_string(sample_time));
  // Bounded work per request: the data of one IRL solve are rollouts x samples points (the
  // paper's 15 x 100; a limit 600x that, so a mistyped value is an error, not hours of work).
  if (rollouts > IrlOptions::kMaxRollouts)
    return fail("irl: rollouts must be at most " + std::to_string(IrlOptions::kMaxRollouts) + ", got " + std::to_string(rollouts));
  if (static_cast<double>(rollouts) * (window / sample_time) > IrlOptions::kMaxDataPoints)
    return fail("irl: rollouts x window / sample_time must be at most " + std::to_string(static_cast<long>(IrlOptions::kMaxDataPoints)) +
                " (the data points of one request), got " + std::to_string(rollouts) + " x " +
                std::to_string(window / sample_time));
  if (max_iterations > IrlOptions::kMaxIterations)
    return fail("irl: max_iterations must be at most " + std::to_string(IrlOptions::kMaxIterations) + ", got " +
                std::to_string(max_iterations));
  if (quadrature == IrlQuadrature::kPaperTrapz && Samples() < 3)
    return fail("irl: the paper quadrature needs window >= 2 sample_time");
  if (!(noise >= 0.0) || !std::isfinite(noise))
    return fail("irl: noise must be finite and >= 0, got " + std::to_string(noise));
  if (!(tolerance > 0.0) || !std::isfinite(tolerance))
    return fail("irl: tolerance must be finite and > 0, got " + std::to_string(tolerance));
  if (!(rank_tolerance > 0.0 && rank_tolerance < 1.0))
    return fail("irl: rank_tolerance must be in (0, 1), got " + std::to_string(rank_tolerance));
  return true;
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

const IrlResult& IrlSolver::Solve(const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R,
                                  const Eigen::MatrixXd& K0, const DataSource& source, NormalRng& rng) {
  const Eigen::Index n = n_, m = m_;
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
  r_chol_.compute(R);
  if (r_chol_.info() != Eigen::Success)
    throw std::invalid_argument("SolveIrl: R must be positive definite, got R = " + detail::Show(R));

  const IrlOptions& options = options_;
  const int unknowns = static_cast<int>(n * (n + 1) / 2);
  const Eigen::Index steps = options.Samples() - 1;
  const double ts = options.sample_time;
  IrlResult& result = result_;
  result.status = IrlStatus::kNotRun;
  result.message.clear();
  result.iterations = 0;
  result.rank = 0;
  result.condition_number = 0.0;
  result.last_change = 0.0;
  result.K = K0;
  result.P.setZero();

  for (int j = 0; j < options.max_iterations; ++j) {
    // The draws in the documented order: per rollout n for x(0), then m per sample.
    for (int i = 0; i < options.rollouts; ++i) {
      for (Eigen::Index s = 0; s < n; ++s) batch_.x0(s, i) = rng();
      double* noise = batch_.noise.data() + static_cast<Eigen::Index>(i) * steps * m;
      for (Eigen::Index k = 0; k < steps * m; ++k) noise[k] = options.noise * rng();
    }
    if (!source.CollectBatch(result.K, ts, Q, R, options.quadrature, batch_))
      throw std::invalid_argument("SolveIrl: quadrature = source, but the data source measures no integral");
    for (int i = 0; i < options.rollouts; ++i) {
      // xbar(x0) - xbar(x(T)), xbar = [x_a x_b, a <= b] (row-major upper triangle).
      Eigen::Index c = 0;
      for (Eigen::Index a = 0; a < n; ++a)
        for (Eigen::Index b = a; b < n; ++b, ++c)
          phi_(i, c) = batch_.x0(a, i) * batch_.x0(b, i) - batch_.x_end(a, i) * batch_.x_end(b, i);
      sai_(i) = batch_.cost(i);
    }
    result.iterations = j + 1;
    if (!phi_.allFinite() || !sai_.allFinite()) {
      result.status = IrlStatus::kNonFinite;
      std::ostringstream os;
      os << "irl: the rollouts of iteration " << j + 1 << " are not finite (the policy K = "
         << detail::Show(result.K) << " may be destabilizing)";
      result.message = os.str();
      return result;
    }
    svd_.compute(phi_, Eigen::ComputeThinU | Eigen::ComputeThinV);
    const Eigen::VectorXd& sv = svd_.singularValues();
    svd_.setThreshold(options.rank_tolerance);
    result.rank = static_cast<int>(svd_.rank());
    result.condition_number = sv(sv.size() - 1) > 0.0 ? sv(0) / sv(sv.size() - 1)
                                                       : std::numeric_limits<double>::infinity();
    if (result.rank < unknowns) {
      result.status = IrlStatus::kRankDeficient;
      std::ostringstream os;
      os << "irl: the least-squares problem of iteration " << j + 1 << " has rank " << result.rank << " < "
         << unknowns << " (condition number " << result.condition_number << "): too little excitation";
      result.message = os.str();
      return result;
    }
    pbar_ = svd_.solve(sai_);
    Eigen::Index c = 0;
    for (Eigen::Index a = 0; a < n; ++a)
      for (Eigen::Index b = a; b < n; ++b) {
        const double v = pbar_(c++);
        if (a == b) result.P(a, a) = v;
        else result.P(a, b) = result.P(b, a) = 0.5 * v;
      }
    K_next_.noalias() = B.transpose() * result.P;
    r_chol_.solveInPlace(K_next_);
    if (!K_next_.allFinite()) {
      result.status = IrlStatus::kNonFinite;
      result.message = "irl: the learned P is not finite at iteration " + std::to_string(j + 1);
      return result;
    }
    if (m == 1 || n == 1) {
      result.last_change = (K_next_ - result.K).norm();
    } else {
      const Eigen::MatrixXd dK = K_next_ - result.K;
      result.last_change = Eigen::JacobiSVD<Eigen::MatrixXd>(dK).singularValues()(0);
    }
    result.K = K_next_;
    if (result.last_change < options.tolerance) {
      result.status = IrlStatus::kConverged;
      return result;
    }
  }
  result.status = IrlStatus::kMaxIterations;
  std::ostringstream os;
  os << "irl: not converged after " << options.max_iterations << " iterations (||K_{j+1} - K_j|| = "
     << result.last_change << " >= " << options.tolerance << ")";
  result.message = os.str();
  return result;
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
