#include "linalg/qz_reorder.hpp"

#include "linalg/lapack.hpp"

#include "linalg/schur_reorder.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>

namespace sdre::detail {
namespace {

using Eigen::Index;
using Eigen::MatrixXd;
using Cplx = std::complex<double>;

// The eigenvalues of the diagonal block pair (S_jj, T_jj) of size p: alpha / beta for p = 1, the
// roots of det(S_jj - lambda T_jj) = a lambda^2 + b lambda + c for p = 2.
void BlockEigenvalues(const MatrixXd& S, const MatrixXd& T, Index j, int p, std::vector<Cplx>& out) {
  const double inf = std::numeric_limits<double>::infinity();
  if (p == 1) {
    const double alpha = S(j, j), beta = T(j, j);
    if (beta == 0.0) out.emplace_back(alpha >= 0.0 ? inf : -inf, 0.0);
    else out.emplace_back(alpha / beta, 0.0);
    return;
  }
  const double s11 = S(j, j), s12 = S(j, j + 1), s21 = S(j + 1, j), s22 = S(j + 1, j + 1);
  const double t11 = T(j, j), t12 = T(j, j + 1), t21 = T(j + 1, j), t22 = T(j + 1, j + 1);
  const double a = t11 * t22 - t12 * t21;
  const double b = -(s11 * t22 + s22 * t11 - s12 * t21 - s21 * t12);
  const double c = s11 * s22 - s12 * s21;
  if (a == 0.0) {  // both infinite to working precision
    out.emplace_back(inf, 0.0);
    out.emplace_back(inf, 0.0);
    return;
  }
  const double mean = -b / (2.0 * a);
  const double disc = mean * mean - c / a;
  if (disc < 0.0) {
    out.emplace_back(mean, std::sqrt(-disc));
    out.emplace_back(mean, -std::sqrt(-disc));
  } else {  // a block whose eigenvalues turned real by rounding
    out.emplace_back(mean + std::sqrt(disc), 0.0);
    out.emplace_back(mean - std::sqrt(disc), 0.0);
  }
}

// Whether the block at j (size p) is selected: finite eigenvalues with Re < 0. For p = 1 this is
// the sign test alpha * beta < 0, as SLICOT's SB02OU, so that no division is needed.
bool Selected(const MatrixXd& S, const MatrixXd& T, Index j, int p) {
  if (p == 1) return S(j, j) * T(j, j) < 0.0;
  std::vector<Cplx> ev;
  BlockEigenvalues(S, T, j, p, ev);
  return std::isfinite(ev[0].real()) && ev[0].real() + ev[1].real() < 0.0;
}

// Orthogonal k x k matrix whose leading q columns span the columns of [X; I_q] (X is p x q).
MatrixXd BasisOf(const MatrixXd& X, int p, int q) {
  MatrixXd V(p + q, q);
  V.topRows(p) = X;
  V.bottomRows(q).setIdentity();
  Eigen::HouseholderQR<MatrixXd> qr(V);
  return qr.householderQ() * MatrixXd::Identity(p + q, p + q);
}

// Swaps the adjacent diagonal block pairs 11 (p x p at j) and 22 (q x q at j + p) of (S, T) by
// the equivalence Qk' (S, T) Zk, accumulated into Q and Z. With (R, L) solving
// S11 R - L S22 = -S12 and T11 R - L T22 = -T12, the pencil maps span [R; I] onto span [L; I]
// with the eigenvalues of block 22, so orthonormal bases of those two subspaces put block 22
// first. Returns the largest entry set to zero below the new blocks.
double SwapBlocks(MatrixXd& S, MatrixXd& T, MatrixXd& Q, MatrixXd& Z, Index j, int p, int q) {
  const int k = p + q, pq = p * q;
  const MatrixXd S11 = S.block(j, j, p, p), S22 = S.block(j + p, j + p, q, q), S12 = S.block(j, j + p, p, q);
  const MatrixXd T11 = T.block(j, j, p, p), T22 = T.block(j + p, j + p, q, q), T12 = T.block(j, j + p, p, q);
  // Unknowns [vec R; vec L] (column-major): vec(S11 R) = (I (x) S11) vec R, vec(L S22) = (S22' (x) I) vec L.
  MatrixXd K = MatrixXd::Zero(2 * pq, 2 * pq);
  Eigen::VectorXd rhs(2 * pq);
  for (int c = 0; c < q; ++c) {
    K.block(c * p, c * p, p, p) = S11;
    K.block(pq + c * p, c * p, p, p) = T11;
    for (int r = 0; r < q; ++r) {
      K.block(c * p, pq + r * p, p, p) -= S22(r, c) * MatrixXd::Identity(p, p);
      K.block(pq + c * p, pq + r * p, p, p) -= T22(r, c) * MatrixXd::Identity(p, p);
    }
    rhs.segment(c * p, p) = -S12.col(c);
    rhs.segment(pq + c * p, p) = -T12.col(c);
  }
  const Eigen::VectorXd sol = K.fullPivLu().solve(rhs);
  const MatrixXd Rs = Eigen::Map<const MatrixXd>(sol.data(), p, q);
  const MatrixXd Ls = Eigen::Map<const MatrixXd>(sol.data() + pq, p, q);
  const MatrixXd Zk = BasisOf(Rs, p, q);
  const MatrixXd Qk = BasisOf(Ls, p, q);

  const Index n = S.rows();
  for (MatrixXd* M : {&S, &T}) {
    M->block(j, j, k, n - j) = (Qk.transpose() * M->block(j, j, k, n - j)).eval();
    M->block(0, j, j + k, k) = (M->block(0, j, j + k, k) * Zk).eval();
  }
  Q.middleCols(j, k) = (Q.middleCols(j, k) * Qk).eval();
  Z.middleCols(j, k) = (Z.middleCols(j, k) * Zk).eval();
  const double discarded =
      std::max(S.block(j + q, j, p, q).cwiseAbs().maxCoeff(), T.block(j + q, j, p, q).cwiseAbs().maxCoeff());
  S.block(j + q, j, p, q).setZero();
  T.block(j + q, j, p, q).setZero();
  // Keep T upper triangular inside the new diagonal blocks: a rotation from the left on each
  // 2 x 2 block (S keeps its 2 x 2 block, whose eigenvalues do not change).
  for (const auto& [start, size] : {std::pair<Index, int>{j, q}, std::pair<Index, int>{j + q, p}}) {
    if (size != 2 || T(start + 1, start) == 0.0) continue;
    Eigen::JacobiRotation<double> g;
    g.makeGivens(T(start, start), T(start + 1, start));
    S.middleRows(start, 2).rightCols(n - start).applyOnTheLeft(0, 1, g.adjoint());
    T.middleRows(start, 2).rightCols(n - start).applyOnTheLeft(0, 1, g.adjoint());
    Q.middleCols(start, 2).applyOnTheRight(0, 1, g);
    T(start + 1, start) = 0.0;
  }
  return discarded;
}

}  // namespace

OrderedQz StableFirstQz(const MatrixXd& M, const MatrixXd& E) {
  OrderedQz out;
  if (M.rows() >= kLapackFromOrder && LapackStableFirstQz(M, E, out)) return out;
  return EigenStableFirstQz(M, E);
}

OrderedQz EigenStableFirstQz(const MatrixXd& M, const MatrixXd& E) {
  OrderedQz out;
  Eigen::RealQZ<MatrixXd> qz(M, E, /*computeQZ=*/true);
  out.converged = qz.info() == Eigen::Success;
  out.S = qz.matrixS();
  out.T = qz.matrixT();
  out.Q = qz.matrixQ();
  out.Z = qz.matrixZ().transpose();  // Eigen: M = Q S Z
  const Index n = M.rows();
  for (Index c = 0; c < n; ++c) {
    for (Index r = c + 2; r < n; ++r) out.S(r, c) = 0.0;
    for (Index r = c + 1; r < n; ++r) out.T(r, c) = 0.0;
  }
  const double norm = std::max(1.0, M.cwiseAbs().colwise().sum().maxCoeff() + E.cwiseAbs().colwise().sum().maxCoeff());

  Index lead = 0;  // rows [0, lead) hold selected blocks
  for (;;) {
    const std::vector<int> sizes = QuasiTriangularBlockSizes(out.S);
    Index pos = 0, found = -1;
    int found_size = 0;
    for (int p : sizes) {
      if (pos >= lead && Selected(out.S, out.T, pos, p)) {
        found = pos;
        found_size = p;
        break;
      }
      pos += p;
    }
    if (found < 0) break;
    while (found > lead) {
      const std::vector<int> cur = QuasiTriangularBlockSizes(out.S);
      Index start = 0;
      std::size_t idx = 0;
      while (start + cur[idx] < found) start += cur[idx++];
      const int p = cur[idx], q = cur[idx + 1];
      const double d = SwapBlocks(out.S, out.T, out.Q, out.Z, start, p, q);
      out.max_swap_residual = std::max(out.max_swap_residual, d / norm);
      found = start;
    }
    lead = found + found_size;
  }

  Index pos = 0;
  for (int p : QuasiTriangularBlockSizes(out.S)) {
    BlockEigenvalues(out.S, out.T, pos, p, out.eigenvalues);
    if (pos < lead && Selected(out.S, out.T, pos, p)) out.n_selected += p;
    pos += p;
  }
  return out;
}

}  // namespace sdre::detail
