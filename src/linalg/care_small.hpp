#pragma once
// Closed-form CARE solvers for the sizes SDRE lives on (n = 1; n = 2 with m = 1), and the
// Newton-Kleinman iteration. Each returns nothing when its preconditions or its accuracy check
// fail, and SolveCare() then uses the Schur method.

#include <sdre/linalg/care.hpp>

#include <cmath>
#include <limits>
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
  double closed_loop_norm2 = 0.0;  ///< ||A - bK||_F^2 (squared: the warning compares squares)
  int steps = 0;                  ///< Kleinman steps taken
  /// ClearOfAxis2x1() holds for this closed loop and the scaled Hamiltonian's norm: the rule of
  /// CareOptions::axis_rounding_factor is settled (true also when that rule is off); false
  /// leaves it to the general test on the Hamiltonian.
  bool clear_of_axis = false;
};

/// ||H||_F^2 of the Hamiltonian H = [[A, -s G], [-Q / s, -A']] scaled by diag(I, I / s),
/// s = sqrt(||Q||_F / ||G||_F) (1 when either norm is 0 or their ratio overflows), from
/// ||A||_F^2, ||Q||_F and ||G||_F: 2 ||A||^2 + 2 ||Q|| ||G|| (else 2 ||A||^2 + ||G||^2 + ||Q||^2).
/// The norm the axis rule measures rounding against (src/linalg/care.cpp, HamiltonianScale).
inline double HamiltonianNorm2x1Squared(double a_norm2, double q_norm, double g_norm) {
  // s = sqrt(||Q|| / ||G||) makes ||s G||_F = ||Q / s||_F = sqrt(||Q|| ||G||). Whether that ratio
  // is finite is asked without dividing (a division costs as much as the rest of this).
  if (q_norm > 0.0 && g_norm > 0.0 && q_norm <= g_norm * std::numeric_limits<double>::max())
    return 2.0 * a_norm2 + 2.0 * q_norm * g_norm;
  return 2.0 * a_norm2 + g_norm * g_norm + q_norm * q_norm;
}

/// The certificate of CareOptions::axis_rounding_factor for n = 2, m = 1 in closed form: the
/// test ClearOfAxisByBound() (Smith's bound on the condition numbers of the Hamiltonian's
/// eigenvalues, the closed loop's and their mirror images) applied to the closed loop F = A - bK
/// from its trace and determinant alone, with no eigenvalue computed as a complex number:
/// alpha^2 > (factor eps)^2 ||H||_F^2 t^3, t = 1 + dep^2 / (12 min(|Delta|, alpha^2)),
/// alpha = max Re eig F, Delta = (tr F / 2)^2 - det F, dep^2 = max(0, ||H||_F^2 -
/// 4 ((tr F / 2)^2 + |Delta|)) + 1e-8 ||H||_F^2 (the derivation is at the definition). F must be
/// Hurwitz (tr F < 0, det F > 0). True when factor <= 0 (the rule is off); false is "not
/// settled", not "refused": the caller then applies the general test.
bool ClearOfAxis2x1(double trace, double det, double norm_h2, double factor);

/// A sufficient form of ClearOfAxis2x1() that the lean solve tries first: no square root and no
/// division, from a lower bound on alpha^2 (the derivation is at the definition). True implies
/// ClearOfAxis2x1(trace, det, norm_h2, factor); false settles nothing (the lean solve calls it
/// only for factor > 0).
bool ClearOfAxis2x1Quick(double trace, double det, double norm_h2, double factor);

/// The lean solve's weights (Lean2x1Weights, in care.hpp): a CareSolver keeps them while Q and r
/// repeat, which in SDRE they usually do, and saves a division and a square root per solve.
Lean2x1Weights MakeLean2x1Weights(const Eigen::Matrix2d& Q, double r);

/// n = 2, m = 1 without allocation. The optimal closed-loop polynomial s^2 + c1 s + c0 is the
/// stable spectral factor of the Hamiltonian's s^4 + p2 s^2 + p0 (c0 = sqrt(p0),
/// c1 = sqrt(2 c0 - p2)); Ackermann's formula gives the gain K0 that places it,
/// K0 = [-b2, b1] (A^2 + c1 A + c0 I) / det[b, Ab]; Kleinman steps (P from the closed-loop
/// Lyapunov equation in closed form, K = b'P / r) then make P the stabilizing solution, each one
/// squaring K's error, until the relative residual of P passes options.refine_above (at most
/// three steps); out.clear_of_axis is ClearOfAxis2x1() for the result. False when a
/// precondition fails (eigenvalues near the imaginary axis, (A, b) nearly uncontrollable: sin of
/// the angle between b and Ab below 1e-6) or the result misses options.fast_path_residual or the
/// stability margin: the caller then uses SolveCare2x1 or the Schur method.
bool SolveCare2x1Lean(const Eigen::Matrix2d& A, const Eigen::Vector2d& b, const Eigen::Matrix2d& Q, double r,
                      const CareOptions& options, Lean2x1& out);
/// The same with the weights made already (the same numbers: MakeLean2x1Weights(Q, r)).
bool SolveCare2x1Lean(const Eigen::Matrix2d& A, const Eigen::Vector2d& b, const Lean2x1Weights& weights,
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
