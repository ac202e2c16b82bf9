#include "linalg/lapack.hpp"

#include <cmath>
#include <complex>
#include <limits>
#include <vector>

extern "C" {
// LAPACK's Fortran interface (liblapack); the logical select function takes two doubles.
using LapackSelect2 = int (*)(const double*, const double*);
void dgees_(const char* jobvs, const char* sort, LapackSelect2 select, const int* n, double* a, const int* lda,
            int* sdim, double* wr, double* wi, double* vs, const int* ldvs, double* work, const int* lwork, int* bwork,
            int* info, std::size_t jobvs_len, std::size_t sort_len);
using LapackSelect3 = int (*)(const double*, const double*, const double*);
void dgges_(const char* jobvsl, const char* jobvsr, const char* sort, LapackSelect3 selctg, const int* n, double* a,
            const int* lda, double* b, const int* ldb, int* sdim, double* alphar, double* alphai, double* beta,
            double* vsl, const int* ldvsl, double* vsr, const int* ldvsr, double* work, const int* lwork, int* bwork,
            int* info, std::size_t jobvsl_len, std::size_t jobvsr_len, std::size_t sort_len);
void dgeev_(const char* jobvl, const char* jobvr, const int* n, double* a, const int* lda, double* wr, double* wi,
            double* vl, const int* ldvl, double* vr, const int* ldvr, double* work, const int* lwork, int* info,
            std::size_t jobvl_len, std::size_t jobvr_len);
void dtrsyl_(const char* trana, const char* tranb, const int* isgn, const int* m, const int* n, const double* a,
             const int* lda, const double* b, const int* ldb, double* c, const int* ldc, double* scale, int* info,
             std::size_t trana_len, std::size_t tranb_len);
void dtrevc_(const char* side, const char* howmny, int* select, const int* n, const double* t, const int* ldt,
             double* vl, const int* ldvl, double* vr, const int* ldvr, const int* mm, int* m, double* work, int* info,
             std::size_t side_len, std::size_t howmny_len);
// LAPACK 3.10 on: the blocked (level 3) triangular Sylvester solver.
void dtrsyl3_(const char* trana, const char* tranb, const int* isgn, const int* m, const int* n, const double* a,
              const int* lda, const double* b, const int* ldb, double* c, const int* ldc, double* scale, int* iwork,
              const int* liwork, double* swork, const int* ldswork, int* info, std::size_t trana_len,
              std::size_t tranb_len);
}

