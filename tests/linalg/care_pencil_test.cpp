// The extended-pencil CARE solver (CareMethod::kPencil) and the ordered QZ decomposition under it.
//
//  - StableFirstQz: a generalized Schur form (Q' M Z = S, Q' E Z = T, orthogonal Q, Z) whose
//    leading eigenvalues are exactly the finite stable ones, counted independently with Eigen's
//    GeneralizedEigenSolver; E may be singular.
//  - kPencil agrees with the Schur method on random well-conditioned problems, and with closed forms.
//  - CAREX 2.2 with R nearly singular: the forward error against an 80-digit reference
//    (tests/data/carex_2_2_reference.csv, mpmath; see tests/data/README.md).
//  - A closed loop that is stable only to rounding (CAREX 2.8, eps = 1e-8) is not accepted.

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <sdre/linalg/care.hpp>

#include "linalg/lapack.hpp"
#include "support/test_support.hpp"

namespace sdre {
namespace {

using Eigen::MatrixXd;
using test::M;

TEST(StableFirstQz, GeneralizedSchurFormWithTheFiniteStableEigenvaluesFirst) {
  test::NormalMatrices rnd(20261212);
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Index n = 1 + trial % 13;
    const MatrixXd Mx = rnd.Next(n, n);
    MatrixXd E = rnd.Next(n, n);
    if (trial % 4 == 0) E.col(trial % n).setZero();  // an infinite eigenvalue
    SCOPED_TRACE("trial " + std::to_string(trial) + ", n = " + std::to_string(n));
    const detail::OrderedQz qz = detail::StableFirstQz(Mx, E);
    ASSERT_TRUE(qz.converged);
    const MatrixXd I = MatrixXd::Identity(n, n);
    EXPECT_LE((qz.Q.transpose() * Mx * qz.Z - qz.S).norm(), 1e-13 * Mx.norm());
    EXPECT_LE((qz.Q.transpose() * E * qz.Z - qz.T).norm(), 1e-13 * E.norm());
    EXPECT_LT((qz.Q.transpose() * qz.Q - I).norm(), 1e-13);
    EXPECT_LT((qz.Z.transpose() * qz.Z - I).norm(), 1e-13);
    for (Eigen::Index c = 0; c < n; ++c)
      for (Eigen::Index r = c + 2; r < n; ++r) EXPECT_EQ(qz.S(r, c), 0.0);

    Eigen::GeneralizedEigenSolver<MatrixXd> ges(Mx, E, false);
    int stable = 0;
    for (Eigen::Index i = 0; i < n; ++i) {
      const std::complex<double> beta = ges.betas()(i);
      if (std::abs(beta) > 1e-12 * E.norm() && (ges.alphas()(i) / beta).real() < 0.0) ++stable;
    }
    EXPECT_EQ(qz.n_selected, stable);
    for (int i = 0; i < qz.n_selected; ++i) EXPECT_LT(qz.eigenvalues[i].real(), 0.0);
    // The leading columns of Z span a deflating subspace: M Z1 and E Z1 lie in the span of Q1.
    const int k = qz.n_selected;
    if (k > 0) {
      const MatrixXd Q2 = qz.Q.rightCols(n - k);
      EXPECT_LE((Q2.transpose() * Mx * qz.Z.leftCols(k)).norm(), 1e-12 * Mx.norm());
      EXPECT_LE((Q2.transpose() * E * qz.Z.leftCols(k)).norm(), 1e-12 * E.norm());
    }
  }
}

CareOptions With(CareMethod method) {
  CareOptions o;
  o.method = method;
  return o;
}

TEST(CarePencil, ScalarAndDoubleIntegratorClosedForms) {
  // a = 1, b = 1, q = 1, r = 1: p = 1 + sqrt(2).
  const CareResult s = SolveCare(M({{1}}), M({{1}}), M({{1}}), M({{1}}), With(CareMethod::kPencil));
  ASSERT_TRUE(s.ok()) << s.message;
  EXPECT_EQ(s.method, CareMethod::kPencil);
  EXPECT_NEAR(s.P(0, 0), 1.0 + std::sqrt(2.0), 1e-14);
  // Double integrator, Q = I, R = 1: P = [sqrt(3) 1; 1 sqrt(3)].
  const CareResult d =
      SolveCare(M({{0, 1}, {0, 0}}), M({{0}, {1}}), M({{1, 0}, {0, 1}}), M({{1}}), With(CareMethod::kPencil));
  ASSERT_TRUE(d.ok()) << d.message;
  EXPECT_LT((d.P - M({{std::sqrt(3.0), 1}, {1, std::sqrt(3.0)}})).norm(), 1e-14);
}

TEST(CarePencil, AgreesWithTheSchurMethodOnRandomProblems) {
  test::NormalMatrices rnd(7);
  for (int trial = 0; trial < 60; ++trial) {
    const Eigen::Index n = 1 + trial % 8, m = 1 + trial % 3;
    const MatrixXd A = rnd.Next(n, n), B = rnd.Next(n, m), C = rnd.Next(n, n), D = rnd.Next(m, m);
    const MatrixXd Q = C.transpose() * C + 1e-2 * MatrixXd::Identity(n, n);
    const MatrixXd R = D.transpose() * D + 0.5 * MatrixXd::Identity(m, m);
    SCOPED_TRACE("trial " + std::to_string(trial));
    const CareResult schur = SolveCare(A, B, Q, R, With(CareMethod::kSchur));
    const CareResult pencil = SolveCare(A, B, Q, R, With(CareMethod::kPencil));
    ASSERT_TRUE(schur.ok()) << schur.message;
    ASSERT_TRUE(pencil.ok()) << pencil.message;
    EXPECT_EQ(pencil.method, CareMethod::kPencil);
    // Some of these problems are nearly unstabilizable (||P|| up to 4e7, rcond(U11) down to 2e-8),
    // so the two solutions agree to the conditioning: 1e-12 / rcond(U11), and the residuals are
    // comparable.
    EXPECT_LT((pencil.P - schur.P).norm(), 1e-12 / std::min(schur.rcond, pencil.rcond) * schur.P.norm());
    EXPECT_LE(pencil.residual, 10.0 * std::max(schur.residual, 1e-15));
    EXPECT_LT(pencil.closed_loop_abscissa, 0.0);
  }
}

TEST(CarePencil, StructuralFailuresKeepTheirStatus) {
  // Not stabilizable (issue 4's pair), and the Lyapunov case B = 0 with A Hurwitz.
  const CareResult ns =
      SolveCare(M({{0, 1}, {0, 0}}), M({{1}, {0}}), M({{1, 0}, {0, 1}}), M({{1}}), With(CareMethod::kPencil));
  EXPECT_EQ(ns.status, CareStatus::kNotStabilizable) << ns.message;
  const CareResult ly =
      SolveCare(M({{-1, 2}, {0, -3}}), M({{0}, {0}}), M({{1, 0}, {0, 1}}), M({{1}}), With(CareMethod::kPencil));
  ASSERT_TRUE(ly.ok()) << ly.message;
  const MatrixXd A = M({{-1, 2}, {0, -3}});
  EXPECT_LT((A.transpose() * ly.P + ly.P * A + MatrixXd::Identity(2, 2)).norm(), 1e-14);
}

// The structural cases, through the pencil (closed forms from tests/linalg/care_test.cpp).
TEST(CarePencil, StructuralCasesThroughThePencil) {
  const CareOptions o = With(CareMethod::kPencil);
  {  // stabilizable but uncontrollable: eigenvalues +1 (eigenvector B) and -1 (uncontrollable)
    const MatrixXd A = M({{-11, 30}, {-4, 11}}), B = M({{10}, {4}});
    const CareResult r = SolveCare(A, B, MatrixXd::Identity(2, 2), M({{1}}), o);
    ASSERT_TRUE(r.ok()) << r.message;
    EXPECT_LT(r.closed_loop_abscissa, 0.0);
    EXPECT_LT(r.residual, 1e-13);
  }
  {  // detectable but unobservable: P = diag(0, 1 + sqrt 2)
    const CareResult r = SolveCare(M({{-1, 0}, {0, 1}}), MatrixXd::Identity(2, 2), M({{0, 0}, {0, 1}}),
                                   MatrixXd::Identity(2, 2), o);
    ASSERT_TRUE(r.ok()) << r.message;
    EXPECT_LT((r.P - M({{0, 0}, {0, 1 + std::sqrt(2.0)}})).norm(), 1e-13);
  }
  {  // indefinite Q: P = diag(-1 + sqrt .5, 3)
    const CareResult r = SolveCare(M({{-1, 0}, {0, 1}}), MatrixXd::Identity(2, 2), M({{-0.5, 0}, {0, 3}}),
                                   MatrixXd::Identity(2, 2), o);
    ASSERT_TRUE(r.ok()) << r.message;
    EXPECT_LT((r.P - M({{-1.0 + std::sqrt(0.5), 0}, {0, 3}})).norm(), 1e-13);
  }
  // H = [0 -1; 1 0] has eigenvalues +-i.
  EXPECT_EQ(SolveCare(M({{0}}), M({{1}}), M({{-1}}), M({{1}}), o).status, CareStatus::kImaginaryAxisEigenvalues);
  EXPECT_EQ(SolveCare(M({{0, 0}, {0, -1}}), M({{1}, {1}}), M({{0, 0}, {0, 1}}), M({{1}}), o).status,
            CareStatus::kNotDetectable);
}

TEST(CareWarning, SmallStabilityMarginOnlyWhereItIsSmall) {
  // CAREX 2.5 at eps = 1e-6: Hamiltonian eigenvalues -+1e-6 -+ i, so the closed loop's are
  // -1e-6 +- i, a margin below 1e-6 ||A - BK||_F. (At eps = 0 there is no stabilizing solution:
  // tests/linalg/care_axis_test.cpp.)
  const double e = 1e-6;
  const CareResult w = SolveCare(M({{3 - e, 1}, {4, 2 - e}}), M({{1}, {1}}),
                                 M({{4 * e - 11, 2 * e - 5}, {2 * e - 5, 2 * e - 2}}), M({{1}}));
  ASSERT_TRUE(w.ok()) << w.message;
  // To kappa eps ||H||_F = 2e-9 (kappa ~ 1 / (2e-6) for the nearly double eigenvalue).
  EXPECT_NEAR(w.closed_loop_abscissa, -1e-6, 5e-9);
  EXPECT_NE(w.warning, "");
  // The double integrator: closed-loop eigenvalues (-sqrt 3 +- i) / 2.
  const CareResult d = SolveCare(M({{0, 1}, {0, 0}}), M({{0}, {1}}), MatrixXd::Identity(2, 2), M({{1}}));
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(d.warning, "");
  EXPECT_NEAR(d.closed_loop_abscissa, -std::sqrt(3.0) / 2.0, 1e-12);
}

struct Carex22Row {
  double eps, r11;
  MatrixXd X;
};

std::vector<Carex22Row> ReadCarex22Reference() {
  std::ifstream in(std::string(SDRE_TEST_DATA_DIR) + "/carex_2_2_reference.csv");
  std::vector<Carex22Row> rows;
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::istringstream ls(line);
    std::vector<double> v;
    std::string cell;
    while (std::getline(ls, cell, ',')) v.push_back(std::stod(cell));
    if (v.size() != 5) throw std::runtime_error("carex_2_2_reference.csv: bad line " + line);
    rows.push_back({v[0], v[1], M({{v[2], v[3]}, {v[3], v[4]}})});
  }
  return rows;
}

