#include <sdre/sim/simulate.hpp>

#include <sdre/io/scenario.hpp>
#include <sdre/model/model.hpp>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace sdre {
namespace {

using ::testing::HasSubstr;

// Independent references (docs/paper-reproduction.md): an independent implementation of MATLAB's
// ode45 on the paper's SDRE closed loop, and the true cost cross-checked with DOP853.
constexpr double kPaperSdreTrapzCost = 9.2113285;
constexpr double kTrueSdreCost = 9.1956177223;
constexpr double kUncontrolledEscapeTime = 1.073239068;

struct TraceRow {
  double t, x1, x2, K1, K2, u;
};

// tests/data/paper_sdre_ode45_trace.csv: columns t,x1,x2,K1,K2,u, produced by an independent
// implementation of MATLAB's ode45 at MATLAB's defaults on the paper's SDRE closed loop.
std::vector<TraceRow> ReadReferenceTrace() {
  const std::string path = std::string(SDRE_TEST_DATA_DIR) + "/paper_sdre_ode45_trace.csv";
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path);
  std::string line;
  std::getline(in, line);
  if (line != "t,x1,x2,K1,K2,u") throw std::runtime_error("unexpected header in " + path + ": " + line);
  std::vector<TraceRow> rows;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::istringstream ls(line);
    std::string cell;
    std::vector<double> v;
    while (std::getline(ls, cell, ',')) v.push_back(std::stod(cell));
    if (v.size() != 6) throw std::runtime_error("bad row in " + path + ": " + line);
    rows.push_back({v[0], v[1], v[2], v[3], v[4], v[5]});
  }
  return rows;
}

bool Close(double a, double b) { return std::abs(a - b) <= std::max(1e-12, 1e-8 * std::abs(b)); }

double Deviation(double a, double b) { return std::abs(a - b) / std::max(1e-4, std::abs(b)); }

// -------------------------------------------------------------------------------------------
// a. The paper's SDRE at defaults reproduces the independent trace.

TEST(SimulatePaperSdre, MatchesIndependentOde45TraceAndCounts) {
  const Scenario sc = PaperScenario();
  const sdre::Run run = Simulate(sc.model, SdreSpec{}, sc.sim);

  EXPECT_EQ(run.status, RunStatus::kRegulated) << run.message;
  EXPECT_TRUE(run.cause.none());
  EXPECT_EQ(run.controller, "sdre");
  EXPECT_EQ(run.stats.output_points, 97);
  EXPECT_EQ(run.stats.rhs_evaluations, 151);
  EXPECT_EQ(run.stats.accepted_steps, 24);
  EXPECT_EQ(run.stats.rejected_steps, 1);
  // One CARE solve per right-hand-side evaluation plus one per output point inside a step (3 of
  // the 4 per step): a step's end reuses the gain of its last (FSAL) evaluation, there exactly.
  ASSERT_NE(run.Find("care_solves"), nullptr);
  EXPECT_EQ(run.Find("care_solves")->value, 151 + 3 * 24);
  EXPECT_EQ(run.Find("irl_calls"), nullptr);
  EXPECT_EQ(run.stats.gain_updates, 151);

  EXPECT_NEAR(std::round(run.cost_trapz * 1e4) / 1e4, 9.2113, 1e-12);
  EXPECT_NEAR(run.cost_trapz, kPaperSdreTrapzCost, 1e-6);

  const std::vector<TraceRow> ref = ReadReferenceTrace();
  ASSERT_EQ(ref.size(), 97u);
  ASSERT_EQ(run.t.size(), ref.size());
  ASSERT_EQ(run.x.size(), ref.size());
  ASSERT_EQ(run.K.size(), ref.size());
  ASSERT_EQ(run.u.size(), ref.size());
  double max_dev = 0.0;
  for (std::size_t k = 0; k < ref.size(); ++k) {
    SCOPED_TRACE("output row " + std::to_string(k));
    ASSERT_EQ(run.x[k].size(), 2);
    ASSERT_EQ(run.K[k].rows(), 1);
    ASSERT_EQ(run.K[k].cols(), 2);
    ASSERT_EQ(run.u[k].size(), 1);
    const double got[6] = {run.t[k], run.x[k](0), run.x[k](1), run.K[k](0, 0), run.K[k](0, 1), run.u[k](0)};
    const double want[6] = {ref[k].t, ref[k].x1, ref[k].x2, ref[k].K1, ref[k].K2, ref[k].u};
    const char* names[6] = {"t", "x1", "x2", "K1", "K2", "u"};
    for (int c = 0; c < 6; ++c) {
      EXPECT_TRUE(Close(got[c], want[c])) << names[c] << ": got " << got[c] << ", reference " << want[c];
      max_dev = std::max(max_dev, Deviation(got[c], want[c]));
    }
  }
  RecordProperty("max_trace_deviation", std::to_string(max_dev));
  std::printf("[ info     ] max relative deviation from the reference trace: %.3g\n", max_dev);

  EXPECT_DOUBLE_EQ(run.t_end, 10.0);
  EXPECT_EQ(run.x_end, run.x.back());
}

