#include "peer/carex_cases.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <exception>
#include <limits>
#include <stdexcept>

namespace sdre::peer {
namespace {

using Eigen::MatrixXd;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double RelativeError(const MatrixXd& X, const MatrixXd& exact) {
  const double den = exact.norm();
  return den > 0.0 ? (X - exact).norm() / den : (X - exact).norm();
}

std::string Sci(double v) {
  if (std::isnan(v)) return "n/a";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1e", v);
  return buf;
}

}  // namespace

std::vector<CarexCase> CarexCases() {
  std::vector<CarexCase> cases;
  auto add = [&](int g, int k, std::vector<double> dpar = {}, int size = 0) {
    cases.push_back({g, k, CarexParams{std::move(dpar), size}});
  };
  // Defaults of every example that needs no data file.
  for (int k : {1, 2}) add(1, k);
  for (int k = 1; k <= 8; ++k) add(2, k);
  for (int k : {1, 2}) add(3, k);
  for (int k = 1; k <= 3; ++k) add(4, k);

  // Parameter ranges (BB01AD's notes on each example), in decade steps toward the hard end,
  // stopping where the defining quantity reaches the limits of double precision.
  // 2.1 Arnold/Laub Ex.1: (A, B) unstabilizable as eps -> 0 (default 1e-6; X11 ~ 2/eps^2).
  for (double e : {1.0, 1e-2, 1e-4, 1e-8, 1e-10, 1e-12, 1e-14}) add(2, 1, {e});
  // 2.2 Arnold/Laub Ex.3: R = [1+eps 1; 1 1] singular as eps -> 0 (default 1e-8); 1 + eps is
  // still distinct from 1 at 1e-14.
  for (double e : {1.0, 1e-2, 1e-4, 1e-6, 1e-10, 1e-12, 1e-14}) add(2, 2, {e});
  // 2.3 Kenney/Laub/Wette Ex.2: ill conditioned as eps -> oo (default 1e6).
  for (double e : {1.0, 1e2, 1e4, 1e8, 1e10, 1e12}) add(2, 3, {e});
  // 2.4 Bai/Qian: ill-conditioned Hamiltonian as eps -> 0 (default 1e-7; Q = eps^2 I).
  for (double e : {1.0, 1e-2, 1e-4, 1e-6, 1e-8, 1e-10, 1e-12}) add(2, 4, {e});
  // 2.5 Laub 1992: Hamiltonian eigenvalues +-eps +-i, on the axis at eps = 0 (the default).
  for (double e : {1.0, 1e-2, 1e-4, 1e-6, 1e-8, 1e-10, 1e-12}) add(2, 5, {e});
  // 2.6 Petkov et al.: increasingly badly scaled as eps -> oo (default 1e6), to 1e9 and beyond.
  for (double e : {1.0, 1e3, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14}) add(2, 6, {e});
  // 2.7 Chow/Kokotovic: singularly perturbed as eps -> 0 (default 1e-6).
  for (double e : {1.0, 1e-2, 1e-4, 1e-8, 1e-10}) add(2, 7, {e});
  // 2.8 Arnold/Laub Ex.2: closed-loop eigenvalues -eps^2/2 +- i as eps -> 0 (default 1e-6).
  for (double e : {1.0, 1e-2, 1e-4, 1e-5, 1e-7, 1e-8}) add(2, 8, {e});
  // 3.1 Laub Ex.4: string of l vehicles, n = 2l - 1 (default l = 20).
  for (int l : {5, 10, 40}) add(3, 1, {}, l);
  // 3.2 Laub Ex.5: circulant, n (default 64).
  for (int n : {8, 16, 128}) add(3, 2, {}, n);
  // 4.1 Laub Ex.6: ill conditioned as n grows (default n = 21, q = r = 1), up to n = 40.
  for (int n : {5, 10, 30, 40}) add(4, 1, {}, n);
  for (double r : {1e-2, 1e2}) add(4, 1, {1.0, r}, 21);
  // 4.2 Rosen/Wang heat flow: n (default 100), diffusion a (default 0.01).
  for (int n : {20, 50}) add(4, 2, {}, n);
  for (double a : {1.0, 1e-1, 1e-3}) add(4, 2, {a}, 100);
  // 4.3 Hench et al. springs, dashpots, masses: l masses, n = 2l (default l = 30, mu = delta =
  // 4, kappa = 1).
  for (int l : {5, 10, 50}) add(4, 3, {}, l);
  for (double mu : {1e-2, 1e2}) add(4, 3, {mu}, 30);
  for (double kappa : {1e-2, 1e2}) add(4, 3, {4.0, 4.0, kappa}, 30);
  return cases;
}

CaseOutcome RunCase(const CarexCase& c) {
  CaseOutcome o;
  o.problem = GenerateCarex(c.group, c.number, c.params);
  const CarexProblem& p = o.problem;

  o.ours_error = kNaN;
  o.ours_abscissa = kNaN;
  o.ours_closed_loop_norm = kNaN;
  try {
    o.ours = SolveCare(p.A, p.B, p.Q, p.R);
  } catch (const std::exception& e) {
    o.ours_threw = true;
    o.ours_exception = e.what();
  }
  if (!o.ours_threw && o.ours.P.size() > 0 && o.ours.P.allFinite()) {
    if (p.has_exact_x) o.ours_error = RelativeError(o.ours.P, p.X);
    // Recomputed from P alone, not taken from the result's K or abscissa.
    const MatrixXd F = p.A - p.B * p.R.llt().solve(p.B.transpose() * o.ours.P);
    o.ours_closed_loop_norm = F.norm();
    o.ours_abscissa = Eigen::EigenSolver<MatrixXd>(F, false).eigenvalues().real().maxCoeff();
  }

  o.exact_abscissa = kNaN;
  if (p.has_exact_x) {
    const MatrixXd F = p.A - p.G * p.X;
    o.exact_abscissa = Eigen::EigenSolver<MatrixXd>(F, false).eigenvalues().real().maxCoeff();
    o.exact_not_stabilizing = !(o.exact_abscissa < -kStabilityMargin * std::max(1.0, F.norm()));
    o.exact_within_sqrt_eps =
        !(o.exact_abscissa < -std::sqrt(std::numeric_limits<double>::epsilon()) * std::max(1.0, F.norm()));
  }

  o.peer = SolveWithSb02md(p.A, p.G, p.Q);
  o.peer_residual = kNaN;
  o.peer_error = kNaN;
  if (o.peer.info == 0 && o.peer.X.allFinite()) {
    o.peer_residual = CareResidual(p.A, p.B, p.Q, p.R, o.peer.X);
    if (p.has_exact_x) o.peer_error = RelativeError(o.peer.X, p.X);
  }
  return o;
}

bool OursVerified(const CaseOutcome& o) {
  if (o.ours_threw || std::isnan(o.ours_abscissa)) return false;
  const double residual = CareResidual(o.problem.A, o.problem.B, o.problem.Q, o.problem.R, o.ours.P);
  return o.ours_abscissa < -kStabilityMargin * std::max(1.0, o.ours_closed_loop_norm) &&
         residual <= CareOptions{}.residual_tolerance;
}

namespace {

Verdict JudgeSolvers(const CaseOutcome& o) {
  const std::string status = o.ours_threw ? "an exception" : ToString(o.ours.status);
  if (o.ours_threw) return {false, "FAIL: SolveCare threw: " + o.ours_exception};
  const bool solved = o.ours.status == CareStatus::kSolved;
  if (o.exact_not_stabilizing && solved)
    return {false, "FAIL: ours reports solved where no stabilizing solution exists (the exact X leaves max Re "
                   "eig(A - G X) = " + Sci(o.exact_abscissa) + ")"};
  if (!solved && o.exact_within_sqrt_eps &&
      (o.ours.status == CareStatus::kImaginaryAxisEigenvalues || o.ours.status == CareStatus::kNotDetectable))
    return {true, std::string(o.exact_not_stabilizing ? "no stabilizing solution exists" :
                                                        "exact closed-loop margin below sqrt(eps): undecidable") +
                      ", ours reports " + status};
  const bool peer_ok = o.peer.info == 0 && o.peer.stabilizing;
  if (peer_ok) {
    const double bound = kResidualFactor * std::max(o.peer_residual, kResidualFloor);
    const double floor_bound = std::max(o.peer_residual, kResidualFloor);
    if (solved) {
      if (o.ours.residual <= floor_bound) return {true, "ok"};
      if (o.ours.residual <= bound) return {true, "ours within 10x"};
      return {false, "FAIL: residual " + Sci(o.ours.residual) + " > 10x SB02MD's " +
                         Sci(o.peer_residual)};
    }
    if (o.peer_residual > CareOptions{}.residual_tolerance)
      return {true, "SB02MD inaccurate, ours reports " + status};
    return {false, "FAIL: ours reports " + status + " where SB02MD solves it (residual " +
                       Sci(o.peer_residual) + ")"};
  }
  const std::string peer_state =
      o.peer.info != 0 ? "SB02MD fails" : "SB02MD non-stabilizing";
  if (!solved) {
    if (o.peer.info != 0) return {true, "both fail"};
    return {true, "SB02MD non-stabilizing, ours reports " + status};
  }
  if (OursVerified(o)) return {true, peer_state + ", ours solved (verified)"};
  return {false, "FAIL: " + peer_state + " but ours reports solved with an unverified P "
                 "(max Re eig(A - BK) = " + Sci(o.ours_abscissa) + ", residual " +
                 Sci(o.ours.residual) + ")"};
}

}  // namespace

Verdict Judge(const CaseOutcome& o) {
  Verdict v = JudgeSolvers(o);
  if (o.exact_not_stabilizing)
    v.text += "; note: the exact X is not stabilizing (max Re eig(A - G X_exact) = " +
              Sci(o.exact_abscissa) + "), so no stabilizing solution exists";
  return v;
}

}  // namespace sdre::peer
