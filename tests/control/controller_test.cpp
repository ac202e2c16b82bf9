// Controllers built by MakeController, checked against the independent reference SolveCare at
// the same state, and every status a gain computation can end with.
#include <sdre/control/controller.hpp>
#include <sdre/linalg/care.hpp>
#include <sdre/model/model.hpp>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "support/test_support.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace sdre {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using testing::HasSubstr;

using test::RelErr;

MatrixXd CareGain(const Model& model, const VectorXd& x) {
  const SdcMatrices s = model.Evaluate(x);
  const CareResult care = SolveCare(s.A, s.B, s.Q, s.R);
  EXPECT_TRUE(care.ok()) << care.message;
  return care.K;
}

const std::vector<VectorXd>& SomeStates() {
  static const std::vector<VectorXd> states = {Eigen::Vector2d(3.0, 1.0), Eigen::Vector2d(1.5, -0.7),
                                               Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(-2.0, 2.5),
                                               Eigen::Vector2d(0.2, 1.3)};
  return states;
}

TEST(Controller, MakesOneForEverySpec) {
  const Model model = PaperModel();
  for (const ControllerSpec& spec : std::vector<ControllerSpec>{UncontrolledSpec{}, SdreSpec{}, IrlSdreSpec{},
                                                                IrlSdreSpec::Rk4Variant()}) {
    const std::unique_ptr<Controller> c = MakeController(spec, model);
    ASSERT_NE(c, nullptr) << ControllerName(spec);
    const GainResult g = c->Gain(Eigen::Vector2d(3.0, 1.0));
    EXPECT_TRUE(g.ok()) << ControllerName(spec) << ": " << g.message;
    EXPECT_EQ(g.K.rows(), 1);
    EXPECT_EQ(g.K.cols(), 2);
  }
  EXPECT_EQ(ControllerName(UncontrolledSpec{}), "uncontrolled");
  EXPECT_EQ(ControllerName(SdreSpec{}), "sdre");
  EXPECT_EQ(ControllerName(IrlSdreSpec{}), "irl_sdre");
}

TEST(Controller, UncontrolledGainIsZero) {
  const auto c = MakeController(UncontrolledSpec{}, PaperModel());
  for (const VectorXd& x : SomeStates()) {
    const GainResult g = c->Gain(x);
    ASSERT_TRUE(g.ok());
    EXPECT_TRUE(g.K.isZero(0.0)) << g.K;
    EXPECT_EQ(g.K.rows(), 1);
    EXPECT_EQ(g.K.cols(), 2);
    EXPECT_EQ(g.riccati_solves, 0);
    EXPECT_EQ(g.irl_calls, 0);
  }
}

TEST(Controller, SdreGainIsTheCareGain) {
  const Model model = PaperModel();
  const auto c = MakeController(SdreSpec{}, model);
  for (const VectorXd& x : SomeStates()) {
    const GainResult g = c->Gain(x);
    ASSERT_TRUE(g.ok()) << g.message;
    const MatrixXd K = CareGain(model, x);
    EXPECT_LT((g.K - K).norm(), 1e-12 * K.norm()) << "x = " << x.transpose();
    EXPECT_EQ(g.riccati_solves, 1);
    EXPECT_EQ(g.irl_calls, 0);
  }
}

