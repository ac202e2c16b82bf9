// Controllers built by MakeController, checked against the independent reference SolveCare at
// the same state, and every status a gain computation can end with.
#include <sdre/control/controller.hpp>
#include <sdre/control/registry.hpp>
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

// One gain request through the controller contract: the model's matrices at x, then Compute.
GainOutput Gain(Controller& c, const Model& model, const VectorXd& x, double t = 0.0) {
  ModelEvaluator ev(model);
  GainOutput out = MakeGainOutput(model.num_inputs, model.num_states);
  c.Compute(t, x, ev.Sdc(t, x), out);
  return out;
}

double Value(const ControllerReport& r, const std::string& name) {
  for (const Diagnostic& d : r.values)
    if (d.name == name) return d.value;
  ADD_FAILURE() << "no diagnostic " << name;
  return -1.0;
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
    const GainOutput g = Gain(*c, model, Eigen::Vector2d(3.0, 1.0));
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
    const GainOutput g = Gain(*c, PaperModel(), x);
    ASSERT_TRUE(g.ok());
    EXPECT_TRUE(g.K.isZero(0.0)) << g.K;
    EXPECT_EQ(g.K.rows(), 1);
    EXPECT_EQ(g.K.cols(), 2);
  }
  EXPECT_TRUE(c->Report().values.empty());
  EXPECT_FALSE(c->EnableP());
}

// A wiring test: the controller gives the gain of the solver it calls (CareGain makes the same
// call). The answer itself is checked against properties that do not depend on that solver in
// the second half: P solves the CARE, is symmetric positive definite, K = R^-1 B'P, and A - BK
// is Hurwitz (together they determine the stabilizing solution).
TEST(Controller, SdreGainIsTheCareGain) {
  const Model model = PaperModel();
  const auto c = MakeController(SdreSpec{}, model);
  for (const VectorXd& x : SomeStates()) {
    const GainOutput g = Gain(*c, model, x);
    ASSERT_TRUE(g.ok()) << g.message;
    const MatrixXd K = CareGain(model, x);
    EXPECT_LT((g.K - K).norm(), 1e-12 * K.norm()) << "x = " << x.transpose();
    EXPECT_FALSE(g.has_P);  // not asked for
  }
  EXPECT_EQ(Value(c->Report(), "care_solves"), static_cast<double>(SomeStates().size()));
  ASSERT_TRUE(c->EnableP());
  const VectorXd x = Eigen::Vector2d(3.0, 1.0);
  const GainOutput g = Gain(*c, model, x);
  ASSERT_TRUE(g.has_P);
  const SdcMatrices s = model.Evaluate(x);
  EXPECT_LT(CareResidual(s.A, s.B, s.Q, s.R, g.P), 1e-12);
  for (const VectorXd& y : SomeStates()) {
    const GainOutput h = Gain(*c, model, y);
    ASSERT_TRUE(h.ok() && h.has_P) << h.message;
    const SdcMatrices sy = model.Evaluate(y);
    const MatrixXd res = sy.A.transpose() * h.P + h.P * sy.A - h.P * sy.B * sy.R.inverse() * sy.B.transpose() * h.P + sy.Q;
    EXPECT_LT(res.norm(), 1e-10 * std::max(1.0, h.P.norm())) << "y = " << y.transpose();
    EXPECT_LT((h.P - h.P.transpose()).norm(), 1e-12 * h.P.norm());
    EXPECT_GT(Eigen::SelfAdjointEigenSolver<MatrixXd>(h.P).eigenvalues().minCoeff(), 0.0);
    EXPECT_LT((h.K - sy.R.inverse() * sy.B.transpose() * h.P).norm(), 1e-12 * std::max(1.0, h.K.norm()));
    EXPECT_LT((sy.A - sy.B * h.K).eigenvalues().real().maxCoeff(), 0.0) << "y = " << y.transpose();
  }
}

