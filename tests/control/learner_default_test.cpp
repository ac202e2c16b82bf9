// IRL-SDRE's learner on a user's own system (issue 23, item 3): an empty [controllers.irl_sdre]
// table learns with known_b, whose data window follows the closed loop's time scale
// (DataWindowRule, learning.hpp), and a failure names its cause.
//
// The references are independent of the learner: the SDRE run of the same scenario (the CARE at
// every point, which the learner must reproduce), eigenvalues chosen before the matrix is built
// (similarity transforms of known spectra), and the scenario files of tests/data/learner_systems,
// written for this test and never tuned for the learner (their header comments say what they
// model).
#include <sdre/control/learning.hpp>
#include <sdre/control/registry.hpp>
#include <sdre/control/spec_options.hpp>
#include <sdre/io/scenario.hpp>
#include <sdre/sim/simulate.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <variant>
#include <vector>

namespace sdre {
namespace {

const std::string kModel = R"(
[model]
states = ["x1", "x2"]
inputs = ["u"]
A = [["0", "1"], ["-1", "0"]]
B = [[0], [1]]
[cost]
Q = [[1, 0], [0, 1]]
R = [[1]]
[simulation]
x0 = [1.0, 0.0]
t_final = 1.0
)";

IrlSdreSpec IrlOf(const std::string& table) {
  const Scenario s = ParseScenario(kModel + "[controllers.irl_sdre]\n" + table + "\n", "t.toml");
  return std::get<IrlSdreSpec>(s.controllers.at(0));
}

std::string Label(const sdre::Run& run, const std::string& key) {
  for (const auto& [k, v] : run.labels)
    if (k == key) return v;
  return "";
}

double Diagnostic(const sdre::Run& run, const std::string& key) {
  for (const auto& d : run.diagnostics)
    if (d.name == key) return d.value;
  return std::nan("");
}

std::string System(const std::string& name) {
  return std::string(SDRE_SOURCE_DIR) + "/tests/data/learner_systems/" + name + ".toml";
}

TEST(LearnerDefault, AnEmptyTableLearnsWithKnownB) {
  EXPECT_EQ(IrlOf("").learner, IrlLearner::kKnownB);
  EXPECT_EQ(IrlOf("seed = 3\ninitial_poles = [-1.0, -2.0]").learner, IrlLearner::kKnownB);
  EXPECT_EQ(IrlOf("learner = \"model_free\"").learner, IrlLearner::kModelFree);
  // The registry's defaults (--controller irl_sdre on a file without the table, Python's
  // sdre.simulate(model, "irl_sdre")) are what an empty table gives.
  const ControllerEntry* entry = FindController("irl_sdre");
  ASSERT_NE(entry, nullptr);
  EXPECT_EQ(std::get<IrlSdreSpec>(entry->defaults).learner, IrlLearner::kKnownB);
}

TEST(LearnerDefault, ThePapersKeysAskForThePapersLearner) {
  // A file written for the paper's learner keeps it: each key only that learner has asks for it.
  for (const std::string& setting : {"variant = \"paper\"", "variant = \"rk4\"", "sample_time = 0.002", "noise = 0.02",
                                     "max_rollout_samples = 1e6"})
    EXPECT_EQ(IrlOf(setting).learner, IrlLearner::kPaper) << setting;
  EXPECT_EQ(IrlOf("learner = \"paper\"").learner, IrlLearner::kPaper);
  // Named when it contradicts an explicit learner, and when mixed with a known_b key.
  EXPECT_THROW(
      {
        try {
          IrlOf("learner = \"known_b\"\nvariant = \"paper\"");
        } catch (const std::invalid_argument& e) {
          EXPECT_NE(std::string(e.what()).find("variant"), std::string::npos) << e.what();
          throw;
        }
      },
      std::invalid_argument);
  EXPECT_THROW(
      {
        try {
          IrlOf("noise = 0.02\niterations = 3");
        } catch (const std::invalid_argument& e) {
          const std::string what = e.what();
          EXPECT_NE(what.find("iterations"), std::string::npos) << what;
          EXPECT_NE(what.find("asks for the paper's learner"), std::string::npos) << what;
          EXPECT_EQ(what.find('\n'), std::string::npos) << what;
          throw;
        }
      },
      std::invalid_argument);
}

TEST(LearnerDefault, ThePaperScenarioKeepsThePapersLearner) {
  // `sdre paper` and scenarios/paper.toml: Table I is the paper's algorithm's.
  const Scenario builtin = BuiltinPaperScenario();
  const Scenario shipped = LoadScenario(std::string(SDRE_SOURCE_DIR) + "/scenarios/paper.toml");
  for (const Scenario* s : {&builtin, &shipped}) {
    bool found = false;
    for (const ControllerSpec& c : s->controllers)
      if (const auto* irl = std::get_if<IrlSdreSpec>(&c)) {
        EXPECT_EQ(irl->learner, IrlLearner::kPaper);
        found = true;
      }
    EXPECT_TRUE(found);
  }
}

// ---------------------------------------------------------------------------------------------
// The window rule.

// M = V diag-or-rotation blocks V^-1 with a spectrum chosen first.
Eigen::MatrixXd WithSpectrum(const Eigen::MatrixXd& blocks, int seed) {
  const Eigen::Index n = blocks.rows();
  Eigen::MatrixXd V(n, n);
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < n; ++j) V(i, j) = (i == j ? 2.0 : 0.0) + std::sin(1.3 * (i + 1) * (j + 2) + seed);
  return V * blocks * V.inverse();
}

