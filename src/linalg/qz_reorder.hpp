#pragma once
// Generalized real Schur (QZ) decomposition of a pencil M - lambda E with the eigenvalues of
// negative real part moved to the leading blocks (what LAPACK's dgges with a selection function
// and dtgsen do), built on Eigen's RealQZ and direct swapping of adjacent blocks (Kagstrom,
// "A direct method for reordering eigenvalues in the generalized real Schur form of a regular
// matrix pair (A, B)", 1993): the swap solves the coupled Sylvester equations of the two blocks
// and takes orthonormal bases of the two deflating subspaces they define.

#include <Eigen/Dense>
#include <complex>
#include <vector>

namespace sdre::detail {

struct OrderedQz {
  Eigen::MatrixXd S;  ///< quasi upper triangular, Q' M Z = S
  Eigen::MatrixXd T;  ///< upper triangular except inside the 2 x 2 blocks of S, Q' E Z = T
  Eigen::MatrixXd Q;  ///< orthogonal
  Eigen::MatrixXd Z;  ///< orthogonal; its leading n_selected columns span the stable deflating subspace
  /// Eigenvalues in the order of S's diagonal blocks; +-inf (or nan) for infinite ones (E singular).
  std::vector<std::complex<double>> eigenvalues;
  int n_selected = 0;  ///< number of leading eigenvalues with Re < 0 (finite)
  double max_swap_residual = 0.0;  ///< largest discarded entry (relative to ||M|| + ||E||) in a swap
  bool converged = true;  ///< false when Eigen's QZ iteration did not converge
};

/// Orders the generalized real Schur form of (M, E) so that the finite eigenvalues with Re < 0
/// come first. M and E are square and of the same size.
/// From order kLapackFromOrder (linalg/lapack.hpp) on by LAPACK's dgges, otherwise (or when dgges
/// fails) by EigenStableFirstQz().
OrderedQz StableFirstQz(const Eigen::MatrixXd& M, const Eigen::MatrixXd& E);
/// Eigen's RealQZ, ordered by swapping adjacent blocks.
OrderedQz EigenStableFirstQz(const Eigen::MatrixXd& M, const Eigen::MatrixXd& E);

}  // namespace sdre::detail
