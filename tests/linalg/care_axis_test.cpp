// The rule that separates "stabilizing" from "on the imaginary axis within rounding"
// (CareOptions::axis_rounding_factor) and the scale-aware structure diagnosis, on problems from
// other projects' test suites whose answer is known in closed form.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <complex>
#include <random>
#include <string>
#include <vector>

#include <sdre/linalg/care.hpp>

#include "linalg/axis_check.hpp"

namespace sdre {
namespace {

using Eigen::MatrixXd;

MatrixXd Rows(std::initializer_list<std::initializer_list<double>> rows) {
  MatrixXd m(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(rows.begin()->size()));
  Eigen::Index i = 0;
  for (const auto& row : rows) {
    Eigen::Index j = 0;
    for (double v : row) m(i, j++) = v;
    ++i;
  }
  return m;
}

struct Problem {
  MatrixXd A, B, Q, R;
};

// CAREX 2.5 (Laub 1992; in SciPy's test_solvers.py as CAREX #11 at eps = 0): the Hamiltonian's
// eigenvalues are -+eps -+ i, double on the imaginary axis at eps = 0, where the only real
// solution leaves the closed loop at +-i.
Problem Carex25(double eps) {
  return {Rows({{3 - eps, 1}, {4, 2 - eps}}), Rows({{1}, {1}}),
          Rows({{4 * eps - 11, 2 * eps - 5}, {2 * eps - 5, 2 * eps - 2}}), Rows({{1}})};
}

// Drake's TestUndetectable (math/test/continuous_algebraic_riccati_equation_test.cc): 12 states,
// 4 inputs; column 3 of A and of Q is zero, so the mode 0 with eigenvector e_3 is unobservable
// on the imaginary axis (and e_3, e_9 form a Jordan chain of A at 0).
Problem DrakeUndetectable() {
  Problem p;
  p.A = MatrixXd::Zero(12, 12);
  p.A.topRightCorner(6, 6) = MatrixXd::Identity(6, 6);
  p.A(6, 0) = -12;
  p.A(6, 4) = 9;
  p.A(7, 5) = -9;
  p.B = MatrixXd::Zero(12, 4);
  p.B.bottomRows(4) << 1, 1, 1, 1, 7, -7, 7, -7, -59, 0, 59, 0, 0, 99, 0, -99;
  p.Q = MatrixXd::Zero(12, 12);
  p.Q(0, 0) = p.Q(1, 1) = p.Q(2, 2) = 10;
  p.R = MatrixXd::Identity(4, 4);
  return p;
}

// Every way to ask: each method of SolveCare, SolveCareNewton from a stabilizing start, and the
// reusable CareSolver.
std::vector<std::pair<std::string, CareResult>> EveryMethod(const Problem& p) {
  std::vector<std::pair<std::string, CareResult>> out;
  for (CareMethod m : {CareMethod::kAuto, CareMethod::kSchur, CareMethod::kClosedForm, CareMethod::kPencil}) {
    CareOptions o;
    o.method = m;
    out.emplace_back(ToString(m), SolveCare(p.A, p.B, p.Q, p.R, o));
  }
  // A start P0 whose gain stabilizes: the stabilizing solution of the same system with Q = I.
  const CareResult start = SolveCare(p.A, p.B, MatrixXd::Identity(p.A.rows(), p.A.rows()), p.R);
  EXPECT_TRUE(start.ok()) << start.message;
  CareOptions newton;
  newton.method = CareMethod::kNewton;
  out.emplace_back("newton", SolveCareNewton(p.A, p.B, p.Q, p.R, start.P, newton));
  CareSolver solver(p.A.rows(), p.B.cols());
  out.emplace_back("CareSolver", solver.Solve(p.A, p.B, p.Q, p.R));
  return out;
}

TEST(CareAxis, Carex25AtEpsZeroHasNoStabilizingSolutionWithAnyMethod) {
  for (const auto& [name, r] : EveryMethod(Carex25(0.0))) {
    SCOPED_TRACE(name);
    EXPECT_EQ(r.status, CareStatus::kImaginaryAxisEigenvalues) << r.message;
    EXPECT_NE(r.message.find("rounding radius of the imaginary axis"), std::string::npos) << r.message;
  }
}

TEST(CareAxis, DrakeUndetectableProblemIsNotDetectableWithAnyMethod) {
  for (const auto& [name, r] : EveryMethod(DrakeUndetectable())) {
    SCOPED_TRACE(name);
    EXPECT_EQ(r.status, CareStatus::kNotDetectable) << r.message;
    EXPECT_NE(r.message.find("not detectable: the mode"), std::string::npos) << r.message;
  }
}

// Exactly on the boundary's other side: eps small but the eigenvalue pair still well apart from
// its mirror image relative to rounding (eps = 1e-6: |Re mu| / radius = 2e2) solves with the
// small-margin warning, and P agrees with the closed form of CAREX 2.5's solution ...
TEST(CareAxis, Carex25JustOffTheAxisStillSolvesWithAnyMethod) {
  const double eps = 1e-6;
  const Problem p = Carex25(eps);
  for (const auto& [name, r] : EveryMethod(p)) {
    SCOPED_TRACE(name);
    ASSERT_TRUE(r.ok()) << r.message;
    EXPECT_NE(r.warning, "");
    // The closed loop's eigenvalues are -eps +- i (the stable half of the Hamiltonian's).
    const Eigen::VectorXcd ev = Eigen::EigenSolver<MatrixXd>(p.A - p.B * r.K, false).eigenvalues();
    for (Eigen::Index i = 0; i < ev.size(); ++i) {
      // kappa eps ||H||_F with kappa ~ 1 / (2 eps) for the nearly double eigenvalue: 2e-9.
      EXPECT_NEAR(ev(i).real(), -eps, 5e-9);
      EXPECT_NEAR(std::abs(ev(i).imag()), 1.0, 1e-9);
    }
    EXPECT_LT(CareResidual(p.A, p.B, p.Q, p.R, r.P), 1e-13);
  }
}

// ... while a closed loop stable by only a few rounding units of its own size, but with a
// well-conditioned eigenvalue (CAREX 2.8, Arnold & Laub Ex. 2, at eps = 1e-7: closed-loop
// eigenvalues -eps^2/2 +- i = -5e-15 +- i, |Re mu| / radius = 3.8), is still accepted.
TEST(CareAxis, WellConditionedEigenvalueFewRoundingUnitsFromTheAxisIsAccepted) {
  const double eps = 1e-7;
  // BB01AD's example 2.8: A = [-eps 1 0 0; -1 -eps 0 0; 0 0 eps 1; 0 0 -1 eps], B = ones,
  // Q = ones, R = 1.
  const MatrixXd A = Rows({{-eps, 1, 0, 0}, {-1, -eps, 0, 0}, {0, 0, eps, 1}, {0, 0, -1, eps}});
  const MatrixXd B = MatrixXd::Ones(4, 1), Q = MatrixXd::Ones(4, 4), R = Rows({{1}});
  const CareResult r = SolveCare(A, B, Q, R);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_LT(r.closed_loop_abscissa, 0.0);
  EXPECT_GT(r.closed_loop_abscissa, -1e-13);
}

// The diagnosis is scale-aware: a stiff stable mode (-10 beside -1e12) is not "Re >= 0" because
// it is small against ||A||; here the failure is the Hamiltonian's eigenvalues +-i from the
// controllable mode with q = -1, and the message must say that, not "not stabilizable".
TEST(CareAxis, DiagnosisDoesNotCallAStiffStableModeUnstable) {
  const MatrixXd A = Rows({{-1e12, 0, 0}, {0, -10, 0}, {0, 0, 0}});
  const MatrixXd B = Rows({{0}, {0}, {1}});
  const MatrixXd Q = Rows({{1, 0, 0}, {0, 1, 0}, {0, 0, -1}});
  for (CareMethod m : {CareMethod::kAuto, CareMethod::kSchur, CareMethod::kPencil}) {
    CareOptions o;
    o.method = m;
    const CareResult r = SolveCare(A, B, Q, Rows({{1}}), o);
    SCOPED_TRACE(ToString(m));
    EXPECT_FALSE(r.ok());
    EXPECT_NE(r.status, CareStatus::kNotStabilizable) << r.message;
    EXPECT_EQ(r.message.find("not stabilizable"), std::string::npos) << r.message;
  }
  // A genuinely uncontrollable unstable mode is still named, whatever the scale.
  const CareResult u = SolveCare(Rows({{-1e12, 0}, {0, 1e-3}}), Rows({{1}, {0}}), MatrixXd::Identity(2, 2), Rows({{1}}));
  EXPECT_EQ(u.status, CareStatus::kNotStabilizable) << u.message;
}

// Smith's bound is an upper bound: on random non-normal matrices the computed condition numbers
// (from the eigenvectors) never exceed it.
TEST(CareAxis, SmithBoundBoundsEigenvalueConditionNumbers) {
  std::mt19937 gen(7);
  std::normal_distribution<double> normal;
  for (int trial = 0; trial < 200; ++trial) {
    const int N = 2 + trial % 7;
    MatrixXd M(N, N);
    for (int i = 0; i < N; ++i)
      for (int j = 0; j < N; ++j) M(i, j) = normal(gen) * (j > i ? 1.0 + trial % 5 : 1.0);
    Eigen::EigenSolver<MatrixXd> es(M, true);
    ASSERT_EQ(es.info(), Eigen::Success);
    const Eigen::MatrixXcd V = es.eigenvectors();
    const Eigen::MatrixXcd W = V.inverse();
    std::vector<std::complex<double>> spectrum(es.eigenvalues().data(), es.eigenvalues().data() + N);
    double sum = 0.0;
    for (const auto& l : spectrum) sum += std::norm(l);
    const double departure = std::sqrt(std::max(0.0, M.squaredNorm() - sum));
    for (int i = 0; i < N; ++i) {
      const double kappa = V.col(i).norm() * W.row(i).norm();
      EXPECT_LE(std::log(kappa), detail::LogConditionBound(spectrum.data(), N, i, departure) + 1e-6)
          << "trial " << trial << " eigenvalue " << i;
    }
  }
}

// The balancing is exact (a similarity by powers of two) and never raises the Frobenius norm.
TEST(CareAxis, FrobeniusBalancingKeepsTheSpectrumAndLowersTheNorm) {
  const MatrixXd M = Rows({{1, 1e6, 0}, {1e-6, 2, 1e3}, {0, 1e-3, 3}});
  const MatrixXd Mb = detail::BalanceFrobenius(M);
  EXPECT_LT(Mb.norm(), 1e-3 * M.norm());
  EXPECT_DOUBLE_EQ(Mb.trace(), M.trace());
  EXPECT_NEAR(Mb.determinant(), M.determinant(), 1e-9 * std::abs(M.determinant()));
}

}  // namespace
}  // namespace sdre
