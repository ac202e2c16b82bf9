#include "linalg/schur_reorder.hpp"

#include "linalg/lapack.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>

namespace sdre::detail {
namespace {

using Eigen::Index;
using Eigen::MatrixXd;

double BlockRealPart(const MatrixXd& T, Index j, int p) {
  return p == 1 ? T(j, j) : 0.5 * (T(j, j) + T(j + 1, j + 1));
}

// Swaps the adjacent diagonal blocks T11 (p x p at j) and T22 (q x q at j + p) by an orthogonal
// similarity, accumulated into U. Returns the largest entry set to zero below the new blocks.
double SwapBlocks(MatrixXd& T, MatrixXd& U, Index j, int p, int q) {
  const int k = p + q;
  const MatrixXd A11 = T.block(j, j, p, p);
  const MatrixXd A22 = T.block(j + p, j + p, q, q);
  const MatrixXd A12 = T.block(j, j + p, p, q);
  // A11 X - X A22 = A12 as (I_q (x) A11 - A22' (x) I_p) vec(X) = vec(A12).
  MatrixXd S = MatrixXd::Zero(p * q, p * q);
  for (int c = 0; c < q; ++c)
    for (int r = 0; r < q; ++r) {
      if (r == c) S.block(c * p, r * p, p, p) += A11;
      S.block(c * p, r * p, p, p) -= A22(r, c) * MatrixXd::Identity(p, p);
    }
  Eigen::VectorXd rhs(p * q);
  for (int c = 0; c < q; ++c) rhs.segment(c * p, p) = A12.col(c);
  const Eigen::VectorXd vecx = S.fullPivLu().solve(rhs);
  MatrixXd Z(k, q);
  for (int c = 0; c < q; ++c) Z.col(c).head(p) = -vecx.segment(c * p, p);
  Z.bottomRows(q).setIdentity();
  // [-X; I] spans the invariant subspace of T22's eigenvalues; its orthonormal basis comes first.
  Eigen::HouseholderQR<MatrixXd> qr(Z);
  const MatrixXd Qk = qr.householderQ() * MatrixXd::Identity(k, k);

  // T is quasi upper triangular: rows j..j+k are zero left of column j, and columns j..j+k are
  // zero below row j+k, so only those parts change.
  const Index n = T.rows();
  T.block(j, j, k, n - j) = (Qk.transpose() * T.block(j, j, k, n - j)).eval();
  T.block(0, j, j + k, k) = (T.block(0, j, j + k, k) * Qk).eval();
  U.middleCols(j, k) = (U.middleCols(j, k) * Qk).eval();
  const double discarded = T.block(j + q, j, p, q).cwiseAbs().maxCoeff();
  T.block(j + q, j, p, q).setZero();
  return discarded;
}

}  // namespace

std::vector<int> QuasiTriangularBlockSizes(const MatrixXd& T) {
  std::vector<int> sizes;
  const Index n = T.rows();
  for (Index i = 0; i < n;) {
    const int p = (i + 1 < n && T(i + 1, i) != 0.0) ? 2 : 1;
    sizes.push_back(p);
    i += p;
  }
  return sizes;
}

OrderedSchur StableFirstSchur(const MatrixXd& M) {
  OrderedSchur out;
  if (M.rows() >= kLapackFromOrder && LapackStableFirstSchur(M, out)) return out;
  return EigenStableFirstSchur(M);
}

OrderedSchur EigenStableFirstSchur(const MatrixXd& M) {
  OrderedSchur out;
  Eigen::RealSchur<MatrixXd> rs(M, /*computeU=*/true);
  out.T = rs.matrixT();
  out.U = rs.matrixU();
  const Index n = M.rows();
  for (Index c = 0; c < n; ++c)
    for (Index r = c + 2; r < n; ++r) out.T(r, c) = 0.0;
  const double m_norm = std::max(1.0, M.cwiseAbs().colwise().sum().maxCoeff());

  // Bubble every selected block up to just below the already ordered leading part.
  Index lead = 0;  // rows [0, lead) hold selected blocks
  for (;;) {
    std::vector<int> sizes = QuasiTriangularBlockSizes(out.T);
    // position of the first selected block at or after lead
    Index pos = 0, found = -1;
    std::size_t b = 0;
    for (; b < sizes.size(); ++b) {
      if (pos >= lead && BlockRealPart(out.T, pos, sizes[b]) < 0.0) {
        found = pos;
        break;
      }
      pos += sizes[b];
    }
    if (found < 0) break;
    // swap with each preceding block until it reaches lead
    while (found > lead) {
      std::vector<int> cur = QuasiTriangularBlockSizes(out.T);
      Index start = 0;
      std::size_t idx = 0;
      while (start + cur[idx] < found) start += cur[idx++];
      const int p = cur[idx], q = cur[idx + 1];
      const double d = SwapBlocks(out.T, out.U, start, p, q);
      out.max_swap_residual = std::max(out.max_swap_residual, d / m_norm);
      found = start;
    }
    lead = found + sizes[b];
  }

  std::vector<int> sizes = QuasiTriangularBlockSizes(out.T);
  Index pos = 0;
  for (int p : sizes) {
    if (p == 1) {
      out.eigenvalues.emplace_back(out.T(pos, pos), 0.0);
    } else {
      const double a = out.T(pos, pos), bb = out.T(pos, pos + 1), c = out.T(pos + 1, pos),
                   d = out.T(pos + 1, pos + 1);
      const double mean = 0.5 * (a + d);
      const double disc = 0.25 * (a - d) * (a - d) + bb * c;
      if (disc < 0.0) {
        out.eigenvalues.emplace_back(mean, std::sqrt(-disc));
        out.eigenvalues.emplace_back(mean, -std::sqrt(-disc));
      } else {  // a 2 x 2 block whose eigenvalues turned real by rounding
        out.eigenvalues.emplace_back(mean + std::sqrt(disc), 0.0);
        out.eigenvalues.emplace_back(mean - std::sqrt(disc), 0.0);
      }
    }
    if (out.eigenvalues.back().real() < 0.0 && pos < lead) out.n_selected += p;
    pos += p;
  }
  return out;
}

}  // namespace sdre::detail