// CAREX 2.2: A = diag(-0.1, -0.02), B = [0.1 0; 0.001 0.01], Q = C'C with C = [10 100],
// R = [1 + eps, 1; 1, 1], singular as eps -> 0. G = B R^-1 B' has a relative error up to
// u / rcond(R) ~ 1e-2 at eps = 1e-14; the pencil never forms it.
TEST(CarePencil, Carex22ForwardErrorAgainstAnEightyDigitReference) {
  const std::vector<Carex22Row> rows = ReadCarex22Reference();
  ASSERT_EQ(rows.size(), 8u);
  const MatrixXd A = M({{-0.1, 0}, {0, -0.02}}), B = M({{0.1, 0}, {0.001, 0.01}});
  const MatrixXd C = M({{10, 100}}), Q = C.transpose() * C;
  for (const Carex22Row& row : rows) {
    SCOPED_TRACE("eps = " + std::to_string(row.eps));
    const MatrixXd R = M({{row.r11, 1}, {1, 1}});
    const CareResult r = SolveCare(A, B, Q, R);
    ASSERT_TRUE(r.ok()) << r.message;
    if (row.eps <= 1e-8) EXPECT_EQ(r.method, CareMethod::kPencil);
    const double error = (r.P - row.X).norm() / row.X.norm();
    // Measured: 0, the reference rounded to double, at every eps: Newton refinement on a residual
    // evaluated in twice the precision is iterative refinement with an accurate residual. SLICOT
    // on the same data: SB02MD 3.0e-10 (eps = 1e-8) to 1.0e-2 (1e-14), SB02OD 1.4e-9 to 3.4e-7.
    EXPECT_LT(error, 1e-12) << "relative error " << error;
    // The reported residual is small; that it is accurate is CareResidual.AccurateForNearlySingularR's
    // check against binary128.
    EXPECT_LT(r.residual, 1e-9);
  }
}

