// The running cost's quadrature (CostQuadrature in src/sim/closed_loop.cpp) and cost_status: a cost
// that is >= 0 by construction, accurate where the Dormand-Prince quadrature is, and "in_doubt"
// (never "ok") when its error estimate, the tolerance check or the trapz comparison says it may be
// more than 1 % off. References: closed forms (a linear plant's x0'P x0) and tight-tolerance runs.
#include <sdre/sim/simulate.hpp>

#include <sdre/io/scenario.hpp>
#include <sdre/model/model.hpp>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace sdre {
namespace {

using ::testing::HasSubstr;

// The true SDRE cost of the paper's run from an independent tight-tolerance reference
// (tests/sim/simulate_test.cpp, kTrueSdreCost).
constexpr double kTrueSdreCost = 9.1956177;

SimOptions Tight(SimOptions o) {
  o.ode45.rel_tol = 1e-10;
  o.ode45.abs_tol = Eigen::VectorXd::Constant(1, 1e-12);
  o.tolerance_check = false;
  return o;
}

// x1' = x2, x2' = u with Q = diag(q1, q2), R = r: the CARE's solution in closed form,
// p12 = sqrt(q1 r), p22 = sqrt(r (q2 + 2 p12)), p11 = p12 p22 / r.
Eigen::Matrix2d DoubleIntegratorP(double q1, double q2, double r) {
  const double p12 = std::sqrt(q1 * r), p22 = std::sqrt(r * (q2 + 2.0 * p12));
  Eigen::Matrix2d P;
  P << p12 * p22 / r, p12, p12, p22;
  return P;
}

Model DoubleIntegrator(double q1, double q2, double r) {
  Model m;
  m.name = "double_integrator";
  m.num_states = 2;
  m.num_inputs = 1;
  Eigen::Matrix2d A;
  A << 0, 1, 0, 0;
  m.A = MatrixFunction::Constant(A);
  m.B = MatrixFunction::Constant(Eigen::Vector2d(0, 1));
  m.Q = MatrixFunction::Constant(Eigen::Vector2d(q1, q2).asDiagonal().toDenseMatrix());
  m.R = MatrixFunction::Constant(Eigen::MatrixXd::Constant(1, 1, r));
  return m;
}

// On a linear plant SDRE is LQR, and the cost of the exact trajectory up to T is
// x0'P x0 - x(T)'P x(T). At the default tolerances the cost is within the trajectory's own error
// of it (and says ok); at tight ones the quadrature matches it to 1e-7.
TEST(CostQuadrature, LinearPlantMatchesTheClosedForm) {
  const Model m = DoubleIntegrator(1.0, 1.0, 1.0);
  const Eigen::Matrix2d P = DoubleIntegratorP(1.0, 1.0, 1.0);
  SimOptions o;
  o.x0 = Eigen::Vector2d(1.0, -0.5);
  o.t_final = 20.0;
  for (const double rel_tol : {1e-3, 1e-8}) {
    SCOPED_TRACE("rel_tol " + std::to_string(rel_tol));
    o.ode45.rel_tol = rel_tol;
    o.ode45.abs_tol = Eigen::VectorXd::Constant(1, rel_tol * 1e-3);
    const sdre::Run run = Simulate(m, SdreSpec{}, o);
    ASSERT_EQ(run.status, RunStatus::kRegulated) << run.message;
    const double exact = o.x0.dot(P * o.x0) - run.x_end.dot(P * run.x_end);
    EXPECT_EQ(run.cost_status, CostStatus::kOk);
    EXPECT_NEAR(run.cost, exact, (rel_tol > 1e-6 ? 0.01 : 1e-7) * exact);
    EXPECT_TRUE(std::isfinite(run.cost_error_estimate));
    EXPECT_LT(run.cost_error_estimate, 1e-3 * run.cost);
  }
}

// A fast closed loop (poles -1 and -1000, R = 1e-6): ode45's steps are limited by stability
// for most of the run, where the Dormand-Prince weights give a decaying quadratic a negative
// increment (sum_j b_j R_j(z)^2 < 0 for h lambda = z < -1.7). The cost stays >= 0 and within
// 1 % of the closed form, or says in_doubt.
TEST(CostQuadrature, StiffLinearPlantStaysNonnegativeAndMatchesTheClosedForm) {
  const double q1 = 1.0, q2 = 1.0, r = 1e-6;
  const Model m = DoubleIntegrator(q1, q2, r);
  const Eigen::Matrix2d P = DoubleIntegratorP(q1, q2, r);
  SimOptions o;
  o.x0 = Eigen::Vector2d(1.0, 0.0);
  o.t_final = 10.0;
  const sdre::Run run = Simulate(m, SdreSpec{}, o);
  ASSERT_EQ(run.status, RunStatus::kRegulated) << run.message;
  const double exact = o.x0.dot(P * o.x0) - run.x_end.dot(P * run.x_end);
  EXPECT_GE(run.cost, 0.0);
  if (std::abs(run.cost - exact) > 0.01 * exact) EXPECT_EQ(run.cost_status, CostStatus::kInDoubt);
  else EXPECT_EQ(run.cost_status, CostStatus::kOk);
  EXPECT_LT(run.cost_error_estimate, 0.01 * run.cost);
}

// The paper's steps all keep their Dormand-Prince increments: the cost is the one Table I's
// trajectory always had, close to the independent tight-tolerance reference.
TEST(CostQuadrature, PaperRunKeepsTheDormandPrinceCost) {
  const Scenario sc = PaperScenario();
  const sdre::Run run = Simulate(sc.model, SdreSpec{}, sc.sim);
  ASSERT_EQ(run.status, RunStatus::kRegulated) << run.message;
  EXPECT_EQ(run.cost_status, CostStatus::kOk);
  EXPECT_EQ(run.stats.cost_replaced_steps, 0);
  EXPECT_NEAR(run.cost, kTrueSdreCost, 5e-4 * kTrueSdreCost);
  EXPECT_LT(run.cost_error_estimate, 1e-3 * run.cost);
}

// scenarios/maglev.toml: a current-limited levitated ball whose Dormand-Prince cost was negative or
// far off at the default tolerances. Now: >= 0, and within 1 % of the tight-tolerance cost or
// flagged in_doubt.
TEST(CostQuadrature, SaturatedMaglevCostIsNonnegativeAndNeverSilentlyOff) {
  const Scenario sc = LoadScenario(std::string(SDRE_SCENARIO_DIR) + "/maglev.toml");
  const sdre::Run run = Simulate(sc.model, SdreSpec{}, sc.sim);
  ASSERT_EQ(run.status, RunStatus::kRegulated) << run.message;
  EXPECT_FALSE(run.stats.input_saturation_time.empty());
  EXPECT_GT(run.stats.saturation_time, 0.0) << "the scenario is meant to hit its current limit";
  EXPECT_GT(run.stats.cost_negative_steps, 0) << "the scenario is meant to have negative Dormand-Prince steps";
  EXPECT_GE(run.cost, 0.0);
  const sdre::Run tight = Simulate(sc.model, SdreSpec{}, Tight(sc.sim));
  ASSERT_EQ(tight.status, RunStatus::kRegulated) << tight.message;
  ASSERT_EQ(tight.cost_status, CostStatus::kOk);
  const double off = std::abs(run.cost - tight.cost) / tight.cost;
  std::printf("[ info     ] maglev cost %.8g (%s, error estimate %.3g), tight %.8g: %.3g %% apart\n", run.cost,
              NameOf(run.cost_status).data(), run.cost_error_estimate, tight.cost, 100.0 * off);
  if (off > 0.01) EXPECT_EQ(run.cost_status, CostStatus::kInDoubt) << "a cost more than 1 % off must say so";
  else EXPECT_THAT(run.cost_status, ::testing::AnyOf(CostStatus::kOk, CostStatus::kInDoubt));
}

// The tolerance check moving the cost by more than 1 % puts it in doubt, and the warning says so.
TEST(CostStatus, ToleranceCheckThatMovesTheCostPutsItInDoubt) {
  Scenario sc = LoadScenario(std::string(SDRE_SCENARIO_DIR) + "/duffing_forced.toml");
  sc.sim.ode45.rel_tol = 1e-3;  // the chaotic trajectory is then the integrator's (the file says 1e-6)
  const sdre::Run run = Simulate(sc.model, UncontrolledSpec{}, sc.sim);
  ASSERT_TRUE(std::isfinite(run.cost_check));
  ASSERT_GT(std::abs(run.cost - run.cost_check), 0.01 * std::abs(run.cost_check));
  EXPECT_EQ(run.cost_status, CostStatus::kInDoubt);
  bool said = false;
  for (const std::string& w : run.warnings) said = said || w.find("cost_status in_doubt") != std::string::npos;
  EXPECT_TRUE(said);
}

// cost(trapz) far from cost: without a tolerance check nothing decides which is off (in_doubt);
// with one that agrees, the gap is trapz's and the warning says that, not that cost is off.
TEST(CostStatus, TrapzGapIsInDoubtOnlyWithoutAToleranceCheck) {
  const Scenario sc = PaperScenario();
  SimOptions o = sc.sim;
  o.output_times = {0.0, 2.5, 5.0, 7.5, 10.0};  // trapz over five rows
  o.tolerance_check = false;
  const sdre::Run unchecked = Simulate(sc.model, SdreSpec{}, o);
  ASSERT_GT(std::abs(unchecked.cost_trapz - unchecked.cost), 0.01 * unchecked.cost);
  EXPECT_EQ(unchecked.cost_status, CostStatus::kInDoubt);
  ASSERT_FALSE(unchecked.warnings.empty());
  EXPECT_THAT(unchecked.warnings.back(), HasSubstr("no tolerance check ran"));
  o.tolerance_check = true;
  const sdre::Run checked = Simulate(sc.model, SdreSpec{}, o);
  EXPECT_EQ(checked.cost_status, CostStatus::kOk);
  EXPECT_EQ(checked.cost, unchecked.cost);
  ASSERT_FALSE(checked.warnings.empty());
  EXPECT_THAT(checked.warnings.back(), HasSubstr("the gap is trapz's"));
  EXPECT_NEAR(checked.cost, kTrueSdreCost, 5e-4 * kTrueSdreCost);
}

}  // namespace
}  // namespace sdre
