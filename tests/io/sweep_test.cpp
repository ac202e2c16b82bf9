// The sweep: its points, its independence from the thread count, each point equal to the single
// run it stands for, and its refusals.
#include <sdre/io/sweep.hpp>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>

namespace sdre {
namespace {

using testing::HasSubstr;

// The mismatch scenario of scenarios/van_der_pol_mismatch.toml, shortened, with its [constants].
const char* kMismatch = R"toml(name = "vdp"
[constants]
mu = 1.0
mu_plant = 1.5
gain_plant = 0.8
[model]
states = ["x1", "x2"]
inputs = ["u"]
A = [[0, 1], [-1, "mu*(1 - x1^2)"]]
B = [[0], [1]]
f = ["x2", "-x1 + mu_plant*(1 - x1^2)*x2"]
g = [[0], ["gain_plant"]]
[cost]
Q = [[1, 0], [0, 1]]
R = [[1]]
[simulation]
x0 = [2.0, 0.0]
t_final = 5.0
[controllers.sdre]
[controllers.uncontrolled]
)toml";

SweepResult Sweep(const std::string& text, SweepPlan plan, int threads) {
  const Scenario base = ParseScenario(text, "vdp.toml");
  ResolveSweep(plan, base, "test");
  SweepOptions o;
  o.threads = threads;
  return RunSweep(base, plan, [&](const auto& c) { return ParseScenario(text, "vdp.toml", c); }, o);
}

TEST(SweepAxes, GridEndsAreExactAndErrorsNameTheFlag) {
  const SweepAxis a = ParseAxisRange("x1", "-5:5:101", "--axis");
  ASSERT_EQ(a.values.size(), 101u);
  EXPECT_EQ(a.values.front(), -5.0);
  EXPECT_EQ(a.values.back(), 5.0);
  EXPECT_EQ(a.values[50], 0.0);
  EXPECT_EQ(ParseAxisRange("x1", "2:3:1", "--axis").values, std::vector<double>{2.0});
  EXPECT_EQ(ParseAxisRange("seed", "3:5", "--seeds").values, (std::vector<double>{3, 4, 5}));
  EXPECT_THAT([] { ParseAxisRange("x1", "1:0:3", "--axis"); }, testing::ThrowsMessage<SweepError>(HasSubstr("FROM must be < TO")));
  EXPECT_THAT([] { ParseAxisRange("x1", "0:1:0", "--axis"); }, testing::ThrowsMessage<SweepError>(HasSubstr("POINTS must be >= 1")));
  EXPECT_THAT([] { ParseAxisRange("x1", "0:1", "--axis"); }, testing::ThrowsMessage<SweepError>(HasSubstr("--axis: 'x1=0:1'")));
  EXPECT_THAT([] { ParseAxisRange("seed", "5:3", "--seeds"); }, testing::ThrowsMessage<SweepError>(HasSubstr("0 <= A <= B")));
}

TEST(SweepPlan, FirstAxisSlowestAndSamplesInTheBox) {
  SweepPlan plan;
  plan.axes = {GridAxis("x1", 0, 1, 2, "t"), GridAxis("x2", 0, 2, 3, "t")};
  ASSERT_EQ(plan.Points(), 6u);
  EXPECT_EQ(plan.PointValues(0), (std::vector<double>{0, 0}));
  EXPECT_EQ(plan.PointValues(1), (std::vector<double>{0, 1}));
  EXPECT_EQ(plan.PointValues(3), (std::vector<double>{1, 0}));
  EXPECT_EQ(plan.PointValues(5), (std::vector<double>{1, 2}));
  plan.samples = 50;
  ASSERT_EQ(plan.Points(), 50u);
  for (std::size_t p = 0; p < 50; ++p) {
    const std::vector<double> v = plan.PointValues(p);
    EXPECT_GE(v[0], 0.0);
    EXPECT_LT(v[0], 1.0);
    EXPECT_GE(v[1], 0.0);
    EXPECT_LT(v[1], 2.0);
    EXPECT_EQ(v, plan.PointValues(p));  // a point's values depend on nothing else
  }
  EXPECT_NE(plan.PointValues(0), plan.PointValues(1));
}

// Every point is the run `sdre run --x0 ...` makes; threads change nothing, byte for byte.
TEST(Sweep, PointsAreSingleRunsAndThreadsChangeNothing) {
  SweepPlan plan;
  plan.axes = {GridAxis("x2", -1, 1, 3, "t"), GridAxis("x1", -2, 2, 3, "t")};  // given out of order
  const SweepResult one = Sweep(kMismatch, plan, 1);
  const SweepResult two = Sweep(kMismatch, plan, 2);
  const SweepResult three = Sweep(kMismatch, plan, 3);
  EXPECT_EQ(SweepCsv(one), SweepCsv(two));
  EXPECT_EQ(SweepCsv(one), SweepCsv(three));
  ASSERT_EQ(one.axis_names, (std::vector<std::string>{"x1", "x2"}));  // the model's order
  ASSERT_EQ(one.rows.size(), 18u);
  const Scenario base = ParseScenario(kMismatch, "vdp.toml");
  for (std::size_t p : {0u, 4u, 8u}) {
    Scenario sc = base;
    sc.sim.x0 << one.points[p][0], one.points[p][1];
    const std::vector<sdre::Run> runs = RunScenario(sc);
    for (std::size_t c = 0; c < runs.size(); ++c) {
      const SweepRow& row = one.rows[p * 2 + c];
      EXPECT_EQ(row.controller, runs[c].controller);
      EXPECT_EQ(row.status, ToString(runs[c].status));
      EXPECT_EQ(row.cost, runs[c].cost);  // bit for bit
      EXPECT_EQ(row.cost_trapz, runs[c].cost_trapz);
      EXPECT_EQ(row.rhs_evaluations, runs[c].stats.rhs_evaluations);
      EXPECT_EQ(row.cost_status, NameOf(runs[c].cost_status));
    }
  }
  EXPECT_THAT(SweepCsv(one), HasSubstr("point,x1,x2,controller,status,outcome,cause,cost_trapz,cost,cost_status,t_end"));
}

// A constant's point is the file with that constant written into it.
TEST(Sweep, ConstantPointsAreTheFileWithTheConstantChanged) {
  SweepPlan plan;
  plan.axes = {GridAxis("mu_plant", 0.5, 2.0, 4, "t")};
  plan.controllers = {"sdre"};
  const SweepResult r = Sweep(kMismatch, plan, 2);
  ASSERT_EQ(r.rows.size(), 4u);
  for (std::size_t p = 0; p < 4; ++p) {
    std::string text = kMismatch;
    const std::string from = "mu_plant = 1.5";
    char value[64];
    std::snprintf(value, sizeof value, "mu_plant = %.17g", r.points[p][0]);
    text.replace(text.find(from), from.size(), value);
    const Scenario sc = ParseScenario(text, "edited.toml");
    const sdre::Run run = Simulate(sc.model, sc.controllers[0], sc.sim);
    EXPECT_EQ(r.rows[p].cost, run.cost) << "mu_plant = " << r.points[p][0];
  }
  // The plant changed: the costs differ along the axis.
  EXPECT_NE(r.rows[0].cost, r.rows[3].cost);
}

TEST(Sweep, RefusalsNameTheAxis) {
  const Scenario base = ParseScenario(kMismatch, "vdp.toml");
  SweepPlan plan;
  plan.axes = {GridAxis("x3", 0, 1, 2, "t")};
  EXPECT_THAT([&] { ResolveSweep(plan, base, "--axis"); },
              testing::ThrowsMessage<SweepError>(HasSubstr("unknown axis 'x3': not a state (x1, x2), a constant of [constants] (gain_plant, mu, mu_plant) or seed")));
  plan.axes = {SeedAxis(1, 3, "t")};
  EXPECT_THAT([&] { ResolveSweep(plan, base, "--seeds"); },
              testing::ThrowsMessage<SweepError>(HasSubstr("a seed axis needs the irl_sdre controller")));
  plan.axes = {GridAxis("x1", 0, 1, 2000, "t"), GridAxis("x2", 0, 1, 1000, "t")};
  EXPECT_THAT([&] { ResolveSweep(plan, base, "sdre sweep"); },
              testing::ThrowsMessage<SweepError>(HasSubstr("2000000 points exceed the limit of 1000000")));
  plan.force = true;
  EXPECT_NO_THROW(ResolveSweep(plan, base, "sdre sweep"));
  EXPECT_THAT([&] { ParseScenario(kMismatch, "vdp.toml", {{"nu", 1.0}}); },
              testing::ThrowsMessage<ScenarioError>(HasSubstr("has no constant 'nu'")));
}

TEST(SweepTable, ReadFromTheFileWithPlaces) {
  const std::string text = std::string(kMismatch) +
                           "[sweep]\nx1 = {from = -1, to = 1, points = 3}\nmu_plant = [1.0, 2.0]\ncontrollers = [\"sdre\"]\n";
  const Scenario s = ParseScenario(text, "vdp.toml");
  ASSERT_TRUE(s.sweep.has_value());
  SweepPlan plan = *s.sweep;
  ResolveSweep(plan, s, "vdp.toml: [sweep]");
  EXPECT_EQ(plan.Points(), 6u);
  EXPECT_EQ(plan.axes[0].name, "x1");
  EXPECT_EQ(plan.axes[1].name, "mu_plant");
  EXPECT_THAT([&] { ParseScenario(std::string(kMismatch) + "[sweep]\nx9 = [1.0]\n", "vdp.toml"); },
              testing::ThrowsMessage<ScenarioError>(HasSubstr("vdp.toml:22:6: [sweep].x9: unknown key")));
  EXPECT_THAT([&] { ParseScenario(std::string(kMismatch) + "[sweep]\nx1 = {from = 1, to = 0, points = 3}\n", "vdp.toml"); },
              testing::ThrowsMessage<ScenarioError>(HasSubstr("FROM must be < TO")));
}

TEST(SweepOutcome, StillConvergingIsNotAFailure) {
  // The outcome is the run's own verdict (Run::converging, the rule for regulated computes it:
  // tests/sim/regulation_test.cpp), never a second rule over the rows.
  sdre::Run run;
  run.status = RunStatus::kNotRegulated;
  run.converging = true;
  EXPECT_EQ(SweepOutcome(run), "converging");
  run.converging = false;
  EXPECT_EQ(SweepOutcome(run), "not_regulated");
  run.status = RunStatus::kDiverged;
  EXPECT_EQ(SweepOutcome(run), "diverged");
}

TEST(Sweep, TimeBudgetMarksPointsNotRun) {
  SweepPlan plan;
  plan.axes = {GridAxis("x1", -2, 2, 400, "t")};
  plan.controllers = {"sdre"};
  const Scenario base = ParseScenario(kMismatch, "vdp.toml");
  ResolveSweep(plan, base, "test");
  SweepOptions o;
  o.threads = 1;
  o.max_time = 1e-6;
  const SweepResult r = RunSweep(base, plan, [&](const auto& c) { return ParseScenario(kMismatch, "vdp.toml", c); }, o);
  EXPECT_GT(r.not_run, 0u);
  EXPECT_THAT(SweepCsv(r), HasSubstr(",sdre,not_run,not_run,"));
  EXPECT_THAT(SweepSummaryJson(r, plan, "vdp"), HasSubstr("\"not_run\": "));
}

}  // namespace
}  // namespace sdre

