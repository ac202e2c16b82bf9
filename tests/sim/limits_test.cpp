// Actuator limits (Model::u_min, u_max): the plant is driven by the clamped input in every mode,
// checked against the closed-form solution of a saturated integrator, and the saturation times.
#include <sdre/sim/simulate.hpp>

#include <sdre/model/model.hpp>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace sdre {
namespace {

using ::testing::HasSubstr;

constexpr double kInf = std::numeric_limits<double>::infinity();

// x' = u with two inputs, Q = I, R = I: the CARE gives P = I, K = I (u = -x, the same gain at every
// state, so every mode applies it), and |u_i| <= 0.5 makes each input saturate while |x_i| > 0.5.
Model SaturatedIntegrators() {
  Model m;
  m.name = "integrators";
  m.num_states = 2;
  m.num_inputs = 2;
  m.A = MatrixFunction::Constant(Eigen::MatrixXd::Zero(2, 2));
  m.B = MatrixFunction::Constant(Eigen::MatrixXd::Identity(2, 2));
  m.Q = MatrixFunction::Constant(Eigen::MatrixXd::Identity(2, 2));
  m.R = MatrixFunction::Constant(Eigen::MatrixXd::Identity(2, 2));
  m.u_min = Eigen::Vector2d(-0.5, -0.5);
  m.u_max = Eigen::Vector2d(0.5, 0.5);
  return m;
}

// The closed form from x_i(0) = a > 0.5 under u = -sat(x): x = a - t/2 until t_s = 2a - 1, then
// x = e^{-(t - t_s)} / 2. Its running cost x^2 + u^2 integrates to
// ((a^3 - 1/8) / (3/2) + t_s / 4) + (1 - e^{-2 (T - t_s)}) / 4.
struct Closed {
  double t_s, x_T, cost;
};
Closed ClosedForm(double a, double T) {
  const double ts = 2.0 * a - 1.0;
  return {ts, 0.5 * std::exp(-(T - ts)), (a * a * a - 0.125) / 1.5 + ts / 4.0 + (1.0 - std::exp(-2.0 * (T - ts))) / 4.0};
}

SimOptions Options() {
  SimOptions o;
  o.x0 = Eigen::Vector2d(2.0, 1.0);
  o.t_final = 10.0;
  o.ode45.rel_tol = 1e-10;
  o.ode45.abs_tol = Eigen::VectorXd::Constant(1, 1e-12);
  o.tolerance_check = false;
  return o;
}

// time_tol, cost_tol: absolute; x_tol: relative. rows_follow_law: u = sat(-K x) at every row (not
// for the input hold, whose rows hold u_j).
void ExpectClosedForm(const sdre::Run& run, double time_tol, double cost_tol, double x_tol, bool rows_follow_law = true) {
  const Closed c1 = ClosedForm(2.0, 10.0), c2 = ClosedForm(1.0, 10.0);
  ASSERT_EQ(run.stats.input_saturation_time.size(), 2u);
  EXPECT_NEAR(run.stats.input_saturation_time[0], c1.t_s, time_tol);  // 3
  EXPECT_NEAR(run.stats.input_saturation_time[1], c2.t_s, time_tol);  // 1
  EXPECT_NEAR(run.stats.saturation_time, c1.t_s, time_tol);            // the union: [0, 3]
  EXPECT_NEAR(run.cost, c1.cost + c2.cost, cost_tol);
  EXPECT_NEAR(run.x_end(0), c1.x_T, x_tol * c1.x_T);
  if (!rows_follow_law) return;
  // Every row: the applied input is the controller's clamped, the gain the controller's.
  for (std::size_t k = 0; k < run.t.size(); ++k) {
    ASSERT_TRUE(run.K[k].isApprox(Eigen::MatrixXd::Identity(2, 2), 1e-12)) << "t = " << run.t[k];
    const Eigen::Vector2d v = -(run.K[k] * run.x[k]);
    for (int i = 0; i < 2; ++i) EXPECT_EQ(run.u[k](i), std::clamp(v(i), -0.5, 0.5)) << "t = " << run.t[k];
  }
}

TEST(SimulateLimits, ContinuousLoopIsTheSaturatedClosedForm) {
  const sdre::Run run = Simulate(SaturatedIntegrators(), SdreSpec{}, Options());
  ASSERT_EQ(run.status, RunStatus::kRegulated) << run.message;
  ExpectClosedForm(run, 1e-4, 1e-7, 1e-6);
  std::printf("[ info     ] saturation times %.8f %.8f (closed form 3, 1), cost %.10f (closed form %.10f)\n",
              run.stats.input_saturation_time[0], run.stats.input_saturation_time[1], run.cost,
              ClosedForm(2.0, 10.0).cost + ClosedForm(1.0, 10.0).cost);
  // At MATLAB's default tolerances the points are further apart; the times stay close.
  SimOptions loose = Options();
  loose.ode45 = Ode45Options{};
  const sdre::Run coarse = Simulate(SaturatedIntegrators(), SdreSpec{}, loose);
  ExpectClosedForm(coarse, 2e-2, 5e-3, 1e-2);  // RelTol 1e-3
  // The warning says how long and what fraction of the run.
  std::string warning;
  for (const std::string& w : run.warnings)
    if (w.find("actuator limits") != std::string::npos) warning = w;
  EXPECT_THAT(warning, HasSubstr("some input was at a limit for 3"));
  EXPECT_THAT(warning, HasSubstr("30 % of the run"));
  EXPECT_THAT(warning, HasSubstr("u2 1"));
}

TEST(SimulateLimits, HeldModesDriveThePlantWithTheClampedInput) {
  // The periodic trigger holds K = I, which is the continuous law: the closed form again.
  SimOptions trig = Options();
  trig.control.mode = ControlMode::kTriggered;
  trig.control.triggers.periodic = 0.05;
  const sdre::Run t = Simulate(SaturatedIntegrators(), SdreSpec{}, trig);
  ASSERT_EQ(t.status, RunStatus::kRegulated) << t.message;
  ExpectClosedForm(t, 1e-4, 1e-7, 1e-6);
  // Sampled with input hold: u_j = -sat(x(t_j)) is held, so input i stays saturated until the
  // first sample instant with |x_i(t_j)| < 0.5, within one period of the closed form's t_s.
  for (const Hold hold : {Hold::kInput, Hold::kGain}) {
    SimOptions s = Options();
    s.control.mode = ControlMode::kSampled;
    s.control.period = 0.01;
    s.control.hold = hold;
    const sdre::Run run = Simulate(SaturatedIntegrators(), SdreSpec{}, s);
    ASSERT_EQ(run.status, RunStatus::kRegulated) << run.message;
    SCOPED_TRACE(std::string(NameOf(hold)));
    // The held input decays as (1 - h)^(t / h) = e^{-t (1 + h/2 + ...)} after t_s: x(T) within
    // (T - t_s) h / 2 = 3.5 % of the continuous closed form, the cost within O(h).
    if (hold == Hold::kInput) ExpectClosedForm(run, 0.01 + 1e-9, 2e-2, 5e-2, false);
    else ExpectClosedForm(run, 1e-4, 1e-7, 1e-6);
    for (std::size_t k = 0; k < run.t.size(); ++k)
      EXPECT_LE(run.u[k].cwiseAbs().maxCoeff(), 0.5) << "t = " << run.t[k];
  }
}

TEST(SimulateLimits, OneSidedAndAbsentLimits) {
  // Only a lower limit on input 1 (u is negative here): the same times for it, none for input 2.
  Model m = SaturatedIntegrators();
  m.u_min = Eigen::Vector2d(-0.5, -kInf);
  m.u_max = Eigen::VectorXd();
  const sdre::Run run = Simulate(m, SdreSpec{}, Options());
  ASSERT_EQ(run.stats.input_saturation_time.size(), 2u);
  EXPECT_NEAR(run.stats.input_saturation_time[0], 3.0, 1e-4);
  EXPECT_EQ(run.stats.input_saturation_time[1], 0.0);
  EXPECT_NEAR(run.stats.saturation_time, 3.0, 1e-4);
  // x2 under u2 = -x2: e^{-t}, exactly LQR.
  EXPECT_NEAR(run.x_end(1), std::exp(-10.0), 1e-9);
  // No limits: no saturation fields, no warning.
  Model free = SaturatedIntegrators();
  free.u_min = Eigen::VectorXd();
  free.u_max = Eigen::VectorXd();
  EXPECT_FALSE(free.HasInputLimits());
  const sdre::Run unlimited = Simulate(free, SdreSpec{}, Options());
  EXPECT_TRUE(unlimited.stats.input_saturation_time.empty());
  EXPECT_EQ(unlimited.stats.saturation_time, 0.0);
  for (const std::string& w : unlimited.warnings) EXPECT_THAT(w, ::testing::Not(HasSubstr("actuator limits")));
}

TEST(SimulateLimits, SaturationTimesDoNotDependOnOutputTimes) {
  SimOptions o = Options();
  const sdre::Run all = Simulate(SaturatedIntegrators(), SdreSpec{}, o);
  for (int i = 0; i <= 20; ++i) o.output_times.push_back(i / 2.0);
  const sdre::Run some = Simulate(SaturatedIntegrators(), SdreSpec{}, o);
  EXPECT_EQ(some.t.size(), 21u);
  EXPECT_EQ(some.stats.input_saturation_time, all.stats.input_saturation_time);
  EXPECT_EQ(some.stats.saturation_time, all.stats.saturation_time);
  EXPECT_EQ(some.cost, all.cost);
}

TEST(SimulateLimits, PlantRhsIsThePlantWithTheClampedInput) {
  const Model m = SaturatedIntegrators();
  const Eigen::VectorXd dx = m.PlantRhs(Eigen::Vector2d(1.0, 1.0), Eigen::Vector2d(5.0, -0.25));
  EXPECT_EQ(dx(0), 0.5);
  EXPECT_EQ(dx(1), -0.25);
  EXPECT_TRUE(std::isnan(m.PlantRhs(Eigen::Vector2d(1.0, 1.0), Eigen::Vector2d(NAN, 0.0))(0)));
}

TEST(SimulateLimits, InconsistentLimitsAreRefusedByName) {
  Model m = SaturatedIntegrators();
  m.u_min = Eigen::Vector2d(-0.5, 1.0);
  m.u_max = Eigen::Vector2d(0.5, 1.0);
  EXPECT_THROW(
      {
        try {
          Simulate(m, SdreSpec{}, Options());
        } catch (const std::invalid_argument& e) {
          EXPECT_THAT(e.what(), HasSubstr("u_min"));
          throw;
        }
      },
      std::invalid_argument);
  m.u_max = Eigen::Vector3d(1, 2, 3);
  EXPECT_THROW(m.Validate(), std::invalid_argument);
}

}  // namespace
}  // namespace sdre
