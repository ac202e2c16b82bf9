#pragma once
// Whether a matrix's eigenvalues are clear of the imaginary axis by more than their rounding
// radius: the rule of CareOptions::axis_rounding_factor, applied to the Hamiltonian.

#include <Eigen/Core>

#include <complex>
#include <cstddef>

namespace sdre::detail {

/// M after a diagonal similarity by powers of two (exact: the eigenvalues do not change), each
/// step taken only where it lowers ||M||_F, so the result's Frobenius norm is at most M's.
Eigen::MatrixXd BalanceFrobenius(Eigen::MatrixXd M);
/// The same in place, with the similarity: M <- diag(t)^-1 M diag(t), t powers of two.
void BalanceFrobenius(Eigen::MatrixXd& M, Eigen::VectorXd& t);
/// The t of that similarity for M (M itself unchanged).
Eigen::VectorXd BalancingOf(Eigen::MatrixXd M);

/// The eigenvalue of a matrix closest to the imaginary axis relative to its rounding radius
/// factor * kappa(mu) * eps * ||M_bal||_F (kappa the eigenvalue's condition number in the
/// balanced matrix M_bal, eps = 2^-52).
struct AxisMargin {
  bool decided = true;              ///< false: the eigen decomposition did not converge
  bool within = false;              ///< that eigenvalue has |Re mu| <= its radius
  std::complex<double> eigenvalue;  ///< the eigenvalue with the smallest |Re mu| / radius
  double radius = 0.0;              ///< its radius
};
AxisMargin AxisMarginOf(const Eigen::MatrixXd& M, double factor);

/// Smith's bound (1967) on the condition number of the eigenvalue spectrum[i] of an N x N matrix
/// whose Schur form has a strictly upper part of Frobenius norm departure:
/// kappa <= (1 + departure^2 / ((N - 1) delta^2))^((N - 1) / 2), delta the distance from
/// spectrum[i] to the nearest other eigenvalue. Returned as its natural logarithm (+inf when
/// delta = 0).
double LogConditionBound(const std::complex<double>* spectrum, std::size_t count, std::size_t i, double departure);

/// A sufficient test for AxisMarginOf(M, factor).within == false without an eigen
/// decomposition: true when the smallest |Re mu| in spectrum (all N of M's eigenvalues) is above
/// factor * eps * norm_f * the largest of Smith's bounds (from the smallest distance between two
/// eigenvalues), with the departure from normality bounded by
/// sqrt(norm_f^2 - sum |mu|^2) (norm_f = ||M||_F, which bounds the balanced matrix's norm).
bool ClearOfAxisByBound(const std::complex<double>* spectrum, std::size_t count, double norm_f, double factor);

}  // namespace sdre::detail
