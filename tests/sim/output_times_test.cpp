// SimOptions::output_times (MATLAB's tspan vector): rows only at the requested times, from the
// integrator's continuous extension, with the integration itself unchanged.
#include <sdre/sim/simulate.hpp>

#include <sdre/io/scenario.hpp>
#include <sdre/linalg/care.hpp>
#include <sdre/sim/cost.hpp>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

namespace sdre {
namespace {

using ::testing::HasSubstr;

std::vector<double> Grid(double step, double to) {
  std::vector<double> t;
  const long n = std::lround(to / step);
  for (long i = 0; i <= n; ++i) t.push_back(static_cast<double>(i) * to / static_cast<double>(n));
  return t;
}

SimOptions Paper() {
  SimOptions o = PaperScenario().sim;
  o.tolerance_check = false;
  return o;
}

// The integration is the run's without output_times: same steps, evaluations, final state, cost.
void ExpectSameIntegration(const sdre::Run& a, const sdre::Run& b) {
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.stats.rhs_evaluations, b.stats.rhs_evaluations);
  EXPECT_EQ(a.stats.accepted_steps, b.stats.accepted_steps);
  EXPECT_EQ(a.stats.rejected_steps, b.stats.rejected_steps);
  EXPECT_EQ(a.stats.gain_updates, b.stats.gain_updates);
  EXPECT_EQ(a.t_end, b.t_end);
  EXPECT_EQ(a.x_end, b.x_end);
  if (std::isnan(b.cost)) EXPECT_TRUE(std::isnan(a.cost));
  else EXPECT_EQ(a.cost, b.cost);
}

// The paper's SDRE gain at x by the Schur method (not the controller's closed form).
Eigen::MatrixXd SchurGain(const Eigen::VectorXd& x) {
  Eigen::MatrixXd A(2, 2), B(2, 1);
  A << 1.0 - x(0) * x(0), 1.0, 1.0 + x(0) * x(1), -1.0;
  B << 1.0, 1.0;
  CareOptions o;
  o.method = CareMethod::kSchur;
  return SolveCare(A, B, Eigen::MatrixXd::Identity(2, 2), Eigen::MatrixXd::Identity(1, 1), o).K;
}

TEST(SimulateOutputTimes, ContinuousRowsAtTheRequestedTimesAndTheSameIntegration) {
  const Scenario sc = PaperScenario();
  const sdre::Run all = Simulate(sc.model, SdreSpec{}, Paper());
  SimOptions o = Paper();
  o.output_times = Grid(0.1, 10.0);
  const sdre::Run some = Simulate(sc.model, SdreSpec{}, o);
  ASSERT_EQ(some.status, RunStatus::kRegulated) << some.message;
  ExpectSameIntegration(some, all);
  ASSERT_EQ(some.t, o.output_times);
  EXPECT_EQ(some.x[0], o.x0);
  EXPECT_EQ(some.x.back(), some.x_end);
  // Against the same loop at 1e-10 (its own continuous extension, but steps 100 times smaller):
  // the rows are as accurate as the default run's own points.
  SimOptions tight = o;
  tight.ode45.rel_tol = 1e-10;
  tight.ode45.abs_tol = Eigen::VectorXd::Constant(1, 1e-12);
  const sdre::Run ref = Simulate(sc.model, SdreSpec{}, tight);
  std::vector<double> running;
  for (std::size_t k = 0; k < some.t.size(); ++k) {
    EXPECT_LE((some.x[k] - ref.x[k]).norm(), 2e-3) << "t = " << some.t[k];
    // The law at the row: the SDRE gain at the row's state, and u = -K x.
    EXPECT_LE((some.K[k] - SchurGain(some.x[k])).norm(), 1e-8 * SchurGain(some.x[k]).norm()) << "t = " << some.t[k];
    EXPECT_NEAR(some.u[k](0), -(some.K[k] * some.x[k])(0), 1e-14 * (1.0 + std::abs(some.u[k](0))));
    running.push_back(some.x[k].squaredNorm() + some.u[k].squaredNorm());
  }
  EXPECT_NEAR(some.cost_trapz, Trapz(some.t, running), 1e-12 * some.cost_trapz);
  EXPECT_EQ(some.stats.output_points, 101);

  // The default run's own times requested: its own rows again (the extension at its Refine points).
  o.output_times = all.t;
  const sdre::Run same = Simulate(sc.model, SdreSpec{}, o);
  ASSERT_EQ(same.t, all.t);
  for (std::size_t k = 0; k < all.t.size(); ++k) {
    EXPECT_LE((same.x[k] - all.x[k]).norm(), 1e-13) << "t = " << all.t[k];
    EXPECT_LE((same.K[k] - all.K[k]).norm(), 1e-10) << "t = " << all.t[k];
  }
  EXPECT_NEAR(same.cost_trapz, all.cost_trapz, 1e-12);
}

TEST(SimulateOutputTimes, HeldModesGiveOneRowWithTheLawAppliedFromThere) {
  const Scenario sc = PaperScenario();
  for (const Hold hold : {Hold::kInput, Hold::kGain}) {
    SCOPED_TRACE(std::string(NameOf(hold)));
    SimOptions o = Paper();
    o.control.mode = ControlMode::kSampled;
    o.control.period = 0.5;
    o.control.hold = hold;
    const sdre::Run all = Simulate(sc.model, SdreSpec{}, o);
    o.output_times = Grid(0.25, 10.0);
    const sdre::Run some = Simulate(sc.model, SdreSpec{}, o);
    ExpectSameIntegration(some, all);
    ASSERT_EQ(some.t, o.output_times);
    // The update rows of the default run: the second of the two rows at each t_j.
    auto after_update = [&](double t) {
      std::size_t last = 0;
      for (std::size_t k = 0; k < all.t.size(); ++k)
        if (all.t[k] <= t) last = k;
      return last;
    };
    for (std::size_t k = 0; k < some.t.size(); ++k) {
      const double t = some.t[k];
      const std::size_t j = after_update(std::floor(t / 0.5) * 0.5 == 10.0 ? 9.5 : std::floor(t / 0.5) * 0.5);
      // The gain is the one of the last update at or before t (at t_final: the one that acted up to it).
      EXPECT_EQ(some.K[k], all.K[j]) << "t = " << t;
      if (hold == Hold::kInput) EXPECT_EQ(some.u[k], all.u[j]) << "t = " << t;
      else EXPECT_NEAR(some.u[k](0), -(some.K[k] * some.x[k])(0), 1e-14 * (1.0 + std::abs(some.u[k](0))));
    }
  }
  SimOptions trig = Paper();
  trig.control.mode = ControlMode::kTriggered;
  trig.control.triggers.sdc = 0.05;
  const sdre::Run all = Simulate(sc.model, SdreSpec{}, trig);
  trig.output_times = Grid(0.05, 10.0);
  const sdre::Run some = Simulate(sc.model, SdreSpec{}, trig);
  ExpectSameIntegration(some, all);
  EXPECT_EQ(some.t, trig.output_times);
}

TEST(SimulateOutputTimes, FixedStepAndTheSameCost) {
  const Scenario sc = PaperScenario();
  SimOptions o = Paper();
  o.integrator = IntegratorKind::kRk4;
  o.fixed_step = 1e-3;
  const sdre::Run all = Simulate(sc.model, SdreSpec{}, o);
  o.output_times = Grid(0.05, 10.0);
  const sdre::Run some = Simulate(sc.model, SdreSpec{}, o);
  ExpectSameIntegration(some, all);
  ASSERT_EQ(some.t, o.output_times);
  // Where a requested time is a step's end the row is the default run's row there.
  for (std::size_t k = 0; k < some.t.size(); k += 20) {
    const std::size_t j = static_cast<std::size_t>(std::lround(some.t[k] / 1e-3));
    EXPECT_NEAR(all.t[j], some.t[k], 1e-12);
    EXPECT_LE((some.x[k] - all.x[j]).norm(), 1e-12) << "t = " << some.t[k];
  }
}

TEST(SimulateOutputTimes, RunThatStopsEarlyEndsWithItsLastGoodPoint) {
  // The uncontrolled paper plant escapes near t = 1.07.
  const Scenario sc = PaperScenario();
  const sdre::Run all = Simulate(sc.model, UncontrolledSpec{}, Paper());
  SimOptions o = Paper();
  o.output_times = Grid(0.1, 10.0);
  const sdre::Run some = Simulate(sc.model, UncontrolledSpec{}, o);
  ASSERT_EQ(some.status, RunStatus::kDiverged) << some.message;
  ExpectSameIntegration(some, all);
  ASSERT_GE(some.t.size(), 2u);
  EXPECT_EQ(some.t.back(), some.t_end);
  EXPECT_EQ(some.x.back(), some.x_end);
  for (std::size_t k = 0; k + 1 < some.t.size(); ++k) {
    EXPECT_EQ(some.t[k], o.output_times[k]);
    EXPECT_LT(some.t[k], some.t_end);
  }
  EXPECT_GT(some.t_end, o.output_times[some.t.size() - 2]);
  EXPECT_LT(some.t_end, o.output_times[some.t.size() - 1]);
}

TEST(SimulateOutputTimes, InvalidListsAreRefusedNamingOutputTimes) {
  const Scenario sc = PaperScenario();
  auto error = [&](std::vector<double> times) {
    SimOptions o = Paper();
    o.output_times = std::move(times);
    std::string why;
    EXPECT_FALSE(o.IsValid(2, &why));
    try {
      Simulate(sc.model, SdreSpec{}, o);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_THAT(error({0.0, 1.0, 1.0}), HasSubstr("output_times[2] = 1 does not follow output_times[1] = 1"));
  EXPECT_THAT(error({0.0, 2.0, 1.0}), HasSubstr("strictly increasing"));
  EXPECT_THAT(error({0.0, NAN}), HasSubstr("output_times[1] = nan is not finite"));
  EXPECT_THAT(error({-1.0, 1.0}), HasSubstr("output_times[0] = -1 lies outside [t0, t_final] = [0, 10]"));
  EXPECT_THAT(error({1.0, 10.5}), HasSubstr("output_times[1] = 10.5 lies outside"));
  std::string why;
  SimOptions ok = Paper();
  ok.output_times = {0.0, 10.0};
  EXPECT_TRUE(ok.IsValid(2, &why)) << why;
  EXPECT_EQ(std::string(error({0.0, 1.0, 1.0})).rfind("Simulate: output_times", 0), 0u);
}

}  // namespace
}  // namespace sdre
