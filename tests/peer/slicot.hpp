#pragma once
/// @file
/// A small C++ face on three SLICOT routines (Debian's libslicot, release 5.0), used only as
/// independent peers in the CARE verification (tests/linalg/carex_test.cpp, tools/carex_report):
///
///  - BB01AD generates the CAREX benchmark collection (Benner, Laub & Mehrmann 1995; Abels &
///    Benner, SLICOT Working Note 1999-14) of equations 0 = Q + A'X + XA - XGX, G = B R^-1 B'.
///  - SB02MD solves Q + A'X + XA - XGX = 0 by Laub's Schur method on the Hamiltonian, here with
///    SCAL = 'G' (the ||Q|| / ||G|| scaling that SolveCare also applies).
///  - SB02OD solves Q + A'X + XA - XB R^-1 B'X = 0 by van Dooren's generalized Schur method on
///    the extended (2n + m) pencil: it works with B and R directly and never forms R^-1 or G.
///
/// Both are Fortran 77: every argument goes by pointer, and each CHARACTER argument adds a
/// hidden length (size_t with gfortran) after the regular arguments.

#include <Eigen/Dense>
#include <string>
#include <vector>

namespace sdre::peer {

/// Parameters of one CAREX example, as BB01AD's DPAR and IPAR(1).
/// All empty / zero: BB01AD's defaults (DEF = 'D'). Otherwise DEF = 'N' and the entries given
/// here replace the defaults; the rest keep their default values.
struct CarexParams {
  /// DPAR(1), DPAR(2), ...: eps for group 2; q, r for 4.1; a, b, c, beta1, beta2, gamma1,
  /// gamma2 for 4.2; mu, delta, kappa for 4.3.
  std::vector<double> dpar;
  /// IPAR(1) on input: the number of vehicles l for 3.1, the order n for 3.2, 4.1, 4.2, the
  /// number of masses l for 4.3 (n = 2l). 0 keeps the default. Ignored for groups 1 and 2.
  int size = 0;

  bool IsDefault() const { return dpar.empty() && size == 0; }
};

/// One generated CARE: A'X + XA - X G X + Q = 0 with G = B R^-1 B'.
struct CarexProblem {
  std::string example;      ///< "2.6" (NR(1).NR(2))
  std::string parameters;   ///< "eps=1e9" (the values actually used), "" for group 1
  std::string id;           ///< "2.6 (eps=1e9)", or "1.1"
  std::string description;  ///< BB01AD's CHPAR on exit ("Petkov et al. 1987: ...")
  bool is_default = true;   ///< generated with DEF = 'D'
  Eigen::MatrixXd A;        ///< n x n
  Eigen::MatrixXd B;        ///< n x m
  Eigen::MatrixXd R;        ///< m x m, symmetric
  Eigen::MatrixXd Q;        ///< n x n, symmetric (Q = C' W C formed by BB01AD)
  Eigen::MatrixXd G;        ///< n x n, B R^-1 B' formed here through the Cholesky factor of R
  bool has_exact_x = false; ///< BB01AD's VEC(9): an analytic solution is known
  Eigen::MatrixXd X;        ///< the exact stabilizing solution when has_exact_x
  std::string note;         ///< how the data were obtained, when not simply B and R from BB01AD
};

/// Generates CAREX example NR = (group, number) with BB01AD, asking for B and R unfactored
/// (BPAR(1) = .FALSE.) and for Q formed (BPAR(4) = .TRUE.), all in full storage.
/// If BB01AD returns only G (VEC(5) = .FALSE.), G = B B' is factored by a symmetric
/// eigendecomposition with R = I, and note says so.
/// @throws std::invalid_argument when BB01AD rejects the example or its parameters (INFO != 0).
CarexProblem GenerateCarex(int group, int number, const CarexParams& params = {});

/// What SB02MD (or SB02OD) returned.
struct PeerResult {
  int info = 0;              ///< the routine's INFO (0: a solution was formed)
  Eigen::MatrixXd X;         ///< n x n solution (empty unless info == 0)
  double rcond = 0.0;        ///< the routine's RCOND estimate of U11
  /// max Re eig(A - G X), computed here (Eigen), not taken from the routine's eigenvalues
  double closed_loop_abscissa = 0.0;
  bool stabilizing = false;  ///< info == 0, X finite and A - G X Hurwitz (abscissa < 0)
  std::string message;       ///< what INFO means
};

/// Solves Q + A'X + XA - XGX = 0 with SB02MD (DICO = 'C', HINV = 'D', UPLO = 'U', SCAL = 'G',
/// SORT = 'S'). LDS is exactly 2N: SB02MD's scaling step (DLASCL on the blocks of S) addresses S
/// with leading dimension 2N whatever LDS is, so any other LDS scales the wrong entries.
/// A, G, Q are n x n; G and Q symmetric.
/// @throws std::invalid_argument on wrong sizes.
PeerResult SolveWithSb02md(const Eigen::MatrixXd& A, const Eigen::MatrixXd& G,
                           const Eigen::MatrixXd& Q);

/// Solves Q + A'X + XA - X B R^-1 B' X = 0 with SB02OD (DICO = 'C', JOBB = 'B', FACT = 'N',
/// UPLO = 'U', JOBL = 'Z', SORT = 'S', TOL = 0: the default EPS), the generalized Schur method
/// on the extended pencil of order 2n + m, which uses R itself and never R^-1. LDS = LDT = 2n + m
/// as SB02OD requires for JOBB = 'B'. The closed-loop abscissa is max Re eig(A - B R^-1 B' X)
/// with R^-1 B' X solved through the Cholesky factor of R (NaN, and not stabilizing, when R is
/// not positive definite). A, Q are n x n, B is n x m, R is m x m; Q and R symmetric.
/// @throws std::invalid_argument on wrong sizes.
PeerResult SolveWithSb02od(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                           const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R);

/// "1e-6", "0.01", "4", "1e9": %g without the exponent's padding.
std::string ShortNumber(double v);

}  // namespace sdre::peer