// CareResidual never forms G. Checked against the same formula evaluated in binary128 (GCC's
// __float128), with R^-1 = [1 -1; -1 r11] / (r11 - 1) exact for the 2 x 2 R of CAREX 2.2, on
// our solutions and on the rounded reference solutions.
TEST(CareResidual, AccurateForNearlySingularR) {
#if defined(__SIZEOF_FLOAT128__)
  using Quad = __float128;
  const MatrixXd A = M({{-0.1, 0}, {0, -0.02}}), B = M({{0.1, 0}, {0.001, 0.01}});
  const MatrixXd C = M({{10, 100}}), Q = C.transpose() * C;
  auto quad_residual = [&](const MatrixXd& R, const MatrixXd& P) {
    Quad Ri[2][2];
    const Quad det = Quad(R(0, 0)) - Quad(1);  // R = [r11 1; 1 1]: det = r11 - 1, exact
    Ri[0][0] = Quad(1) / det;
    Ri[0][1] = Ri[1][0] = Quad(-1) / det;
    Ri[1][1] = Quad(R(0, 0)) / det;
    Quad G[2][2], PGP[2][2], res[2][2];
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < 2; ++j) {
        G[i][j] = 0;
        for (int a = 0; a < 2; ++a)
          for (int b = 0; b < 2; ++b) G[i][j] += Quad(B(i, a)) * Ri[a][b] * Quad(B(j, b));
      }
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < 2; ++j) {
        PGP[i][j] = 0;
        for (int k = 0; k < 2; ++k)
          for (int l = 0; l < 2; ++l) PGP[i][j] += Quad(P(i, k)) * G[k][l] * Quad(P(l, j));
      }
    double n_res = 0, n_atp = 0, n_pgp = 0;
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < 2; ++j) {
        Quad atp = 0, pa = 0;
        for (int k = 0; k < 2; ++k) {
          atp += Quad(A(k, i)) * Quad(P(k, j));
          pa += Quad(P(i, k)) * Quad(A(k, j));
        }
        res[i][j] = atp + pa - PGP[i][j] + Quad(Q(i, j));
        n_res += static_cast<double>(res[i][j] * res[i][j]);
        n_atp += static_cast<double>(atp * atp);
        n_pgp += static_cast<double>(PGP[i][j] * PGP[i][j]);
      }
    return std::sqrt(n_res) / (2.0 * std::sqrt(n_atp) + std::sqrt(n_pgp) + Q.norm());
  };
  for (const Carex22Row& row : ReadCarex22Reference()) {
    SCOPED_TRACE("eps = " + std::to_string(row.eps));
    const MatrixXd R = M({{row.r11, 1}, {1, 1}});
    const CareResult r = SolveCare(A, B, Q, R);
    ASSERT_TRUE(r.ok()) << r.message;
    for (const MatrixXd& P : {r.P, row.X}) {
      const double quad = quad_residual(R, P), ours = CareResidual(A, B, Q, R, P);
      EXPECT_NEAR(ours, quad, 0.05 * quad + 1e-16) << "CareResidual " << ours << ", binary128 " << quad;
    }
  }
