#include <sdre/linalg/lyapunov.hpp>

#include <Eigen/Eigenvalues>
#include <complex>
#include <stdexcept>

#include "detail/checks.hpp"
#include "linalg/lapack.hpp"

namespace sdre {

Eigen::MatrixXd SolveLyapunov(const Eigen::MatrixXd& A, const Eigen::MatrixXd& C) {
  if (A.rows() == 0 || A.rows() != A.cols())
    throw std::invalid_argument("SolveLyapunov: A must be square and non-empty, got " +
                                std::to_string(A.rows()) + " x " + std::to_string(A.cols()));
  detail::CheckSquare("SolveLyapunov: C", C, A.rows());
  detail::CheckFinite("SolveLyapunov: A", A);
  detail::CheckFinite("SolveLyapunov: C", C);
  const Eigen::Index n = A.rows();
  if (n >= detail::kLapackLyapunovFromOrder) {
    Eigen::MatrixXd X;
    if (detail::LapackLyapunov(A, C, X)) return X;
  }
  // A = U T U^H; with Y = U^H X U and F = U^H C U the equation becomes T^H Y + Y T = -F, solved
  // one column at a time: (T^H + t_jj I) y_j = -f_j - sum_{k<j} y_k t_kj, T^H lower triangular.
  Eigen::ComplexSchur<Eigen::MatrixXd> schur(A);
  const Eigen::MatrixXcd& T = schur.matrixT();
  const Eigen::MatrixXcd& U = schur.matrixU();
  const Eigen::MatrixXcd F = U.adjoint() * C.cast<std::complex<double>>() * U;
  Eigen::MatrixXcd Y(n, n);
  const Eigen::MatrixXcd TH = T.adjoint();
  for (Eigen::Index j = 0; j < n; ++j) {
    Eigen::VectorXcd rhs = -F.col(j);
    if (j > 0) rhs.noalias() -= Y.leftCols(j) * T.col(j).head(j);
    Eigen::MatrixXcd L = TH;
    L.diagonal().array() += T(j, j);
    Y.col(j) = L.triangularView<Eigen::Lower>().solve(rhs);
  }
  return (U * Y * U.adjoint()).real();
}

}  // namespace sdre
