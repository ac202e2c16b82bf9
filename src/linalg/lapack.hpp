#pragma once
// The reference LAPACK (Debian liblapack-dev) for the dense decompositions under the CARE: the
// ordered real Schur form of the Hamiltonian and the ordered generalized Schur form of the
// extended pencil at every order (dgees / dgges with the stable-first selection, whose reordering
// is dtrsen / dtgsen), the Lyapunov solves of the refinement, and eigenvectors for the
// certificates from order 64 on. Eigen's unblocked Francis iteration with a block-swap reordering
// written here did the ordered forms below order 64 until issue 24; benchmarks/reorder_benchmark.cpp
// measured it slower than LAPACK at every order from 2 to 64 on the same matrices, with the same
// subspaces (docs/architecture.md, "The ordered Schur forms"). Above 64 it cost 10-20 times
// LAPACK's blocked, aggressive-early-deflation QR (care-hang-03, n = 500: 6.8 s for the Schur
// method). Called through the Fortran interface (LAPACKE adds nothing these calls need).

#include <Eigen/Dense>

#include <complex>
#include <vector>

namespace sdre::detail {

/// From this order on the eigenvalues and eigenvectors of the certificates and of Diagnose() come
/// from LAPACK (dgeev, dgees + dtrevc); below it from Eigen's EigenSolver, whose results the tests
/// compare with these at sizes on both sides.
constexpr Eigen::Index kLapackFromOrder = 64;
/// From this order on SolveLyapunov() uses LAPACK (dgees, dtrsyl), and the CARE's refinement keeps
/// the closed loop's Schur form over chord steps; below it Eigen's complex Schur form.
constexpr Eigen::Index kLapackLyapunovFromOrder = 32;

/// A real Schur form with the eigenvalues of negative real part leading.
struct OrderedSchur {
  Eigen::MatrixXd T;  ///< quasi upper triangular, U' M U = T
  Eigen::MatrixXd U;  ///< orthogonal
  std::vector<std::complex<double>> eigenvalues;  ///< in the order of T's diagonal blocks
  int n_selected = 0;  ///< number of leading eigenvalues with Re < 0
  /// false when dgees failed (the QR iteration did not converge, or the reordering of an
  /// ill-conditioned pair failed: INFO = n + 2); nothing else is then to be used
  bool converged = true;
};

/// The real Schur form M = U T U' with the eigenvalues of negative real part leading (dgees,
/// SORT = 'S': the reordering is dtrsen's, Bai & Demmel's direct swap of adjacent blocks).
OrderedSchur StableFirstSchur(const Eigen::MatrixXd& M);

/// X with A' X + X A + C = 0 by the real Schur form of A (dgees) and the quasi-triangular
/// Sylvester solver dtrsyl. False when dgees fails; X then holds NaN. A and C must be square, of
/// one size; C symmetric.
bool LapackLyapunov(const Eigen::MatrixXd& A, const Eigen::MatrixXd& C, Eigen::MatrixXd& X);

/// The same with the Schur form of A kept for several right-hand sides (SolveCare's refinement
/// reuses one closed loop's factorization over chord steps): Factor() once, Solve() per C.
class LapackLyapunovFactor {
 public:
  /// False when dgees fails; Ready() is then false.
  bool Factor(const Eigen::MatrixXd& A);
  bool Ready() const { return ready_; }
  void Reset() { ready_ = false; }
  /// X with A' X + X A + C = 0 for the factored A; false (X NaN) when not Ready() or dtrsyl fails.
  bool Solve(const Eigen::MatrixXd& C, Eigen::MatrixXd& X) const;

 private:
  Eigen::MatrixXd T_, U_;
  bool ready_ = false;
};

/// A generalized real Schur form of a pencil M - lambda E with the finite eigenvalues of negative
/// real part leading.
struct OrderedQz {
  Eigen::MatrixXd S;  ///< quasi upper triangular, Q' M Z = S
  Eigen::MatrixXd T;  ///< upper triangular, Q' E Z = T
  Eigen::MatrixXd Q;  ///< orthogonal
  Eigen::MatrixXd Z;  ///< orthogonal; its leading n_selected columns span the stable deflating subspace
  /// Eigenvalues in the order of S's diagonal blocks; +-inf (or nan) for infinite ones (E singular).
  std::vector<std::complex<double>> eigenvalues;
  int n_selected = 0;  ///< number of leading eigenvalues with Re < 0 (finite)
  /// false when dgges failed (no convergence, or a failed reordering: INFO = n + 1 .. n + 3);
  /// nothing else is then to be used
  bool converged = true;
};

/// The generalized real Schur form Q' M Z = S, Q' E Z = T with the finite eigenvalues of negative
/// real part leading (dgges, SORT = 'S': the reordering is dtgsen's, Kagstrom's direct swap). M
/// and E square, of one size.
OrderedQz StableFirstQz(const Eigen::MatrixXd& M, const Eigen::MatrixXd& E);

/// The eigenvalues of M with right eigenvectors V (columns) and left ones Y (rows), scaled so that
/// Y.row(j) V.col(j) = 1 (as the rows of V^-1 are, for distinct eigenvalues), from dgeev; a row
/// of Y is infinite where y^H x vanishes (defective). False when the QR iteration fails.
bool LapackEigenvectors(const Eigen::MatrixXd& M, Eigen::VectorXcd& lambda, Eigen::MatrixXcd& V, Eigen::MatrixXcd& Y);

/// The eigenvalues of M (dgeev without vectors). False when the QR iteration fails.
bool LapackEigenvalues(const Eigen::MatrixXd& M, Eigen::VectorXcd& lambda);

/// The eigenvalues of M and each one's condition number kappa_j = ||x_j|| ||y_j|| / |y_j^H x_j|
/// from its right and left eigenvectors (dgeev with both); infinity where y^H x vanishes (a
/// defective eigenvalue). False when the QR iteration fails.
bool LapackEigenConditions(const Eigen::MatrixXd& M, Eigen::VectorXcd& lambda, Eigen::VectorXd& kappa);

}  // namespace sdre::detail