namespace sdre::detail {
namespace {

int StableLeft(const double* wr, const double*) { return *wr < 0.0 ? 1 : 0; }
// Below this beta (set per call: 16 n eps ||E||_F) dgges's alpha / beta is infinite to working
// precision: a singular E gives beta = O(eps ||E||), not 0, and its sign is rounding's.
thread_local double beta_floor = 0.0;
// A finite eigenvalue alpha / beta (beta >= 0 in dgges) with negative real part.
int StableFinite(const double* ar, const double*, const double* beta) {
  return *beta > beta_floor && *ar < 0.0 ? 1 : 0;
}

// dgees on a copy of M: T in place, U, the eigenvalues; sort = 'S' selects Re < 0 first.
bool Dgees(const Eigen::MatrixXd& M, bool sort, Eigen::MatrixXd& T, Eigen::MatrixXd& U, std::vector<double>& wr,
           std::vector<double>& wi, int& sdim) {
  const int n = static_cast<int>(M.rows());
  T = M;
  U.resize(n, n);
  wr.assign(static_cast<std::size_t>(n), 0.0);
  wi.assign(static_cast<std::size_t>(n), 0.0);
  std::vector<int> bwork(static_cast<std::size_t>(n));
  int info = 0, lwork = -1;
  double query = 0.0;
  const char jobvs = 'V', srt = sort ? 'S' : 'N';
  dgees_(&jobvs, &srt, StableLeft, &n, T.data(), &n, &sdim, wr.data(), wi.data(), U.data(), &n, &query, &lwork,
         bwork.data(), &info, 1, 1);
  if (info != 0) return false;
  lwork = static_cast<int>(query);
  std::vector<double> work(static_cast<std::size_t>(std::max(lwork, 1)));
  dgees_(&jobvs, &srt, StableLeft, &n, T.data(), &n, &sdim, wr.data(), wi.data(), U.data(), &n, work.data(), &lwork,
         bwork.data(), &info, 1, 1);
  return info == 0;
}

}  // namespace

bool Dgeev(const Eigen::MatrixXd& M, bool vectors, Eigen::VectorXcd& lambda, Eigen::MatrixXd& VL,
           Eigen::MatrixXd& VR) {
  const int n = static_cast<int>(M.rows());
  Eigen::MatrixXd A = M;
  std::vector<double> wr(static_cast<std::size_t>(n)), wi(static_cast<std::size_t>(n));
  const char job = vectors ? 'V' : 'N';
  const int ldv = vectors ? n : 1;
  VL.resize(ldv, vectors ? n : 1);
  VR.resize(ldv, vectors ? n : 1);
  int info = 0, lwork = -1;
  double query = 0.0;
  dgeev_(&job, &job, &n, A.data(), &n, wr.data(), wi.data(), VL.data(), &ldv, VR.data(), &ldv, &query, &lwork, &info,
         1, 1);
  if (info != 0) return false;
  lwork = static_cast<int>(query);
  std::vector<double> work(static_cast<std::size_t>(std::max(lwork, 1)));
  dgeev_(&job, &job, &n, A.data(), &n, wr.data(), wi.data(), VL.data(), &ldv, VR.data(), &ldv, work.data(), &lwork,
         &info, 1, 1);
  if (info != 0) return false;
  lambda.resize(n);
  for (int i = 0; i < n; ++i) lambda(i) = {wr[static_cast<std::size_t>(i)], wi[static_cast<std::size_t>(i)]};
  return true;
}

OrderedQz StableFirstQz(const Eigen::MatrixXd& M, const Eigen::MatrixXd& E) {
  const int n = static_cast<int>(M.rows());
  OrderedQz out;
  out.S = M;
  out.T = E;
  out.Q.resize(n, n);
  out.Z.resize(n, n);
  std::vector<double> ar(static_cast<std::size_t>(n)), ai(static_cast<std::size_t>(n)), be(static_cast<std::size_t>(n));
  std::vector<int> bwork(static_cast<std::size_t>(n));
  int sdim = 0, info = 0, lwork = -1;
  double query = 0.0;
  const char v = 'V', sort = 'S';
  beta_floor = 16.0 * n * std::numeric_limits<double>::epsilon() * E.norm();
  dgges_(&v, &v, &sort, StableFinite, &n, out.S.data(), &n, out.T.data(), &n, &sdim, ar.data(), ai.data(), be.data(),
         out.Q.data(), &n, out.Z.data(), &n, &query, &lwork, bwork.data(), &info, 1, 1, 1);
  if (info == 0) {
    lwork = static_cast<int>(query);
    std::vector<double> work(static_cast<std::size_t>(std::max(lwork, 1)));
    dgges_(&v, &v, &sort, StableFinite, &n, out.S.data(), &n, out.T.data(), &n, &sdim, ar.data(), ai.data(),
           be.data(), out.Q.data(), &n, out.Z.data(), &n, work.data(), &lwork, bwork.data(), &info, 1, 1, 1);
  }
  out.converged = info == 0;
  if (!out.converged) return out;
  for (Eigen::Index c = 0; c < n; ++c) {
    for (Eigen::Index r = c + 2; r < n; ++r) out.S(r, c) = 0.0;
    for (Eigen::Index r = c + 1; r < n; ++r) out.T(r, c) = 0.0;
  }
  // dgges leaves T upper triangular (S's 2 x 2 blocks are paired with a diagonal T block).
  const double inf = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < static_cast<std::size_t>(n); ++i)
    out.eigenvalues.push_back(be[i] > beta_floor ? std::complex<double>(ar[i], ai[i]) / be[i]
                                                 : std::complex<double>(ar[i] >= 0.0 ? inf : -inf, 0.0));
  int lead = 0;
  for (std::size_t i = 0; i < static_cast<std::size_t>(n) && be[i] > beta_floor && ar[i] < 0.0; ++i) ++lead;
  out.n_selected = lead;
  return out;
}

bool LapackEigenvalues(const Eigen::MatrixXd& M, Eigen::VectorXcd& lambda) {
  Eigen::MatrixXd VL, VR;
  return Dgeev(M, false, lambda, VL, VR);
}

