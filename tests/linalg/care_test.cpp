// CARE tests against closed-form solutions and structural properties. Every expected P below is
// derived by hand in the comment next to it, never taken from the solver's own output.
#include <sdre/linalg/care.hpp>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "linalg/care_small.hpp"
#include "support/test_support.hpp"

#include <Eigen/Eigenvalues>
#include <unsupported/Eigen/KroneckerProduct>
#include <cmath>
#include <random>

namespace sdre {
namespace {

using Eigen::MatrixXd;
using testing::HasSubstr;

using test::M;

double MaxRealEig(const MatrixXd& A) {
  return Eigen::EigenSolver<MatrixXd>(A, false).eigenvalues().real().maxCoeff();
}

// The relative residual ||A'P + PA - PGP + Q||_F / (2 ||A'P||_F + ||PGP||_F + ||Q||_F) of
// CareResult::residual, evaluated here without the library: in long double (64-bit significand,
// 2^11 times double's precision on x86-64), with G = B R^-1 B' as (B'P)' R^-1 (B'P) through a
// long double Cholesky factor of R. Its own rounding is then far below the double-precision
// evaluation it is compared with.
double IndependentResidual(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q, const MatrixXd& R,
                           const MatrixXd& P) {
  using MatrixL = Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic>;
  const MatrixL a = A.cast<long double>(), b = B.cast<long double>(), q = Q.cast<long double>();
  const MatrixL r = R.cast<long double>(), p = P.cast<long double>();
  const MatrixL btp = b.transpose() * p;
  const MatrixL atp = a.transpose() * p;
  const MatrixL pgp = btp.transpose() * r.llt().solve(btp);
  const MatrixL res = atp + atp.transpose() - pgp + q;
  const long double scale = 2 * atp.norm() + pgp.norm() + q.norm();
  return static_cast<double>(scale > 0 ? res.norm() / scale : res.norm());
}

// Properties every solved CARE must have.
// The residual bound is 1e-12 for the small closed-form problems; random problems pass a looser
// bound because some of them have ||P|| ~ 1e3..1e4, where the Schur method's residual grows
// with the conditioning (the relative residual is a backward-error measure, not a forward error).
void ExpectStabilizingSolution(const CareResult& r, const MatrixXd& A, const MatrixXd& B,
                               const MatrixXd& Q, const MatrixXd& R, double max_residual = 1e-12) {
  ASSERT_EQ(r.status, CareStatus::kSolved) << r.message;
  EXPECT_LT((r.P - r.P.transpose()).norm(), 1e-14 * std::max(1.0, r.P.norm()));
  EXPECT_LT(r.residual, max_residual);
  // The reported residual is an independent recomputation's, up to the rounding error of
  // evaluating a residual in double: eps times the residual's terms formed with absolute values
  // (these exceed the terms themselves when the products cancel, as for large ||P||).
  const double recomputed = IndependentResidual(A, B, Q, R, r.P);
  const MatrixXd G = B * R.llt().solve(B.transpose());
  const MatrixXd aP = A.cwiseAbs().transpose() * r.P.cwiseAbs();
  const double terms = 2.0 * (A.transpose() * r.P).norm() + (r.P * G * r.P).norm() + Q.norm();
  const double floor = 1e-15 * static_cast<double>(A.rows()) *
                       (2.0 * aP.norm() + (r.P.cwiseAbs() * G.cwiseAbs() * r.P.cwiseAbs()).norm() + Q.norm()) /
                       std::max(terms, 1e-300);
  EXPECT_NEAR(r.residual, recomputed, std::max(10.0 * floor, 1e-2 * recomputed));
  EXPECT_LT((r.K - R.llt().solve(B.transpose() * r.P)).norm(), 1e-12 * std::max(1.0, r.K.norm()));
  const double abscissa = MaxRealEig(A - B * r.K);
  EXPECT_LT(abscissa, 0.0);
  EXPECT_NEAR(r.closed_loop_abscissa, abscissa, 1e-10 * std::max(1.0, std::abs(abscissa)));
}

// Scalar: 2 a p - p^2 b^2 / r + q = 0, stabilizing root p = r (a + sqrt(a^2 + b^2 q / r)) / b^2.
TEST(Care, ScalarClosedForm) {
  for (double a : {-3.0, -0.1, 0.0, 0.5, 4.0})
    for (double b : {0.2, 1.0, 3.0})
      for (double q : {0.01, 1.0, 10.0})
        for (double r : {0.1, 1.0, 5.0}) {
          const MatrixXd A = M({{a}}), B = M({{b}}), Q = M({{q}}), R = M({{r}});
          const CareResult res = SolveCare(A, B, Q, R);
          ExpectStabilizingSolution(res, A, B, Q, R);
          const double p = r * (a + std::sqrt(a * a + b * b * q / r)) / (b * b);
          EXPECT_NEAR(res.P(0, 0), p, 1e-13 * std::max(1.0, p)) << a << " " << b << " " << q << " " << r;
        }
}

// Double integrator, Q = I, R = 1: P = [[sqrt 3, 1], [1, sqrt 3]], K = [1, sqrt 3]
// (from p12^2 = 1, 2 p12 = p22^2 - 1... i.e. p12 = 1, p22 = sqrt 3, p11 = p12 p22).
TEST(Care, DoubleIntegrator) {
  const MatrixXd A = M({{0, 1}, {0, 0}}), B = M({{0}, {1}}), Q = MatrixXd::Identity(2, 2), R = M({{1}});
  const CareResult res = SolveCare(A, B, Q, R);
  ExpectStabilizingSolution(res, A, B, Q, R);
  const double s3 = std::sqrt(3.0);
  EXPECT_LT((res.P - M({{s3, 1}, {1, s3}})).norm(), 1e-13);
  EXPECT_LT((res.K - M({{1, s3}})).norm(), 1e-13);
}

// Decoupled diagonal problem rotated by an orthogonal V: P = V diag(p_i) V' with the scalar
// formula for each p_i. Covers several inputs and a coupled (non-diagonal) solution.
TEST(Care, RotatedDiagonalClosedForm) {
  const Eigen::Vector3d a(-1.0, 0.5, 2.0), q(1.0, 2.0, 0.5), r(1.0, 0.5, 3.0);
  Eigen::Vector3d p;
  for (int i = 0; i < 3; ++i) p(i) = r(i) * (a(i) + std::sqrt(a(i) * a(i) + q(i) / r(i)));
  const MatrixXd V = Eigen::HouseholderQR<MatrixXd>(M({{1, 2, 0}, {-1, 1, 3}, {2, 0, 1}})).householderQ();
  const MatrixXd A = V * a.asDiagonal() * V.transpose();
  const MatrixXd B = V;  // B = V I
  const MatrixXd Q = V * q.asDiagonal() * V.transpose();
  const MatrixXd R = r.asDiagonal();
  const CareResult res = SolveCare(A, B, Q, R);
  ExpectStabilizingSolution(res, A, B, Q, R);
  EXPECT_LT((res.P - V * p.asDiagonal() * V.transpose()).norm(), 1e-12);
}

// Indefinite Q that still has a stabilizing solution. Scalar a = -1, b = r = 1, q = -1/2:
// p^2 + 2p + 1/2 = 0, stabilizing (a - p < 0) root p = -1 + sqrt(1/2) < 0.
TEST(Care, IndefiniteQWithStabilizingSolution) {
  {
    const MatrixXd A = M({{-1}}), B = M({{1}}), Q = M({{-0.5}}), R = M({{1}});
    const CareResult res = SolveCare(A, B, Q, R);
    ExpectStabilizingSolution(res, A, B, Q, R);
    EXPECT_NEAR(res.P(0, 0), -1.0 + std::sqrt(0.5), 1e-14);
  }
  {  // 2 x 2: diag(a) = (-1, 1), Q = diag(-1/2, 3) indefinite, B = I: p = (-1 + sqrt .5, 1 + 2)
    const MatrixXd A = M({{-1, 0}, {0, 1}}), B = MatrixXd::Identity(2, 2), Q = M({{-0.5, 0}, {0, 3}}),
                   R = MatrixXd::Identity(2, 2);
    const CareResult res = SolveCare(A, B, Q, R);
    ExpectStabilizingSolution(res, A, B, Q, R);
    EXPECT_LT((res.P - M({{-1.0 + std::sqrt(0.5), 0}, {0, 3}})).norm(), 1e-13);
  }
}

// Stabilizable but not controllable: A = [-11 30; -4 11] has eigenvalues +1 (eigenvector B)
// and -1 (uncontrollable but stable). A stabilizing solution exists.
TEST(Care, StabilizableButUncontrollable) {
  const MatrixXd A = M({{-11, 30}, {-4, 11}}), B = M({{10}, {4}}), Q = MatrixXd::Identity(2, 2),
                 R = M({{1}});
  const CareResult res = SolveCare(A, B, Q, R);
  ExpectStabilizingSolution(res, A, B, Q, R);
}

// Detectable but unobservable: mode -1 is unobservable (Q = diag(0, 1)) but stable.
// B = I decouples: p1 solves -2 p1 - p1^2 = 0 -> p1 = 0 (stabilizing), p2 = 1 + sqrt 2.
TEST(Care, DetectableButUnobservable) {
  const MatrixXd A = M({{-1, 0}, {0, 1}}), B = MatrixXd::Identity(2, 2), Q = M({{0, 0}, {0, 1}}),
                 R = MatrixXd::Identity(2, 2);
  const CareResult res = SolveCare(A, B, Q, R);
  ExpectStabilizingSolution(res, A, B, Q, R);
  EXPECT_LT((res.P - M({{0, 0}, {0, 1 + std::sqrt(2.0)}})).norm(), 1e-13);
}

// B = 0 with A Hurwitz: the Lyapunov equation A'P + PA + Q = 0. A = -2 I: P = Q / 4.
TEST(Care, LyapunovCaseBZero) {
  const MatrixXd A = -2.0 * MatrixXd::Identity(2, 2), B = MatrixXd::Zero(2, 1),
                 Q = M({{2, 1}, {1, 3}}), R = M({{1}});
  const CareResult res = SolveCare(A, B, Q, R);
  ExpectStabilizingSolution(res, A, B, Q, R);
  EXPECT_LT((res.P - Q / 4.0).norm(), 1e-14);
}

TEST(Care, NotStabilizableUncontrollableModeOnAxis) {
  const MatrixXd A = M({{0, 1}, {0, 0}}), B = M({{1}, {0}}), Q = MatrixXd::Identity(2, 2), R = M({{1}});
  const CareResult res = SolveCare(A, B, Q, R);
  EXPECT_EQ(res.status, CareStatus::kNotStabilizable) << res.message;
  EXPECT_THAT(res.message, HasSubstr("not stabilizable"));
}

TEST(Care, NotStabilizableUnstableUncontrollableMode) {
  const MatrixXd A = M({{1, 0}, {0, -1}}), B = M({{0}, {1}}), Q = MatrixXd::Identity(2, 2), R = M({{1}});
  const CareResult res = SolveCare(A, B, Q, R);
  EXPECT_EQ(res.status, CareStatus::kNotStabilizable) << res.message;
  EXPECT_FALSE(res.ok());
}

// a = 0, b = r = 1, q = -1: -p^2 - 1 = 0 has no real root; H = [0 -1; 1 0] has eigenvalues +-i.
TEST(Care, ImaginaryAxisEigenvalues) {
  const CareResult res = SolveCare(M({{0}}), M({{1}}), M({{-1}}), M({{1}}));
  EXPECT_EQ(res.status, CareStatus::kImaginaryAxisEigenvalues) << res.message;
}

// Unobservable mode on the imaginary axis: A = diag(0, -1), Q = diag(0, 1), B = [0; 1]: the mode 0
// is uncontrollable too, so it is reported as not stabilizable; with B = [1; 1] it is controllable
// and the unobservable mode 0 on the axis makes the solution non-stabilizing (P only PSD).
TEST(Care, NotDetectableOnAxis) {
  const MatrixXd A = M({{0, 0}, {0, -1}}), Q = M({{0, 0}, {0, 1}}), R = M({{1}});
  const CareResult res = SolveCare(A, M({{1}, {1}}), Q, R);
  EXPECT_EQ(res.status, CareStatus::kNotDetectable) << res.message;
}

// Random, reasonably conditioned problems (at least one input per three states, so that the
// pair is far from uncontrollable; ill-conditioned problems are the CAREX collection's job).
TEST(Care, RandomProblemsHaveStabilizingSolutions) {
  test::NormalMatrices rnd(42);
  for (int trial = 0; trial < 200; ++trial) {
    const int n = 1 + trial % 8, m = (n + 2) / 3 + trial % 2;
    const MatrixXd A = rnd.Next(n, n), B = rnd.Next(n, m), C = rnd.Next(n, n), D = rnd.Next(m, m);
    const MatrixXd Q = C * C.transpose() + 1e-3 * MatrixXd::Identity(n, n);
    const MatrixXd R = D * D.transpose() + 0.1 * MatrixXd::Identity(m, m);
    const CareResult res = SolveCare(A, B, Q, R);
    ExpectStabilizingSolution(res, A, B, Q, R, 1e-10);
    // P is positive definite for Q > 0.
    EXPECT_GT(Eigen::SelfAdjointEigenSolver<MatrixXd>(res.P).eigenvalues().minCoeff(), 0.0);
  }
}

TEST(Care, PaperSystemAtOrigin) {
  // A(0) = [[1, 1], [1, -1]], B = [1; 1], Q = I, R = 1.
  const MatrixXd A = M({{1, 1}, {1, -1}}), B = M({{1}, {1}}), Q = MatrixXd::Identity(2, 2), R = M({{1}});
  ExpectStabilizingSolution(SolveCare(A, B, Q, R), A, B, Q, R);
}

TEST(Care, BadArgumentsThrowWithNames) {
  const MatrixXd A = MatrixXd::Identity(2, 2), B = M({{1}, {1}}), Q = MatrixXd::Identity(2, 2), R = M({{1}});
  EXPECT_THAT([&] { SolveCare(M({{1, 2}}), B, Q, R); },
              testing::ThrowsMessage<std::invalid_argument>(HasSubstr("A must be square")));
  EXPECT_THAT([&] { SolveCare(A, M({{1}}), Q, R); },
              testing::ThrowsMessage<std::invalid_argument>(HasSubstr("B must be 2 x m")));
  EXPECT_THAT([&] { SolveCare(A, B, MatrixXd::Identity(3, 3), R); },
              testing::ThrowsMessage<std::invalid_argument>(HasSubstr("Q must be 2 x 2")));
  EXPECT_THAT([&] { SolveCare(A, B, Q, M({{-1}})); },
              testing::ThrowsMessage<std::invalid_argument>(HasSubstr("R must be positive definite")));
  EXPECT_THAT([&] { SolveCare(A, B, M({{1, 2}, {0, 1}}), R); },
              testing::ThrowsMessage<std::invalid_argument>(HasSubstr("Q must be symmetric")));
  EXPECT_THAT([&] { SolveCare(M({{NAN, 0}, {0, 1}}), B, Q, R); },
              testing::ThrowsMessage<std::invalid_argument>(HasSubstr("A must be finite")));
  EXPECT_THAT([&] { SolveCare(A, B, Q, M({{INFINITY}})); },
              testing::ThrowsMessage<std::invalid_argument>(HasSubstr("R must be finite")));
  CareOptions bad;
  bad.residual_tolerance = -1;
  EXPECT_THAT([&] { SolveCare(A, B, Q, R, bad); },
              testing::ThrowsMessage<std::invalid_argument>(HasSubstr("residual_tolerance")));
}


// The fast paths against the general solver on many random problems (a property test): same P,
// and the method field says which path produced it.
TEST(CareFastPath, ClosedFormsAgreeWithSchur) {
  test::NormalMatrices rnd(7);
  CareOptions schur;
  schur.method = CareMethod::kSchur;
  int closed_form_used = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const int n = 1 + trial % 2, m = n == 1 ? 1 + trial % 3 : 1;
    const MatrixXd A = rnd.Next(n, n), B = rnd.Next(n, m), C = rnd.Next(n, n), D = rnd.Next(m, m);
    const MatrixXd Q = C * C.transpose() + 1e-2 * MatrixXd::Identity(n, n);
    const MatrixXd R = D * D.transpose() + 0.1 * MatrixXd::Identity(m, m);
    const CareResult fast = SolveCare(A, B, Q, R);
    const CareResult ref = SolveCare(A, B, Q, R, schur);
    ASSERT_EQ(ref.method, CareMethod::kSchur);
    if (!ref.ok()) continue;
    ExpectStabilizingSolution(fast, A, B, Q, R, 1e-10);
    closed_form_used += fast.method == CareMethod::kClosedForm;
    EXPECT_LT((fast.P - ref.P).norm(), 1e-10 * ref.P.norm()) << "trial " << trial;
  }
  // The closed forms must carry nearly all of these well-posed problems, or they are not a fast path.
  EXPECT_GT(closed_form_used, 1900);
}

TEST(CareFastPath, PaperProblemUsesTheClosedForm) {
  // A(x) at x = [3, 1]: [[1 - 9, 1], [1 + 3, -1]].
  const MatrixXd A = M({{-8, 1}, {4, -1}}), B = M({{1}, {1}}), Q = MatrixXd::Identity(2, 2), R = M({{1}});
  const CareResult fast = SolveCare(A, B, Q, R);
  EXPECT_EQ(fast.method, CareMethod::kClosedForm);
  CareOptions schur;
  schur.method = CareMethod::kSchur;
  EXPECT_LT((fast.P - SolveCare(A, B, Q, R, schur).P).norm(), 1e-13);
}

// Where the closed form's preconditions fail (an uncontrollable but stable mode makes the
// Hamiltonian's basis degenerate for the closed form; no solution at all), SolveCare still gives
// the right status through the general solver.
TEST(CareFastPath, FallsBackWhenPreconditionsFail) {
  const MatrixXd Q = MatrixXd::Identity(2, 2), R = M({{1}});
  const CareResult a = SolveCare(M({{0, 1}, {0, 0}}), M({{1}, {0}}), Q, R);
  EXPECT_EQ(a.status, CareStatus::kNotStabilizable);
  const CareResult b = SolveCare(M({{-11, 30}, {-4, 11}}), M({{10}, {4}}), Q, R);
  ExpectStabilizingSolution(b, M({{-11, 30}, {-4, 11}}), M({{10}, {4}}), Q, R);
  const CareResult c = SolveCare(M({{0}}), M({{1}}), M({{-1}}), M({{1}}));
  EXPECT_EQ(c.status, CareStatus::kImaginaryAxisEigenvalues);
}

TEST(CareNewton, WarmStartConvergesToTheSchurSolution) {
  test::NormalMatrices rnd(11);
  CareOptions schur;
  schur.method = CareMethod::kSchur;
  int newton_used = 0;
  for (int trial = 0; trial < 50; ++trial) {
    const int n = 2 + trial % 5, m = 1 + trial % 2;
    const MatrixXd A = rnd.Next(n, n), B = rnd.Next(n, m), E = rnd.Next(n, n);
    const MatrixXd Q = MatrixXd::Identity(n, n), R = MatrixXd::Identity(m, m);
    const CareResult ref = SolveCare(A, B, Q, R, schur);
    ASSERT_TRUE(ref.ok());
    // A nearby warm start, as the previous state's P along a trajectory.
    const MatrixXd P0 = ref.P + 1e-3 * ref.P.norm() * (E + E.transpose()) / (E + E.transpose()).norm();
    const CareResult nk = SolveCareNewton(A, B, Q, R, P0);
    ExpectStabilizingSolution(nk, A, B, Q, R, 1e-10);
    EXPECT_LT((nk.P - ref.P).norm(), 1e-9 * ref.P.norm());
    newton_used += nk.method == CareMethod::kNewton;
  }
  EXPECT_GE(newton_used, 45);
}

TEST(CareNewton, NonStabilizingWarmStartFallsBack) {
  // A unstable, P0 = 0: A - G P0 = A is not Hurwitz, so Newton cannot start.
  const MatrixXd A = M({{1, 1}, {0, 2}}), B = M({{0}, {1}}), Q = MatrixXd::Identity(2, 2), R = M({{1}});
  const CareResult r = SolveCareNewton(A, B, Q, R, MatrixXd::Zero(2, 2));
  EXPECT_NE(r.method, CareMethod::kNewton);
  ExpectStabilizingSolution(r, A, B, Q, R);
  EXPECT_THAT([&] { SolveCareNewton(A, B, Q, R, MatrixXd::Zero(3, 3)); },
              testing::ThrowsMessage<std::invalid_argument>(HasSubstr("P0 must be 2 x 2")));
}


}  // namespace
}  // namespace sdre

