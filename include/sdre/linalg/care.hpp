#pragma once
/// @file
/// The continuous-time algebraic Riccati equation (CARE)
///
///     A'P + P A - P B R^-1 B' P + Q = 0,
///
/// its stabilizing solution P = P' (A - B K Hurwitz, K = R^-1 B' P) by the Schur method on the
/// Hamiltonian matrix (Laub 1979) or, for an ill-conditioned R, the generalized Schur method on the
/// extended pencil (Van Dooren 1981; Arnold & Laub 1984), with norm scaling and Newton refinement
/// (Kleinman 1968), and every way it can fail as a status.

#include <sdre/util/enum_names.hpp>

#include <Eigen/Dense>
#include <limits>
#include <string>

namespace sdre {

/// How a CARE solve ended. Only kSolved carries a P to use.
enum class CareStatus {
  kNotRun,                   ///< no solve has filled the result in
  kSolved,                   ///< P stabilizing, residual below the tolerance
  /// (A, B) has an uncontrollable mode with Re >= 0: its left eigenvector y has ||y B|| <=
  /// 1e-10 ||y|| ||B|| (the message states the value). A mode coupled more weakly than 1e-6 makes a
  /// failure's message say "(A, B) is nearly not stabilizable" with the distance, and the status
  /// stays the method's: a stabilizing P exists there, of order 1 / distance^2 along the mode.
  kNotStabilizable,
  kNotDetectable,            ///< (Q, A) has an unobservable mode on the imaginary axis
  kImaginaryAxisEigenvalues, ///< the Hamiltonian has eigenvalues on the imaginary axis
  kIllConditioned,           ///< the basis of the stable subspace is singular to working precision
  kNoStabilizingSolution,    ///< a solution was formed but A - BK is not Hurwitz
  kResidualTooLarge,         ///< P stabilizing but its relative residual exceeds the tolerance
};

template <>
struct EnumNames<CareStatus> {
  static constexpr std::pair<CareStatus, std::string_view> kNames[] = {
      {CareStatus::kNotRun, "not_run"},
      {CareStatus::kSolved, "solved"},
      {CareStatus::kNotStabilizable, "not_stabilizable"},
      {CareStatus::kNotDetectable, "not_detectable"},
      {CareStatus::kImaginaryAxisEigenvalues, "imaginary_axis_eigenvalues"},
      {CareStatus::kIllConditioned, "ill_conditioned"},
      {CareStatus::kNoStabilizingSolution, "no_stabilizing_solution"},
      {CareStatus::kResidualTooLarge, "residual_too_large"},
  };
};

/// Short snake_case name of a status ("solved", "not_stabilizable", ...).
inline const char* ToString(CareStatus status) { return NameOf(status).data(); }

/// Which algorithm SolveCare() uses.
enum class CareMethod {
  /// closed form for n = 1 and for n = 2 with m = 1, the Schur method otherwise or when the
  /// closed form's preconditions or checks fail
  kAuto,
  kSchur,       ///< ordered Schur decomposition of the Hamiltonian (Laub 1979)
  kClosedForm,  ///< n = 1, or n = 2 with m = 1; falls back to kSchur when it cannot be used
  kNewton,      ///< Newton-Kleinman from a warm start (SolveCareNewton); falls back to kSchur
  /// ordered generalized Schur form of the extended (2n + m) pencil, with R never inverted (as
  /// SLICOT's SB02OD); kAuto uses it when R is ill-conditioned and when the Schur method fails
  kPencil,
};

template <>
struct EnumNames<CareMethod> {
  static constexpr std::pair<CareMethod, std::string_view> kNames[] = {
      {CareMethod::kAuto, "auto"},       {CareMethod::kSchur, "schur"},   {CareMethod::kClosedForm, "closed_form"},
      {CareMethod::kNewton, "newton"},   {CareMethod::kPencil, "pencil"},
  };
};

/// "auto", "schur", "closed_form", "newton", "pencil".
inline const char* ToString(CareMethod method) { return NameOf(method).data(); }

/// Options of SolveCare(). Every tolerance has a documented default.
struct CareOptions {
  CareMethod method = CareMethod::kAuto;
  /// Eigenvalues of the (scaled) Hamiltonian with |Re| <= this * max(1, ||H||_1) count as on the
  /// imaginary axis when a solve fails, to name the failure. They do not make a solve fail: the
  /// number of stable eigenvalues, the closed-loop check and the residual decide.
  double imaginary_axis_tolerance = 1e-10;
  /// kIllConditioned when the reciprocal condition number of U11 is below this. Before that, for
  /// n <= 100 and rcond(U11) within 1000x of this, one more try at the scale s = 1 / rcond(U11)
  /// ~ ||P||, whose basis is well conditioned, accepted only with a residual <= fast_path_residual:
  /// a nearly uncontrollable unstable mode (A = diag(1, -1), B = [1e-7; 1]) is solved so (README,
  /// `sdre care`).
  double min_rcond = 1e-13;
  /// A - BK counts as Hurwitz only when max Re eig(A - BK) < -stability_margin ||A - BK||_F.
  /// The default, 2 machine epsilons, is the rounding error of a well-conditioned computed
  /// eigenvalue: a closed loop that is stable only to rounding (CAREX 2.8 with eps = 1e-8, where
  /// max Re eig = -5.6e-17 with ||A - BK||_F = 4.5) is not accepted as stabilizing.
  double stability_margin = 2.0 * std::numeric_limits<double>::epsilon();
  /// A solution is accepted as stabilizing only if no eigenvalue mu of the Hamiltonian
  /// H = [A -G; -Q -A'] (G = B R^-1 B', balanced by a diagonal similarity of powers of two) lies
  /// within its first-order rounding radius of the imaginary axis:
  ///   |Re mu| > axis_rounding_factor * kappa(mu) * u * ||H||_F,
  /// kappa(mu) the eigenvalue's condition number and u the unit roundoff. A perturbation of H of
  /// one rounding unit in norm can move mu by up to kappa u ||H||, so inside that radius a
  /// stabilizing solution cannot be told apart from none. Otherwise the status is
  /// kImaginaryAxisEigenvalues (or the structural reason Diagnose finds: kNotDetectable,
  /// kNotStabilizable). The rule is a property of the problem, applied after every method, so
  /// methods cannot disagree about existence (docs/architecture.md, "Existence decided once"). Cases it separates: CAREX 2.5 at
  /// eps = 0 (a double eigenvalue on the axis, rounded to -3e-8 +- i: |Re mu| / (kappa u ||H||) =
  /// 0.05) and Drake's undetectable 12 x 12 problem (0.0014) are refused; CAREX 2.8 at eps = 1e-7
  /// (closed-loop eigenvalues -5e-15 +- i, well conditioned: 3.8) still solves. 0 turns it off.
  double axis_rounding_factor = 1.0;
  /// CareResult::warning is set for a solved equation with
  /// max Re eig(A - BK) > -warn_margin ||A - BK||_F.
  double warn_margin = 1e-6;
  /// kResidualTooLarge when the relative residual exceeds this.
  double residual_tolerance = 1e-8;
  /// Scale the equation (P = s X with Q/s and s G) before the Schur decomposition:
  /// s = 1 first; if that solve fails, s = sqrt(||Q||_F / ||G||_F) and SB02MD's ||Q||_1 / ||G||_1
  /// (the order that keeps the forward error within 10x SB02MD's on CAREX, src/linalg/care.cpp).
  /// false: s = 1 only.
  bool scale = true;
  /// Balance the state coordinates first (general path, n >= 2): a diagonal similarity T of
  /// powers of two (exact in floating point) that lowers ||T^-1 A T||_F, taken only when it at
  /// least halves the scaled Hamiltonian's norm; the equation is solved for T P T with
  /// T^-1 A T, T^-1 B and T Q T, and P, K are returned in the original coordinates with the
  /// residual evaluated there. A failed balanced solve falls back to the original coordinates.
  /// CAREX #20 (||A||_F = 6e11, balanced 1.7e6): the Newton refinement in the original
  /// coordinates left P with a forward error of 9e-6 and an eigenvalue -2.4e3 (P must be >= 0);
  /// balanced, 3e-12 and P >= 0. false: the original coordinates only.
  bool balance = true;
  /// Newton (Kleinman) refinement steps applied to the Schur or pencil solution while its
  /// relative residual exceeds refine_above; a step is kept only if it lowers the residual, and
  /// the refinement stops after a step that gains less than a factor 2 (the rounding floor).
  /// Badly scaled problems need several (CAREX 2.6 with eps = 1e13: 4).
  int max_refinement_steps = 8;
  double refine_above = 1e-14;
  /// The closed forms and Newton-Kleinman must reach this relative residual, or the Schur method
  /// is used instead.
  double fast_path_residual = 1e-13;
  /// kAuto solves with the extended pencil, and evaluates the residual without forming
  /// G = B R^-1 B', when the reciprocal condition number of R (Cholesky estimate) is below this.
  double pencil_below_rcond = 1e-6;
  /// Iterations of SolveCareNewton() before it falls back.
  int max_newton_iterations = 8;

