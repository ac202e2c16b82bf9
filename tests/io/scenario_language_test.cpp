// Scenario files in the model language of issue 13: [expressions], constants from expressions,
// t, actuator limits, labels and output times, as read from TOML; the messages of bad input
// (file, line, column, key); and the shipped systems of the issue (cart-pole, two-link arm,
// forced Duffing) checked against their equations of motion written out here independently.

#include <sdre/io/scenario.hpp>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#ifndef SDRE_SCENARIO_DIR
#error "SDRE_SCENARIO_DIR must name the scenarios/ directory"
#endif

namespace sdre {
namespace {

using ::testing::HasSubstr;
using ::testing::MatchesRegex;

const std::string kDir = SDRE_SCENARIO_DIR;

// A valid scenario with the language's new parts; line numbers matter to the tests below.
const char* const kBase =
    "[constants]\n"                                         // 1
    "k = 2.0\n"                                             // 2
    "k2 = \"k^2\"\n"                                        // 3
    "[expressions]\n"                                       // 4
    "w = \"x1*x2\"\n"                                       // 5
    "[model]\n"                                             // 6
    "states = [\"x1\", \"x2\"]\n"                           // 7
    "inputs = [\"u\"]\n"                                    // 8
    "A = [[\"1 - x1^2\", \"1\"], [\"1 + w\", \"-k2\"]]\n"   // 9
    "B = [[1], [1]]\n"                                      // 10
    "u_min = [-1.0]\n"                                      // 11
    "u_max = [inf]\n"                                       // 12
    "state_labels = [\"x₁ [m]\", \"x_2\"]\n"                // 13
    "[cost]\n"                                              // 14
    "Q = [[1, 0], [0, 1]]\n"                                // 15
    "R = [[1]]\n"                                           // 16
    "[simulation]\n"                                        // 17
    "x0 = [3.0, 1.0]\n"                                     // 18
    "t_final = 10.0\n"                                      // 19
    "output_times = \"0:0.5:10\"\n"                         // 20
    "[controllers.sdre]\n";                                 // 21

std::string With(const std::string& from, const std::string& to) {
  std::string s = kBase;
  const auto pos = s.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  if (pos != std::string::npos) s.replace(pos, from.size(), to);
  return s;
}

std::string ErrorOf(const std::string& text) {
  try {
    ParseScenario(text, "bad.toml");
  } catch (const ScenarioError& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected a ScenarioError for:\n" << text;
  return {};
}

TEST(ScenarioLanguage, ReadsTheNewParts) {
  const Scenario s = ParseScenario(kBase, "ok.toml");
  EXPECT_EQ(s.constants.at("k2"), 4.0);
  const SdcMatrices v = s.model.Evaluate(Eigen::Vector2d(0.5, 3.0));
  EXPECT_DOUBLE_EQ(v.A(1, 0), 1 + 1.5);
  EXPECT_EQ(v.A(1, 1), -4.0);
  ASSERT_EQ(s.model.u_min.size(), 1);
  EXPECT_EQ(s.model.u_min(0), -1.0);
  EXPECT_TRUE(std::isinf(s.model.u_max(0)));
  EXPECT_TRUE(s.model.HasInputLimits());
  EXPECT_EQ(s.model.StateLabels(), (std::vector<std::string>{"x₁ [m]", "x_2"}));
  EXPECT_EQ(s.model.InputLabels(), (std::vector<std::string>{"u"}));  // the fallback
  ASSERT_EQ(s.sim.output_times.size(), 21u);
  EXPECT_EQ(s.sim.output_times.back(), 10.0);
  EXPECT_EQ(s.source, "ok.toml");
  EXPECT_EQ(s.source_text, kBase);
}

TEST(ScenarioLanguage, ASweepOverAConstantReachesTheConstantsDerivedFromIt) {
  const Scenario s = ParseScenario(kBase, "ok.toml", {{"k", 3.0}});
  EXPECT_EQ(s.constants.at("k2"), 9.0);
  EXPECT_EQ(s.model.Evaluate(Eigen::Vector2d(0, 0)).A(1, 1), -9.0);
}

TEST(ScenarioLanguage, BadInputNamesFileLineColumnAndKey) {
  // each: the change, then the start of the one-line message
  const std::pair<std::pair<std::string, std::string>, std::string> cases[] = {
      {{"w = \"x1*x2\"", "w = \"w*x2\""}, "bad.toml:5:5: [expressions].w: 'w*x2' refers to itself"},
      {{"w = \"x1*x2\"", "w = \"x1*v\"\nv = \"x2\""}, "bad.toml:5:5: [expressions].w: 'x1*v' refers to 'v', which is defined after it"},
      {{"k2 = \"k^2\"", "k2 = \"k^2 + k3\"\nk3 = \"1\""}, "bad.toml:3:6: [constants].k2: 'k^2 + k3' refers to 'k3', which is defined after it"},
      {{"\"1 + w\"", "\"1 + foo(x1)\""}, "bad.toml:9:26: [model].A[1][0]: unknown function 'foo'"},
      {{"\"1 + w\"", "\"1 + t\""}, "bad.toml:9:26: [model].A[1][0]: the time 't' in '1 + t': A is part of the SDC model"},
      {{"u_max = [inf]", "u_max = [-2.0]"}, "bad.toml:12:10: [model].u_max[0]: u_min must be below u_max for input 0"},
      {{"u_max = [inf]", "u_max = [1.0, 2.0]"}, "bad.toml:12:9: [model].u_max: must have 1 entry (one per input), got 2"},
      {{"u_max = [inf]", "u_max = [nan]"}, "bad.toml:12:10: [model].u_max[0]: expected a finite number"},
      {{"[\"x₁ [m]\", \"x_2\"]", "[\"x1\"]"}, "bad.toml:13:16: [model].state_labels: must have 2 labels (one per state), got 1"},
      {{"\"0:0.5:10\"", "\"0:0:10\""}, "bad.toml:20:16: [simulation].output_times: '0:0:10': the step must be > 0"},
      {{"\"0:0.5:10\"", "\"0:0.5\""}, "bad.toml:20:16: [simulation].output_times: '0:0.5': a grid is from:step:to"},
      {{"\"0:0.5:10\"", "\"0:0.5:12\""}, "bad.toml:20:16: [simulation].output_times: the output times must lie within [t0, t_final]"},
      {{"\"0:0.5:10\"", "[1, 0.5]"}, "bad.toml:20:20: [simulation].output_times[1]: the output times must be strictly increasing"},
      {{"[controllers.sdre]", "[controllers.sdr]"}, "bad.toml:21:14: [controllers].sdr: unknown controller 'sdr'; did you mean 'sdre'?"},
  };
  for (const auto& [change, expected] : cases) {
    const std::string e = ErrorOf(With(change.first, change.second));
    EXPECT_EQ(e.substr(0, expected.size()), expected) << e;
    EXPECT_EQ(e.find('\n'), std::string::npos) << e;
  }
  // t where the file declares the model time-free
  const std::string e =
      ErrorOf(With("B = [[1], [1]]", "B = [[1], [1]]\ntime_varying = false\nf = [\"x2\", \"-x1 + cos(t)\"]"));
  EXPECT_THAT(e, HasSubstr("bad.toml:12:12:"));  // the entry f[1]
  EXPECT_THAT(e, HasSubstr("[model].f[1]: the time 't' in '-x1 + cos(t)': the model is declared time-free"));
}

Scenario Shipped(const std::string& file) { return LoadScenario(kDir + "/" + file); }

std::size_t Lines(const std::string& file) {
  std::ifstream in(kDir + "/" + file);
  std::size_t n = 0;
  for (std::string line; std::getline(in, line);) ++n;
  return n;
}

// The cart-pole's equations of motion (the comment of scenarios/cart_pole.toml), written out.
Eigen::Vector4d CartPoleRhs(const Eigen::Vector4d& x, double F) {
  const double g = 9.81, mc = 1.0, mp = 0.1, l = 0.5;
  const double th = x(1), v = x(2), w = x(3), s = std::sin(th), c = std::cos(th), D = mc + mp * s * s;
  return {v, w, (F + mp * l * w * w * s - mp * g * s * c) / D,
          (-F * c - mp * l * w * w * s * c + (mc + mp) * g * s) / (l * D)};
}

TEST(ScenarioLanguage, CartPoleInTheNewLanguageIsItsEquationsOfMotion) {
  EXPECT_LE(Lines("cart_pole_limited.toml"), 40u);
  for (const char* file : {"cart_pole.toml", "cart_pole_limited.toml"}) {
    const Scenario s = Shipped(file);
    std::mt19937_64 gen(3);
    std::uniform_real_distribution<double> d(-1.4, 1.4);
    for (int k = 0; k < 50; ++k) {
      const Eigen::Vector4d x(d(gen), d(gen), d(gen), d(gen));
      const double F = 5 * d(gen);  // within the limits of the limited one
      const Eigen::VectorXd dx = s.model.PlantRhs(x, Eigen::VectorXd::Constant(1, F));
      EXPECT_LT((dx - CartPoleRhs(x, F)).norm(), 1e-12 * (1 + dx.norm())) << file;
    }
  }
  const Scenario limited = Shipped("cart_pole_limited.toml");
  EXPECT_EQ(limited.model.u_min(0), -10.0);
  EXPECT_EQ(limited.model.u_max(0), 10.0);
}

// The two-link arm's manipulator equations (the comment of scenarios/two_link_arm.toml), written
// out with matrices: q'' = M^-1 (tau - C q' + G).
Eigen::Vector4d ArmRhs(const Eigen::Vector4d& x, const Eigen::Vector2d& tau) {
  const double g = 9.81, m1 = 1, m2 = 1, l1 = 1, l2 = 1, lc1 = l1 / 2, lc2 = l2 / 2, I1 = m1 * l1 * l1 / 12,
               I2 = m2 * l2 * l2 / 12;
  const double q1 = x(0), q2 = x(1);
  const Eigen::Vector2d dq(x(2), x(3));
  Eigen::Matrix2d M;
  M << m1 * lc1 * lc1 + m2 * (l1 * l1 + lc2 * lc2 + 2 * l1 * lc2 * std::cos(q2)) + I1 + I2,
      m2 * (lc2 * lc2 + l1 * lc2 * std::cos(q2)) + I2, m2 * (lc2 * lc2 + l1 * lc2 * std::cos(q2)) + I2,
      m2 * lc2 * lc2 + I2;
  const double h = m2 * l1 * lc2 * std::sin(q2);
  // Coriolis and centripetal torques, from the Christoffel symbols of M
  const Eigen::Vector2d c(-h * (2 * dq(0) * dq(1) + dq(1) * dq(1)), h * dq(0) * dq(0));
  const Eigen::Vector2d G((m1 * lc1 + m2 * l1) * g * std::sin(q1) + m2 * lc2 * g * std::sin(q1 + q2),
                          m2 * lc2 * g * std::sin(q1 + q2));
  const Eigen::Vector2d ddq = M.lu().solve(tau - c + G);
  return {dq(0), dq(1), ddq(0), ddq(1)};
}

TEST(ScenarioLanguage, TwoLinkArmWithoutGeneratedEntriesIsItsEquationsOfMotion) {
  const Scenario s = Shipped("two_link_arm.toml");
  ASSERT_EQ(s.model.num_states, 4);
  ASSERT_EQ(s.model.num_inputs, 2);
  std::mt19937_64 gen(5);
  std::uniform_real_distribution<double> d(-2.0, 2.0);
  for (int k = 0; k < 50; ++k) {
    const Eigen::Vector4d x(d(gen), d(gen), d(gen), d(gen));
    const Eigen::Vector2d tau(d(gen), d(gen));
    const Eigen::VectorXd dx = s.model.PlantRhs(x, tau);
    EXPECT_LT((dx - ArmRhs(x, tau)).norm(), 1e-12 * (1 + dx.norm()));
  }
  // no entry longer than a line: the point of the sub-expressions
  std::ifstream in(kDir + "/two_link_arm.toml");
  for (std::string line; std::getline(in, line);) EXPECT_LE(line.size(), 100u) << line;
}

TEST(ScenarioLanguage, ForcedDuffingHasTheForcingInThePlantOnly) {
  const Scenario s = Shipped("duffing_forced.toml");
  const double alpha = -1, beta = 1, delta = 0.3, gamma = 0.5, omega = 1.2;
  for (const double t : {0.0, 0.7, 13.1}) {
    const Eigen::Vector2d x(0.4, -0.9);
    const Eigen::VectorXd dx = s.model.PlantRhs(x, Eigen::VectorXd::Constant(1, 0.25), t);
    EXPECT_DOUBLE_EQ(dx(1), -delta * x(1) - alpha * x(0) - beta * std::pow(x(0), 3) + gamma * std::cos(omega * t) + 0.25);
    // the SDC model is time-free: A(x) at any t is the same
    EXPECT_EQ(s.model.Evaluate(x, t).A, s.model.Evaluate(x, 0.0).A);
  }
}

}  // namespace
}  // namespace sdre
