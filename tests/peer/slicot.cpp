#include "peer/slicot.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

// Fortran interfaces (SLICOT 5.0, gfortran ABI: INTEGER and LOGICAL are 4-byte int, arrays are
// column-major, one hidden size_t length per CHARACTER argument, in order, at the end).
extern "C" {
void bb01ad_(const char* def, const int* nr, double* dpar, int* ipar, const int* bpar,
             char* chpar, int* vec, int* n, int* m, int* p, double* a, const int* lda, double* b,
             const int* ldb, double* c, const int* ldc, double* g, const int* ldg, double* q,
             const int* ldq, double* x, const int* ldx, double* dwork, const int* ldwork,
             int* info, std::size_t def_len, std::size_t chpar_len);

void sb02md_(const char* dico, const char* hinv, const char* uplo, const char* scal,
             const char* sort, const int* n, double* a, const int* lda, double* g, const int* ldg,
             double* q, const int* ldq, double* rcond, double* wr, double* wi, double* s,
             const int* lds, double* u, const int* ldu, int* iwork, double* dwork,
             const int* ldwork, int* bwork, int* info, std::size_t dico_len,
             std::size_t hinv_len, std::size_t uplo_len, std::size_t scal_len,
             std::size_t sort_len);

void sb02od_(const char* dico, const char* jobb, const char* fact, const char* uplo,
             const char* jobl, const char* sort, const int* n, const int* m, const int* p,
             double* a, const int* lda, double* b, const int* ldb, double* q, const int* ldq,
             double* r, const int* ldr, double* l, const int* ldl, double* rcond, double* x,
             const int* ldx, double* alfar, double* alfai, double* beta, double* s,
             const int* lds, double* t, const int* ldt, double* u, const int* ldu,
             const double* tol, int* iwork, double* dwork, const int* ldwork, int* bwork,
             int* info, std::size_t dico_len, std::size_t jobb_len, std::size_t fact_len,
             std::size_t uplo_len, std::size_t jobl_len, std::size_t sort_len);
}

