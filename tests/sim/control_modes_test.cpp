// The three ways of closing the loop (sim/simulate.hpp): sampled against an independent
// implementation (written out here: the paper's plant by hand, the CARE by the Schur method, RK4
// at a fine step), triggered against the definitions of its triggers, and the contract that the
// reported u and K are the ones applied.
#include <sdre/sim/simulate.hpp>

#include <sdre/io/scenario.hpp>
#include <sdre/linalg/care.hpp>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "support/test_support.hpp"

namespace sdre {
namespace {

using ::testing::HasSubstr;

SimOptions Tight(SimOptions o) {
  o.ode45.rel_tol = 1e-10;
  o.ode45.abs_tol = Eigen::VectorXd::Constant(1, 1e-12);
  o.tolerance_check = false;
  return o;
}

SimOptions Sampled(double h, Hold hold) {
  SimOptions o = Tight(PaperScenario().sim);
  o.control.mode = ControlMode::kSampled;
  o.control.period = h;
  o.control.hold = hold;
  return o;
}

// ---- an independent digital SDRE controller on the paper's plant -------------------------------

// The paper's plant written out (x1' = x1 - x1^3 + x2 + u, x2' = x1 + x1^2 x2 - x2 + u) and the
// running cost x'x + u^2 as a third state.
Eigen::Vector3d PaperRhs(const Eigen::Vector3d& z, double u) {
  const double x1 = z(0), x2 = z(1);
  return {x1 - x1 * x1 * x1 + x2 + u, x1 + x1 * x1 * x2 - x2 + u, x1 * x1 + x2 * x2 + u * u};
}

// The gain at x by the Schur method (not the closed form the controller uses).
Eigen::RowVector2d SchurGain(double x1, double x2) {
  Eigen::MatrixXd A(2, 2), B(2, 1);
  A << 1.0 - x1 * x1, 1.0, 1.0 + x1 * x2, -1.0;
  B << 1.0, 1.0;
  CareOptions o;
  o.method = CareMethod::kSchur;
  const CareResult r = SolveCare(A, B, Eigen::MatrixXd::Identity(2, 2), Eigen::MatrixXd::Identity(1, 1), o);
  EXPECT_TRUE(r.ok()) << r.message;
  return r.K.row(0);
}

// The cost of the paper's sampled SDRE on [0, 10] from [3, 1]: K_j at t_j = j h, then classical
// RK4 with `substeps` steps per period on the plant with u = -K_j x(t_j) (input hold) or
// u = -K_j x(t) (gain hold).
double ReferenceSampledCost(double h, Hold hold, int substeps) {
  Eigen::Vector3d z(3.0, 1.0, 0.0);
  const long periods = std::lround(10.0 / h);
  const double dt = h / substeps;
  for (long j = 0; j < periods; ++j) {
    const Eigen::RowVector2d K = SchurGain(z(0), z(1));
    const double u_held = -K.dot(z.head<2>());
    auto f = [&](const Eigen::Vector3d& y) {
      const double u = hold == Hold::kInput ? u_held : -K.dot(y.head<2>());
      return PaperRhs(y, u);
    };
    for (int k = 0; k < substeps; ++k) {
      const Eigen::Vector3d k1 = f(z), k2 = f(z + 0.5 * dt * k1), k3 = f(z + 0.5 * dt * k2), k4 = f(z + dt * k3);
      z += dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    }
  }
  return z(2);
}

TEST(SampledControl, CostMatchesAnIndependentDigitalController) {
  const Scenario sc = PaperScenario();
  for (const double h : {0.01, 0.001}) {
    for (const Hold hold : {Hold::kInput, Hold::kGain}) {
      SCOPED_TRACE("h_c = " + std::to_string(h) + ", hold " + std::string(NameOf(hold)));
      const sdre::Run run = Simulate(sc.model, SdreSpec{}, Sampled(h, hold));
      ASSERT_EQ(run.status, RunStatus::kRegulated) << run.message;
      // RK4's error at these substeps is below 1e-10 (it halves 16-fold per halving of the step;
      // checked here by the two substep counts agreeing).
      const double ref = ReferenceSampledCost(h, hold, h > 0.005 ? 40 : 8);
      const double ref2 = ReferenceSampledCost(h, hold, h > 0.005 ? 80 : 16);
      EXPECT_NEAR(ref, ref2, 1e-10);
      EXPECT_NEAR(run.cost, ref, 1e-8);
      std::printf("[ info     ] sampled h_c = %g, %s hold: cost %.10f (independent %.10f), trapz %.10f\n", h,
                  NameOf(hold).data(), run.cost, ref, run.cost_trapz);
      EXPECT_EQ(run.stats.gain_updates, std::lround(10.0 / h));
      EXPECT_NEAR(run.stats.min_update_gap, h, 1e-12);
      EXPECT_NEAR(run.stats.last_update_t, 10.0 - h, 1e-9);
      EXPECT_EQ(run.Find("care_solves")->value, run.stats.gain_updates);  // the controller runs at the samples only
    }
  }
}

// At every sample instant the output has the held values before the update and the new ones, and
// in between the input (input hold) or the gain (gain hold) does not change.
TEST(SampledControl, HeldValuesAreWhatTheOutputShows) {
  const Scenario sc = PaperScenario();
  for (const Hold hold : {Hold::kInput, Hold::kGain}) {
    const sdre::Run run = Simulate(sc.model, SdreSpec{}, Sampled(0.1, hold));
    ASSERT_EQ(run.status, RunStatus::kRegulated) << run.message;
    int updates = 1;  // the one at t0 has no row before it
    for (std::size_t k = 1; k < run.t.size(); ++k) {
      const bool update = run.t[k] == run.t[k - 1];
      if (update) {
        ++updates;
        EXPECT_EQ(run.x[k], run.x[k - 1]);  // the measured state is the same
        EXPECT_NEAR(std::remainder(run.t[k], 0.1), 0.0, 1e-12);
        continue;
      }
      EXPECT_EQ(run.K[k], run.K[k - 1]) << "t = " << run.t[k];  // the gain is held
      if (hold == Hold::kInput) EXPECT_EQ(run.u[k](0), run.u[k - 1](0)) << "t = " << run.t[k];
      else EXPECT_DOUBLE_EQ(run.u[k](0), -(run.K[k] * run.x[k])(0));
    }
    EXPECT_EQ(updates, run.stats.gain_updates);
    EXPECT_EQ(updates, 100);
  }
}

// The periodic trigger with gain hold is the sampled gain-hold controller.
TEST(TriggeredControl, PeriodicTriggerIsTheSampledGainHold) {
  const Scenario sc = PaperScenario();
  SimOptions o = Tight(sc.sim);
  o.control.mode = ControlMode::kTriggered;
  o.control.triggers.periodic = 0.01;
  const sdre::Run periodic = Simulate(sc.model, SdreSpec{}, o);
  const sdre::Run sampled = Simulate(sc.model, SdreSpec{}, Sampled(0.01, Hold::kGain));
  ASSERT_EQ(periodic.status, RunStatus::kRegulated) << periodic.message;
  EXPECT_EQ(periodic.stats.gain_updates, sampled.stats.gain_updates);
  EXPECT_NEAR(periodic.cost, sampled.cost, 1e-9);
  EXPECT_EQ(periodic.stats.trigger_fired[static_cast<int>(TriggerKind::kPeriodic)], 999);
}

// Rows where the gain changes (two rows with one time), and for each the state of the update.
std::vector<std::size_t> UpdateRows(const sdre::Run& run) {
  std::vector<std::size_t> rows = {0};
  for (std::size_t k = 1; k < run.t.size(); ++k)
    if (run.t[k] == run.t[k - 1]) rows.push_back(k);
  return rows;
}

Eigen::Matrix2d PaperA(const Eigen::VectorXd& x) {
  Eigen::Matrix2d A;
  A << 1.0 - x(0) * x(0), 1.0, 1.0 + x(0) * x(1), -1.0;
  return A;
}

// Each sdc update is where ||A(x) - A(x_j)||_F reached delta_A, located to 1e-12 in time: the
// trigger function at the update state is zero to the interpolant's accuracy.
TEST(TriggeredControl, SdcUpdatesAreWhereTheFrozenModelHasMovedByDelta) {
  const Scenario sc = PaperScenario();
  long previous_updates = 1L << 40;
  for (const double delta : {0.01, 0.1, 1.0}) {
    SCOPED_TRACE("delta_A = " + std::to_string(delta));
    SimOptions o = Tight(sc.sim);
    o.control.mode = ControlMode::kTriggered;
    o.control.triggers.sdc = delta;
    const sdre::Run run = Simulate(sc.model, SdreSpec{}, o);
    ASSERT_EQ(run.status, RunStatus::kRegulated) << run.message;
    const std::vector<std::size_t> rows = UpdateRows(run);
    ASSERT_EQ(static_cast<long>(rows.size()), run.stats.gain_updates);
    for (std::size_t i = 1; i < rows.size(); ++i) {
      const double g = (PaperA(run.x[rows[i]]) - PaperA(run.x[rows[i - 1]])).norm() - delta;
      EXPECT_NEAR(g, 0.0, 1e-9 * (1.0 + delta)) << "update " << i << " at t = " << run.t[rows[i]];
      // Between updates the trigger stayed below its threshold at every output point.
      for (std::size_t k = rows[i - 1] + 1; k < rows[i]; ++k)
        EXPECT_LT((PaperA(run.x[k]) - PaperA(run.x[rows[i - 1]])).norm() - delta, 1e-9);
    }
    EXPECT_LT(run.stats.gain_updates, previous_updates);  // fewer updates for a larger threshold
    previous_updates = run.stats.gain_updates;
    EXPECT_LT(run.stats.last_update_t, 2.7);  // a finite number of updates, all early
    std::printf("[ info     ] triggered sdc %g: %ld updates, last at t = %.6f, min gap %.3g, cost %.10f\n", delta,
                run.stats.gain_updates, run.stats.last_update_t, run.stats.min_update_gap, run.cost);
  }
}

TEST(TriggeredControl, LyapunovGuardKeepsTheLoopRegulatedAndSaysHowOftenItFired) {
  const Scenario sc = PaperScenario();
  SimOptions o = Tight(sc.sim);
  o.control.mode = ControlMode::kTriggered;
  o.control.triggers.sdc = 2.0;
  o.control.triggers.lyapunov = 0.9;
  const sdre::Run run = Simulate(sc.model, SdreSpec{}, o);
  ASSERT_EQ(run.status, RunStatus::kRegulated) << run.message;
  EXPECT_GT(run.stats.guard_fired(), 0);
  EXPECT_EQ(run.stats.gain_updates, 1 + run.stats.guard_fired() + run.stats.trigger_fired[0]);
}

TEST(TriggeredControl, MinimumGapDefersUpdatesAndWarns) {
  const Scenario sc = PaperScenario();
  SimOptions o = Tight(sc.sim);
  o.control.mode = ControlMode::kTriggered;
  o.control.triggers.sdc = 0.01;  // fires every 67 microseconds at first
  o.control.min_update_gap = 0.01;
  const sdre::Run run = Simulate(sc.model, SdreSpec{}, o);
  ASSERT_EQ(run.status, RunStatus::kRegulated) << run.message;
  EXPECT_GE(run.stats.min_update_gap, 0.01 - 1e-12);
  EXPECT_GT(run.stats.deferred_updates, 0);
  ASSERT_FALSE(run.warnings.empty());
  EXPECT_THAT(run.warnings.back(), HasSubstr("min_update_gap"));
}

TEST(TriggeredControl, LyapunovTriggerNeedsAControllerWithP) {
  const Scenario sc = PaperScenario();
  SimOptions o = sc.sim;
  o.control.mode = ControlMode::kTriggered;
  o.control.triggers.lyapunov = 0.5;
  EXPECT_THAT(test::ThrownMessage([&] { Simulate(sc.model, UncontrolledSpec{}, o); }),
              HasSubstr("lyapunov trigger needs the controller's P"));
}

TEST(ControlOptions, InvalidSettingsNameTheOption) {
  auto why = [](const ControlOptions& c) {
    std::string w;
    EXPECT_FALSE(c.IsValid(&w));
    return w;
  };
  ControlOptions c;
  c.mode = ControlMode::kSampled;
  EXPECT_THAT(why(c), HasSubstr("control_period"));
  c.period = -1.0;
  EXPECT_THAT(why(c), HasSubstr("control_period"));
  c = ControlOptions{};
  c.mode = ControlMode::kTriggered;
  EXPECT_THAT(why(c), HasSubstr("at least one"));
  c.triggers.lyapunov = 1.5;
  EXPECT_THAT(why(c), HasSubstr("triggers.lyapunov"));
  c.triggers.lyapunov = 0.5;
  c.triggers.sdc = 0.0;
  EXPECT_THAT(why(c), HasSubstr("triggers.sdc"));
  c.triggers.sdc = 0.1;
  c.min_update_gap = -1.0;
  EXPECT_THAT(why(c), HasSubstr("min_update_gap"));
  c = ControlOptions{};
  c.period = 0.1;  // continuous
  EXPECT_THAT(why(c), HasSubstr("control_period applies to control = sampled"));
  c = ControlOptions{};
  c.triggers.sdc = 0.1;
  EXPECT_THAT(why(c), HasSubstr("triggers apply to control = triggered"));
}

// ---- continuous: the gains reported are the ones applied ----------------------------------------

// For IRL-SDRE (random at every request) the K of every output row is the gain the controller
// gives at that point: at a step's end the one its last evaluation applied, inside a step the law
// at the interpolated state. A fresh controller reproduces each one bit for bit.
TEST(ContinuousControl, ReportedGainsAreTheControllersGainsThere) {
  const Scenario sc = PaperScenario();
  SimOptions o = sc.sim;
  o.tolerance_check = false;
  const IrlSdreSpec spec;
  const sdre::Run run = Simulate(sc.model, spec, o);
  ASSERT_EQ(run.status, RunStatus::kRegulated) << run.message;
  const auto controller = MakeController(spec, sc.model);
  ModelEvaluator ev(sc.model);
  GainOutput g = MakeGainOutput(1, 2);
  for (std::size_t k = 0; k < run.t.size(); k += 7) {
    controller->Compute(run.t[k], run.x[k], ev.Sdc(run.t[k], run.x[k]), g);
    ASSERT_TRUE(g.ok());
    EXPECT_TRUE((g.K.array() == run.K[k].array()).all()) << "row " << k;
    EXPECT_EQ(run.u[k](0), -(run.K[k](0, 0) * run.x[k](0) + run.K[k](0, 1) * run.x[k](1)));
  }
}

// The cost is that of the reported trajectory: with more output points per step (refine 64
// against 4: trapz's error 256 times smaller) its trapz approximation converges to it, while the
// steps and the cost stay the same.
TEST(ContinuousControl, CostIsTheCostOfTheReportedTrajectory) {
  const Scenario sc = PaperScenario();
  SimOptions o = Tight(sc.sim);
  o.ode45.refine = 64;
  const sdre::Run fine = Simulate(sc.model, SdreSpec{}, o);
  o.ode45.refine = 4;
  const sdre::Run paper = Simulate(sc.model, SdreSpec{}, o);
  EXPECT_EQ(fine.stats.rhs_evaluations, paper.stats.rhs_evaluations);
  EXPECT_EQ(fine.cost, paper.cost);
  EXPECT_LT(std::abs(fine.cost_trapz - fine.cost), std::abs(paper.cost_trapz - paper.cost) / 100.0);
  EXPECT_NEAR(fine.cost_trapz, fine.cost, 1e-6);
}

// The tolerance check flags a cost that the integrator's accuracy decides: an uncontrolled,
// chaotic double pendulum at MATLAB's default tolerances.
TEST(ContinuousControl, ToleranceCheckWarnsAboutAnInaccurateTrajectory) {
  const std::string toml = R"toml(
name = "double_pendulum"
[constants]
g = 9.81
[model]
states = ["th1", "th2", "w1", "w2"]
inputs = ["u"]
A = [[0,0,1,0],[0,0,0,1],[0,0,0,0],[0,0,0,0]]
B = [[0],[0],[1],[0]]
f = ["w1", "w2",
 "(-g*3*sin(th1) - g*sin(th1-2*th2) - 2*sin(th1-th2)*(w2^2 + w1^2*cos(th1-th2))) / (3 - cos(2*th1-2*th2))",
 "(2*sin(th1-th2)*(2*w1^2 + 2*g*cos(th1) + w2^2*cos(th1-th2))) / (3 - cos(2*th1-2*th2))"]
[cost]
Q = [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]
R = [[1]]
[simulation]
x0 = [2.0, 2.5, 0.0, 0.0]
t_final = 20.0
[controllers.uncontrolled]
)toml";
  const Scenario sc = ParseScenario(toml, "double_pendulum.toml");
  const sdre::Run run = Simulate(sc.model, UncontrolledSpec{}, sc.sim);
  ASSERT_EQ(run.status, RunStatus::kNotRegulated) << run.message;
  ASSERT_TRUE(std::isfinite(run.cost_check));
  EXPECT_GT(std::abs(run.cost - run.cost_check), 0.01 * run.cost_check);
  ASSERT_FALSE(run.warnings.empty());
  EXPECT_THAT(run.warnings[0], HasSubstr("the cost depends on the integrator's accuracy"));
  // The paper's SDRE run is accurate at its tolerances: no warning, and the check agrees.
  const Scenario paper = PaperScenario();
  const sdre::Run sdre = Simulate(paper.model, SdreSpec{}, paper.sim);
  EXPECT_TRUE(sdre.warnings.empty());
  EXPECT_NEAR(sdre.cost, sdre.cost_check, 1e-3 * sdre.cost);
}

}  // namespace
}  // namespace sdre