// -------------------------------------------------------------------------------------------
// b. The true cost (running cost integrated as a state).

TEST(SimulatePaperSdre, TrueCostAtTightTolerancesMatchesIndependentReference) {
  const Scenario sc = PaperScenario();
  SimOptions o = sc.sim;
  o.ode45.rel_tol = 1e-10;
  o.ode45.abs_tol = Eigen::VectorXd::Constant(1, 1e-12);
  const sdre::Run run = Simulate(sc.model, SdreSpec{}, o);
  ASSERT_EQ(run.status, RunStatus::kRegulated) << run.message;
  EXPECT_EQ(run.cost_status, CostStatus::kOk);
  EXPECT_NEAR(run.cost, kTrueSdreCost, 2e-7);
  std::printf("[ info     ] true cost at 1e-10/1e-12: %.11f (reference %.10f)\n", run.cost, kTrueSdreCost);
}

TEST(SimulatePaperSdre, PaperFigureMixesQuadratureErrorAtDefaults) {
  const Scenario sc = PaperScenario();
  const sdre::Run run = Simulate(sc.model, SdreSpec{}, sc.sim);
  ASSERT_EQ(run.status, RunStatus::kRegulated) << run.message;
  EXPECT_TRUE(std::isfinite(run.cost));
  EXPECT_TRUE(std::isfinite(run.cost_trapz));
  // The paper's figure is about 0.0157 above the true cost.
  EXPECT_GT(std::abs(run.cost_trapz - kTrueSdreCost), 0.01);
}

TEST(SimulatePaperSdre, TrueCostCanBeSkipped) {
  const Scenario sc = PaperScenario();
  SimOptions o = sc.sim;
  o.true_cost = false;
  const sdre::Run run = Simulate(sc.model, SdreSpec{}, o);
  EXPECT_EQ(run.status, RunStatus::kRegulated);
  EXPECT_TRUE(std::isnan(run.cost));
  EXPECT_EQ(run.cost_status, CostStatus::kSkipped);
  EXPECT_NEAR(run.cost_trapz, kPaperSdreTrapzCost, 1e-6);
}

// -------------------------------------------------------------------------------------------
// c. Uncontrolled: finite escape.

TEST(SimulateUncontrolled, DivergesBeforeTheTrueEscapeTime) {
  const Scenario sc = PaperScenario();
  const sdre::Run run = Simulate(sc.model, UncontrolledSpec{}, sc.sim);
  EXPECT_EQ(run.status, RunStatus::kDiverged);
  EXPECT_EQ(run.cause.Name(), "integrator.tolerance_not_met");
  EXPECT_EQ(run.controller, "uncontrolled");
  EXPECT_EQ(run.stats.rhs_evaluations, 931);
  EXPECT_GE(run.t_end, 1.07);
  EXPECT_LE(run.t_end, 1.0733);
  EXPECT_LT(run.t_end, kUncontrolledEscapeTime);
  EXPECT_TRUE(std::isinf(run.cost_trapz) && run.cost_trapz > 0);
  EXPECT_TRUE(std::isinf(run.cost) && run.cost > 0);
  EXPECT_THAT(run.message, HasSubstr("t = 1.07"));
  EXPECT_THAT(run.message, HasSubstr("diverged"));
  EXPECT_TRUE(run.diagnostics.empty());
}

