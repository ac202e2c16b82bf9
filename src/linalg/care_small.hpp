#pragma once
// Closed-form CARE solvers for the sizes SDRE lives on (n = 1; n = 2 with m = 1), and the
// Newton-Kleinman iteration. Each returns nothing when its preconditions or its accuracy check
// fail, and SolveCare() then uses the Schur method.

#include <sdre/linalg/care.hpp>

#include <optional>

namespace sdre::detail {

/// n = 1, any m. g = B R^-1 B' (scalar), so 2 a p - g p^2 + q = 0.
std::optional<CareResult> SolveCareScalar(double a, double g, double q, const Eigen::MatrixXd& B,
                                          const Eigen::LLT<Eigen::MatrixXd>& r_chol,
                                          const CareOptions& options);

/// n = 2, m = 1, from the characteristic polynomial of the Hamiltonian (even: s^4 + a s^2 + b), the
/// closed-loop polynomial s^2 + c1 s + c0 with c0 = sqrt(b), c1 = sqrt(2 sqrt(b) - a), and the stable
/// invariant subspace as the range of H^2 - c1 H + c0 I; then Newton steps on the closed-form 2 x 2
/// Lyapunov equation until the residual passes options.fast_path_residual.
std::optional<CareResult> SolveCare2x1(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                       const Eigen::MatrixXd& Q, double r, const CareOptions& options);

/// What SolveCare2x1Lean() gives: the stabilizing P and K = b'P / r, with the checks' numbers.
struct Lean2x1 {
  Eigen::Matrix2d P;
  Eigen::RowVector2d K;
  double residual = 0.0;          ///< relative residual of P (as CareResult::residual)
  double abscissa = 0.0;          ///< max Re eig(A - bK)
  double closed_loop_norm = 0.0;  ///< ||A - bK||_F
  int steps = 0;                  ///< Kleinman steps taken
};

/// n = 2, m = 1 without allocation. The optimal closed-loop polynomial s^2 + c1 s + c0 is the
/// stable spectral factor of the Hamiltonian's s^4 + p2 s^2 + p0 (c0 = sqrt(p0),
/// c1 = sqrt(2 c0 - p2)); Ackermann's formula gives the gain K0 that places it,
/// K0 = [-b2, b1] (A^2 + c1 A + c0 I) / det[b, Ab]; Kleinman steps (P from the closed-loop
/// Lyapunov equation in closed form, K = b'P / r) then make P the stabilizing solution, each one
/// squaring K's error, until the relative residual of P passes options.refine_above (at most
/// three steps). False when a precondition fails (eigenvalues near the imaginary axis, (A, b)
/// nearly uncontrollable: sin of the angle between b and Ab below 1e-6) or the result misses
/// options.fast_path_residual or the stability margin: the caller then uses SolveCare2x1 or the
/// Schur method.
bool SolveCare2x1Lean(const Eigen::Matrix2d& A, const Eigen::Vector2d& b, const Eigen::Matrix2d& Q, double r,
                      const CareOptions& options, Lean2x1& out);

/// Newton-Kleinman from P0; empty unless A - G P0 is Hurwitz and the residual reaches
/// options.fast_path_residual within options.max_newton_iterations.
std::optional<CareResult> NewtonKleinman(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                         const Eigen::MatrixXd& Q, const Eigen::MatrixXd& G,
                                         const Eigen::LLT<Eigen::MatrixXd>& r_chol,
                                         const Eigen::MatrixXd& P0, const CareOptions& options);

/// The residual of P evaluated without G = B R^-1 B', for an ill-conditioned R: K = R^-1 B' P is
/// solved through the Cholesky factor and refined with residuals B'P - R K in twice the working
/// precision (compensated dot products, Ogita, Rump & Oishi 2005), and P B K is summed the same
/// way. Forming G instead costs a relative error up to u / rcond(R) in P G P, which for R close to
/// singular (CAREX 2.2) is larger than any residual tolerance.
struct AccurateResidual {
  Eigen::MatrixXd K;         ///< R^-1 B' P, m x n
  Eigen::MatrixXd residual;  ///< A'P + P A - P B K + Q, symmetrized
  double relative = 0.0;     ///< as CareResult::residual
};
AccurateResidual EvaluateResidual(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                                  const Eigen::MatrixXd& R, const Eigen::LLT<Eigen::MatrixXd>& r_chol,
                                  const Eigen::MatrixXd& P);

/// Relative residual of P (see CareResult::residual) with G = B R^-1 B' given; the residual
/// matrix A'P + PA - PGP + Q in *residual when that is not null.
double RelativeResidual(const Eigen::MatrixXd& A, const Eigen::MatrixXd& G, const Eigen::MatrixXd& Q,
                        const Eigen::MatrixXd& P, Eigen::MatrixXd* residual = nullptr);

}  // namespace sdre::detail
