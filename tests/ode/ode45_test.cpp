#include <sdre/ode/ode45.hpp>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <functional>

#include "support/test_support.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace sdre {
namespace {

using ::testing::HasSubstr;

// x' = -x + sin(t), x(0) = 1 has x(t) = 1.5 e^-t + (sin t - cos t) / 2.
Eigen::VectorXd ForcedDecay(double t, const Eigen::VectorXd& x) {
  return Eigen::VectorXd::Constant(1, -x(0) + std::sin(t));
}
double ForcedDecayExact(double t) { return 1.5 * std::exp(-t) + 0.5 * (std::sin(t) - std::cos(t)); }

// Harmonic oscillator x1' = x2, x2' = -x1 from [1, 0]: x = [cos t, -sin t].
Eigen::VectorXd Oscillator(double /*t*/, const Eigen::VectorXd& x) {
  Eigen::VectorXd dx(2);
  dx << x(1), -x(0);
  return dx;
}

Eigen::VectorXd Decay(double /*t*/, const Eigen::VectorXd& x) { return -x; }

Eigen::VectorXd Scalar(double v) { return Eigen::VectorXd::Constant(1, v); }

double OscillatorErrorAtEnd(const IntegrationResult& r) {
  const double t = r.trajectory.t.back();
  const Eigen::VectorXd& x = r.trajectory.x.back();
  return std::hypot(x(0) - std::cos(t), x(1) + std::sin(t));
}

// Van der Pol (mu = 1) exercises step rejections and growth.
Eigen::VectorXd VanDerPol(double /*t*/, const Eigen::VectorXd& x) {
  Eigen::VectorXd dx(2);
  dx << x(1), (1.0 - x(0) * x(0)) * x(1) - x(0);
  return dx;
}

Eigen::VectorXd Vec2(double a, double b) {
  Eigen::VectorXd v(2);
  v << a, b;
  return v;
}

TEST(Ode45, SolvesForcedDecayWithinTolerance) {
  const IntegrationResult r = Ode45(ForcedDecay, 0.0, 10.0, Scalar(1.0));
  ASSERT_EQ(r.status, IntegrationStatus::kSuccess);
  EXPECT_TRUE(r.message.empty());
  EXPECT_EQ(r.t_reached, 10.0);
  double max_error = 0.0;
  for (std::size_t k = 0; k < r.trajectory.size(); ++k) {
    max_error = std::max(max_error, std::abs(r.trajectory.x[k](0) - ForcedDecayExact(r.trajectory.t[k])));
  }
  // Default RelTol 1e-3 on a solution of size ~1: the global error is of that order, not larger.
  EXPECT_LT(max_error, 5e-3);
}

TEST(Ode45, ErrorDecreasesWithRelTol) {
  auto error_at = [](double rel_tol) {
    Ode45Options options;
    options.rel_tol = rel_tol;
    options.abs_tol = Scalar(rel_tol * 1e-3);
    const IntegrationResult r = Ode45(ForcedDecay, 0.0, 10.0, Scalar(1.0), options);
    EXPECT_EQ(r.status, IntegrationStatus::kSuccess);
    double max_error = 0.0;
    for (std::size_t k = 0; k < r.trajectory.size(); k += 4) {  // step ends only
      max_error =
          std::max(max_error, std::abs(r.trajectory.x[k](0) - ForcedDecayExact(r.trajectory.t[k])));
    }
    return max_error;
  };
  const double e3 = error_at(1e-3);
  const double e6 = error_at(1e-6);
  const double e9 = error_at(1e-9);
  EXPECT_LT(e3, 1e-2);
  EXPECT_LT(e6, 1e-5);
  EXPECT_LT(e9, 1e-8);
  EXPECT_LT(e6, e3 / 100.0);
  EXPECT_LT(e9, e6 / 100.0);
  EXPECT_GT(e9, 0.0);
}

TEST(Ode45, ConstantStepShowsFifthOrder) {
  // MaxStep = InitialStep = h with a tolerance the steps meet easily: every step has size h,
  // so the global error must scale like h^5.
  auto run = [](double h) {
    Ode45Options options;
    options.initial_step = h;
    options.max_step = h;
    const IntegrationResult r = Ode45(Oscillator, 0.0, 10.0, Vec2(1.0, 0.0), options);
    EXPECT_EQ(r.status, IntegrationStatus::kSuccess);
    EXPECT_EQ(r.rejected_steps, 0);
    EXPECT_EQ(r.accepted_steps, std::lround(10.0 / h));
    return OscillatorErrorAtEnd(r);
  };
  const double e1 = run(0.2);
  const double e2 = run(0.1);
  const double e3 = run(0.05);
  EXPECT_GT(e1 / e2, 20.0);
  EXPECT_LT(e1 / e2, 45.0);
  EXPECT_GT(e2 / e3, 20.0);
  EXPECT_LT(e2 / e3, 45.0);
}

TEST(Ode45, CountsAndOutputLayout) {
  Ode45Options options;
  const IntegrationResult r = Ode45(VanDerPol, 0.0, 20.0, Vec2(2.0, 0.0), options);
  ASSERT_EQ(r.status, IntegrationStatus::kSuccess);
  ASSERT_GT(r.rejected_steps, 0) << "the problem should exercise rejections";
  EXPECT_EQ(r.trajectory.size(), static_cast<std::size_t>(4 * r.accepted_steps + 1));
  EXPECT_EQ(r.trajectory.x.size(), r.trajectory.t.size());
  EXPECT_EQ(r.rhs_evaluations, 1 + 6 * (r.accepted_steps + r.rejected_steps));
  EXPECT_EQ(r.trajectory.t.front(), 0.0);
  EXPECT_EQ(r.trajectory.x.front(), Vec2(2.0, 0.0));
  EXPECT_EQ(r.trajectory.t.back(), 20.0);
  EXPECT_EQ(r.t_reached, 20.0);
  for (std::size_t k = 1; k < r.trajectory.size(); ++k) {
    EXPECT_GT(r.trajectory.t[k], r.trajectory.t[k - 1]);
  }
  // Interpolated points sit at the quarters of each step; MaxStep (0.1 * span) bounds the steps.
  for (std::size_t k = 0; k + 4 < r.trajectory.size(); k += 4) {
    const double t_start = r.trajectory.t[k];
    const double h = r.trajectory.t[k + 4] - t_start;
    EXPECT_LE(h, 2.0 + 1e-14);
    for (int i = 1; i < 4; ++i) {
      EXPECT_NEAR(r.trajectory.t[k + i], t_start + h * i / 4.0, 1e-14 * (1.0 + t_start));
    }
  }
}

TEST(Ode45, RefineOneGivesOnlyStepEndsAndTheSameSteps) {
  Ode45Options refine1;
  refine1.refine = 1;
  const IntegrationResult r1 = Ode45(VanDerPol, 0.0, 20.0, Vec2(2.0, 0.0), refine1);
  const IntegrationResult r4 = Ode45(VanDerPol, 0.0, 20.0, Vec2(2.0, 0.0));
  ASSERT_EQ(r1.status, IntegrationStatus::kSuccess);
  EXPECT_EQ(r1.trajectory.size(), static_cast<std::size_t>(r1.accepted_steps + 1));
  // Output refinement must not influence the step sequence.
  ASSERT_EQ(r1.accepted_steps, r4.accepted_steps);
  EXPECT_EQ(r1.rejected_steps, r4.rejected_steps);
  for (std::size_t k = 0; k < r1.trajectory.size(); ++k) {
    EXPECT_EQ(r1.trajectory.t[k], r4.trajectory.t[4 * k]);
    EXPECT_EQ(r1.trajectory.x[k], r4.trajectory.x[4 * k]);
  }
}

TEST(Ode45, RefineTenPlacesNinePointsPerStep) {
  Ode45Options options;
  options.refine = 10;
  const IntegrationResult r = Ode45(Decay, 0.0, 3.0, Scalar(1.0), options);
  ASSERT_EQ(r.status, IntegrationStatus::kSuccess);
  EXPECT_EQ(r.trajectory.size(), static_cast<std::size_t>(10 * r.accepted_steps + 1));
  EXPECT_EQ(r.trajectory.t.back(), 3.0);
}

TEST(Ode45, AutomaticInitialStepFollowsMatlabFormula) {
  // For x' = -x, x0 = 1: ||f0 ./ max(|x0|, threshold)|| = 1, so the first step is
  // 0.8 RelTol^(1/5) when that is below MaxStep (here 0.1 * 10 = 1) and the step is accepted.
  const IntegrationResult r = Ode45(Decay, 0.0, 10.0, Scalar(1.0));
  ASSERT_EQ(r.status, IntegrationStatus::kSuccess);
  EXPECT_DOUBLE_EQ(r.trajectory.t[4], 0.8 * std::pow(1e-3, 0.2));
}

TEST(Ode45, ExplicitInitialStepIsUsed) {
  Ode45Options options;
  options.initial_step = 0.01;
  const IntegrationResult r = Ode45(Decay, 0.0, 10.0, Scalar(1.0), options);
  ASSERT_EQ(r.status, IntegrationStatus::kSuccess);
  EXPECT_DOUBLE_EQ(r.trajectory.t[4], 0.01);
}

TEST(Ode45, MaxStepBoundsEveryStep) {
  Ode45Options options;
  options.max_step = 0.05;
  const IntegrationResult r = Ode45(Decay, 0.0, 1.0, Scalar(1.0), options);
  ASSERT_EQ(r.status, IntegrationStatus::kSuccess);
  EXPECT_GE(r.accepted_steps, 20);
  for (std::size_t k = 0; k + 4 < r.trajectory.size(); k += 4) {
    // The last step may be stretched by up to 10% to land on t_final.
    EXPECT_LE(r.trajectory.t[k + 4] - r.trajectory.t[k], 1.1 * 0.05 + 1e-15);
  }
}

TEST(Ode45, ContinuousExtensionIsAccurate) {
  auto max_interp_error = [](double rel_tol, double h) {
    Ode45Options options;
    options.rel_tol = rel_tol;
    options.abs_tol = Scalar(rel_tol * 1e-3);
    if (h > 0.0) {
      options.initial_step = h;
      options.max_step = h;
    }
    const IntegrationResult r = Ode45(Decay, 0.0, 5.0, Scalar(1.0), options);
    EXPECT_EQ(r.status, IntegrationStatus::kSuccess);
    double e = 0.0;
    for (std::size_t k = 0; k < r.trajectory.size(); ++k) {
      if (k % 4 == 0) continue;  // interpolated points only
      e = std::max(e, std::abs(r.trajectory.x[k](0) - std::exp(-r.trajectory.t[k])));
    }
    return e;
  };
  EXPECT_LT(max_interp_error(1e-3, 0.0), 1e-3);
  EXPECT_LT(max_interp_error(1e-6, 0.0), 1e-6);
  EXPECT_LT(max_interp_error(1e-9, 0.0), 1e-9);
  // With forced constant steps the interpolant's error scales at least like h^4.
  const double e1 = max_interp_error(1e-3, 0.2);
  const double e2 = max_interp_error(1e-3, 0.1);
  EXPECT_GT(e1 / e2, 14.0);
}

TEST(Ode45, FiniteEscapeEndsWithToleranceNotMet) {
  // x' = x^2, x(0) = 1 has x = 1 / (1 - t), which escapes at t = 1.
  IntegrationResult r;
  ASSERT_NO_THROW(r = Ode45([](double, const Eigen::VectorXd& x) { return Eigen::VectorXd(x.array().square()); },
                            0.0, 2.0, Scalar(1.0)));
  EXPECT_EQ(r.status, IntegrationStatus::kToleranceNotMet);
  EXPECT_GT(r.t_reached, 0.99);
  EXPECT_LT(r.t_reached, 1.0);
  EXPECT_EQ(r.trajectory.t.back(), r.t_reached);
  EXPECT_THAT(r.message, HasSubstr("unable to meet integration tolerances"));
  EXPECT_EQ(r.trajectory.size(), static_cast<std::size_t>(4 * r.accepted_steps + 1));
  EXPECT_EQ(r.rhs_evaluations, 1 + 6 * (r.accepted_steps + r.rejected_steps));
  for (const Eigen::VectorXd& x : r.trajectory.x) EXPECT_TRUE(x.allFinite());
}

TEST(Ode45, PaperUncontrolledSystemFailsBeforeEscapeTime) {
  // Paper, Section V, u = 0: x1' = x1 - x1^3 + x2, x2' = x1 + x1^2 x2 - x2 from [3, 1].
  auto rhs = [](double, const Eigen::VectorXd& x) {
    return Vec2(x(0) - x(0) * x(0) * x(0) + x(1), x(0) + x(0) * x(0) * x(1) - x(1));
  };
  const IntegrationResult r = Ode45(rhs, 0.0, 10.0, Vec2(3.0, 1.0));
  EXPECT_EQ(r.status, IntegrationStatus::kToleranceNotMet);
  // Independent implementation: failure at t = 1.07295; true escape t* = 1.073239068.
  EXPECT_GE(r.t_reached, 1.07);
  EXPECT_LE(r.t_reached, 1.0733);
  EXPECT_LT(r.t_reached, 1.073239068);
  EXPECT_THAT(r.message, HasSubstr("t = 1.0729"));
}

TEST(Ode45, NanDerivativeStopsAtLastGoodPoint) {
  auto rhs = [](double t, const Eigen::VectorXd& x) -> Eigen::VectorXd {
    if (t > 0.5) return Eigen::VectorXd::Constant(1, std::numeric_limits<double>::quiet_NaN());
    return Eigen::VectorXd(-x);
  };
  Ode45Options options;
  options.max_step = 0.05;
  IntegrationResult r;
  ASSERT_NO_THROW(r = Ode45(rhs, 0.0, 2.0, Scalar(1.0), options));
  EXPECT_EQ(r.status, IntegrationStatus::kNonFiniteDerivative);
  EXPECT_LE(r.t_reached, 0.5);
  EXPECT_GE(r.t_reached, 0.5 - 1.1 * 0.05);
  EXPECT_EQ(r.trajectory.t.back(), r.t_reached);
  EXPECT_THAT(r.message, HasSubstr("non-finite"));
  for (const Eigen::VectorXd& x : r.trajectory.x) EXPECT_TRUE(x.allFinite());
}

TEST(Ode45, InfiniteDerivativeAtStartKeepsInitialPoint) {
  auto rhs = [](double, const Eigen::VectorXd&) -> Eigen::VectorXd {
    return Eigen::VectorXd::Constant(1, std::numeric_limits<double>::infinity());
  };
  const IntegrationResult r = Ode45(rhs, 0.0, 1.0, Scalar(1.0));
  EXPECT_EQ(r.status, IntegrationStatus::kNonFiniteDerivative);
  EXPECT_EQ(r.t_reached, 0.0);
  EXPECT_EQ(r.trajectory.size(), 1u);
  EXPECT_EQ(r.rhs_evaluations, 1);
}

TEST(Ode45, PerStateAbsTol) {
  // State 1 decays slowly and sets the pace under a scalar AbsTol; state 2 is a tiny fast
  // oscillation, x2 = 1e-7 sin(10 t), that only its own absolute tolerance can resolve.
  auto rhs = [](double t, const Eigen::VectorXd& x) { return Vec2(-x(0), 1e-6 * std::cos(10.0 * t)); };
  const Eigen::VectorXd x0 = Vec2(1.0, 0.0);
  auto error2 = [](const IntegrationResult& r) {
    double e = 0.0;
    for (std::size_t k = 0; k < r.trajectory.size(); k += 4) {
      e = std::max(e, std::abs(r.trajectory.x[k](1) - 1e-7 * std::sin(10.0 * r.trajectory.t[k])));
    }
    return e;
  };
  const IntegrationResult loose = Ode45(rhs, 0.0, 5.0, x0);
  Ode45Options per_state;
  per_state.abs_tol = Vec2(1e-6, 1e-13);
  const IntegrationResult tight = Ode45(rhs, 0.0, 5.0, x0, per_state);
  ASSERT_EQ(loose.status, IntegrationStatus::kSuccess);
  ASSERT_EQ(tight.status, IntegrationStatus::kSuccess);
  EXPECT_GT(tight.accepted_steps, loose.accepted_steps);
  EXPECT_LT(error2(tight), error2(loose) / 10.0);
  EXPECT_LT(error2(tight), 1e-2 * 1e-7);  // about RelTol relative to the amplitude of x2

  // A vector of equal entries means the same as the scalar.
  Ode45Options same;
  same.abs_tol = Vec2(1e-6, 1e-6);
  const IntegrationResult r_same = Ode45(rhs, 0.0, 5.0, x0, same);
  ASSERT_EQ(r_same.trajectory.size(), loose.trajectory.size());
  for (std::size_t k = 0; k < loose.trajectory.size(); ++k) {
    EXPECT_EQ(r_same.trajectory.x[k], loose.trajectory.x[k]);
  }
}

TEST(Ode45, TinyRelTolIsRaisedSilently) {
  Ode45Options tiny;
  tiny.rel_tol = 1e-20;
  tiny.abs_tol = Scalar(1e-20);
  Ode45Options floor_tol;
  floor_tol.rel_tol = 100.0 * std::numeric_limits<double>::epsilon();
  floor_tol.abs_tol = Scalar(1e-20);
  IntegrationResult a;
  ASSERT_NO_THROW(a = Ode45(Decay, 0.0, 1.0, Scalar(1.0), tiny));
  const IntegrationResult b = Ode45(Decay, 0.0, 1.0, Scalar(1.0), floor_tol);
  ASSERT_EQ(a.status, IntegrationStatus::kSuccess);
  EXPECT_EQ(a.accepted_steps, b.accepted_steps);
  EXPECT_EQ(a.trajectory.t, b.trajectory.t);
  EXPECT_NEAR(a.trajectory.x.back()(0), std::exp(-1.0), 1e-12);
}

TEST(Ode45, MaxStepsLimit) {
  Ode45Options options;
  options.max_steps = 5;
  options.max_step = 0.01;
  const IntegrationResult r = Ode45(Decay, 0.0, 1.0, Scalar(1.0), options);
  EXPECT_EQ(r.status, IntegrationStatus::kMaxStepsReached);
  EXPECT_EQ(r.accepted_steps + r.rejected_steps, 5);
  EXPECT_EQ(r.trajectory.t.back(), r.t_reached);
  EXPECT_LT(r.t_reached, 1.0);
}

TEST(Ode45, NonZeroStartTime) {
  // x' = -x from x(100) = 1: x = exp(-(t - 100)). Checks that no code assumes t0 = 0.
  const IntegrationResult r = Ode45(Decay, 100.0, 103.0, Scalar(1.0));
  ASSERT_EQ(r.status, IntegrationStatus::kSuccess);
  EXPECT_EQ(r.trajectory.t.front(), 100.0);
  EXPECT_EQ(r.trajectory.t.back(), 103.0);
  EXPECT_NEAR(r.trajectory.x.back()(0), std::exp(-3.0), 1e-4);
}

// ---- argument validation ---------------------------------------------------------------

std::string InvalidArgumentMessage(const std::function<void()>& f) { return test::ThrownMessage(f); }

TEST(Ode45, RejectsInvalidArguments) {
  const Eigen::VectorXd x0 = Vec2(1.0, 0.0);
  EXPECT_THAT(InvalidArgumentMessage([&] { Ode45(Oscillator, 0.0, 1.0, Eigen::VectorXd()); }),
              HasSubstr("x0"));
  EXPECT_THAT(InvalidArgumentMessage([&] {
                Ode45(Oscillator, 0.0, 1.0, Vec2(1.0, std::numeric_limits<double>::quiet_NaN()));
              }),
              testing::AllOf(HasSubstr("x0"), HasSubstr("nan")));
  EXPECT_THAT(InvalidArgumentMessage([&] { Ode45(Oscillator, 1.0, 1.0, x0); }),
              testing::AllOf(HasSubstr("t_final"), HasSubstr("1")));
  EXPECT_THAT(InvalidArgumentMessage([&] { Ode45(Oscillator, 2.0, 1.5, x0); }),
              testing::AllOf(HasSubstr("t_final"), HasSubstr("1.5")));

  auto with = [&](auto modify) {
    Ode45Options options;
    modify(options);
    return InvalidArgumentMessage([&] { Ode45(Oscillator, 0.0, 1.0, x0, options); });
  };
  EXPECT_THAT(with([](Ode45Options& o) { o.rel_tol = 0.0; }), HasSubstr("rel_tol = 0"));
  EXPECT_THAT(with([](Ode45Options& o) { o.rel_tol = 1e300; }), HasSubstr("must be < 1"));
  EXPECT_THAT(with([](Ode45Options& o) { o.rel_tol = 1.0; }), HasSubstr("must be < 1"));
  EXPECT_THAT(with([](Ode45Options& o) { o.rel_tol = -1e-3; }), HasSubstr("rel_tol = -0.001"));
  EXPECT_THAT(with([](Ode45Options& o) { o.rel_tol = std::numeric_limits<double>::infinity(); }),
              HasSubstr("rel_tol"));
  EXPECT_THAT(with([](Ode45Options& o) { o.abs_tol = Eigen::VectorXd::Constant(3, 1e-6); }),
              testing::AllOf(HasSubstr("abs_tol"), HasSubstr("3")));
  EXPECT_THAT(with([](Ode45Options& o) { o.abs_tol = Eigen::VectorXd(); }), HasSubstr("abs_tol"));
  EXPECT_THAT(with([](Ode45Options& o) { o.abs_tol = Vec2(1e-6, -2.0); }),
              testing::AllOf(HasSubstr("abs_tol"), HasSubstr("-2")));
  EXPECT_THAT(with([](Ode45Options& o) { o.abs_tol = Scalar(0.0); }), HasSubstr("abs_tol"));
  EXPECT_THAT(with([](Ode45Options& o) { o.refine = 0; }), HasSubstr("refine = 0"));
  EXPECT_THAT(with([](Ode45Options& o) { o.max_step = -0.5; }), HasSubstr("max_step = -0.5"));
  EXPECT_THAT(with([](Ode45Options& o) { o.initial_step = -0.25; }),
              HasSubstr("initial_step = -0.25"));
}

TEST(Ode45, RhsOfWrongSizeIsAProgrammingError) {
  auto rhs = [](double, const Eigen::VectorXd&) -> Eigen::VectorXd { return Scalar(1.0); };
  EXPECT_THAT(InvalidArgumentMessage([&] { Ode45(rhs, 0.0, 1.0, Vec2(1.0, 0.0)); }),
              testing::AllOf(HasSubstr("rhs"), HasSubstr("size 1")));
}

TEST(Ode45, IsValidExplainsTheProblem) {
  Ode45Options options;
  std::string why;
  EXPECT_TRUE(options.IsValid(2, &why));
  EXPECT_TRUE(options.IsValid(2, nullptr));
  options.abs_tol = Eigen::VectorXd::Constant(3, 1e-6);
  EXPECT_TRUE(options.IsValid(3, &why));
  EXPECT_FALSE(options.IsValid(2, &why));
  EXPECT_THAT(why, testing::MatchesRegex(".*abs_tol.*size 3.*"));
  EXPECT_FALSE(options.IsValid(2, nullptr));
}

// ---- the paper's SDRE closed loop against an independent implementation's trace ------------

#ifdef SDRE_TEST_DATA_DIR
// Stabilizing CARE solution for the 2x2, single-input case (Q = I, R = 1) by the matrix sign
// function of the Hamiltonian (Roberts 1980); kept local so this test depends only on the
// integrator. sign(H) maps the stable subspace [I; P] to its negative, so (sign(H) + I)[I; P] = 0.
Eigen::Matrix2d CareSolution(const Eigen::Matrix2d& a, const Eigen::Vector2d& b) {
  Eigen::Matrix4d z;
  z << a, -b * b.transpose(), -Eigen::Matrix2d::Identity(), -a.transpose();
  for (int iter = 0; iter < 100; ++iter) {
    const double c = std::pow(std::abs(z.determinant()), -0.25);  // determinantal scaling
    const Eigen::Matrix4d next = 0.5 * (c * z + z.inverse() / c);
    const double change = (next - z).cwiseAbs().sum();
    z = next;
    if (change <= 1e-13 * z.cwiseAbs().sum()) break;
  }
  Eigen::Matrix<double, 4, 2> m;
  m << z.topRightCorner<2, 2>(), z.bottomRightCorner<2, 2>() + Eigen::Matrix2d::Identity();
  Eigen::Matrix<double, 4, 2> rhs;
  rhs << -(z.topLeftCorner<2, 2>() + Eigen::Matrix2d::Identity()), -z.bottomLeftCorner<2, 2>();
  const Eigen::Matrix2d p = (m.transpose() * m).inverse() * (m.transpose() * rhs);
  return 0.5 * (p + p.transpose());
}
#endif

TEST(Ode45, PaperSdreClosedLoopMatchesIndependentTrace) {
#ifndef SDRE_TEST_DATA_DIR
  if (sdre::test::PeersRequired()) FAIL() << "SDRE_TEST_DATA_DIR not defined";
  GTEST_SKIP() << "SDRE_TEST_DATA_DIR not defined";
#else
  std::ifstream in(std::string(SDRE_TEST_DATA_DIR) + "/paper_sdre_ode45_trace.csv");
  if (!in && test::PeersRequired()) FAIL() << "tests/data/paper_sdre_ode45_trace.csv not found";
  if (!in) GTEST_SKIP() << "paper_sdre_ode45_trace.csv not found";
  std::string line;
  std::getline(in, line);  // header
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::stringstream ss(line);
    std::vector<double> row;
    std::string cell;
    while (std::getline(ss, cell, ',')) row.push_back(std::stod(cell));
    rows.push_back(row);
  }
  ASSERT_EQ(rows.size(), 97u);