// -------------------------------------------------------------------------------------------
// d. IRL-SDRE, paper variant.

TEST(SimulateIrlSdre, PaperVariantSeedOneIsCloseToPaperAndDeterministic) {
  const Scenario sc = PaperScenario(1);
  SimOptions o = sc.sim;
  o.true_cost = false;  // keep the test quick; the paper's figure is the trapz cost
  IrlSdreSpec spec;
  spec.seed = 1;
  const sdre::Run a = Simulate(sc.model, spec, o);
  const sdre::Run b = Simulate(sc.model, spec, o);

  ASSERT_EQ(a.status, RunStatus::kRegulated) << a.message;
  EXPECT_EQ(a.controller, "irl_sdre");
  EXPECT_NEAR(a.cost_trapz, 9.2268, 5e-4);
  EXPECT_EQ(a.cost_trapz, b.cost_trapz);
  EXPECT_EQ(a.t, b.t);
  EXPECT_EQ(a.Find("irl_iterations")->value, b.Find("irl_iterations")->value);

  // One IRL call per right-hand-side evaluation and per output point inside a step.
  const double calls = a.Find("irl_calls")->value;
  EXPECT_EQ(calls, a.stats.rhs_evaluations + 3 * a.stats.accepted_steps);
  EXPECT_EQ(a.Find("irl_not_converged")->value, 0);
  EXPECT_EQ(a.Find("irl_min_rank")->value, 3);  // n(n+1)/2 unknowns of P, all identified
  EXPECT_EQ(a.Find("care_solves"), nullptr);
  EXPECT_TRUE(a.warnings.empty());
  const double mean_iterations = a.Find("irl_iterations")->value / calls;
  EXPECT_GE(mean_iterations, 3.0);
  EXPECT_LE(mean_iterations, 12.0);
}

TEST(SimulateIrlSdre, AnotherSeedIsAlsoCloseToPaper) {
  const Scenario sc = PaperScenario(2);
  SimOptions o = sc.sim;
  o.true_cost = false;
  IrlSdreSpec spec;
  spec.seed = 2;
  const sdre::Run run = Simulate(sc.model, spec, o);
  ASSERT_EQ(run.status, RunStatus::kRegulated) << run.message;
  // docs/paper-reproduction.md: 9.22681 and 9.22689 for two seeds; Table I: 9.2268.
  EXPECT_NEAR(run.cost_trapz, 9.2268, 1e-3);
}

// -------------------------------------------------------------------------------------------
// e. Numerical failures are statuses, not exceptions.

// The paper's A(x), with B(x) = 0 when x1 < 1: there A(x) is unstable (eigenvalues near +-sqrt 2
// close to the origin) and (A, 0) is not stabilizable, so the CARE has no stabilizing solution.
Model UncontrollableBelowOneModel() {
  Model m = PaperModel();
  m.name = "uncontrollable_below_one";
  m.f = nullptr;
  m.B = [](const Eigen::VectorXd& x) -> Eigen::MatrixXd {
    return x(0) < 1.0 ? Eigen::MatrixXd::Zero(2, 1) : Eigen::MatrixXd::Ones(2, 1);
  };
  return m;
}

