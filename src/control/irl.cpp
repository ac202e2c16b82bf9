#include <sdre/control/irl.hpp>

#include <cmath>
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

namespace {

// xbar(x) = [x_i x_j, i <= j], row-major over the upper triangle.
void QuadraticBasis(const Eigen::VectorXd& x, Eigen::Ref<Eigen::RowVectorXd> out) {
  Eigen::Index c = 0;
  for (Eigen::Index i = 0; i < x.size(); ++i)
    for (Eigen::Index j = i; j < x.size(); ++j) out(c++) = x(i) * x(j);
}

// x'Mx for small dynamic sizes without temporaries (this runs once per sample).
double QuadForm(const Eigen::MatrixXd& M, const double* x, Eigen::Index n) {
  double s = 0.0;
  for (Eigen::Index j = 0; j < n; ++j) {
    double col = 0.0;
    for (Eigen::Index i = 0; i < n; ++i) col += M(i, j) * x[i];
    s += col * x[j];
  }
  return s;
}

double RunningCostIntegral(const Rollout& r, const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R,
                           double ts, IrlQuadrature quadrature) {
  const Eigen::Index steps = r.U.cols();  // Nt - 1
  const Eigen::Index n = r.X.rows(), m = r.U.rows();
  auto cost = [&](Eigen::Index k, Eigen::Index ku) {
    return QuadForm(Q, r.X.data() + k * n, n) + QuadForm(R, r.U.data() + ku * m, m);
  };
  double sum = 0.0;
  switch (quadrature) {
    case IrlQuadrature::kPaperTrapz: {
      // trapz over r_0 .. r_{Nt-2}: the reference code leaves out [T - Ts, T]
      double prev = cost(0, 0);
      for (Eigen::Index k = 0; k + 1 < steps; ++k) {
        const double next = cost(k + 1, k + 1);
        sum += 0.5 * ts * (prev + next);
        prev = next;
      }
      return sum;
    }
    case IrlQuadrature::kTrapz: {
      double prev = cost(0, 0);
      for (Eigen::Index k = 0; k < steps; ++k) {
        const double next = cost(k + 1, std::min(k + 1, steps - 1));
        sum += 0.5 * ts * (prev + next);
        prev = next;
      }
      return sum;
    }
    case IrlQuadrature::kSource:
      return r.integral.value();
  }
  return sum;
}

}  // namespace

IrlResult SolveIrl(const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R,
                   const Eigen::MatrixXd& K0, const DataSource& source, const IrlOptions& options,
                   NormalRng& rng) {
  const Eigen::Index n = B.rows(), m = B.cols();
  if (n == 0 || m == 0)
    throw std::invalid_argument("SolveIrl: B must be n x m with n, m >= 1, got " + std::to_string(n) + " x " +
                                std::to_string(m));
  std::string why;
  if (!options.IsValid(static_cast<int>(n), &why)) throw std::invalid_argument("SolveIrl: " + why);
  detail::CheckSquare("SolveIrl: Q", Q, n);
  detail::CheckSquare("SolveIrl: R", R, m);
  detail::CheckSize("SolveIrl: K0", K0, m, n);
  detail::CheckFinite("SolveIrl: B", B);
  detail::CheckFinite("SolveIrl: Q", Q);
  detail::CheckFinite("SolveIrl: R", R);
  detail::CheckFinite("SolveIrl: K0", K0);
  detail::CheckSymmetric("SolveIrl: Q", Q);
  detail::CheckSymmetric("SolveIrl: R", R);
  const Eigen::LLT<Eigen::MatrixXd> r_chol(R);
  if (r_chol.info() != Eigen::Success)
    throw std::invalid_argument("SolveIrl: R must be positive definite, got R = " + detail::Show(R));

  const int unknowns = static_cast<int>(n * (n + 1) / 2);
  const int nt = options.Samples();
  const double ts = options.sample_time;
  IrlResult result;
  result.K = K0;
  Eigen::MatrixXd phi(options.rollouts, unknowns);
  Eigen::VectorXd sai(options.rollouts);
  Eigen::VectorXd x0(n);
  Eigen::MatrixXd noise(m, nt - 1);
  Eigen::RowVectorXd basis0(unknowns), basis1(unknowns);

  for (int j = 0; j < options.max_iterations; ++j) {
    for (int i = 0; i < options.rollouts; ++i) {
      for (Eigen::Index s = 0; s < n; ++s) x0(s) = rng();
      for (Eigen::Index k = 0; k < noise.cols(); ++k)
        for (Eigen::Index s = 0; s < m; ++s) noise(s, k) = options.noise * rng();
      const Rollout roll = source.Collect(result.K, x0, noise, ts, Q, R);
      if (options.quadrature == IrlQuadrature::kSource && !roll.integral)
        throw std::invalid_argument("SolveIrl: quadrature = source, but the data source measures no integral");
      QuadraticBasis(roll.X.col(0), basis0);
      QuadraticBasis(roll.X.col(roll.X.cols() - 1), basis1);
      phi.row(i) = basis0 - basis1;
      sai(i) = RunningCostIntegral(roll, Q, R, ts, options.quadrature);
    }
    result.iterations = j + 1;
    if (!phi.allFinite() || !sai.allFinite()) {
      result.status = IrlStatus::kNonFinite;
      std::ostringstream os;
      os << "irl: the rollouts of iteration " << j + 1 << " are not finite (the policy K = "
         << detail::Show(result.K) << " may be destabilizing)";
      result.message = os.str();
      return result;
    }
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(phi, Eigen::ComputeThinU | Eigen::ComputeThinV);
    const Eigen::VectorXd& sv = svd.singularValues();
    svd.setThreshold(options.rank_tolerance);
    result.rank = static_cast<int>(svd.rank());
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
    const Eigen::VectorXd pbar = svd.solve(sai);
    Eigen::MatrixXd P(n, n);
    Eigen::Index c = 0;
    for (Eigen::Index a = 0; a < n; ++a)
      for (Eigen::Index b = a; b < n; ++b) {
        const double v = pbar(c++);
        if (a == b) P(a, a) = v;
        else P(a, b) = P(b, a) = 0.5 * v;
      }
    const Eigen::MatrixXd K_next = r_chol.solve(B.transpose() * P);
    result.P = P;
    if (!K_next.allFinite()) {
      result.status = IrlStatus::kNonFinite;
      result.message = "irl: the learned P is not finite at iteration " + std::to_string(j + 1);
      return result;
    }
    const Eigen::MatrixXd dK = K_next - result.K;
    result.last_change = (dK.cols() == 1 || dK.rows() == 1) ? dK.norm()
                         : Eigen::JacobiSVD<Eigen::MatrixXd>(dK).singularValues()(0);
    result.K = K_next;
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

}  // namespace sdre
