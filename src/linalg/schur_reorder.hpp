#pragma once
// Real Schur decomposition with the eigenvalues of negative real part moved to the leading
// blocks (what LAPACK's dgees with a selection function and dtrsen do), built on Eigen's
// RealSchur and direct swapping of adjacent blocks (Bai & Demmel, "On swapping diagonal blocks
// in real Schur form", Linear Algebra Appl. 186, 1993).

#include <Eigen/Dense>
#include <complex>
#include <vector>

namespace sdre::detail {

struct OrderedSchur {
  Eigen::MatrixXd T;  ///< quasi upper triangular, U' M U = T
  Eigen::MatrixXd U;  ///< orthogonal
  std::vector<std::complex<double>> eigenvalues;  ///< in the order of T's diagonal blocks
  int n_selected = 0;  ///< number of leading eigenvalues with Re < 0
  double max_swap_residual = 0.0;  ///< largest discarded entry (relative to ||M||) in a swap
};

/// Sizes (1 or 2) of the diagonal blocks of a quasi upper triangular T, read off its subdiagonal.
std::vector<int> QuasiTriangularBlockSizes(const Eigen::MatrixXd& T);

/// Orders the real Schur form of M so that the eigenvalues with Re < 0 come first. From order
/// kLapackFromOrder (linalg/lapack.hpp) on by LAPACK's dgees, otherwise (or when dgees fails) by
/// EigenStableFirstSchur().
OrderedSchur StableFirstSchur(const Eigen::MatrixXd& M);
/// Eigen's real Schur form, ordered by swapping adjacent blocks (Bai & Demmel's direct swap).
OrderedSchur EigenStableFirstSchur(const Eigen::MatrixXd& M);

}  // namespace sdre::detail
