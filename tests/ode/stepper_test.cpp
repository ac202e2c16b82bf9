// The steppers under Ode45() and IntegrateFixedStep(): quadrature components, restarts, cuts,
// continuous extensions, and the hooks (observer, events, evaluation budget), against exact
// solutions.
#include <sdre/ode/fixed_step.hpp>
#include <sdre/ode/ode45.hpp>
#include <sdre/ode/stepper.hpp>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace sdre {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Harmonic oscillator x1' = x2, x2' = -x1 from [1, 0] (x = [cos t, -sin t]); with a third
// component, the quadrature of x1^2 (exact: t/2 + sin(2t)/4).
class Oscillator final : public OdeSystem {
 public:
  bool Evaluate(double, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> dx) override {
    ++calls;
    dx(0) = x(1);
    dx(1) = -x(0);
    if (dx.size() > 2) dx(2) = x(0) * x(0);
    return true;
  }
  long calls = 0;
};

Eigen::VectorXd Start(int n) {
  Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
  x(0) = 1.0;
  return x;
}

struct Path {
  std::vector<double> t;
  std::vector<Eigen::VectorXd> x;
};

Path Integrate(Stepper& s, OdeSystem& f, int n, double t_final) {
  Path p;
  EXPECT_EQ(s.Start(f, 0.0, Start(n)), IntegrationStatus::kSuccess);
  while (s.t() < t_final) {
    EXPECT_EQ(s.Step(f, t_final), IntegrationStatus::kSuccess) << s.message();
    p.t.push_back(s.t());
    p.x.push_back(s.x());
  }
  return p;
}

TEST(Ode45Stepper, QuadratureComponentsLeaveTheStepsUnchanged) {
  Oscillator f;
  Ode45Stepper plain(Ode45Options{}, 2, 2, 0.0, 2 * kPi);
  Ode45Stepper with_quadrature(Ode45Options{}, 3, 2, 0.0, 2 * kPi);
  const Path a = Integrate(plain, f, 2, 2 * kPi);
  const Path b = Integrate(with_quadrature, f, 3, 2 * kPi);
  ASSERT_EQ(a.t, b.t);
  for (std::size_t k = 0; k < a.x.size(); ++k) {
    EXPECT_EQ(a.x[k](0), b.x[k](0));
    EXPECT_EQ(a.x[k](1), b.x[k](1));
  }
  EXPECT_EQ(plain.rejected_steps(), with_quadrature.rejected_steps());
  // The quadrature is accurate to the tolerance the state is held to (RelTol 1e-3): the integral
  // of cos^2 over a period is pi.
  EXPECT_LT(std::abs(b.x.back()(2) - kPi) / kPi, 1e-3);
}

TEST(Ode45Stepper, QuadratureIsAccurateAtTightTolerances) {
  Oscillator f;
  Ode45Options o;
  o.rel_tol = 1e-10;
  o.abs_tol = Eigen::VectorXd::Constant(1, 1e-12);
  Ode45Stepper s(o, 3, 2, 0.0, 3.0);
  const Path p = Integrate(s, f, 3, 3.0);
  EXPECT_NEAR(p.x.back()(2), 1.5 + std::sin(6.0) / 4.0, 1e-9);
}

TEST(Ode45Stepper, LandsOnEveryStopTimeAndRestartsThere) {
  Oscillator f;
  Ode45Options o;
  o.rel_tol = 1e-8;
  o.abs_tol = Eigen::VectorXd::Constant(1, 1e-10);
  Ode45Stepper s(o, 2, 2, 0.0, 5.0);
  ASSERT_EQ(s.Start(f, 0.0, Start(2)), IntegrationStatus::kSuccess);
  for (int j = 1; j <= 50; ++j) {
    const double stop = 0.1 * j;
    while (s.t() < stop) ASSERT_EQ(s.Step(f, stop), IntegrationStatus::kSuccess);
    EXPECT_EQ(s.t(), stop);  // exactly, not to rounding
    const long before = f.calls;
    ASSERT_EQ(s.Start(f, s.t(), s.x()), IntegrationStatus::kSuccess);  // a restart: one evaluation
    EXPECT_EQ(f.calls, before + 1);
  }
  EXPECT_NEAR(s.x()(0), std::cos(5.0), 1e-7);
  // A restart keeps the step size: no step is shorter than the first one of the plain run.
  EXPECT_LE(s.accepted_steps(), 120);
}