TEST(DataWindow, FastestRateIsTheSpectralRadius) {
  // Real spectra, a complex pair (|lambda| = 5 for -3 +- 4i), sizes 1 to 6, fixed and dynamic.
  Eigen::MatrixXd one(1, 1);
  one << -7.0;
  EXPECT_DOUBLE_EQ(FastestRate(one), 7.0);
  Eigen::MatrixXd pair(2, 2);
  pair << -3.0, 4.0, -4.0, -3.0;
  EXPECT_NEAR(FastestRate(WithSpectrum(pair, 1)), 5.0, 1e-12);
  Eigen::Matrix2d fixed = WithSpectrum(Eigen::Vector2d(-2000.0, -0.5).asDiagonal(), 2);
  EXPECT_NEAR(FastestRate(fixed), 2000.0, 2000.0 * 1e-12);
  Eigen::MatrixXd four = Eigen::MatrixXd::Zero(4, 4);
  four.topLeftCorner(2, 2) = pair;
  four(2, 2) = -0.1;
  four(3, 3) = 1.5;  // unstable modes count as well: the rate is |lambda|
  EXPECT_NEAR(FastestRate(WithSpectrum(four, 3)), 5.0, 1e-10);
  Eigen::Matrix4d four_fixed = WithSpectrum(four, 4);
  EXPECT_NEAR(FastestRate(four_fixed), 5.0, 1e-10);
  Eigen::MatrixXd six = Eigen::VectorXd::LinSpaced(6, -1.0, -600.0).asDiagonal();
  EXPECT_NEAR(FastestRate(WithSpectrum(six, 5)), 600.0, 600.0 * 1e-10);
  Eigen::MatrixXd bad = pair;
  bad(0, 1) = std::nan("");
  EXPECT_TRUE(std::isnan(FastestRate(bad)));
}

TEST(DataWindow, TheWindowIsAFixedFractionOfTheFastestTimeConstant) {
  const DataWindowRule rule;  // 0.05 time constants, at most 0.01 s
  EXPECT_EQ(rule.Window(2000.0), 0.05 / 2000.0);
  EXPECT_EQ(rule.Window(1.0), 0.01);  // a slow loop keeps 0.01 s
  EXPECT_EQ(rule.Window(0.0), 0.01);
  EXPECT_EQ(rule.Window(std::nan("")), 0.01);
  // From the closed loop's matrix: the spectral radius, not its norm (a badly scaled but slow
  // loop keeps 0.01 s; a fast pole shortens the window).
  Eigen::MatrixXd slow(2, 2);
  slow << -1.0, 1e4, 0.0, -2.0;  // norm 1e4, eigenvalues -1, -2
  EXPECT_EQ(rule.WindowFor(slow), 0.01);
  Eigen::MatrixXd fast = WithSpectrum(Eigen::Vector3d(-2000.0, -40.0, -30.0).asDiagonal(), 6);
  EXPECT_NEAR(rule.WindowFor(fast), 0.05 / 2000.0, 1e-12 * 0.05 / 2000.0);
}