TEST(Controller, IrlSdreGainNearCareAndDeterministicPerSeed) {
  const Model model = PaperModel();
  const VectorXd x0 = Eigen::Vector2d(3.0, 1.0);
  const MatrixXd K_care = CareGain(model, x0);

  IrlSdreSpec spec;  // the paper variant
  spec.seed = 17;
  const auto a = MakeController(spec, model);
  const auto b = MakeController(spec, model);
  spec.seed = 18;
  const auto c = MakeController(spec, model);
  const GainResult ga = a->Gain(x0), gb = b->Gain(x0), gc = c->Gain(x0);
  ASSERT_TRUE(ga.ok()) << ga.message;
  ASSERT_TRUE(gb.ok()) << gb.message;
  ASSERT_TRUE(gc.ok()) << gc.message;
  EXPECT_LT(RelErr(ga.K, K_care), 0.015) << ga.K << " vs CARE " << K_care;
  EXPECT_LT(RelErr(gc.K, K_care), 0.015);
  EXPECT_TRUE((ga.K.array() == gb.K.array()).all()) << ga.K << " vs " << gb.K;
  EXPECT_FALSE((ga.K.array() == gc.K.array()).all());
  EXPECT_EQ(ga.irl_calls, 1);
  EXPECT_GE(ga.irl_iterations, 1);
  EXPECT_TRUE(ga.irl_converged);
  EXPECT_EQ(ga.irl_rank, 3);
  EXPECT_EQ(ga.riccati_solves, 0);  // IRL-SDRE never solves a CARE

  // the controller's stream advances: a second call learns from fresh draws
  const GainResult ga2 = a->Gain(x0);
  ASSERT_TRUE(ga2.ok());
  EXPECT_FALSE((ga2.K.array() == ga.K.array()).all());
  EXPECT_LT(RelErr(ga2.K, K_care), 0.015);
}

TEST(Controller, IrlSdreRk4VariantWithin1e3OfCare) {
  const Model model = PaperModel();
  const auto c = MakeController(IrlSdreSpec::Rk4Variant(), model);
  for (const VectorXd& x : SomeStates()) {
    const GainResult g = c->Gain(x);
    ASSERT_TRUE(g.ok()) << g.message;
    EXPECT_LT(RelErr(g.K, CareGain(model, x)), 1e-3) << "x = " << x.transpose();
  }
}

TEST(Controller, IrlSdreCustomInitialPoles) {
  const Model model = PaperModel();
  IrlSdreSpec spec = IrlSdreSpec::Rk4Variant();
  spec.initial_poles = {-3.0, -5.0};
  const auto c = MakeController(spec, model);
  const VectorXd x = Eigen::Vector2d(3.0, 1.0);
  const GainResult g = c->Gain(x);
  ASSERT_TRUE(g.ok()) << g.message;
  EXPECT_LT(RelErr(g.K, CareGain(model, x)), 1e-3);
}

// The paper model with B(x) = [x1; x1]: at x1 = 0, A = [[1, 1], [1, -1]] has the unstable
// eigenvalue sqrt(2) and B = 0, so (A, B) is not stabilizable there (and only there).
Model VanishingInputModel() {
  Model m = PaperModel();
  m.name = "vanishing_input";
  m.f = nullptr;
  m.B = [](const VectorXd& x) { return MatrixXd::Constant(2, 1, x(0)); };
  return m;
}

TEST(Controller, SdreNotStabilizableIsCareFailed) {
  const auto c = MakeController(SdreSpec{}, VanishingInputModel());
  ASSERT_TRUE(c->Gain(Eigen::Vector2d(3.0, 1.0)).ok());  // fine away from x1 = 0
  const GainResult g = c->Gain(Eigen::Vector2d(0.0, 2.5));
  EXPECT_EQ(g.status, GainStatus::kCareFailed);
  EXPECT_FALSE(g.ok());
  EXPECT_EQ(g.failure, "no_stabilizing_solution");
  EXPECT_THAT(g.message, HasSubstr("x = [0, 2.5]"));
}

TEST(Controller, IrlSdreNotControllableIsInitialGainFailed) {
  const auto c = MakeController(IrlSdreSpec{}, VanishingInputModel());
  const GainResult g = c->Gain(Eigen::Vector2d(0.0, 2.5));
  EXPECT_EQ(g.status, GainStatus::kInitialGainFailed);
  EXPECT_EQ(g.failure, "initial_gain_failed");
  EXPECT_THAT(g.message, HasSubstr("x = [0, 2.5]"));
}

