#pragma once
// The reference LAPACK (Debian liblapack-dev) for the large dense decompositions, where Eigen's
// unblocked Francis iteration and our block-swap reordering cost 10-20 times LAPACK's blocked,
// aggressive-early-deflation QR (care-hang-03, n = 500: 6.8 s for the Schur method).
// Called through the Fortran interface (LAPACKE adds nothing these two calls need).

#include <Eigen/Dense>

#include "linalg/qz_reorder.hpp"
#include "linalg/schur_reorder.hpp"

namespace sdre::detail {

/// From this order on StableFirstSchur() and SolveLyapunov() use LAPACK (dgees with the
/// stable-first selection, dtrsyl); below it the Eigen-based code, whose results the tests
/// compare with these at sizes on both sides.
constexpr Eigen::Index kLapackFromOrder = 64;
/// The same for SolveLyapunov(), whose A is half the Hamiltonian's order: from n = 32 on, so that
/// a CARE takes one path (its 2n x 2n Schur form from n = 32 on as well).
constexpr Eigen::Index kLapackLyapunovFromOrder = 32;

/// The real Schur form M = U T U' with the eigenvalues of negative real part leading (dgees,
/// SORT = 'S'), as StableFirstSchur() returns it. False when dgees fails (the QR iteration did
/// not converge, or the reordering of an ill-conditioned pair failed: INFO = n + 2); then out is
/// not to be used.
bool LapackStableFirstSchur(const Eigen::MatrixXd& M, OrderedSchur& out);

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

/// The generalized real Schur form Q' M Z = S, Q' E Z = T with the finite eigenvalues of negative
/// real part leading (dgges, SORT = 'S'), as StableFirstQz() returns it. False when it fails
/// (no convergence, or a failed reordering); then out is not to be used.
bool LapackStableFirstQz(const Eigen::MatrixXd& M, const Eigen::MatrixXd& E, OrderedQz& out);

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