#else
  GTEST_SKIP() << "no __float128 on this compiler";
#endif
}

// CAREX 2.8: A = diag([-eps 1; -1 -eps], [eps 1; -1 eps]), B = ones, Q = ones, R = 1. The closed
// loop keeps a pair near +-i with real part about -eps^2 / 2.
MatrixXd Carex28A(double eps) {
  return M({{-eps, 1, 0, 0}, {-1, -eps, 0, 0}, {0, 0, eps, 1}, {0, 0, -1, eps}});
}

TEST(CarePencil, ClosedLoopStableOnlyToRoundingIsNotAccepted) {
  const MatrixXd B = MatrixXd::Ones(4, 1), Q = MatrixXd::Ones(4, 4), R = M({{1}});
  const CareResult ok = SolveCare(Carex28A(1e-6), B, Q, R);
  ASSERT_TRUE(ok.ok()) << ok.message;
  EXPECT_NEAR(ok.closed_loop_abscissa, -0.5e-12, 0.1e-12);
  for (CareMethod method : {CareMethod::kAuto, CareMethod::kSchur, CareMethod::kPencil}) {
    const CareResult r = SolveCare(Carex28A(1e-8), B, Q, R, With(method));
    EXPECT_FALSE(r.ok()) << ToString(method) << ": " << r.message;
  }
}

}  // namespace
}  // namespace sdre