// A(x) with a NaN for x1 > 5 (a model evaluated outside its domain).
Model NanModel() {
  Model m = PaperModel();
  m.name = "nan";
  m.f = nullptr;
  m.A = [](const VectorXd& x) {
    MatrixXd a(2, 2);
    a << 1.0 - x(0) * x(0), 1.0, 1.0 + x(0) * x(1), -1.0;
    if (x(0) > 5.0) a(1, 0) = std::numeric_limits<double>::quiet_NaN();
    return a;
  };
  return m;
}

TEST(Controller, NonFiniteModelIsReported) {
  for (const ControllerSpec& spec : std::vector<ControllerSpec>{SdreSpec{}, IrlSdreSpec{}}) {
    const auto c = MakeController(spec, NanModel());
    ASSERT_TRUE(c->Gain(Eigen::Vector2d(3.0, 1.0)).ok()) << ControllerName(spec);
    const GainResult g = c->Gain(Eigen::Vector2d(6.0, 1.0));
    EXPECT_EQ(g.status, GainStatus::kNonFiniteModel) << ControllerName(spec);
    EXPECT_EQ(g.failure, "non_finite_model");
    EXPECT_THAT(g.message, HasSubstr("x = [6, 1]"));
  }
}

// R(x) = x1: positive definite only for x1 > 0.
Model StateDependentRModel() {
  Model m = PaperModel();
  m.name = "bad_r";
  m.R = [](const VectorXd& x) { return MatrixXd::Constant(1, 1, x(0)); };
  return m;
}

TEST(Controller, SdreRNotPositiveDefiniteIsInvalidModel) {
  const auto c = MakeController(SdreSpec{}, StateDependentRModel());
  ASSERT_TRUE(c->Gain(Eigen::Vector2d(3.0, 1.0)).ok());
  const GainResult g = c->Gain(Eigen::Vector2d(-1.0, 0.5));
  EXPECT_EQ(g.status, GainStatus::kInvalidModel);
  EXPECT_EQ(g.failure, "invalid_model");
  EXPECT_THAT(g.message, HasSubstr("x = [-1, 0.5]"));
}

TEST(Controller, IrlSdreRNotPositiveDefiniteIsInvalidModel) {
  const auto c = MakeController(IrlSdreSpec{}, StateDependentRModel());
  ASSERT_TRUE(c->Gain(Eigen::Vector2d(3.0, 1.0)).ok());
  GainResult g;
  ASSERT_NO_THROW(g = c->Gain(Eigen::Vector2d(-1.0, 0.5)));
  EXPECT_EQ(g.status, GainStatus::kInvalidModel);
  EXPECT_EQ(g.failure, "invalid_model");
  EXPECT_THAT(g.message, HasSubstr("x = [-1, 0.5]"));
}

using test::ThrownMessage;

TEST(Controller, InvalidSpecsThrow) {
  const Model model = PaperModel();
  IrlSdreSpec poles;
  poles.initial_poles = {-1.0, -2.0, -3.0};
  EXPECT_THAT(ThrownMessage([&] { MakeController(poles, model); }), HasSubstr("initial_poles"));
  IrlSdreSpec rollouts;
  rollouts.irl.rollouts = 2;  // < n(n+1)/2 = 3
  EXPECT_THAT(ThrownMessage([&] { MakeController(rollouts, model); }), HasSubstr("rollouts"));
  IrlSdreSpec source;
  source.irl.quadrature = IrlQuadrature::kSource;  // the Euler source measures no integral
  EXPECT_THAT(ThrownMessage([&] { MakeController(source, model); }), HasSubstr("quadrature"));
  SdreSpec care;
  care.care.residual_tolerance = -1.0;
  EXPECT_THROW(MakeController(care, model), std::invalid_argument);
  Model broken = model;
  broken.B = nullptr;
  EXPECT_THAT(ThrownMessage([&] { MakeController(SdreSpec{}, broken); }), HasSubstr("B(x)"));
}

}  // namespace
}  // namespace sdre
