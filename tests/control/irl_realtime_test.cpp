// IRL-SDRE with the real-time learners (known_b, model_free) in the closed loop, against SDRE
// (the CARE at the same states, by SolveCare's solver) in all three ways of closing the loop.
// docs/learning.md gives the expected accuracy: 3 warm-started iterations per request reproduce
// the SDRE cost to about 1e-8 on the paper problem.
#include <sdre/control/irl_sdre.hpp>
#include <sdre/control/registry.hpp>
#include <sdre/io/scenario.hpp>
#include <sdre/linalg/care.hpp>
#include <sdre/sim/simulate.hpp>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "control/irl_realtime.hpp"
#include "support/test_support.hpp"

#include <cmath>
#include <iostream>
#include <random>
#include <string>
#include <vector>

namespace sdre {
namespace {

IrlSdreSpec Learner(IrlLearner learner, int iterations = 3) {
  IrlSdreSpec s;
  s.learner = learner;
  s.rt.iterations = iterations;
  return s;
}

double Diagnostic(const sdre::Run& r, const std::string& name) {
  const sdre::Diagnostic* d = r.Find(name);
  return d != nullptr ? d->value : std::nan("");
}

TEST(RealTimeIrl, ThreeIterationsGiveTheSdreCostOfThePaperRow) {
  const Scenario sc = PaperScenario(1);
  const sdre::Run sdre = Simulate(sc.model, SdreSpec{}, sc.sim);
  for (const IrlLearner learner : {IrlLearner::kKnownB, IrlLearner::kModelFree}) {
    const sdre::Run r3 = Simulate(sc.model, Learner(learner, 3), sc.sim);
    ASSERT_EQ(r3.status, RunStatus::kRegulated) << r3.message;
    EXPECT_NEAR(r3.cost_trapz, sdre.cost_trapz, 1e-6) << NameOf(learner);
    EXPECT_EQ(r3.stats.output_points, sdre.stats.output_points);
    EXPECT_LT(Diagnostic(r3, "gain_error_max"), 1e-5);
    EXPECT_EQ(Diagnostic(r3, "irl_cold_starts"), 1.0);  // only the first request
    const sdre::Run r2 = Simulate(sc.model, Learner(learner, 2), sc.sim);
    std::cout << NameOf(learner) << ": cost_trapz - SDRE = " << r3.cost_trapz - sdre.cost_trapz << " (3 iterations), "
              << r2.cost_trapz - sdre.cost_trapz << " (2 iterations); gain_error_max " << Diagnostic(r3, "gain_error_max")
              << " / " << Diagnostic(r2, "gain_error_max") << "\n";
    EXPECT_GT(std::abs(r2.cost_trapz - sdre.cost_trapz), std::abs(r3.cost_trapz - sdre.cost_trapz));
  }
}

TEST(RealTimeIrl, SampledMatchesSampledSdre) {
  Scenario sc = PaperScenario(1);
  sc.sim.ode45.rel_tol = 1e-10;
  sc.sim.ode45.abs_tol = Eigen::VectorXd::Constant(1, 1e-12);
  sc.sim.control.mode = ControlMode::kSampled;
  for (const double h : {0.01, 0.001}) {
    sc.sim.control.period = h;
    const sdre::Run sdre = Simulate(sc.model, SdreSpec{}, sc.sim);
    for (const IrlLearner learner : {IrlLearner::kKnownB, IrlLearner::kModelFree}) {
      const sdre::Run r = Simulate(sc.model, Learner(learner), sc.sim);
      ASSERT_EQ(r.status, RunStatus::kRegulated) << r.message;
      EXPECT_NEAR(r.cost, sdre.cost, 1e-6) << NameOf(learner) << " h_c = " << h;
      EXPECT_EQ(r.stats.gain_updates, sdre.stats.gain_updates);
      std::cout << NameOf(learner) << " sampled h_c = " << h << ": cost " << r.cost << " - SDRE " << sdre.cost << " = "
                << r.cost - sdre.cost << "\n";
    }
  }
}

TEST(RealTimeIrl, TriggeredUpdatesMatchCareAtEveryUpdate) {
  Scenario sc = PaperScenario(1);
  sc.sim.ode45.rel_tol = 1e-10;
  sc.sim.ode45.abs_tol = Eigen::VectorXd::Constant(1, 1e-12);
  sc.sim.control.mode = ControlMode::kTriggered;
  sc.sim.control.triggers.sdc = 0.1;
  const sdre::Run sdre = Simulate(sc.model, SdreSpec{}, sc.sim);
  for (const IrlLearner learner : {IrlLearner::kKnownB, IrlLearner::kModelFree}) {
    const sdre::Run r = Simulate(sc.model, Learner(learner), sc.sim);
    ASSERT_EQ(r.status, RunStatus::kRegulated) << r.message;
    EXPECT_EQ(r.stats.gain_updates, sdre.stats.gain_updates) << NameOf(learner);
    // the committed points are the updates: the learner's gain there against the CARE's
    EXPECT_LT(Diagnostic(r, "gain_error_max"), 1e-6) << NameOf(learner);
    std::cout << NameOf(learner) << " triggered sdc = 0.1: " << r.stats.gain_updates << " updates (SDRE "
              << sdre.stats.gain_updates << "), gain_error_max " << Diagnostic(r, "gain_error_max") << ", cost - SDRE "
              << r.cost - sdre.cost << "\n";
  }
}

TEST(RealTimeIrl, FixedSizePathGivesTheGeneralPathsGains) {
  const Model model = PaperModel();
  const IrlSdreSpec spec = Learner(IrlLearner::kKnownB);
  auto fast = detail::MakeRealTimeIrlController(spec, model, true);
  auto general = detail::MakeRealTimeIrlController(spec, model, false);
  ModelEvaluator eval(model);
  std::mt19937_64 gen(4);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  GainOutput a = MakeGainOutput(1, 2), b = MakeGainOutput(1, 2);
  for (int k = 0; k < 50; ++k) {
    const Eigen::Vector2d x(uni(gen), uni(gen));
    const SdcMatrices& s = eval.Sdc(0.0, x);
    fast->Compute(0.0, x, s, a);
    general->Compute(0.0, x, s, b);
    ASSERT_TRUE(a.ok() && b.ok()) << a.message << b.message;
    EXPECT_LT((a.K - b.K).norm(), 1e-9 * std::max(1.0, b.K.norm())) << "x = " << x.transpose();
    fast->Commit(a);  // the warm chains advance alike
    general->Commit(b);
  }
}

TEST(RealTimeIrl, CartPoleKnownBConvergesAtEveryCallAndMatchesSdre) {
  const Scenario sc = LoadScenario(std::string(SDRE_SCENARIO_DIR) + "/cart_pole.toml");
  ASSERT_EQ(sc.model.num_states, 4);
  const ControllerSpec* irl = nullptr;
  const ControllerSpec* care = nullptr;
  for (const ControllerSpec& c : sc.controllers) {
    if (std::holds_alternative<IrlSdreSpec>(c)) irl = &c;
    if (std::holds_alternative<SdreSpec>(c)) care = &c;
  }
  ASSERT_NE(irl, nullptr);
  ASSERT_NE(care, nullptr);
  ASSERT_EQ(std::get<IrlSdreSpec>(*irl).learner, IrlLearner::kKnownB);
  const sdre::Run sdre = Simulate(sc.model, *care, sc.sim);
  const sdre::Run r = Simulate(sc.model, *irl, sc.sim);
  ASSERT_EQ(r.status, RunStatus::kRegulated) << r.message;
  EXPECT_NEAR(r.cost_trapz, sdre.cost_trapz, 1e-5);
  EXPECT_EQ(Diagnostic(r, "irl_restarts"), 0.0);     // every warm request usable
  EXPECT_EQ(Diagnostic(r, "irl_cold_starts"), 1.0);  // the first only
  EXPECT_TRUE(r.warnings.empty()) << r.warnings.front();
  std::cout << "cart-pole: known_b cost_trapz - SDRE = " << r.cost_trapz - sdre.cost_trapz << ", gain_error_max "
            << Diagnostic(r, "gain_error_max") << ", " << Diagnostic(r, "irl_calls") << " requests\n";
}

// A frozen model whose closed loop does not move the state (A - B K0 = 0): x1 = x0 in every
// rollout, so the first iteration's matrix (the change of x x') is zero. Both paths must say
// rank_deficient; neither may return a gain.
TEST(RealTimeIrl, DataThatDoNotMoveAreRankDeficientOnBothPaths) {
  const Model model = PaperModel();
  IrlSdreSpec spec = Learner(IrlLearner::kKnownB);
  spec.initial_gain = test::M({{0.0, 0.0}});
  SdcMatrices s;
  s.A = Eigen::MatrixXd::Zero(2, 2);
  s.B = test::M({{0.0}, {1.0}});
  s.Q = Eigen::MatrixXd::Identity(2, 2);
  s.R = test::M({{1.0}});
  const Eigen::Vector2d x(0.3, -0.2);
  std::vector<std::string> messages;
  for (const bool fixed_size : {true, false}) {
    auto c = detail::MakeRealTimeIrlController(spec, model, fixed_size);
    GainOutput out = MakeGainOutput(1, 2);
    c->Compute(0.0, x, s, out);
    EXPECT_FALSE(out.ok()) << "fixed_size " << fixed_size << ": K = " << out.K;
    EXPECT_EQ(out.cause.Name(), "learner.rank_deficient") << "fixed_size " << fixed_size << ": " << out.message;
    messages.push_back(out.message);
  }
  // One rank test: both paths compute the rank of the same (zero) matrix and say so alike.
  EXPECT_EQ(messages[0], messages[1]);
  EXPECT_THAT(messages[0], testing::HasSubstr("rank 0 of 3"));
}

TEST(RealTimeIrl, AnInitialGainReplacesPolePlacement) {
  const Scenario sc = PaperScenario(1);
  const SdcMatrices s0 = sc.model.Evaluate(sc.sim.x0);
  IrlSdreSpec spec = Learner(IrlLearner::kKnownB);
  spec.initial_gain = SolveCare(s0.A, s0.B, 2.0 * s0.Q, s0.R).K;  // stabilizing, not the answer
  const sdre::Run sdre = Simulate(sc.model, SdreSpec{}, sc.sim);
  const sdre::Run r = Simulate(sc.model, spec, sc.sim);
  ASSERT_EQ(r.status, RunStatus::kRegulated) << r.message;
  EXPECT_NEAR(r.cost_trapz, sdre.cost_trapz, 1e-6);
  EXPECT_EQ(Diagnostic(r, "irl_cold_starts"), 1.0);
  spec.initial_gain = test::M({{-10.0, -10.0}});  // destabilizing: the learned P is not positive definite
  const sdre::Run bad = Simulate(sc.model, spec, sc.sim);
  EXPECT_EQ(bad.status, RunStatus::kControllerFailed);
  EXPECT_EQ(bad.cause.Name(), "learner.not_positive_definite");
  spec.initial_gain = Eigen::MatrixXd::Zero(2, 2);  // m = 1
  EXPECT_THAT(test::ThrownMessage([&] { MakeController(spec, sc.model); }), testing::HasSubstr("initial_gain must have m = 1"));
}

TEST(RealTimeIrl, SettingsAreCheckedNamingTheKey) {
  IrlSdreSpec s = Learner(IrlLearner::kKnownB, 0);
  std::string why;
  EXPECT_FALSE(s.IsValid(2, &why));
  EXPECT_THAT(why, testing::HasSubstr("iterations"));
  s = Learner(IrlLearner::kModelFree);
  s.rt.exploration = 0.0;
  EXPECT_FALSE(s.IsValid(2, &why));
  EXPECT_THAT(why, testing::HasSubstr("exploration"));
  s = Learner(IrlLearner::kKnownB);
  s.rt.rollouts = 2;
  EXPECT_FALSE(s.IsValid(2, &why));
  EXPECT_THAT(why, testing::HasSubstr("rollouts must be >= n(n+1)/2 = 3"));
}

TEST(RealTimeIrl, PaperRolloutsScaleWithTheStateCount) {
  const IrlSdreSpec s;
  EXPECT_EQ(s.PaperOptions(2).rollouts, 15);  // the paper's
  EXPECT_EQ(s.PaperOptions(6).rollouts, 42);  // 2 n(n+1)/2: 15 would be rejected for n >= 6
  std::string why;
  EXPECT_TRUE(s.IsValid(6, &why)) << why;
}

}  // namespace
}  // namespace sdre
