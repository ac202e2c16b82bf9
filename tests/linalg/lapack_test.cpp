// The LAPACK-backed decompositions (src/linalg/lapack.cpp) against the Eigen-based ones they
// replace from order 64 on, and against their defining equations.
#include <Eigen/Dense>
#include <sdre/linalg/lyapunov.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <cmath>
#include <random>

#include "linalg/lapack.hpp"
#include "linalg/schur_reorder.hpp"

namespace sdre::detail {
namespace {

Eigen::MatrixXd Random(int n, std::uint64_t seed) {
  std::mt19937_64 gen(seed);
  std::normal_distribution<double> nd;
  Eigen::MatrixXd M(n, n);
  for (Eigen::Index i = 0; i < M.size(); ++i) M.data()[i] = nd(gen) / std::sqrt(double(n));
  return M;
}

// dgees's ordered Schur form: U orthogonal, U' M U quasi upper triangular equal to T, the stable
// eigenvalues leading, and the same stable invariant subspace as the Eigen path's (projectors).
TEST(Lapack, StableFirstSchurMatchesTheEigenPath) {
  for (int n : {70, 130}) {
    const Eigen::MatrixXd M = Random(n, 100 + n);
    OrderedSchur ours;
    ASSERT_TRUE(LapackStableFirstSchur(M, ours));
    const OrderedSchur eig = EigenStableFirstSchur(M);
    const double tol = 1e-12 * n;
    EXPECT_LE((ours.U.transpose() * ours.U - Eigen::MatrixXd::Identity(n, n)).norm(), tol);
    EXPECT_LE((ours.U.transpose() * M * ours.U - ours.T).norm(), tol * M.norm());
    for (Eigen::Index c = 0; c < n; ++c)
      for (Eigen::Index r = c + 2; r < n; ++r) ASSERT_EQ(ours.T(r, c), 0.0);
    ASSERT_EQ(ours.n_selected, eig.n_selected);
    ASSERT_GT(ours.n_selected, 0);
    for (int i = 0; i < n; ++i)
      EXPECT_EQ(ours.eigenvalues[static_cast<std::size_t>(i)].real() < 0.0, i < ours.n_selected) << i;
    const int k = ours.n_selected;
    const Eigen::MatrixXd P1 = ours.U.leftCols(k) * ours.U.leftCols(k).transpose();
    const Eigen::MatrixXd P2 = eig.U.leftCols(k) * eig.U.leftCols(k).transpose();
    EXPECT_LE((P1 - P2).norm(), 1e-9) << "n = " << n;
  }
}

// A' X + X A + C = 0 to rounding, and equal to the complex-Schur solve below order 64.
TEST(Lapack, LyapunovSolvesItsEquation) {
  for (int n : {5, 80}) {
    Eigen::MatrixXd A = Random(n, 7 + n) - 2.0 * Eigen::MatrixXd::Identity(n, n);  // stable
    const Eigen::MatrixXd W = Random(n, 9 + n);
    const Eigen::MatrixXd C = W * W.transpose();
    Eigen::MatrixXd X;
    ASSERT_TRUE(LapackLyapunov(A, C, X));
    const double res = (A.transpose() * X + X * A + C).norm() / (2 * A.norm() * X.norm() + C.norm());
    EXPECT_LT(res, 1e-14) << "n = " << n;
    if (n < kLapackLyapunovFromOrder) EXPECT_LE((X - SolveLyapunov(A, C)).norm(), 1e-10 * X.norm());
  }
}

// Condition numbers from dgeev's left and right eigenvectors equal ||x|| ||y|| with y = rows of
// V^-1 (Eigen's path), and eigenvalues are the same set.
TEST(Lapack, EigenConditionsMatchTheInverseOfTheEigenvectors) {
  const int n = 70;
  Eigen::MatrixXd M = Random(n, 3);
  M(0, n - 1) += 50.0;  // some non-normality
  Eigen::VectorXcd lambda;
  Eigen::VectorXd kappa;
  ASSERT_TRUE(LapackEigenConditions(M, lambda, kappa));
  Eigen::EigenSolver<Eigen::MatrixXd> es(M, true);
  const Eigen::MatrixXcd V = es.eigenvectors();
  const Eigen::MatrixXcd Wi = V.partialPivLu().inverse();
  for (Eigen::Index j = 0; j < n; ++j) {
    // the matching eigenvalue of Eigen's list
    Eigen::Index best = 0;
    for (Eigen::Index i = 1; i < n; ++i)
      if (std::abs(es.eigenvalues()(i) - lambda(j)) < std::abs(es.eigenvalues()(best) - lambda(j))) best = i;
    ASSERT_LT(std::abs(es.eigenvalues()(best) - lambda(j)), 1e-10 * M.norm());
    const double k_eigen = V.col(best).norm() * Wi.row(best).norm();
    EXPECT_NEAR(kappa(j), k_eigen, 1e-6 * k_eigen) << j;
    EXPECT_GE(kappa(j), 1.0 - 1e-12);
  }
  Eigen::VectorXcd only;
  ASSERT_TRUE(LapackEigenvalues(M, only));
  // dgeev (balanced) for the eigenvalues alone, dgees + dtrevc for the conditions: the same
  // eigenvalues to rounding, not necessarily in the same order.
  for (Eigen::Index j = 0; j < n; ++j) {
    double nearest = std::numeric_limits<double>::infinity();
    for (Eigen::Index i = 0; i < n; ++i) nearest = std::min(nearest, std::abs(only(i) - lambda(j)));
    EXPECT_LT(nearest, 1e-12 * M.norm()) << j;
  }
}

}  // namespace
}  // namespace sdre::detail

namespace sdre::detail {
namespace {

// dgges's ordered generalized Schur form of a pencil with a singular E (infinite eigenvalues):
// Q, Z orthogonal, Q' M Z = S, Q' E Z = T, the finite stable eigenvalues leading, and the same
// deflating subspace as the Eigen path's.
TEST(Lapack, StableFirstQzMatchesTheEigenPath) {
  const int n = 80;
  const Eigen::MatrixXd M = Random(n, 41);
  Eigen::MatrixXd E = Random(n, 43);
  E.col(5).setZero();  // one infinite eigenvalue
  OrderedQz ours;
  ASSERT_TRUE(LapackStableFirstQz(M, E, ours));
  const OrderedQz eig = EigenStableFirstQz(M, E);
  ASSERT_TRUE(eig.converged);
  const double tol = 1e-12 * n;
  EXPECT_LE((ours.Q.transpose() * M * ours.Z - ours.S).norm(), tol * M.norm());
  EXPECT_LE((ours.Q.transpose() * E * ours.Z - ours.T).norm(), tol * E.norm());
  EXPECT_LE((ours.Z.transpose() * ours.Z - Eigen::MatrixXd::Identity(n, n)).norm(), tol);
  ASSERT_EQ(ours.n_selected, eig.n_selected);
  ASSERT_GT(ours.n_selected, 0);
  const int k = ours.n_selected;
  const Eigen::MatrixXd P1 = ours.Z.leftCols(k) * ours.Z.leftCols(k).transpose();
  const Eigen::MatrixXd P2 = eig.Z.leftCols(k) * eig.Z.leftCols(k).transpose();
  EXPECT_LE((P1 - P2).norm(), 1e-8);
  int infinite = 0;
  for (const auto& ev : ours.eigenvalues) infinite += std::isfinite(std::abs(ev)) ? 0 : 1;
  EXPECT_GE(infinite, 1);
}

}  // namespace
}  // namespace sdre::detail