TEST(DataWindow, TheHintNamesTheWindowAndTheTimeConstant) {
  const std::string hint = WindowHint(0.01, 2000.0);
  EXPECT_NE(hint.find("the data window 0.01 s is 20x the closed loop's time constant 0.0005 s"), std::string::npos)
      << hint;
  EXPECT_NE(hint.find("window <= 2.5e-05"), std::string::npos) << hint;
  EXPECT_EQ(hint.find('\n'), std::string::npos);
  EXPECT_EQ(WindowHint(0.01, 5.0), "");  // 0.05 time constants: not the cause
  EXPECT_EQ(WindowHint(0.01, std::nan("")), "");
}

// ---------------------------------------------------------------------------------------------
// Three systems the learners were not tuned on, each with its default (empty) irl_sdre table.

class NewSystems : public ::testing::TestWithParam<std::string> {};

TEST_P(NewSystems, TheDefaultLearnerRegulatesAsSdre) {
  const Scenario s = LoadScenario(System(GetParam()));
  ASSERT_EQ(s.controllers.size(), 2u);
  ASSERT_EQ(std::get<IrlSdreSpec>(s.controllers[1]).learner, IrlLearner::kKnownB);
  const std::vector<sdre::Run> runs = RunScenario(s, 1);
  const sdre::Run& care = runs[0];
  const sdre::Run& irl = runs[1];
  ASSERT_EQ(care.status, RunStatus::kRegulated) << care.message;
  ASSERT_EQ(irl.status, RunStatus::kRegulated) << irl.message;
  EXPECT_EQ(Label(irl, "learner"), "known_b");
  ASSERT_TRUE(std::isfinite(care.cost) && care.cost > 0.0);
  const double relative = std::abs(irl.cost - care.cost) / care.cost;
  EXPECT_LE(relative, 1e-5) << "cost " << irl.cost << " against SDRE's " << care.cost;
  std::printf("%s: cost sdre %.10g irl_sdre %.10g (relative %.2e), gain_error_max %.2e, restarts %g of %g\n",
              GetParam().c_str(), care.cost, irl.cost, relative, Diagnostic(irl, "gain_error_max"),
              Diagnostic(irl, "irl_restarts"), Diagnostic(irl, "irl_calls"));
}

INSTANTIATE_TEST_SUITE_P(LearnerSystems, NewSystems,
                         ::testing::Values("maglev_fast_coil", "ball_and_beam", "planar_quadrotor"));

// The maglev's closed loop keeps the coil's -2000 rad/s pole: with the automatic window no warm
// request restarts; with the old fixed 0.01 s (h rho = 10, RK4 diverges) the first request
// fails, and the message says that the window is the cause and what to set.
TEST(DataWindow, AFastLoopNeedsNoRestartsAndALongWindowIsNamed) {
  Scenario s = LoadScenario(System("maglev_fast_coil"));
  auto irl = std::get<IrlSdreSpec>(s.controllers[1]);
  s.controllers = {irl};
  const sdre::Run automatic = RunScenario(s, 1).at(0);
  ASSERT_EQ(automatic.status, RunStatus::kRegulated) << automatic.message;
  EXPECT_EQ(Diagnostic(automatic, "irl_restarts"), 0.0);
  EXPECT_EQ(Diagnostic(automatic, "irl_cold_starts"), 1.0);
  irl.rt.window = 0.01;
  s.controllers = {irl};
  const sdre::Run fixed = RunScenario(s, 1).at(0);
  ASSERT_EQ(fixed.status, RunStatus::kControllerFailed) << fixed.message;
  EXPECT_NE(fixed.message.find("the data window 0.01 s is 20x the closed loop's time constant"), std::string::npos)
      << fixed.message;
  EXPECT_NE(fixed.message.find("set window <= 2.5e-05"), std::string::npos) << fixed.message;
  EXPECT_EQ(fixed.message.find('\n'), std::string::npos);
}

// The paper's learner on the maglev fails at once; its message says what to use instead.
TEST(LearnerDefault, ThePapersLearnerFailingPointsToKnownB) {
  Scenario s = LoadScenario(System("maglev_fast_coil"));
  IrlSdreSpec paper;  // the struct's defaults are the paper's learner
  s.controllers = {paper};
  const sdre::Run run = RunScenario(s, 1).at(0);
  ASSERT_EQ(run.status, RunStatus::kControllerFailed) << run.message;
  EXPECT_NE(run.message.find("learner = \"known_b\""), std::string::npos) << run.message;
  EXPECT_EQ(run.message.find('\n'), std::string::npos);
}

}  // namespace
}  // namespace sdre