namespace sdre {
namespace {

// The lean n = 2, m = 1 kernel (Ackermann's gain from the optimal closed-loop polynomial,
// refined by Kleinman steps) against the Schur method on random problems: when it answers, its P
// meets its own residual target (refine_above), agrees with the Schur solution as the other fast
// paths must (CareFastPath above), and K = b'P / r gives a Hurwitz closed loop.
TEST(CareLeanPath, AgreesWithTheSchurMethodOnRandomProblems) {
  test::NormalMatrices draw(2024);
  CareOptions schur;
  schur.method = CareMethod::kSchur;
  const CareOptions defaults;
  int answered = 0, solvable = 0;
  for (int k = 0; k < 500; ++k) {
    const Eigen::Matrix2d A = draw.Next(2, 2) * (k % 3 == 0 ? 5.0 : 1.0);
    const Eigen::Vector2d b = draw.Next(2, 1);
    const Eigen::Matrix2d L = draw.Next(2, 2);
    const Eigen::Matrix2d Q = L * L.transpose() + 1e-3 * Eigen::Matrix2d::Identity();
    const double r = 0.1 + std::abs(draw.Next(1, 1)(0, 0));
    const CareResult ref = SolveCare(A, b, Q, Eigen::MatrixXd::Constant(1, 1, r), schur);
    if (!ref.ok()) continue;
    ++solvable;
    detail::Lean2x1 lean;
    if (!detail::SolveCare2x1Lean(A, b, Q, r, defaults, lean)) continue;
    ++answered;
    EXPECT_LE(lean.residual, defaults.refine_above) << k;
    EXPECT_LT((lean.P - ref.P).norm(), 1e-10 * ref.P.norm()) << k;
    const Eigen::RowVector2d K = b.transpose() * lean.P / r;
    EXPECT_LE((lean.K - K).norm(), 4 * std::numeric_limits<double>::epsilon() * K.norm()) << k;
    EXPECT_LT(lean.abscissa, 0.0);
    // The residual it reports is the residual (IndependentResidual evaluates it in long double),
    // to 1 % or to the rounding of evaluating it in double: each of the four entries sums five
    // terms of two or three roundings each relative to the scale, about 10 eps per entry and
    // 20 eps in the Frobenius norm.
    const double recomputed = IndependentResidual(A, b, Q, Eigen::MatrixXd::Constant(1, 1, r), lean.P);
    EXPECT_NEAR(lean.residual, recomputed, std::max(1e-2 * recomputed, 20 * std::numeric_limits<double>::epsilon()));
  }
  EXPECT_GT(answered, 0.9 * solvable);  // a fast path that rarely answers is not one
}

// CareSolver gives SolveCare()'s results, bit for bit, for the fast path and the others.
TEST(CareSolver, SameResultsAsSolveCare) {
  test::NormalMatrices draw(77);
  for (const auto [n, m] : {std::pair{2, 1}, std::pair{1, 1}, std::pair{3, 2}, std::pair{2, 2}}) {
    CareSolver solver(n, m);
    for (int k = 0; k < 20; ++k) {
      const Eigen::MatrixXd A = draw.Next(n, n), B = draw.Next(n, m), L = draw.Next(n, n);
      const Eigen::MatrixXd Q = L * L.transpose() + Eigen::MatrixXd::Identity(n, n);
      const Eigen::MatrixXd R = Eigen::MatrixXd::Identity(m, m);
      const CareResult want = SolveCare(A, B, Q, R);
      const CareResult& got = solver.Solve(A, B, Q, R);
      EXPECT_EQ(got.status, want.status);
      EXPECT_EQ(got.method, want.method);
      EXPECT_EQ(got.P, want.P);
      EXPECT_EQ(got.K, want.K);
      EXPECT_EQ(got.residual, want.residual);
    }
  }
  CareOptions bad;
  bad.residual_tolerance = -1.0;
  EXPECT_THROW(CareSolver(2, 1, bad), std::invalid_argument);
  EXPECT_THROW(CareSolver(0, 1), std::invalid_argument);
  CareSolver solver(2, 1);
  EXPECT_THROW(solver.Solve(Eigen::MatrixXd::Zero(2, 2), Eigen::MatrixXd::Ones(2, 1), Eigen::MatrixXd::Identity(2, 2),
                            -Eigen::MatrixXd::Identity(1, 1)),
               std::invalid_argument);  // R not positive definite: the message SolveCare() gives
}

// Near loss of controllability (b and Ab almost parallel) the lean path refuses and the
// subspace closed form or the Schur method answers: the paper's state where det[B, AB] = 0.
TEST(CareLeanPath, NearlyUncontrollablePairsGoTheGeneralWay) {
  // On x1^2 + x1 x2 - 2 = 0 the paper's (A(x), B) loses controllability (mode -2 uncontrollable).
  const double x1 = 1.2, x2 = (2.0 - x1 * x1) / x1;
  Eigen::MatrixXd A(2, 2);
  A << 1.0 - x1 * x1, 1.0, 1.0 + x1 * x2, -1.0;
  const Eigen::MatrixXd B = Eigen::MatrixXd::Ones(2, 1);
  const CareResult r = SolveCare(A, B, Eigen::MatrixXd::Identity(2, 2), Eigen::MatrixXd::Identity(1, 1));
  ASSERT_TRUE(r.ok()) << r.message;
  CareOptions schur;
  schur.method = CareMethod::kSchur;
  const CareResult ref = SolveCare(A, B, Eigen::MatrixXd::Identity(2, 2), Eigen::MatrixXd::Identity(1, 1), schur);
  EXPECT_LT(test::RelErr(r.P, ref.P), 1e-10);
}


// A basis beyond rescue at s = 1 (rcond(U11) more than 1000 times below min_rcond): the smaller
// scale sqrt(||Q|| / ||G||) = 0.0316 is not tried, since with P = s X the basis of span [I; P/s]
// has rcond(U11) = sqrt((s^2 + sigma_min(P)^2) / (s^2 + sigma_max(P)^2)), nondecreasing in s. Here
// A = V diag(1e16, -1e3) V' (V the 45-degree rotation), B = R = I, Q = 1e-3 I: P = V diag(p1, p2) V'
// with p1 = 1e16 + sqrt(1e32 + 1e-3) ~ 2e16 and p2 = sqrt(1e6 + 1e-3) - 1e3 ~ 5e-7.
TEST(CareLadder, NoSmallerScaleAfterABasisBeyondRescue) {
  const double a = 1e16, b = 1e3;
  MatrixXd A(2, 2);
  A << (a - b) / 2, (a + b) / 2, (a + b) / 2, (a - b) / 2;
  const MatrixXd B = MatrixXd::Identity(2, 2), R = MatrixXd::Identity(2, 2), Q = 1e-3 * MatrixXd::Identity(2, 2);
  CareOptions schur;
  schur.method = CareMethod::kSchur;
  const CareResult r = SolveCare(A, B, Q, R, schur);
  ASSERT_EQ(r.status, CareStatus::kIllConditioned) << r.message;
  EXPECT_LT(r.rcond * 1e3, schur.min_rcond);
  EXPECT_THAT(r.message, HasSubstr("the scale 0.0316228 was not tried"));
  const CareResult automatic = SolveCare(A, B, Q, R);
  EXPECT_EQ(automatic.status, CareStatus::kIllConditioned) << automatic.message;
  EXPECT_THAT(automatic.message, HasSubstr("the extended pencil was not tried"));
  // The attempt skipped, made by hand: the equation with Q/s and s G (B sqrt(s)) at scale 1 is the
  // original one at scale s, and it fails too. (Its exact rcond(U11) is 30 times smaller, 1.6e-18
  // against 5e-17; the computed ones, 3e-18 and 1e-19, are both rounding.)
  const double s = std::sqrt(Q.norm() / B.norm());
  CareOptions plain = schur;
  plain.scale = false;
  plain.balance = false;
  const CareResult scaled = SolveCare(A, B * std::sqrt(s), Q / s, R, plain);
  EXPECT_EQ(scaled.status, CareStatus::kIllConditioned) << scaled.message;
  EXPECT_LT(scaled.rcond * 1e3, plain.min_rcond);
}

// Newton-Kleinman on a 2 x 2 CARE with one input, written here independently of the library:
// each step solves the Lyapunov equation Ac' P + P Ac = -(Q + K' R K) as a 4 x 4 linear system.
Eigen::Matrix2d NewtonKleinman2(const Eigen::Matrix2d& A, const Eigen::Vector2d& b, const Eigen::Matrix2d& Q,
                                double r, Eigen::RowVector2d K) {
  Eigen::Matrix2d P = Eigen::Matrix2d::Zero();
  for (int it = 0; it < 60; ++it) {
    const Eigen::Matrix2d Ac = A - b * K;
    const Eigen::Matrix2d rhs = -(Q + K.transpose() * r * K);
    Eigen::Matrix4d L = Eigen::kroneckerProduct(Eigen::Matrix2d::Identity(), Ac.transpose()) +
                        Eigen::kroneckerProduct(Ac.transpose(), Eigen::Matrix2d::Identity());
    const Eigen::Vector4d p = L.fullPivLu().solve(Eigen::Map<const Eigen::Vector4d>(rhs.data()));
    P = Eigen::Map<const Eigen::Matrix2d>(p.data());
    P = 0.5 * (P + P.transpose()).eval();
    K = b.transpose() * P / r;
  }
  return P;
}

// Issue 23: A = diag(1, -1), B = [eps; 1] (the unstable mode controllable only through eps) was
// refused as ill_conditioned from eps = 1e-7 on, which SciPy solves to a residual of 1e-10: P
// grows as 1/eps^2 and the basis of span [I; P] is singular at the scale 1. The reference is the
// same equation in the coordinates z = T^-1 x, T = diag(eps, 1): A, T^-1 B = [1; 1] and
// T Q T = diag(eps^2, 1), a well-conditioned problem solved by Newton-Kleinman above (from
// K0 = [3, 0]: A - B K0 has trace -3 and determinant 2), and P = T^-1 P_z T^-1 exactly.
TEST(CareRescue, NearlyUncontrollableUnstableModeIsSolved) {
  for (const double eps : {1e-7, 1e-8, 1e-9}) {
    SCOPED_TRACE(eps);
    Eigen::Matrix2d A;
    A << 1.0, 0.0, 0.0, -1.0;
    const Eigen::Vector2d b(eps, 1.0);
    const Eigen::Matrix2d Pz = NewtonKleinman2(A, Eigen::Vector2d(1.0, 1.0),
                                               Eigen::Vector2d(eps * eps, 1.0).asDiagonal(), 1.0,
                                               Eigen::RowVector2d(3.0, 0.0));
    const Eigen::Matrix2d Tinv = Eigen::Vector2d(1.0 / eps, 1.0).asDiagonal();
    const Eigen::Matrix2d ref = Tinv * Pz * Tinv;
    const CareResult r = SolveCare(A, b, Eigen::Matrix2d::Identity(), Eigen::MatrixXd::Identity(1, 1));
    // Solved at 1e-7 (refused on main); further down (a basis beyond rescue) it stays refused,
    // and is never solved wrong.
    if (eps == 1e-7) ASSERT_EQ(r.status, CareStatus::kSolved) << r.message;
    if (r.status != CareStatus::kSolved) {
      EXPECT_EQ(r.status, CareStatus::kIllConditioned) << r.message;
      continue;
    }
    // Entry by entry against the reference, relative to the geometric mean of the diagonal (the
    // entries span 1/eps^2 to 1).
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < 2; ++j)
        EXPECT_LT(std::abs(r.P(i, j) - ref(i, j)) / std::sqrt(ref(i, i) * ref(j, j)), 1e-8) << i << j;
    const Eigen::Matrix2d Ac = A - b * r.K;
    EXPECT_LT(Ac.trace(), 0.0);
    EXPECT_GT(Ac.determinant(), 0.0);
  }
}

}  // namespace
}  // namespace sdre