TEST(SimulateFailures, NoStabilizingSolutionIsAStatusNamingTimeAndState) {
  const Model m = UncontrollableBelowOneModel();
  {  // the premise: A(x) is unstable where B vanishes
    Eigen::Vector2d x(0.5, 0.5);
    const Eigen::VectorXcd ev = m.Evaluate(x).A.eigenvalues();
    EXPECT_GT(ev.real().maxCoeff(), 0.0);
    EXPECT_TRUE(m.Evaluate(x).B.isZero());
  }
  SimOptions o;
  o.x0 = Eigen::Vector2d(3.0, 1.0);
  sdre::Run run;
  ASSERT_NO_THROW(run = Simulate(m, SdreSpec{}, o));
  EXPECT_EQ(run.status, RunStatus::kControllerFailed);
  EXPECT_EQ(run.cause.part(), "care") << run.cause.Name();
  EXPECT_FALSE(run.cause.As<CareStatus>() == CareStatus::kSolved);
  EXPECT_THAT(run.message, HasSubstr("t = "));
  EXPECT_THAT(run.message, HasSubstr("x = "));
  EXPECT_FALSE(std::isfinite(run.cost_trapz));
  EXPECT_FALSE(std::isfinite(run.cost));
  EXPECT_LT(run.t_end, 10.0);
}

TEST(SimulateFailures, NanDriftIsNotAnException) {
  Model m = PaperModel();
  m.name = "nan_drift";
  // The true plant's drift (the paper's, written out) turns NaN once x1 has dropped below 1.5
  // (about t = 0.16 on the SDRE trajectory).
  m.f = [](const Eigen::VectorXd& x) -> Eigen::VectorXd {
    if (x(0) < 1.5) return Eigen::VectorXd::Constant(2, std::numeric_limits<double>::quiet_NaN());
    Eigen::VectorXd d(2);
    d << x(0) - x(0) * x(0) * x(0) + x(1), x(0) + x(0) * x(0) * x(1) - x(1);
    return d;
  };
  SimOptions o;
  o.x0 = Eigen::Vector2d(3.0, 1.0);
  sdre::Run run;
  ASSERT_NO_THROW(run = Simulate(m, SdreSpec{}, o));
  EXPECT_NE(run.status, RunStatus::kRegulated);
  EXPECT_NE(run.status, RunStatus::kNotRegulated);
  EXPECT_TRUE(run.status == RunStatus::kDiverged || run.status == RunStatus::kToleranceNotMet ||
              run.status == RunStatus::kControllerFailed || run.status == RunStatus::kIntegrationFailed)
      << NameOf(run.status);
  EXPECT_FALSE(run.cause.none());
  EXPECT_FALSE(run.message.empty());
  EXPECT_LT(run.t_end, 10.0);
  EXPECT_FALSE(std::isfinite(run.cost_trapz) && std::isfinite(run.cost));
}

TEST(SimulateFailures, EvaluationBudgetIsAStatus) {
  const Scenario sc = PaperScenario();
  SimOptions o = sc.sim;
  o.max_rhs_evaluations = 50;
  sdre::Run run;
  ASSERT_NO_THROW(run = Simulate(sc.model, SdreSpec{}, o));
  EXPECT_EQ(run.status, RunStatus::kIntegrationFailed);
  EXPECT_EQ(run.cause.Name(), "integrator.max_evaluations");
  EXPECT_THAT(run.message, HasSubstr("budget of 50 right-hand-side evaluations (max_rhs_evaluations)"));
  EXPECT_LE(run.stats.rhs_evaluations, 50);
  EXPECT_LT(run.t_end, 10.0);
  EXPECT_FALSE(std::isfinite(run.cost_trapz));
}

// -------------------------------------------------------------------------------------------
// f. Fixed-step integrators converge to the same true cost.

TEST(SimulateFixedStep, Rk4TrueCostMatchesReference) {
  const Scenario sc = PaperScenario();
  SimOptions o = sc.sim;
  o.integrator = IntegratorKind::kRk4;
  o.fixed_step = 1e-3;
  o.max_rhs_evaluations = 1'000'000;  // 4 evaluations per step, 10^4 steps
  const sdre::Run run = Simulate(sc.model, SdreSpec{}, o);
  ASSERT_EQ(run.status, RunStatus::kRegulated) << run.message;
  EXPECT_NEAR(run.cost, kTrueSdreCost, 1e-6);
  EXPECT_DOUBLE_EQ(run.t_end, 10.0);
}