namespace sdre {
namespace {

// A sweep of scenarios/maglev.toml (current-limited, a fast loop) over initial states: no row has a
// negative cost, a row whose cost may be more than 1 % off says in_doubt in sweep.csv, and
// summary.json counts those points and keeps them out of the cost statistics.
TEST(SweepCost, MaglevHasNoNegativeCostAndCountsPointsInDoubt) {
  const std::string path = std::string(SDRE_SCENARIO_DIR) + "/maglev.toml";
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  const Scenario base = ParseScenario(text.str(), path);
  SweepPlan plan;
  plan.axes = {GridAxis("p", -2.0, 2.0, 3, "t"), GridAxis("v", -200.0, 200.0, 5, "t")};
  plan.controllers = {"sdre"};
  ResolveSweep(plan, base, "test");
  SweepOptions o;
  o.threads = 2;
  const SweepResult r = RunSweep(base, plan, [&](const auto& c) { return ParseScenario(text.str(), path, c); }, o);
  ASSERT_EQ(r.rows.size(), 15u);
  std::size_t regulated = 0, doubtful = 0;
  double lowest = std::numeric_limits<double>::infinity();
  for (const SweepRow& row : r.rows) {
    SCOPED_TRACE("point " + std::to_string(row.point));
    if (row.status != "regulated") continue;
    ++regulated;
    EXPECT_GE(row.cost, 0.0);
    EXPECT_THAT(row.cost_status, testing::AnyOf("ok", "in_doubt"));
    if (row.cost_status == "in_doubt") ++doubtful;
    else lowest = std::min(lowest, row.cost);
  }
  ASSERT_GT(regulated, 0u);
  const std::string csv = SweepCsv(r);
  EXPECT_THAT(csv, HasSubstr(",cost_status,"));
  const nlohmann::json s = nlohmann::json::parse(SweepSummaryJson(r, plan, "maglev"))["controllers"]["sdre"];
  EXPECT_EQ(s["cost_in_doubt"].get<std::size_t>(), doubtful);
  EXPECT_EQ(s["cost_points"].get<std::size_t>() + doubtful, s["regulated"].get<std::size_t>());
  if (regulated > doubtful) {
    EXPECT_GE(s["cost_min"].get<double>(), 0.0);
    EXPECT_EQ(s["cost_min"].get<double>(), lowest) << "the statistics leave the points in doubt out";
  }
  EXPECT_EQ(s["first_cost_in_doubt"].size(), std::min<std::size_t>(5, doubtful));
}

}  // namespace
}  // namespace sdre