TEST(Controller, IrlSdreGainNearCareAndDeterministicPerSeedAndPoint) {
  const Model model = PaperModel();
  const VectorXd x0 = Eigen::Vector2d(3.0, 1.0);
  const MatrixXd K_care = CareGain(model, x0);

  IrlSdreSpec spec;  // the paper variant
  spec.seed = 17;
  const auto a = MakeController(spec, model);
  const auto b = MakeController(spec, model);
  spec.seed = 18;
  const auto c = MakeController(spec, model);
  const GainOutput ga = Gain(*a, model, x0), gb = Gain(*b, model, x0), gc = Gain(*c, model, x0);
  ASSERT_TRUE(ga.ok()) << ga.message;
  ASSERT_TRUE(gb.ok()) << gb.message;
  ASSERT_TRUE(gc.ok()) << gc.message;
  EXPECT_LT(RelErr(ga.K, K_care), 0.015) << ga.K << " vs CARE " << K_care;
  EXPECT_LT(RelErr(gc.K, K_care), 0.015);
  EXPECT_TRUE((ga.K.array() == gb.K.array()).all()) << ga.K << " vs " << gb.K;
  EXPECT_FALSE((ga.K.array() == gc.K.array()).all());
  const ControllerReport r = a->Report();
  EXPECT_EQ(Value(r, "irl_calls"), 1.0);
  EXPECT_GE(Value(r, "irl_iterations"), 1.0);
  EXPECT_EQ(Value(r, "irl_not_converged"), 0.0);
  EXPECT_EQ(Value(r, "irl_min_rank"), 3.0);

  // The draws are seeded by the point: the same request gives the same gain, another time or
  // another state gives fresh draws.
  const GainOutput again = Gain(*a, model, x0);
  EXPECT_TRUE((again.K.array() == ga.K.array()).all());
  const GainOutput later = Gain(*a, model, x0, 0.5);
  ASSERT_TRUE(later.ok());
  EXPECT_FALSE((later.K.array() == ga.K.array()).all());
  EXPECT_LT(RelErr(later.K, K_care), 0.015);
}

// The contract of controller.hpp: Compute() depends on the point and the committed state only,
// so trials elsewhere leave no trace, for every controller of the registry.
TEST(Controller, TrialsLeaveNoTraceForEveryRegisteredController) {
  const Model model = PaperModel();
  for (const ControllerEntry& entry : Controllers()) {
    SCOPED_TRACE(entry.name);
    const auto c = MakeController(entry.defaults, model);
    const VectorXd x = Eigen::Vector2d(1.5, -0.7);
    const GainOutput first = Gain(*c, model, x, 0.25);
    ASSERT_TRUE(first.ok()) << first.message;
    for (const VectorXd& y : SomeStates()) Gain(*c, model, y, 0.3);  // trial points, not committed
    const GainOutput second = Gain(*c, model, x, 0.25);
    ASSERT_TRUE(second.ok());
    EXPECT_TRUE((first.K.array() == second.K.array()).all()) << first.K << " vs " << second.K;
  }
}

// A warm start advances only on Commit(); it converges to the CARE gain either way.
TEST(Controller, SdreWarmStartAdvancesOnCommitOnly) {
  const Model model = PaperModel();
  SdreSpec spec;
  spec.warm_start = CareWarmStart::kPreviousSolution;
  const auto c = MakeController(spec, model);
  const VectorXd x1 = Eigen::Vector2d(3.0, 1.0), x2 = Eigen::Vector2d(2.9, 1.05);
  const GainOutput g1 = Gain(*c, model, x1);
  ASSERT_TRUE(g1.ok() && g1.has_P);
  const GainOutput cold = Gain(*c, model, x2);  // nothing committed: a cold solve
  c->Commit(g1);
  const GainOutput warm = Gain(*c, model, x2);  // Newton-Kleinman from P(x1)
  ASSERT_TRUE(cold.ok() && warm.ok());
  EXPECT_LT(RelErr(warm.K, CareGain(model, x2)), 1e-12);
  EXPECT_LT(RelErr(cold.K, CareGain(model, x2)), 1e-12);
}