TEST(SimulateFixedStep, EulerTrueCostIsFirstOrderClose) {
  const Scenario sc = PaperScenario();
  SimOptions o = sc.sim;
  o.integrator = IntegratorKind::kEuler;
  o.max_rhs_evaluations = 1'000'000;
  // First order: ten times smaller a step, about ten times smaller an error of the cost.
  double error[2];
  int i = 0;
  for (const double h : {1e-3, 1e-4}) {
    o.fixed_step = h;
    const sdre::Run run = Simulate(sc.model, SdreSpec{}, o);
    ASSERT_EQ(run.status, RunStatus::kRegulated) << run.message;
    error[i++] = std::abs(run.cost - kTrueSdreCost);
  }
  EXPECT_GT(error[0] / error[1], 7.0) << error[0] << " " << error[1];
  EXPECT_LT(error[0] / error[1], 14.0) << error[0] << " " << error[1];
  EXPECT_LT(error[1], 1e-2);
  std::cout << "euler: |cost - true| = " << error[0] << " (h = 1e-3), " << error[1] << " (h = 1e-4), ratio "
            << error[0] / error[1] << "\n";
}

// -------------------------------------------------------------------------------------------
// g. Caller mistakes throw std::invalid_argument naming the option.

void ExpectInvalidOption(const SimOptions& o, const std::string& name) {
  const Model m = PaperModel();
  try {
    Simulate(m, SdreSpec{}, o);
    ADD_FAILURE() << "expected std::invalid_argument naming " << name;
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr(name));
  }
}

TEST(SimulateOptions, InvalidOptionsThrowNamingTheOption) {
  const SimOptions good = PaperScenario().sim;
  std::string why;
  EXPECT_TRUE(good.IsValid(2, &why)) << why;

  SimOptions o = good;
  o.x0 = Eigen::Vector3d(3.0, 1.0, 0.0);
  ExpectInvalidOption(o, "x0");

  o = good;
  o.t_final = o.t0;
  ExpectInvalidOption(o, "t_final");
  o.t_final = -1.0;
  ExpectInvalidOption(o, "t_final");

  o = good;
  o.ode45.rel_tol = 0.0;
  ExpectInvalidOption(o, "rel_tol");
  o.ode45.rel_tol = -1e-3;
  ExpectInvalidOption(o, "rel_tol");

  o = good;
  o.ode45.abs_tol = Eigen::VectorXd::Constant(3, 1e-6);
  ExpectInvalidOption(o, "abs_tol");

  o = good;
  o.max_rhs_evaluations = -1;
  ExpectInvalidOption(o, "max_rhs_evaluations");

  o = good;
  o.integrator = IntegratorKind::kRk4;
  o.fixed_step = 0.0;
  ExpectInvalidOption(o, "step");
}

// -------------------------------------------------------------------------------------------
// h. SimulateTimed.

TEST(SimulateTimed, SameNumbersAsSimulateAndPositiveTime) {
  const Scenario sc = PaperScenario();
  const sdre::Run plain = Simulate(sc.model, SdreSpec{}, sc.sim);
  const sdre::Run timed = SimulateTimed(sc.model, SdreSpec{}, sc.sim, 3);
  EXPECT_EQ(timed.status, plain.status);
  EXPECT_EQ(timed.cost_trapz, plain.cost_trapz);
  EXPECT_EQ(timed.cost, plain.cost);
  EXPECT_EQ(timed.t, plain.t);
  ASSERT_EQ(timed.x.size(), plain.x.size());
  for (std::size_t k = 0; k < plain.x.size(); ++k) EXPECT_EQ(timed.x[k], plain.x[k]);
  EXPECT_EQ(timed.stats.rhs_evaluations, plain.stats.rhs_evaluations);
  EXPECT_EQ(timed.Find("care_solves")->value, plain.Find("care_solves")->value);
  EXPECT_GT(timed.time_s, 0.0);
}