bool LapackEigenvectors(const Eigen::MatrixXd& M, Eigen::VectorXcd& lambda, Eigen::MatrixXcd& V, Eigen::MatrixXcd& Y) {
  Eigen::MatrixXd VL, VR;
  if (!Dgeev(M, true, lambda, VL, VR)) return false;
  const Eigen::Index n = M.rows();
  V.resize(n, n);
  Y.resize(n, n);
  const std::complex<double> I(0.0, 1.0);
  for (Eigen::Index j = 0; j < n;) {
    if (lambda(j).imag() == 0.0) {
      V.col(j) = VR.col(j).cast<std::complex<double>>();
      Y.row(j) = VL.col(j).transpose().cast<std::complex<double>>();
      ++j;
    } else {
      const Eigen::VectorXcd x = VR.col(j).cast<std::complex<double>>() + I * VR.col(j + 1).cast<std::complex<double>>();
      const Eigen::VectorXcd y = VL.col(j).cast<std::complex<double>>() + I * VL.col(j + 1).cast<std::complex<double>>();
      V.col(j) = x;
      V.col(j + 1) = x.conjugate();
      Y.row(j) = y.adjoint();
      Y.row(j + 1) = y.transpose();
      j += 2;
    }
  }
  for (Eigen::Index j = 0; j < n; ++j) {  // y x = 1
    const std::complex<double> d = Y.row(j) * V.col(j);
    Y.row(j) /= d;  // d = 0 (defective) gives inf/nan: an infinite condition, as with V^-1
  }
  return true;
}

namespace {

// The eigenvalues of M and the left and right eigenvectors of its real Schur form T (dgees
// without Schur vectors, dtrevc on T): the condition numbers are those of M (an orthogonal
// similarity keeps them), at about half of dgeev's cost with both vector sets back-transformed.
bool SchurEigenvectors(const Eigen::MatrixXd& M, Eigen::VectorXcd& lambda, Eigen::MatrixXd& VL, Eigen::MatrixXd& VR) {
  const int n = static_cast<int>(M.rows());
  Eigen::MatrixXd T = M;
  std::vector<double> wr(static_cast<std::size_t>(n)), wi(static_cast<std::size_t>(n));
  std::vector<int> bwork(1);
  int info = 0, lwork = -1, sdim = 0, ldvs = 1;
  double query = 0.0, vs = 0.0;
  const char jobvs = 'N', srt = 'N';
  dgees_(&jobvs, &srt, StableLeft, &n, T.data(), &n, &sdim, wr.data(), wi.data(), &vs, &ldvs, &query, &lwork,
         bwork.data(), &info, 1, 1);
  if (info != 0) return false;
  lwork = static_cast<int>(query);
  std::vector<double> work(static_cast<std::size_t>(std::max(lwork, 3 * n)));
  dgees_(&jobvs, &srt, StableLeft, &n, T.data(), &n, &sdim, wr.data(), wi.data(), &vs, &ldvs, work.data(), &lwork,
         bwork.data(), &info, 1, 1);
  if (info != 0) return false;
  VL.resize(n, n);
  VR.resize(n, n);
  const char side = 'B', howmny = 'A';
  int m = 0;
  dtrevc_(&side, &howmny, nullptr, &n, T.data(), &n, VL.data(), &n, VR.data(), &n, &n, &m, work.data(), &info, 1, 1);
  if (info != 0 || m != n) return false;
  lambda.resize(n);
  for (int i = 0; i < n; ++i) lambda(i) = {wr[static_cast<std::size_t>(i)], wi[static_cast<std::size_t>(i)]};
  return true;
}

}  // namespace

bool LapackEigenConditions(const Eigen::MatrixXd& M, Eigen::VectorXcd& lambda, Eigen::VectorXd& kappa) {
  Eigen::MatrixXd VL, VR;
  if (!SchurEigenvectors(M, lambda, VL, VR)) return false;
  const Eigen::Index n = M.rows();
  kappa.resize(n);
  const double inf = std::numeric_limits<double>::infinity();
  for (Eigen::Index j = 0; j < n;) {
    if (lambda(j).imag() == 0.0) {  // real: the columns themselves, unit 2-norm
      const double d = std::abs(VL.col(j).dot(VR.col(j)));
      kappa(j) = d > 0.0 ? VL.col(j).norm() * VR.col(j).norm() / d : inf;
      ++j;
      continue;
    }
    // A complex pair: x = VR(:, j) + i VR(:, j + 1), y = VL(:, j) + i VL(:, j + 1) for lambda(j),
    // the conjugates for lambda(j + 1), with the same condition number.
    const auto xr = VR.col(j), xi = VR.col(j + 1), yr = VL.col(j), yi = VL.col(j + 1);
    const std::complex<double> yhx(yr.dot(xr) + yi.dot(xi), yr.dot(xi) - yi.dot(xr));
    const double norms = std::sqrt(xr.squaredNorm() + xi.squaredNorm()) * std::sqrt(yr.squaredNorm() + yi.squaredNorm());
    const double k = std::abs(yhx) > 0.0 ? norms / std::abs(yhx) : inf;
    kappa(j) = k;
    if (j + 1 < n) kappa(j + 1) = k;
    j += 2;
  }
  return true;
}

