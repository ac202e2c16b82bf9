// How a run that reaches t_final is classified (SimOptions::regulation_tolerance): by its final
// state, or by the trend of ||x|| over the last half of the run. Closed-form decays, the cart-pole
// that is still converging at t_final, and the cases the trend must never call regulated: limit
// cycles (Van der Pol), a steady offset, a growing oscillation.
#include <sdre/sim/simulate.hpp>

#include <sdre/io/scenario.hpp>
#include <sdre/io/sweep.hpp>
#include <sdre/sim/regulation.hpp>
#include <sdre/model/model.hpp>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

namespace sdre {
namespace {

using ::testing::HasSubstr;

SimOptions Tight(double x0, double t_final) {
  SimOptions o;
  o.x0 = Eigen::VectorXd::Constant(1, x0);
  o.t_final = t_final;
  o.ode45.rel_tol = 1e-10;
  o.ode45.abs_tol = Eigen::VectorXd::Constant(1, 1e-12);
  o.tolerance_check = false;
  return o;
}

// x' = -lambda x (+ u, which the uncontrolled controller leaves at 0): x(t) = x0 e^{-lambda t}.
Model Decay(double lambda) {
  Model m;
  m.num_states = 1;
  m.num_inputs = 1;
  m.A = MatrixFunction::Constant(Eigen::MatrixXd::Constant(1, 1, -lambda));
  m.B = MatrixFunction::Constant(Eigen::MatrixXd::Ones(1, 1));
  m.Q = MatrixFunction::Constant(Eigen::MatrixXd::Ones(1, 1));
  m.R = MatrixFunction::Constant(Eigen::MatrixXd::Ones(1, 1));
  return m;
}

bool Warned(const sdre::Run& run, const std::string& what) {
  for (const std::string& w : run.warnings)
    if (w.find(what) != std::string::npos) return true;
  return false;
}

TEST(SimulateRegulation, DecayingStateIsRegulatedByItsTrend) {
  // x(10) = 0.012 = 1.2 tol; the last twelfth's maximum x(55/6) = 0.012 e^{5 lambda / 6} = 0.0173
  // <= 2 tol; the maxima fall by e^{-2.5 lambda} = 0.33 per quarter.
  const double lambda = std::log(1.0 / 0.012) / 10.0;
  const sdre::Run run = Simulate(Decay(lambda), UncontrolledSpec{}, Tight(1.0, 10.0));
  EXPECT_NEAR(run.x_end(0), 0.012, 1e-9);
  EXPECT_EQ(run.status, RunStatus::kRegulated) << run.message;
  EXPECT_THAT(run.message, HasSubstr("converging: ||x(T)|| = 0.012 is 1.2x the tolerance 0.01"));
  // The reported rate is lambda (the maxima of a monotone decay are at the windows' starts).
  EXPECT_THAT(run.message, HasSubstr("falling at about 0.442 /s"));
  EXPECT_TRUE(Warned(run, "regulated by its trend")) << run.message;

  // Within the tolerance: regulated with no message.
  const sdre::Run done = Simulate(Decay(0.6), UncontrolledSpec{}, Tight(1.0, 10.0));
  EXPECT_EQ(done.status, RunStatus::kRegulated);
  EXPECT_TRUE(done.message.empty()) << done.message;
  EXPECT_FALSE(Warned(done, "trend"));

  // The same decay stopped earlier: x(T) = 3 tol, more than the multiple.
  const double t3 = std::log(1.0 / 0.03) / lambda;
  const sdre::Run early = Simulate(Decay(lambda), UncontrolledSpec{}, Tight(1.0, t3));
  EXPECT_EQ(early.status, RunStatus::kNotRegulated);
  EXPECT_THAT(early.message, HasSubstr("more than regulation_trend_multiple = 2x, so no trend counts"));

  // The trend switched off (multiple 1) or asked to fall faster than it does.
  SimOptions off = Tight(1.0, 10.0);
  off.regulation_trend_multiple = 1.0;
  EXPECT_EQ(Simulate(Decay(lambda), UncontrolledSpec{}, off).status, RunStatus::kNotRegulated);
  SimOptions steep = Tight(1.0, 10.0);
  steep.regulation_trend_decay = 0.2;  // e^{-2.5 lambda} = 0.33 > 0.2
  const sdre::Run slow = Simulate(Decay(lambda), UncontrolledSpec{}, steep);
  EXPECT_EQ(slow.status, RunStatus::kNotRegulated);
  EXPECT_THAT(slow.message, HasSubstr("not decaying clearly"));
}

TEST(SimulateRegulation, CartPoleStillConvergingAtTheEndIsRegulated) {
  Scenario sc = LoadScenario(std::string(SDRE_SCENARIO_DIR) + "/cart_pole.toml");
  sc.sim.x0 = Eigen::Vector4d(0.0, 1.0, 0.0, 0.0);
  sc.sim.tolerance_check = false;
  const sdre::Run run = Simulate(sc.model, SdreSpec{}, sc.sim);
  EXPECT_GT(run.x_end.norm(), 0.01);  // not within the tolerance at t_final
  EXPECT_LT(run.x_end.norm(), 0.02);
  EXPECT_EQ(run.status, RunStatus::kRegulated) << run.message;
  EXPECT_THAT(run.message, HasSubstr("converging"));
}

// Van der Pol, x1' = x2, x2' = -x1 + mu (1 - (x1/eps)^2) x2: the limit cycle of the unscaled
// oscillator scaled by eps (the scenario's model for eps = 1).
Model VanDerPol(double mu, double eps) {
  Model m;
  m.num_states = 2;
  m.num_inputs = 1;
  m.A = [mu, eps](const Eigen::VectorXd& x) {
    Eigen::MatrixXd a(2, 2);
    a << 0.0, 1.0, -1.0, mu * (1.0 - (x(0) / eps) * (x(0) / eps));
    return a;
  };
  m.B = MatrixFunction::Constant((Eigen::MatrixXd(2, 1) << 0.0, 1.0).finished());
  m.Q = MatrixFunction::Constant(Eigen::MatrixXd::Identity(2, 2));
  m.R = MatrixFunction::Constant(Eigen::MatrixXd::Identity(1, 1));
  return m;
}

TEST(SimulateRegulation, LimitCyclesAreNeverRegulated) {
  const Scenario sc = LoadScenario(std::string(SDRE_SCENARIO_DIR) + "/van_der_pol.toml");
  SimOptions o = sc.sim;
  o.tolerance_check = false;
  const sdre::Run run = Simulate(sc.model, UncontrolledSpec{}, o);
  EXPECT_EQ(run.status, RunStatus::kNotRegulated);
  EXPECT_THAT(run.message, HasSubstr("no trend counts"));

  // The cycle scaled so that ||x|| on it stays within [1.15, 2.1] tol, run to many final times
  // (so every phase of the cycle ends a run), relaxation oscillations (mu = 4) included: the
  // final state is never within the tolerance, and the trend never counts.
  int trend_refusals = 0;
  for (const double mu : {1.0, 2.0, 4.0}) {
    for (double t_final = 4.0; t_final <= 40.0; t_final += 0.7) {
      SimOptions v;
      v.x0 = Eigen::Vector2d(2 * 0.0075, 0.0);
      v.t_final = t_final;
      v.tolerance_check = false;
      const sdre::Run r = Simulate(VanDerPol(mu, 0.0075), UncontrolledSpec{}, v);
      SCOPED_TRACE("mu = " + std::to_string(mu) + ", t_final = " + std::to_string(t_final));
      if (r.x_end.norm() <= 0.01) continue;  // an early final time on the way to the cycle
      EXPECT_EQ(r.status, RunStatus::kNotRegulated) << r.message;
      EXPECT_THAT(r.message, ::testing::Not(HasSubstr("converging")));
      if (r.message.find("not decaying") != std::string::npos) ++trend_refusals;
    }
  }
  EXPECT_GT(trend_refusals, 10);  // the windows' maxima were looked at, and refused
}

TEST(SimulateRegulation, SteadyOffsetAndGrowingOscillationAreNotRegulated) {
  // x' = -(x - c) with the plant's own f: x -> c = 1.5 tol.
  Model offset = Decay(1.0);
  offset.f = [](const Eigen::VectorXd& x) { return Eigen::VectorXd::Constant(1, -(x(0) - 0.015)); };
  const sdre::Run flat = Simulate(offset, UncontrolledSpec{}, Tight(1.0, 10.0));
  EXPECT_NEAR(flat.x_end(0), 0.015 + 0.985 * std::exp(-10.0), 1e-9);
  EXPECT_EQ(flat.status, RunStatus::kNotRegulated);
  EXPECT_THAT(flat.message, HasSubstr("not decaying clearly"));
  EXPECT_THAT(flat.message, HasSubstr("a steady offset"));

  // x' = [[s, w], [-w, s]] x: ||x|| = ||x0|| e^{s t}, rotating; ends at 1.5 tol.
  Model grow;
  grow.num_states = 2;
  grow.num_inputs = 1;
  grow.A = MatrixFunction::Constant((Eigen::MatrixXd(2, 2) << 0.05, 3.0, -3.0, 0.05).finished());
  grow.B = MatrixFunction::Constant((Eigen::MatrixXd(2, 1) << 0.0, 1.0).finished());
  grow.Q = MatrixFunction::Constant(Eigen::MatrixXd::Identity(2, 2));
  grow.R = MatrixFunction::Constant(Eigen::MatrixXd::Identity(1, 1));
  SimOptions o = Tight(0.0, 10.0);
  o.x0 = Eigen::Vector2d(0.015 * std::exp(-0.5), 0.0);
  const sdre::Run up = Simulate(grow, UncontrolledSpec{}, o);
  EXPECT_NEAR(up.x_end.norm(), 0.015, 1e-9);
  EXPECT_EQ(up.status, RunStatus::kNotRegulated);
  EXPECT_THAT(up.message, HasSubstr("not decaying steadily"));
}

TEST(SimulateRegulation, TrendOptionsAreValidatedByName) {
  SimOptions o = Tight(1.0, 10.0);
  std::string why;
  o.regulation_trend_multiple = 0.5;
  EXPECT_FALSE(o.IsValid(1, &why));
  EXPECT_THAT(why, HasSubstr("regulation_trend_multiple"));
  o = Tight(1.0, 10.0);
  o.regulation_trend_decay = 1.0;
  EXPECT_FALSE(o.IsValid(1, &why));
  EXPECT_THAT(why, HasSubstr("regulation_trend_decay"));
}

// scenario-bad_success-10 (tests/reproducers): x0 = (1e6, 1e150) ended `regulated` at 6e134,
// since tol grew with ||x0|| without bound. Here the closed form x(T) = x0 e^{-lambda T} ends at
// 1e-3 x0 = 1e147, within 0.01 ||x0|| = 1e148 but far from small: not regulated, and the message
// names the tolerance (0.01 x 1e6) and the key that caps it.
TEST(SimulateRegulation, HugeStartIsNotRegulatedAtAHugeFinalState) {
  const double lambda = std::log(1e3) / 10.0;
  const sdre::Run run = Simulate(Decay(lambda), UncontrolledSpec{}, Tight(1e150, 10.0));
  EXPECT_NEAR(run.x_end(0) / 1e147, 1.0, 1e-6);
  EXPECT_EQ(run.status, RunStatus::kNotRegulated) << run.message;
  EXPECT_THAT(run.message, HasSubstr("the tolerance 1e+04"));
  EXPECT_THAT(run.message, HasSubstr("regulation_scale_max"));
}

// Between 1 and regulation_scale_max the tolerance is relative to ||x0|| as before (the same
// decay by 1e-3 from 1e5 ends at 100 <= 0.01 x 1e5); with regulation_scale_max = 1 it is
// absolute, 0.01; and below ||x0|| = 1 it is absolute whatever the cap.
TEST(SimulateRegulation, ToleranceIsRelativeOnlyBetweenOneAndTheCap) {
  const double lambda = std::log(1e3) / 10.0;
  EXPECT_EQ(Simulate(Decay(lambda), UncontrolledSpec{}, Tight(1e5, 10.0)).status, RunStatus::kRegulated);
  SimOptions absolute = Tight(1e5, 10.0);
  absolute.regulation_scale_max = 1.0;
  EXPECT_DOUBLE_EQ(absolute.RegulationTolerance(), 1e-2);
  const sdre::Run strict = Simulate(Decay(lambda), UncontrolledSpec{}, absolute);
  EXPECT_EQ(strict.status, RunStatus::kNotRegulated) << strict.message;
  EXPECT_THAT(strict.message, HasSubstr("the tolerance 0.01"));
  // From 0.5 to 0.009: regulated by the final state itself (tol = 0.01, not 0.01 x 0.5), so
  // without the trend's warning.
  const double slow = std::log(0.5 / 0.009) / 10.0;
  const sdre::Run small = Simulate(Decay(slow), UncontrolledSpec{}, Tight(0.5, 10.0));
  EXPECT_NEAR(small.x_end(0), 0.009, 1e-9);
  EXPECT_EQ(small.status, RunStatus::kRegulated) << small.message;
  EXPECT_FALSE(Warned(small, "regulated by its trend")) << small.message;
  std::string why;
  absolute.regulation_scale_max = 0.5;
  EXPECT_FALSE(absolute.IsValid(1, &why));
  EXPECT_THAT(why, HasSubstr("regulation_scale_max must be finite and >= 1"));
}

// Issue 23, item 4: a ball and beam reached omega = -2768 rad/s and ended `controller_failed`
// ("nearly not stabilizable"). Here x1'' = x1^3 + u / (1 + x1^6) with |u| <= 1 from x1 = 3 at
// rest must escape whatever the controller does (x1'' >= 27 - 1 > 0 there, and x1^3 grows
// faster than any bounded input can oppose), and SDRE's pair (A(x), B(x)) becomes nearly
// uncontrollable as B -> 0: the CARE fails at a state far past the divergence bound. That is a
// divergence, with the controller's cause kept and both said in the message.
TEST(SimulateRegulation, ControllerFailingAfterABlowUpIsDiverged) {
  const Scenario sc = ParseScenario(R"toml(
[model]
states = ["x1", "x2"]
inputs = ["u"]
A = [[0, 1], ["x1^2", 0]]
B = [[0], ["1/(1 + x1^6)"]]
u_min = [-1]
u_max = [1]
[cost]
Q = [[1, 0], [0, 1]]
R = [[1]]
[simulation]
x0 = [3.0, 0.0]
t_final = 10.0
tolerance_check = false
[controllers.sdre]
)toml", "escape.toml");
  const sdre::Run run = Simulate(sc.model, sc.controllers.front(), sc.sim);
  const double bound = sc.sim.divergence_ratio * 3.0;
  ASSERT_GT(run.x_end.norm(), bound) << run.message;
  EXPECT_LT(run.t_end, sc.sim.t_final);
  EXPECT_EQ(run.status, RunStatus::kDiverged) << run.message;
  EXPECT_EQ(run.cause.Name().rfind("care.", 0), 0u) << run.cause.Name();
  EXPECT_THAT(run.message, HasSubstr("diverged: the state grew past the divergence bound before the controller failed"));
  EXPECT_THAT(run.message, HasSubstr("sdre: no gain at"));
  EXPECT_EQ(run.cost_status, CostStatus::kDiverged);
  EXPECT_TRUE(std::isinf(run.cost));
  // The trajectory up to there is the escape: x1 increasing all along (independent of the gain).
  for (std::size_t j = 1; j < run.x.size(); ++j) EXPECT_GE(run.x[j](0), run.x[j - 1](0)) << j;
}

// The other side of the rule: a controller that fails at a moderate state (B(x0) = 0 with A
// unstable: no gain exists at t0) is a controller failure, not a divergence.
TEST(SimulateRegulation, ControllerFailingAtAModerateStateIsAControllerFailure) {
  const Scenario sc = ParseScenario(R"toml(
[model]
states = ["x"]
inputs = ["u"]
A = [[1]]
B = [["x - 2"]]
[cost]
Q = [[1]]
R = [[1]]
[simulation]
x0 = [2.0]
t_final = 1.0
tolerance_check = false
[controllers.sdre]
)toml", "stuck.toml");
  const sdre::Run run = Simulate(sc.model, sc.controllers.front(), sc.sim);
  EXPECT_EQ(run.status, RunStatus::kControllerFailed) << run.message;
  EXPECT_EQ(run.cause.Name().rfind("care.", 0), 0u) << run.cause.Name();
  EXPECT_LE(run.x_end.norm(), 2.0 * sc.sim.divergence_ratio);
}

// ---- one rule: Simulate's verdict, --strict (status) and the sweep's outcome -----------------

// x1' = -a x1 + x2, x2' = -a x2 from (0, 1): x = e^{-a t} (t, 1), a transient that peaks at
// t = 1 / a and then decays, slowly at first.
Model Transient(double a) {
  Model m;
  m.num_states = 2;
  m.num_inputs = 1;
  Eigen::Matrix2d A;
  A << -a, 1.0, 0.0, -a;
  m.A = MatrixFunction::Constant(A);
  m.B = MatrixFunction::Constant(Eigen::Vector2d(0.0, 1.0));
  m.Q = MatrixFunction::Constant(Eigen::MatrixXd::Identity(2, 2));
  m.R = MatrixFunction::Constant(Eigen::MatrixXd::Ones(1, 1));
  return m;
}

TEST(SimulateRegulation, TheSweepsConvergingIsTheRunsOwnVerdict) {
  // ||x|| = e^{-t/5} sqrt(1 + t^2) on [0, 10]. The sweep's former rule (the peak over the last
  // fifth below 0.9 x the peak over the fifth before: ||x(8)|| / ||x(6)|| = 0.889) called this
  // run "converging", while its own verdict is that ||x|| does not decay clearly: the maxima of
  // the last half's windows fall by ||x(7.5)|| / ||x(5)|| = 0.90 > regulation_trend_decay.
  SimOptions o;
  o.x0 = Eigen::Vector2d(0.0, 1.0);
  o.t_final = 10.0;
  o.ode45.rel_tol = 1e-10;
  o.ode45.abs_tol = Eigen::Vector2d::Constant(1e-12);
  o.tolerance_check = false;
  const sdre::Run run = Simulate(Transient(0.2), UncontrolledSpec{}, o);
  ASSERT_EQ(run.status, RunStatus::kNotRegulated) << run.message;
  // The former rule, computed here from the rows, said converging.
  double before = 0.0, last = 0.0;
  for (std::size_t j = 0; j < run.t.size(); ++j) {
    if (run.t[j] >= 6.0 && run.t[j] < 8.0) before = std::max(before, run.x[j].norm());
    if (run.t[j] >= 8.0) last = std::max(last, run.x[j].norm());
  }
  ASSERT_LT(last, 0.9 * before);
  EXPECT_FALSE(run.converging);
  EXPECT_EQ(SweepOutcome(run), "not_regulated");

  // A decay stopped while still above the trend's multiple: converging, by the run and the sweep.
  const double lambda = std::log(1.0 / 0.012) / 10.0;
  const sdre::Run early = Simulate(Decay(lambda), UncontrolledSpec{}, Tight(1.0, std::log(1.0 / 0.03) / lambda));
  ASSERT_EQ(early.status, RunStatus::kNotRegulated) << early.message;
  EXPECT_TRUE(early.converging);
  EXPECT_EQ(SweepOutcome(early), "converging");
  // And a regulated run is never converging.
  const sdre::Run done = Simulate(Decay(lambda), UncontrolledSpec{}, Tight(1.0, 10.0));
  EXPECT_EQ(done.status, RunStatus::kRegulated);
  EXPECT_FALSE(done.converging);
}

// The rule on a spiral into the origin, a limit cycle and a growing spiral: ||x|| rises and falls
// in each turn, the envelope decides.
TEST(RegulationRule, SpiralsAreJudgedByTheirEnvelope) {
  const auto verdict = [](double decay) {
    SimOptions o;
    o.x0 = Eigen::Vector2d(1.0, 0.0);
    o.t0 = 0.0;
    o.t_final = 20.0;
    RegulationTrend trend(o.t0, o.t_final);
    Eigen::Vector2d x;
    for (int i = 0; i <= 2000; ++i) {
      const double t = 0.01 * i;
      x << std::exp(-decay * t) * std::cos(3.0 * t), 0.3 * std::exp(-decay * t) * std::sin(3.0 * t);
      trend.Add(t, x.data(), 2);
    }
    return JudgeRegulation(trend.maxima(), o.t_final, x, o);
  };
  const RegulationVerdict in = verdict(0.15);
  EXPECT_FALSE(in.regulated);
  EXPECT_TRUE(in.converging) << in.message;
  const RegulationVerdict cycle = verdict(0.0);
  EXPECT_FALSE(cycle.regulated);
  EXPECT_FALSE(cycle.converging) << "a limit cycle is not converging";
  EXPECT_THAT(cycle.message, HasSubstr("more than regulation_trend_multiple"));
  EXPECT_FALSE(verdict(-0.05).converging);
  // Fast enough to end within the tolerance's multiple: regulated by the trend.
  const RegulationVerdict fast = verdict(0.22);
  EXPECT_TRUE(fast.regulated && fast.by_trend) << fast.message;
  EXPECT_FALSE(fast.converging);
}

}  // namespace
}  // namespace sdre