TEST(SimulateTimed, NonPositiveRepeatsThrow) {
  const Scenario sc = PaperScenario();
  EXPECT_THROW(SimulateTimed(sc.model, SdreSpec{}, sc.sim, 0), std::invalid_argument);
  EXPECT_THROW(SimulateTimed(sc.model, SdreSpec{}, sc.sim, -1), std::invalid_argument);
}

TEST(SimulateStatus, NamesAreSnakeCase) {
  EXPECT_STREQ(ToString(RunStatus::kNotRun), "not_run");
  EXPECT_EQ(sdre::Run{}.status, RunStatus::kNotRun);  // a result nobody filled in says so
  EXPECT_STREQ(ToString(RunStatus::kRegulated), "regulated");
  EXPECT_STREQ(ToString(RunStatus::kNotRegulated), "not_regulated");
  EXPECT_STREQ(ToString(RunStatus::kDiverged), "diverged");
  EXPECT_STREQ(ToString(RunStatus::kToleranceNotMet), "tolerance_not_met");
  EXPECT_STREQ(ToString(RunStatus::kControllerFailed), "controller_failed");
  EXPECT_STREQ(ToString(RunStatus::kIntegrationFailed), "integration_failed");
}


// The CARE fast path (closed form for n = 2, m = 1) and the general Schur solver give the same
// SDRE trajectory, gains and cost along the paper's experiment, to 1e-10.
TEST(SimulatePaperSdre, FastPathAndGeneralSolverGiveTheSameNumbers) {
  const Scenario sc = PaperScenario();
  SdreSpec general;
  general.care.method = CareMethod::kSchur;
  const sdre::Run fast = Simulate(sc.model, SdreSpec{}, sc.sim);
  const sdre::Run slow = Simulate(sc.model, general, sc.sim);
  ASSERT_EQ(fast.t.size(), slow.t.size());
  EXPECT_EQ(fast.stats.rhs_evaluations, slow.stats.rhs_evaluations);
  auto close = [](double a, double b) { return std::abs(a - b) <= 1e-10 * std::max(1.0, std::abs(b)); };
  for (std::size_t k = 0; k < fast.t.size(); ++k) {
    EXPECT_TRUE(close(fast.t[k], slow.t[k])) << k;
    for (int i = 0; i < 2; ++i) {
      EXPECT_TRUE(close(fast.x[k](i), slow.x[k](i))) << k;
      EXPECT_TRUE(close(fast.K[k](0, i), slow.K[k](0, i))) << k;
    }
    EXPECT_TRUE(close(fast.u[k](0), slow.u[k](0))) << k;
  }
  EXPECT_TRUE(close(fast.cost_trapz, slow.cost_trapz));
  EXPECT_TRUE(close(fast.cost, slow.cost));
}


// Newton-Kleinman warm-started from the previous P gives the same SDRE trajectory as solving
// each CARE from scratch, on a 3-state system (no closed form there).
TEST(SimulateSdre, WarmStartedNewtonGivesTheSameRun) {
  const Scenario sc = LoadScenario(std::string(SDRE_SCENARIO_DIR) + "/spacecraft_detumbling.toml");
  SdreSpec warm;
  warm.warm_start = CareWarmStart::kPreviousSolution;
  const sdre::Run a = Simulate(sc.model, SdreSpec{}, sc.sim);
  const sdre::Run b = Simulate(sc.model, warm, sc.sim);
  ASSERT_EQ(a.status, RunStatus::kRegulated) << a.message;
  ASSERT_EQ(b.status, RunStatus::kRegulated) << b.message;
  ASSERT_EQ(a.t.size(), b.t.size());
  for (std::size_t k = 0; k < a.t.size(); ++k) {
    EXPECT_LT((a.x[k] - b.x[k]).norm(), 1e-9 * std::max(1.0, a.x[k].norm())) << k;
    EXPECT_LT((a.K[k] - b.K[k]).norm(), 1e-9 * std::max(1.0, a.K[k].norm())) << k;
  }
  EXPECT_NEAR(a.cost_trapz, b.cost_trapz, 1e-10 * a.cost_trapz);
}

}  // namespace
}  // namespace sdre