  const Eigen::Vector2d b(1.0, 1.0);
  auto rhs = [&b](double, const Eigen::VectorXd& x) {
    Eigen::Matrix2d a;
    a << 1.0 - x(0) * x(0), 1.0, 1.0 + x(0) * x(1), -1.0;
    const Eigen::RowVector2d k = b.transpose() * CareSolution(a, b);
    const double u = -k.dot(x.head<2>());
    return Eigen::VectorXd(a * x + b * u);
  };
  const IntegrationResult r = Ode45(rhs, 0.0, 10.0, Vec2(3.0, 1.0));
  ASSERT_EQ(r.status, IntegrationStatus::kSuccess);
  EXPECT_EQ(r.accepted_steps, 24);
  EXPECT_EQ(r.rejected_steps, 1);
  EXPECT_EQ(r.rhs_evaluations, 151);
  ASSERT_EQ(r.trajectory.size(), rows.size());
  for (std::size_t k = 0; k < rows.size(); ++k) {
    EXPECT_NEAR(r.trajectory.t[k], rows[k][0], 1e-9) << "row " << k;
    EXPECT_NEAR(r.trajectory.x[k](0), rows[k][1], 1e-9) << "row " << k;
    EXPECT_NEAR(r.trajectory.x[k](1), rows[k][2], 1e-9) << "row " << k;
  }
#endif
}

}  // namespace
}  // namespace sdre