TEST(Ode45Stepper, CutAtMovesToTheContinuousExtension) {
  Oscillator f;
  Ode45Options o;
  o.rel_tol = 1e-9;
  o.abs_tol = Eigen::VectorXd::Constant(1, 1e-11);
  Ode45Stepper s(o, 2, 2, 0.0, 10.0);
  ASSERT_EQ(s.Start(f, 0.0, Start(2)), IntegrationStatus::kSuccess);
  ASSERT_EQ(s.Step(f, 10.0), IntegrationStatus::kSuccess);
  const double t_cut = 0.5 * (s.t_previous() + s.t());
  Eigen::VectorXd interpolated(2);
  s.Interpolate(t_cut, interpolated);
  s.CutAt(t_cut);
  EXPECT_EQ(s.t(), t_cut);
  EXPECT_EQ(s.x(), interpolated);
  EXPECT_NEAR(s.x()(0), std::cos(t_cut), 1e-9);
  EXPECT_THROW(s.Step(f, 10.0), std::logic_error);  // a cut needs a restart
  ASSERT_EQ(s.Start(f, s.t(), s.x()), IntegrationStatus::kSuccess);
  EXPECT_EQ(s.Step(f, 10.0), IntegrationStatus::kSuccess);
}

TEST(Ode45Stepper, BudgetStopsBeforeItIsExceeded) {
  Oscillator f;
  Ode45Options o;
  o.rel_tol = 1e-12;
  o.abs_tol = Eigen::VectorXd::Constant(1, 1e-14);
  o.max_evaluations = 100;
  Ode45Stepper s(o, 2, 2, 0.0, 100.0);
  ASSERT_EQ(s.Start(f, 0.0, Start(2)), IntegrationStatus::kSuccess);
  IntegrationStatus st = IntegrationStatus::kSuccess;
  while (st == IntegrationStatus::kSuccess) st = s.Step(f, 100.0);
  EXPECT_EQ(st, IntegrationStatus::kMaxEvaluations);
  EXPECT_LE(s.evaluations(), 100);
  EXPECT_GT(s.evaluations(), 100 - 6);
  EXPECT_EQ(f.calls, s.evaluations());
  EXPECT_THAT(s.message(), testing::HasSubstr("max_evaluations = 100"));
}

TEST(FixedStepper, Rk4ContinuousExtensionIsThirdOrder) {
  // The interpolant's error at the middle of every step: halving h divides it by about 2^3 or more.
  auto midpoint_error = [](double h) {
    Oscillator f;
    FixedStepOptions o;
    o.step = h;
    FixedStepper s(o, 2, 2);
    EXPECT_EQ(s.Start(f, 0.0, Start(2)), IntegrationStatus::kSuccess);
    double worst = 0.0;
    Eigen::VectorXd mid(2);
    while (s.t() < 2.0) {
      EXPECT_EQ(s.Step(f, 2.0), IntegrationStatus::kSuccess);
      const double tm = 0.5 * (s.t_previous() + s.t());
      s.Interpolate(tm, mid);
      worst = std::max(worst, std::abs(mid(0) - std::cos(tm)));
    }
    return worst;
  };
  const double e1 = midpoint_error(0.1), e2 = midpoint_error(0.05);
  EXPECT_LT(e1, 1e-4);
  EXPECT_GT(e1 / e2, 7.0);
}

TEST(FixedStepper, StepsCountFromTheLastStartAndLandOnStops) {
  Oscillator f;
  FixedStepOptions o;
  o.step = 0.3;
  FixedStepper s(o, 2, 2);
  ASSERT_EQ(s.Start(f, 0.0, Start(2)), IntegrationStatus::kSuccess);
  std::vector<double> times;
  while (s.t() < 1.0) {
    ASSERT_EQ(s.Step(f, 1.0), IntegrationStatus::kSuccess);
    times.push_back(s.t());
  }
  EXPECT_EQ(times, (std::vector<double>{0.3, 0.6, 0.8999999999999999, 1.0}));
  ASSERT_EQ(s.Start(f, s.t(), s.x()), IntegrationStatus::kSuccess);
  ASSERT_EQ(s.Step(f, 2.0), IntegrationStatus::kSuccess);
  EXPECT_DOUBLE_EQ(s.t(), 1.3);
}

// ---- the hooks of Ode45() ---------------------------------------------------------------------

Eigen::VectorXd OscillatorRhs(double, const Eigen::VectorXd& x) {
  Eigen::VectorXd dx(2);
  dx << x(1), -x(0);
  return dx;
}