namespace sdre {
namespace {

// -------------------------------------------------------------------------------------------
// Budgets: every run's work is bounded, and reaching a bound is a status that names it.

TEST(SimulateBudgets, LearningBudgetEndsTheRunNamingTheKey) {
  const Scenario sc = PaperScenario();
  IrlSdreSpec spec;
  spec.max_rollout_samples = 2e5;  // the paper's run spends about 1.6e6
  const sdre::Run run = Simulate(sc.model, spec, sc.sim);
  EXPECT_EQ(run.status, RunStatus::kControllerFailed);
  EXPECT_EQ(run.cause.Name(), "irl.learning_budget");
  EXPECT_THAT(run.message, HasSubstr("max_rollout_samples"));
  const Diagnostic* used = run.Find("irl_rollout_samples");
  ASSERT_NE(used, nullptr);
  // The request that would start beyond the budget is refused; the last one admitted may end past it
  // by at most one request's work (max_iterations x rollouts x samples).
  EXPECT_GE(used->value, 2e5);
  EXPECT_LE(used->value, 2e5 + 100.0 * 15 * 100);
  EXPECT_LT(run.t_end, sc.sim.t_final);
  // Within the budget nothing changes: the default run regulates, and spends what it reports.
  const sdre::Run full = Simulate(sc.model, IrlSdreSpec{}, sc.sim);
  EXPECT_EQ(full.status, RunStatus::kRegulated);
  EXPECT_EQ(full.Find("irl_rollout_samples")->value, full.Find("irl_iterations")->value * 15 * 100);
}

TEST(SimulateBudgets, WallClockBudgetIsAStatusAndUncheckedRun) {
  const Scenario sc = PaperScenario();
  SimOptions o = sc.sim;
  o.max_time = 1e-9;  // spent before the first step
  const sdre::Run run = Simulate(sc.model, SdreSpec{}, o);
  EXPECT_EQ(run.status, RunStatus::kIntegrationFailed);
  EXPECT_EQ(run.cause.Name(), "integrator.max_time");
  EXPECT_THAT(run.message, HasSubstr("wall-clock budget"));
  EXPECT_LT(run.t_end, o.t_final);
  EXPECT_TRUE(std::isnan(run.cost_check)) << "a budget-stopped run is not re-run by the tolerance check";
  // A generous budget changes nothing.
  o.max_time = 1e3;
  const sdre::Run same = Simulate(sc.model, SdreSpec{}, o);
  const sdre::Run plain = Simulate(sc.model, SdreSpec{}, sc.sim);
  EXPECT_EQ(same.cost_trapz, plain.cost_trapz);
  EXPECT_EQ(same.cost_check, plain.cost_check);
  o.max_time = -1.0;
  EXPECT_THROW(Simulate(sc.model, SdreSpec{}, o), std::invalid_argument);
}

TEST(SimulateBudgets, EvaluationBudgetStopIsNotCheckedAgain) {
  const Scenario sc = PaperScenario();
  SimOptions o = sc.sim;
  o.max_rhs_evaluations = 50;
  const sdre::Run run = Simulate(sc.model, SdreSpec{}, o);
  EXPECT_EQ(run.cause.Name(), "integrator.max_evaluations");
  EXPECT_TRUE(std::isnan(run.cost_check));
  EXPECT_TRUE(std::isfinite(Simulate(sc.model, SdreSpec{}, sc.sim).cost_check)) << "the check runs otherwise";
}

}  // namespace
}  // namespace sdre
