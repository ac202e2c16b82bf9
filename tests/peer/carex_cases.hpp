#pragma once
/// @file
/// The CAREX verification cases shared by tests/linalg/carex_test.cpp and tools/carex_report:
/// which examples and parameters, how one case is run (SolveCare and SLICOT SB02MD on the same
/// BB01AD data), and the acceptance rule that judges it.
///
/// Acceptance (issue "Verification on the standard benchmark collection"): on every case our
/// residual is within kResidualFactor of SB02MD's or better, and wherever SB02MD fails or
/// returns a non-stabilizing X, ours reports a failure status instead of a wrong P.

#include <sdre/linalg/care.hpp>

#include <string>
#include <vector>

#include "peer/slicot.hpp"

namespace sdre::peer {

/// Ours may be at most this many times SB02MD's residual...
inline constexpr double kResidualFactor = 10.0;
/// ...where SB02MD's residual is first raised to this floor: below ~1e-15 both residuals are
/// rounding noise of the residual evaluation itself (a few ulps of the largest term), and a
/// ratio of two noise values says nothing about either solver.
inline constexpr double kResidualFloor = 1e-15;
/// A P that ours calls solved where SB02MD has no stabilizing X must have its closed-loop
/// eigenvalues (recomputed here from P) at least this far left of the axis, relative to
/// ||A - BK||_F: beyond the rounding error of the eigenvalue computation, so "stabilizing"
/// is not an accident of the last bits.
inline constexpr double kStabilityMargin = 1e-13;

/// One example with one parameter set.
struct CarexCase {
  int group = 0;   ///< NR(1)
  int number = 0;  ///< NR(2)
  CarexParams params;  ///< empty: BB01AD's defaults
};

/// Every CAREX example that needs no data file (1.1, 1.2, 2.1-2.8, 3.1, 3.2, 4.1-4.3), first at
/// its default parameters, then across the parameter range in the direction that makes it hard.
std::vector<CarexCase> CarexCases();

/// Both solvers on one generated problem.
struct CaseOutcome {
  CarexProblem problem;
  // ours: SolveCare(A, B, Q, R) with default CareOptions
  bool ours_threw = false;
  std::string ours_exception;
  CareResult ours;
  double ours_error = 0.0;  ///< ||P - X||_F / ||X||_F (NaN without exact X or without P)
  /// max Re eig(A - B R^-1 B' P) recomputed from our P (NaN without P)
  double ours_abscissa = 0.0;
  double ours_closed_loop_norm = 0.0;  ///< ||A - B R^-1 B' P||_F
  // peer: SB02MD(A, G, Q)
  PeerResult peer;
  double peer_residual = 0.0;  ///< CareResidual(A, B, Q, R, X_sb02md) (NaN without X)
  double peer_error = 0.0;     ///< ||X_sb02md - X||_F / ||X||_F (NaN without exact X or X)
  /// max Re eig(A - G X_exact) (NaN without exact X). Not below -kStabilityMargin ||A - G X||_F:
  /// the equation has no stabilizing solution, and BB01AD's X is the limit of stabilizing ones.
  double exact_abscissa = 0.0;
  bool exact_not_stabilizing = false;
  /// BB01AD's exact X leaves a closed-loop eigenvalue within sqrt(eps) ||A - G X||_F of the axis
  /// (eps = 2^-52): where such an eigenvalue comes from a (nearly) double eigenvalue of the
  /// Hamiltonian, as in CAREX 2.5 (-+eps -+ i), rounding alone moves it by about sqrt(eps), so
  /// existence cannot be decided in double precision and a refusal is not wrong.
  bool exact_within_sqrt_eps = false;
};

/// Generates the problem and runs both solvers. Exceptions from SolveCare are caught and
/// recorded (ours_threw); exceptions from the generator propagate.
CaseOutcome RunCase(const CarexCase& c);

/// Our P is "verified" when it exists, is finite, A - BK is Hurwitz by kStabilityMargin and its
/// residual is within CareOptions{}.residual_tolerance.
bool OursVerified(const CaseOutcome& o);

/// The verdict on one case.
struct Verdict {
  bool pass = false;
  /// "ok", "ours within 10x", "both fail", "SB02MD non-stabilizing, ours reports <status>",
  /// "SB02MD fails, ours solved (verified)", "SB02MD inaccurate, ours reports <status>", or
  /// "FAIL: <why>".
  std::string text;
};

/// Applies the acceptance rule:
///  - SB02MD gives a stabilizing X: ours must be kSolved with residual <= kResidualFactor *
///    max(SB02MD's, kResidualFloor). Ours may decline (any status but kSolved) only when
///    SB02MD's own residual is above our residual_tolerance.
///  - SB02MD fails (INFO != 0) or its X is not stabilizing: ours must not be kSolved, unless
///    OursVerified() (then ours is right where the peer is not).
///  - BB01AD's exact X is not stabilizing (exact_not_stabilizing): no stabilizing solution
///    exists, and ours must not be kSolved, whatever SB02MD returns (its "stabilizing" X then
///    exists only by rounding).
///  - Ours may refuse with kImaginaryAxisEigenvalues or kNotDetectable where
///    exact_within_sqrt_eps holds, whatever SB02MD returns.
Verdict Judge(const CaseOutcome& o);

}  // namespace sdre::peer