namespace sdre::peer {
namespace {

using Eigen::MatrixXd;

constexpr int kChparLength = 255;  // CHPAR is CHARACTER*255 in BB01AD
constexpr int kDparLength = 7;
constexpr int kIparLength = 4;     // 3 in release 5.0, 4 in later releases: 4 is safe for both

struct RawCarex {
  int info = 0;
  int n = 0, m = 0, p = 0;
  std::vector<double> dpar = std::vector<double>(kDparLength, 0.0);
  std::vector<int> ipar = std::vector<int>(kIparLength, 0);
  std::vector<int> vec = std::vector<int>(9, 0);
  std::string chpar;
  MatrixXd A, B, R, G, Q, X;
};

// One BB01AD call with leading dimension ld for every array.
RawCarex CallBb01ad(char def, int group, int number, const std::vector<double>& dpar_in,
                    int ipar1_in, int ld) {
  RawCarex out;
  std::copy(dpar_in.begin(), dpar_in.end(), out.dpar.begin());
  out.ipar[0] = ipar1_in;
  const int nr[2] = {group, number};
  // BPAR: (1) F: B and R, not G; (2) T: full storage of what is in array G; (3) unused;
  // (4) T: Q formed as C'WC; (5) T: full storage of Q; (6) unused.
  const int bpar[6] = {0, 1, 0, 1, 1, 0};
  std::vector<char> chpar(kChparLength, ' ');
  const std::size_t sq = static_cast<std::size_t>(ld) * static_cast<std::size_t>(ld);
  std::vector<double> a(sq, 0.0), b(sq, 0.0), c(sq, 0.0), g(sq, 0.0), q(sq, 0.0), x(sq, 0.0);
  const int ldwork = ld * std::max(4, ld);
  std::vector<double> dwork(static_cast<std::size_t>(ldwork), 0.0);
  // Release 5.0 tests LDWORK against the output N before setting it: start N at 0.
  int n = 0, m = 0, p = 0, info = 0;
  bb01ad_(&def, nr, out.dpar.data(), out.ipar.data(), bpar, chpar.data(), out.vec.data(), &n, &m,
          &p, a.data(), &ld, b.data(), &ld, c.data(), &ld, g.data(), &ld, q.data(), &ld,
          x.data(), &ld, dwork.data(), &ldwork, &info, 1, kChparLength);
  out.info = info;
  if (info != 0) return out;
  out.n = n;
  out.m = m;
  out.p = p;
  std::string s(chpar.begin(), chpar.end());
  s.erase(s.find_last_not_of(' ') + 1);
  out.chpar = s;
  using Map = Eigen::Map<const MatrixXd, 0, Eigen::OuterStride<>>;
  const Eigen::OuterStride<> stride(ld);
  out.A = Map(a.data(), n, n, stride);
  out.Q = Map(q.data(), n, n, stride);
  if (out.vec[4] != 0) {  // VEC(5): B and R returned
    out.B = Map(b.data(), n, m, stride);
    out.R = Map(g.data(), m, m, stride);
  } else {
    out.G = Map(g.data(), n, n, stride);
  }
  if (out.vec[8] != 0) out.X = Map(x.data(), n, n, stride);
  return out;
}

// The leading dimension for all of BB01AD's arrays: large enough for the requested size.
int LeadingDimension(int group, int number, int size) {
  int n = 128;  // covers every default size that needs no data file (largest: 4.2, n = 100)
  if (group == 3 && number == 1) n = std::max(n, 2 * size);
  else if (group == 4 && number == 3) n = std::max(n, 2 * size);
  else n = std::max(n, size);
  return n + 1;
}

// IPAR(1) on input from the order N that a default call reports on output.
int SizeParameterFromOrder(int group, int number, int n) {
  if (group == 3 && number == 1) return (n + 1) / 2;  // N = 2l - 1
  if (group == 4 && number == 3) return n / 2;        // N = 2l
  return n;
}

std::string Describe(int group, int number, const RawCarex& raw) {
  const auto& d = raw.dpar;
  auto num = [](double v) { return ShortNumber(v); };
  if (group == 1) return "";
  if (group == 2) {
    if (number == 9) return "";
    return "eps=" + num(d[0]);
  }
  if (group == 3) {
    if (number == 1) return "l=" + std::to_string(SizeParameterFromOrder(group, number, raw.n));
    return "n=" + std::to_string(raw.n);
  }
  switch (number) {
    case 1:
      return "n=" + std::to_string(raw.n) + ", q=" + num(d[0]) + ", r=" + num(d[1]);
    case 2:
      return "n=" + std::to_string(raw.n) + ", a=" + num(d[0]) + ", b=" + num(d[1]) +
             ", c=" + num(d[2]) + ", beta=[" + num(d[3]) + "," + num(d[4]) + "], gamma=[" +
             num(d[5]) + "," + num(d[6]) + "]";
    case 3:
      return "l=" + std::to_string(raw.n / 2) + ", mu=" + num(d[0]) + ", delta=" + num(d[1]) +
             ", kappa=" + num(d[2]);
    default:
      return "n=" + std::to_string(raw.n);
  }
}

std::string Bb01adError(int info) {
  switch (info) {
    case 1: return "a data file could not be opened or had the wrong format";
    case 2: return "division by zero (a parameter is 0 where it divides)";
    case 3: return "R is singular";
    default:
      return info < 0 ? "argument " + std::to_string(-info) + " had an illegal value"
                      : "unknown INFO";
  }
}

// Takes X into out when it is finite; an empty X (n = 0) is trivially stabilizing. True when the
// closed loop is still to be checked.
bool AcceptSolution(PeerResult& out, const MatrixXd& X) {
  out.X = X;
  if (!out.X.allFinite()) {
    out.message = "solution formed but not finite";
    return false;
  }
  if (X.rows() == 0) {
    out.closed_loop_abscissa = -std::numeric_limits<double>::infinity();
    out.stabilizing = true;
    return false;
  }
  return true;
}

// max Re eig(F) by Eigen, and whether F (named `what` in the message) is Hurwitz.
void CheckClosedLoop(PeerResult& out, const MatrixXd& F, const std::string& what) {
  out.closed_loop_abscissa =
      Eigen::EigenSolver<MatrixXd>(F, /*computeEigenvectors=*/false).eigenvalues().real().maxCoeff();
  out.stabilizing = out.closed_loop_abscissa < 0.0;
  if (!out.stabilizing)
    out.message = "solution formed but " + what + " is not Hurwitz (max Re eig = " +
                  ShortNumber(out.closed_loop_abscissa) + ")";
}

}  // namespace

std::string ShortNumber(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%g", v);
  std::string s(buf);
  const auto e = s.find('e');
  if (e == std::string::npos) return s;
  std::string mant = s.substr(0, e), exp = s.substr(e + 1);
  std::string sign;
  if (!exp.empty() && (exp[0] == '+' || exp[0] == '-')) {
    if (exp[0] == '-') sign = "-";
    exp.erase(0, 1);
  }
  exp.erase(0, std::min(exp.find_first_not_of('0'), exp.size() - 1));
  return mant + "e" + sign + exp;
}

CarexProblem GenerateCarex(int group, int number, const CarexParams& params) {
  const std::string nr = std::to_string(group) + "." + std::to_string(number);
  // Always ask for the defaults first: they fill the DPAR entries the caller leaves out.
  const int ld = LeadingDimension(group, number, params.size);
  RawCarex raw = CallBb01ad('D', group, number, {}, 0, ld);
  if (raw.info != 0)
    throw std::invalid_argument("GenerateCarex: BB01AD rejects example " + nr + " (INFO = " +
                                std::to_string(raw.info) + ": " + Bb01adError(raw.info) + ")");
  if (!params.IsDefault()) {
    if (params.dpar.size() > static_cast<std::size_t>(kDparLength))
      throw std::invalid_argument("GenerateCarex: at most 7 DPAR entries, got " +
                                  std::to_string(params.dpar.size()));
    std::vector<double> dpar = raw.dpar;
    std::copy(params.dpar.begin(), params.dpar.end(), dpar.begin());
    const int size =
        params.size > 0 ? params.size : SizeParameterFromOrder(group, number, raw.n);
    raw = CallBb01ad('N', group, number, dpar, size, ld);
    if (raw.info != 0)
      throw std::invalid_argument("GenerateCarex: BB01AD rejects example " + nr +
                                  " with the given parameters (INFO = " +
                                  std::to_string(raw.info) + ": " + Bb01adError(raw.info) + ")");
  }

  CarexProblem p;
  p.example = nr;
  p.parameters = Describe(group, number, raw);
  p.id = p.parameters.empty() ? nr : nr + " (" + p.parameters + ")";
  p.description = raw.chpar;
  p.is_default = params.IsDefault();
  p.A = raw.A;
  p.Q = 0.5 * (raw.Q + raw.Q.transpose());  // BB01AD mirrors the lower triangle: exact already
  if (raw.vec[4] != 0) {
    p.B = raw.B;
    p.R = 0.5 * (raw.R + raw.R.transpose());
    Eigen::LLT<MatrixXd> llt(p.R);
    if (llt.info() != Eigen::Success)
      throw std::invalid_argument("GenerateCarex: R of example " + p.id +
                                  " is not positive definite");
    const MatrixXd W = llt.matrixL().solve(p.B.transpose());
    p.G = W.transpose() * W;
  } else {
    // Only G: G = V diag(l) V' = B B' with B = V_+ diag(sqrt(l_+)) over the eigenvalues above
    // rounding level, and R = I.
    p.G = 0.5 * (raw.G + raw.G.transpose());
    Eigen::SelfAdjointEigenSolver<MatrixXd> es(p.G);
    const auto& l = es.eigenvalues();
    const double tol = static_cast<double>(p.G.rows()) * std::numeric_limits<double>::epsilon() *
                       std::max(1.0, l.cwiseAbs().maxCoeff());
    if (l.minCoeff() < -tol)
      throw std::invalid_argument("GenerateCarex: G of example " + p.id +
                                  " is indefinite; no factor G = B B'");
    std::vector<Eigen::Index> keep;
    for (Eigen::Index i = 0; i < l.size(); ++i)
      if (l(i) > tol) keep.push_back(i);
    p.B.resize(p.G.rows(), static_cast<Eigen::Index>(keep.size()));
    for (std::size_t j = 0; j < keep.size(); ++j)
      p.B.col(static_cast<Eigen::Index>(j)) = es.eigenvectors().col(keep[j]) * std::sqrt(l(keep[j]));
    p.R = MatrixXd::Identity(p.B.cols(), p.B.cols());
    p.note = "G given by BB01AD; factored here as G = B B' (symmetric eigendecomposition), R = I";
  }
  p.has_exact_x = raw.vec[8] != 0;
  if (p.has_exact_x) p.X = raw.X;
  return p;
}

PeerResult SolveWithSb02md(const MatrixXd& A, const MatrixXd& G, const MatrixXd& Q) {
  const Eigen::Index n = A.rows();
  if (A.cols() != n || G.rows() != n || G.cols() != n || Q.rows() != n || Q.cols() != n)
    throw std::invalid_argument("SolveWithSb02md: A, G, Q must be n x n with the same n, got A " +
                                std::to_string(A.rows()) + "x" + std::to_string(A.cols()) +
                                ", G " + std::to_string(G.rows()) + "x" +
                                std::to_string(G.cols()) + ", Q " + std::to_string(Q.rows()) +
                                "x" + std::to_string(Q.cols()));
  PeerResult out;
  const int ni = static_cast<int>(n);
  const int n2 = 2 * ni;
  const int lda = std::max(1, ni), ldg = lda, ldq = lda;
  const int lds = std::max(1, n2);  // exactly 2N: see the header
  const int ldu = lds;
  MatrixXd a = A, g = G, q = Q;  // SB02MD overwrites Q with X (and A when DICO = 'D')
  std::vector<double> wr(static_cast<std::size_t>(std::max(1, n2)));
  std::vector<double> wi(wr.size());
  std::vector<double> s(static_cast<std::size_t>(lds) * static_cast<std::size_t>(std::max(1, n2)));
  std::vector<double> u(s.size());
  std::vector<int> iwork(static_cast<std::size_t>(std::max(1, n2)));
  std::vector<int> bwork(static_cast<std::size_t>(std::max(1, n2)));
  // 6N is the minimum; more lets DGEES block its Hessenberg reduction.
  const int ldwork = std::max(2, 6 * ni + 64 * n2);
  std::vector<double> dwork(static_cast<std::size_t>(ldwork));
  double rcond = 0.0;
  int info = 0;
  const char dico = 'C', hinv = 'D', uplo = 'U', scal = 'G', sort = 'S';
  sb02md_(&dico, &hinv, &uplo, &scal, &sort, &ni, a.data(), &lda, g.data(), &ldg, q.data(), &ldq,
          &rcond, wr.data(), wi.data(), s.data(), &lds, u.data(), &ldu, iwork.data(),
          dwork.data(), &ldwork, bwork.data(), &info, 1, 1, 1, 1, 1);
  out.info = info;
  out.rcond = rcond;
  switch (info) {
    case 0: out.message = "solution formed"; break;
    case 2: out.message = "the Hamiltonian could not be reduced to real Schur form"; break;
    case 3: out.message = "the real Schur form could not be ordered"; break;
    case 4: out.message = "the Hamiltonian has fewer than N stable eigenvalues"; break;
    case 5: out.message = "U11 is singular to working precision (RCOND < eps)"; break;
    default:
      out.message = info < 0 ? "argument " + std::to_string(-info) + " had an illegal value"
                             : "INFO = " + std::to_string(info);
  }
  out.closed_loop_abscissa = std::numeric_limits<double>::quiet_NaN();
  if (info != 0) return out;
  if (AcceptSolution(out, q)) CheckClosedLoop(out, A - G * out.X, "A - G X");
  return out;
}

PeerResult SolveWithSb02od(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q,
                           const MatrixXd& R) {
  const Eigen::Index n = A.rows();
  const Eigen::Index m = B.cols();
  if (A.cols() != n || B.rows() != n || Q.rows() != n || Q.cols() != n || R.rows() != m ||
      R.cols() != m)
    throw std::invalid_argument(
        "SolveWithSb02od: need A n x n, B n x m, Q n x n, R m x m, got A " +
        std::to_string(A.rows()) + "x" + std::to_string(A.cols()) + ", B " +
        std::to_string(B.rows()) + "x" + std::to_string(B.cols()) + ", Q " +
        std::to_string(Q.rows()) + "x" + std::to_string(Q.cols()) + ", R " +
        std::to_string(R.rows()) + "x" + std::to_string(R.cols()));
  PeerResult out;
  const int ni = static_cast<int>(n);
  const int mi = static_cast<int>(m);
  const int pi = 0;  // FACT = 'N': P is not used
  const int n2 = 2 * ni;
  const int nnm = n2 + mi;
  const int lda = std::max(1, ni), ldb = lda, ldq = lda, ldx = lda;
  const int ldr = std::max(1, mi);
  const int ldl = 1;                 // JOBL = 'Z': L is not referenced
  const int lds = std::max(1, nnm);  // 2N + M for JOBB = 'B'
  const int ldt = lds;
  const int ldu = std::max(1, n2);
  MatrixXd a = A, b = B, q = Q, r = R;  // SB02OD restores Q and R on exit; copies all the same
  MatrixXd x = MatrixXd::Zero(std::max<Eigen::Index>(1, n), std::max<Eigen::Index>(1, n));
  double l_dummy = 0.0;
  const std::size_t n2s = static_cast<std::size_t>(std::max(1, n2));
  std::vector<double> alfar(n2s), alfai(n2s), beta(n2s);
  // S must have 2N + M columns for JOBB = 'B'; T is documented with 2N, given 2N + M as well.
  const std::size_t cols = static_cast<std::size_t>(std::max(1, nnm));
  std::vector<double> s(static_cast<std::size_t>(lds) * cols);
  std::vector<double> t(static_cast<std::size_t>(ldt) * cols);
  std::vector<double> u(static_cast<std::size_t>(ldu) * n2s);
  std::vector<int> iwork(static_cast<std::size_t>(std::max({1, mi, n2})));
  std::vector<int> bwork(n2s);
  // Minimum for JOBB = 'B': max(7(2N+1)+16, 16N, 2N+M, 3M) (and max(3, 6N)); more lets DGGES
  // and the QL compression of the extended pencil block.
  const int ldwork = std::max({3, 6 * ni, 7 * (n2 + 1) + 16, 16 * ni, nnm, 3 * mi}) +
                     64 * std::max(1, nnm);
  std::vector<double> dwork(static_cast<std::size_t>(ldwork));
  double rcond = 0.0;
  const double tol = 0.0;  // default: EPS
  int info = 0;
  const char dico = 'C', jobb = 'B', fact = 'N', uplo = 'U', jobl = 'Z', sort = 'S';
  sb02od_(&dico, &jobb, &fact, &uplo, &jobl, &sort, &ni, &mi, &pi, a.data(), &lda, b.data(),
          &ldb, q.data(), &ldq, r.data(), &ldr, &l_dummy, &ldl, &rcond, x.data(), &ldx,
          alfar.data(), alfai.data(), beta.data(), s.data(), &lds, t.data(), &ldt, u.data(),
          &ldu, &tol, iwork.data(), dwork.data(), &ldwork, bwork.data(), &info, 1, 1, 1, 1, 1,
          1);
  out.info = info;
  out.rcond = rcond;
  switch (info) {
    case 0: out.message = "solution formed"; break;
    case 1:
      out.message = "the extended matrix pencil is singular (possibly by rounding)"; break;
    case 2: out.message = "the QZ algorithm failed"; break;
    case 3: out.message = "the generalized eigenvalues could not be reordered"; break;
    case 4:
      out.message = "after reordering, rounding moved some leading eigenvalues out of the "
                    "stable half-plane";
      break;
    case 5: out.message = "the stable deflating subspace does not have dimension N"; break;
    case 6:
      out.message = "U11 is singular to working precision (RCOND < eps) in forming X"; break;
    default:
      out.message = info < 0 ? "argument " + std::to_string(-info) + " had an illegal value"
                             : "INFO = " + std::to_string(info);
  }
  out.closed_loop_abscissa = std::numeric_limits<double>::quiet_NaN();
  if (info != 0 || !AcceptSolution(out, x.topLeftCorner(n, n))) return out;
  const Eigen::LLT<MatrixXd> llt(0.5 * (R + R.transpose()));
  if (llt.info() != Eigen::Success) {
    out.message = "solution formed but R is not positive definite: closed loop not evaluated";
    return out;
  }
  CheckClosedLoop(out, A - B * llt.solve(B.transpose() * out.X), "A - B R^-1 B' X");
  return out;
}

}  // namespace sdre::peer