TEST(Ode45Hooks, EventsAreLocatedOnTheContinuousExtension) {
  Ode45Options o;
  o.rel_tol = 1e-10;
  o.abs_tol = Eigen::VectorXd::Constant(1, 1e-12);
  OdeHooks hooks;
  // x1 = cos t falls through 0 at pi/2 + k pi... rising at 3 pi / 2, falling at pi / 2 and 5 pi / 2.
  hooks.events.push_back({[](double, const Eigen::VectorXd& x) { return x(0); }, EventDirection::kRising, false});
  hooks.events.push_back({[](double, const Eigen::VectorXd& x) { return x(0); }, EventDirection::kFalling, false});
  const IntegrationResult r = Ode45(OscillatorRhs, 0.0, 8.0, Start(2), o, hooks);
  ASSERT_EQ(r.status, IntegrationStatus::kSuccess);
  ASSERT_EQ(r.events.size(), 3u);
  EXPECT_EQ(r.events[0].index, 1u);
  EXPECT_EQ(r.events[1].index, 0u);
  EXPECT_EQ(r.events[2].index, 1u);
  const double expected[3] = {kPi / 2, 3 * kPi / 2, 5 * kPi / 2};
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(r.events[k].t, expected[k], 1e-9);
    EXPECT_NEAR(r.events[k].x(0), 0.0, 1e-9);
  }
}

TEST(Ode45Hooks, TerminalEventEndsTheIntegrationThere) {
  OdeHooks hooks;
  hooks.events.push_back({[](double, const Eigen::VectorXd& x) { return -x(1) - 0.5; }, EventDirection::kRising, true});
  const IntegrationResult r = Ode45(OscillatorRhs, 0.0, 10.0, Start(2), Ode45Options{}, hooks);
  EXPECT_EQ(r.status, IntegrationStatus::kStopped);
  ASSERT_EQ(r.events.size(), 1u);
  // sin t = 0.5 at t = pi / 6, to ode45's accuracy at its defaults.
  EXPECT_NEAR(r.events[0].t, kPi / 6, 1e-3);
  EXPECT_EQ(r.trajectory.t.back(), r.events[0].t);
  EXPECT_EQ(r.t_reached, r.events[0].t);
  for (double t : r.trajectory.t) EXPECT_LE(t, r.events[0].t);
}

TEST(Ode45Hooks, ObserverSeesEveryAcceptedStepAndCanStop) {
  long seen = 0;
  OdeHooks hooks;
  hooks.observer = [&](const Stepper& s) {
    ++seen;
    EXPECT_GT(s.t(), s.t_previous());
    return s.t() >= 3.0 ? ObserverAction::kStop : ObserverAction::kContinue;
  };
  const IntegrationResult r = Ode45(OscillatorRhs, 0.0, 10.0, Start(2), Ode45Options{}, hooks);
  EXPECT_EQ(r.status, IntegrationStatus::kStopped);
  EXPECT_EQ(seen, r.accepted_steps);
  EXPECT_GE(r.t_reached, 3.0);
  EXPECT_LT(r.t_reached, 10.0);
}

TEST(Ode45Hooks, EvaluationBudgetIsAStatusNotANaN) {
  Ode45Options o;
  o.max_evaluations = 60;
  const IntegrationResult r = Ode45(OscillatorRhs, 0.0, 100.0, Start(2), o);
  EXPECT_EQ(r.status, IntegrationStatus::kMaxEvaluations);
  EXPECT_LE(r.rhs_evaluations, 60);
  for (const auto x : r.trajectory.x) EXPECT_TRUE(x.allFinite());
}

TEST(LocateCrossing, IllinoisConvergesOnSmoothAndFlatFunctions) {
  // A root of a cubic, and one of a function that is flat near its root.
  const double r1 = detail::LocateCrossing([](double t) { return t * t * t - 2.0; }, 0.0, -2.0, 2.0, 6.0, 1e-14);
  EXPECT_NEAR(r1, std::cbrt(2.0), 2e-14);
  EXPECT_GE(r1 * r1 * r1 - 2.0, 0.0);  // the end on the crossed side
  int calls = 0;
  const double r2 = detail::LocateCrossing(
      [&](double t) {
        ++calls;
        return std::pow(t - 1.0, 5);
      },
      0.0, -1.0, 3.0, 32.0, 1e-12);
  EXPECT_NEAR(r2, 1.0, 1e-12);
  EXPECT_LT(calls, 200);
}

}  // namespace
}  // namespace sdre