TEST(ControllerRegistry, NamesKeysDefaultsAndReaders) {
  std::vector<std::string> names;
  for (const ControllerEntry& e : Controllers()) {
    names.push_back(e.name);
    EXPECT_EQ(FindController(e.name), &e);
    EXPECT_EQ(ControllerName(e.defaults), e.name);
    EXPECT_FALSE(e.summary.empty());
    std::string why;
    EXPECT_TRUE(IsValid(e.defaults, 2, &why)) << e.name << ": " << why;
  }
  EXPECT_EQ(names, (std::vector<std::string>{"sdre", "irl_sdre", "uncontrolled"}));
  EXPECT_EQ(ControllerNameList(), "sdre, irl_sdre, uncontrolled");
  EXPECT_EQ(FindController("lqr"), nullptr);
  EXPECT_TRUE(FindController("sdre")->has_P);
  EXPECT_FALSE(FindController("uncontrolled")->has_P);
}

TEST(Controller, IrlSdreRk4VariantWithin1e3OfCare) {
  const Model model = PaperModel();
  const auto c = MakeController(IrlSdreSpec::Rk4Variant(), model);
  for (const VectorXd& x : SomeStates()) {
    const GainOutput g = Gain(*c, model, x);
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
  const GainOutput g = Gain(*c, model, x);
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
  const Model m = VanishingInputModel();
  const auto c = MakeController(SdreSpec{}, m);
  ASSERT_TRUE(Gain(*c, m, Eigen::Vector2d(3.0, 1.0)).ok());  // fine away from x1 = 0
  const GainOutput g = Gain(*c, m, Eigen::Vector2d(0.0, 2.5));
  EXPECT_EQ(g.status, GainStatus::kFailed);
  EXPECT_FALSE(g.ok());
  EXPECT_EQ(g.cause, Cause(CareStatus::kNotStabilizable));
  EXPECT_EQ(g.cause.Name(), "care.not_stabilizable");
  EXPECT_THAT(g.message, HasSubstr("x = [0, 2.5]"));
}

TEST(Controller, IrlSdreNotControllableIsInitialGainFailed) {
  const Model m = VanishingInputModel();
  const auto c = MakeController(IrlSdreSpec{}, m);
  const GainOutput g = Gain(*c, m, Eigen::Vector2d(0.0, 2.5));
  EXPECT_EQ(g.status, GainStatus::kFailed);
  EXPECT_EQ(g.cause.Name(), "place.not_controllable");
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
    const Model m = NanModel();
    const auto c = MakeController(spec, m);
    ASSERT_TRUE(Gain(*c, m, Eigen::Vector2d(3.0, 1.0)).ok()) << ControllerName(spec);
    const GainOutput g = Gain(*c, m, Eigen::Vector2d(6.0, 1.0));
    EXPECT_EQ(g.status, GainStatus::kFailed) << ControllerName(spec);
    EXPECT_EQ(g.cause.Name(), "model.non_finite");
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

TEST(Controller, RNotPositiveDefiniteIsInvalidModel) {
  const Model m = StateDependentRModel();
  for (const ControllerSpec& spec : std::vector<ControllerSpec>{SdreSpec{}, IrlSdreSpec{}}) {
    const auto c = MakeController(spec, m);
    ASSERT_TRUE(Gain(*c, m, Eigen::Vector2d(3.0, 1.0)).ok());
    GainOutput g;
    ASSERT_NO_THROW(g = Gain(*c, m, Eigen::Vector2d(-1.0, 0.5)));
    EXPECT_EQ(g.status, GainStatus::kFailed);
    EXPECT_EQ(g.cause.Name(), "model.invalid");
    EXPECT_THAT(g.message, HasSubstr("x = [-1, 0.5]"));
  }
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