  /// True when the options are usable; otherwise false and a message in *why (if not null).
  bool IsValid(std::string* why) const;
};

/// Result of SolveCare().
struct CareResult {
  CareStatus status = CareStatus::kNotRun;
  Eigen::MatrixXd P;                 ///< n x n symmetric (empty unless a solution was formed)
  Eigen::MatrixXd K;                 ///< m x n, K = R^-1 B' P
  /// ||A'P + PA - PGP + Q||_F / (||A'P||_F + ||PA||_F + ||PGP||_F + ||Q||_F), G = B R^-1 B'
  /// (when rcond(R) < 1e-2, PGP = (B'P)' K with K = R^-1 B'P solved and refined in twice the
  /// working precision, as CareResidual() always does: G itself has a relative error up to
  /// u / rcond(R))
  /// (the absolute residual when the denominator is 0)
  double residual = 0.0;
  double closed_loop_abscissa = 0.0; ///< max Re eig(A - B K)
  double rcond = 0.0;                ///< reciprocal condition number of U11
  int refinement_steps = 0;          ///< Newton refinement steps kept (Newton iterations for kNewton)
  CareMethod method = CareMethod::kSchur;  ///< the algorithm that produced P
  std::string message;               ///< one line; says why when status != kSolved
  /// One line, set only for a solved equation whose stability margin is small for the closed
  /// loop's size, max Re eig(A - BK) > -CareOptions::warn_margin ||A - BK||_F: the Hamiltonian
  /// then has eigenvalues close to the imaginary axis relative to its norm and P is
  /// ill-conditioned; at a boundary case the stabilizing solution may exist only by rounding
  /// (CAREX 2.5 with eps = 0, where rounding splits the double eigenvalues +-i of the
  /// Hamiltonian to about -3e-8 +- i). Stiff closed loops (CAREX 2.7) also get it. Empty otherwise.
  std::string warning;
  bool ok() const { return status == CareStatus::kSolved; }
};

/// Solves A'P + PA - P B R^-1 B' P + Q = 0 for the stabilizing P.
/// A (n x n), B (n x m), Q (n x n, symmetric), R (m x m, symmetric positive definite).
/// Q may be indefinite; a stabilizing solution is still found when one exists.
/// @throws std::invalid_argument on wrong sizes, non-finite entries, Q or R not symmetric,
///   R not positive definite, or invalid options.
CareResult SolveCare(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                     const Eigen::MatrixXd& R, const CareOptions& options = {});

/// Newton-Kleinman iteration (Kleinman 1968) from a warm start P0 (n x n symmetric), as along an
/// SDRE trajectory where the previous state's P is close: K_j = R^-1 B' P_j, P_{j+1} solves
/// (A - B K_j)' P + P (A - B K_j) + Q + K_j' R K_j = 0. It is used when A - B R^-1 B' P0 is
/// Hurwitz and converges to the residual tolerance within max_newton_iterations; otherwise the
/// result comes from SolveCare() with options.method (kAuto when that is kNewton; result.method
/// says which).
/// @throws std::invalid_argument as SolveCare(), and when P0 is not n x n or not finite.
CareResult SolveCareNewton(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                           const Eigen::MatrixXd& R, const Eigen::MatrixXd& P0, const CareOptions& options = {});

/// SolveCare() for many problems of one size, as along an SDRE trajectory: the options are
/// checked once and the result lives in the solver, so the fast paths solve without allocating
/// (n = 2, m = 1 with method kAuto or kClosedForm: the closed-loop polynomial's gain refined by
/// Kleinman steps and checked by the residual). Every other case gives what SolveCare() gives (and
/// allocates as it does). Results are those of SolveCare() on the same input.
namespace detail {
/// What the closed form for n = 2, m = 1 takes from Q and r alone (Q symmetrized, 1 / r, ||Q||_F);
/// internal: a CareSolver keeps it between solves while Q and r repeat (src/linalg/care_small.hpp).
struct Lean2x1Weights {
  double q11 = 0.0, q12 = 0.0, q22 = 0.0, r = 0.0, ir = 0.0, q_norm = 0.0;
};
}  // namespace detail

class CareSolver {
 public:
  /// @throws std::invalid_argument on n or m below 1 or invalid options.
  CareSolver(Eigen::Index n, Eigen::Index m, const CareOptions& options = {});
  /// Solves A'P + PA - P B R^-1 B' P + Q = 0; the result is valid until the next call.
  /// @throws std::invalid_argument as SolveCare().
  const CareResult& Solve(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                          const Eigen::MatrixXd& R);
  /// As SolveCareNewton() from the warm start P0 (for n = 2, m = 1, where the fast path needs
  /// no start, as Solve()).
  const CareResult& SolveFrom(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                              const Eigen::MatrixXd& R, const Eigen::MatrixXd& P0);
  const CareOptions& options() const { return options_; }

 private:
  Eigen::Index n_, m_;
  CareOptions options_;
  CareResult result_;
  bool lean_ = false;  ///< n = 2, m = 1 and a method that allows the closed form: the lean path first
  /// The lean path's weights and the Q (column-major) and r they were made from; NaN: none yet.
  detail::Lean2x1Weights lean_weights_;
  double lean_key_[5] = {std::numeric_limits<double>::quiet_NaN()};
};

/// One line saying why the result came from another method than the one asked for (CareResult::
/// method is the one that produced it), e.g. "closed_form applies only to n = 1, or n = 2 with
/// m = 1 (here n = 4, m = 1): the result is from schur"; "" when `requested` is kAuto (which
/// chooses) or is the method that was used. n x m are the sizes of B.
std::string CareMethodNote(CareMethod requested, const CareResult& result, Eigen::Index n, Eigen::Index m);

/// The relative residual of a candidate P, as reported in CareResult::residual.
double CareResidual(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                    const Eigen::MatrixXd& R, const Eigen::MatrixXd& P);

}  // namespace sdre