OrderedSchur StableFirstSchur(const Eigen::MatrixXd& M) {
  OrderedSchur out;
  std::vector<double> wr, wi;
  int sdim = 0;
  out.converged = Dgees(M, /*sort=*/true, out.T, out.U, wr, wi, sdim);
  if (!out.converged) return out;
  const Eigen::Index n = M.rows();
  for (Eigen::Index c = 0; c < n; ++c)
    for (Eigen::Index r = c + 2; r < n; ++r) out.T(r, c) = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) out.eigenvalues.emplace_back(wr[static_cast<std::size_t>(i)], wi[static_cast<std::size_t>(i)]);
  // SDIM counts the selected eigenvalues as dgees's SELECT saw them before the reordering; the
  // leading ones of the result are what the basis is made of, so those are counted: leading
  // blocks with Re < 0.
  int lead = 0;
  for (Eigen::Index i = 0; i < n && out.eigenvalues[static_cast<std::size_t>(i)].real() < 0.0; ++i) ++lead;
  out.n_selected = lead;
  return out;
}

bool LapackLyapunovFactor::Factor(const Eigen::MatrixXd& A) {
  std::vector<double> wr, wi;
  int sdim = 0;
  ready_ = Dgees(A, /*sort=*/false, T_, U_, wr, wi, sdim);
  return ready_;
}

bool LapackLyapunovFactor::Solve(const Eigen::MatrixXd& C, Eigen::MatrixXd& X) const {
  const int n = static_cast<int>(C.rows());
  if (!ready_ || T_.rows() != n) {
    X = Eigen::MatrixXd::Constant(n, n, std::numeric_limits<double>::quiet_NaN());
    return false;
  }
  // A = U T U': T' Y + Y T = -U' C U with X = U Y U'.
  Eigen::MatrixXd Y = -(U_.transpose() * C * U_);
  const char trana = 'T', tranb = 'N';
  const int isgn = 1;
  double scale = 1.0;
  int info = 0;
  // dtrsyl3 (blocked, from order 64 on: below it its blocks are dtrsyl's own work): the
  // workspace query first, then the solve; dtrsyl wherever dtrsyl3 refuses its arguments.
  bool solved = false;
  if (n >= 64) {
    int query_i = 0, minus_one = -1;
    double query_s[2] = {0.0, 0.0};
    dtrsyl3_(&trana, &tranb, &isgn, &n, &n, T_.data(), &n, T_.data(), &n, Y.data(), &n, &scale, &query_i, &minus_one,
             query_s, &minus_one, &info, 1, 1);
    if (info == 0 && query_i > 0 && query_s[0] >= 1.0 && query_s[1] >= 1.0) {
      const int liwork = query_i, ldswork = std::max(2, static_cast<int>(query_s[0]));
      std::vector<int> iwork(static_cast<std::size_t>(liwork));
      std::vector<double> swork(static_cast<std::size_t>(ldswork) * static_cast<std::size_t>(query_s[1]));
      dtrsyl3_(&trana, &tranb, &isgn, &n, &n, T_.data(), &n, T_.data(), &n, Y.data(), &n, &scale, iwork.data(), &liwork,
               swork.data(), &ldswork, &info, 1, 1);
      solved = info >= 0;
    }
  }
  if (!solved) {
    Y = -(U_.transpose() * C * U_);
    scale = 1.0;
    info = 0;
    dtrsyl_(&trana, &tranb, &isgn, &n, &n, T_.data(), &n, T_.data(), &n, Y.data(), &n, &scale, &info, 1, 1);
  }
  // INFO = 1: A and -A' have close eigenvalues and the solution was perturbed: still the best
  // available, and the residual check of the caller decides. INFO < 0 is a programming error.
  if (info < 0 || !(scale > 0.0)) {
    X = Eigen::MatrixXd::Constant(n, n, std::numeric_limits<double>::quiet_NaN());
    return false;
  }
  X = U_ * (Y / scale) * U_.transpose();
  return true;
}

bool LapackLyapunov(const Eigen::MatrixXd& A, const Eigen::MatrixXd& C, Eigen::MatrixXd& X) {
  LapackLyapunovFactor f;
  if (!f.Factor(A)) {
    X = Eigen::MatrixXd::Constant(A.rows(), A.rows(), std::numeric_limits<double>::quiet_NaN());
    return false;
  }
  return f.Solve(C, X);
}

}  // namespace sdre::detail
