#include <sdre/model/model.hpp>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <random>
#include <stdexcept>
#include <string>
#include <vector>

namespace sdre {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

// The paper's plant written out independently (Section V).
Eigen::Vector2d PaperDrift(const Eigen::Vector2d& x) {
  return {x(0) - x(0) * x(0) * x(0) + x(1), x(0) + x(0) * x(0) * x(1) - x(1)};
}

// A minimal valid model: n = 3 states, m = 2 inputs, no f or g.
Model SmallModel() {
  Model m;
  m.name = "small";
  m.num_states = 3;
  m.num_inputs = 2;
  m.A = [](const Eigen::VectorXd& x) {
    Eigen::MatrixXd a(3, 3);
    a << 0, 1, 0, 0, 0, 1, -x(0), -2, -3;
    return a;
  };
  m.B = [](const Eigen::VectorXd& x) {
    Eigen::MatrixXd b(3, 2);
    b << 1, 0, 0, x(1), 1, 1;
    return b;
  };
  m.Q = [](const Eigen::VectorXd&) { return Eigen::MatrixXd::Identity(3, 3).eval(); };
  m.R = [](const Eigen::VectorXd&) { return Eigen::MatrixXd::Identity(2, 2).eval(); };
  return m;
}

void ExpectInvalid(const Model& m, const std::string& fragment) {
  try {
    m.Validate();
    ADD_FAILURE() << "expected std::invalid_argument containing '" << fragment << "'";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr(fragment));
  }
}

TEST(PaperModel, SdcFactorizationIsExactAtRandomStates) {
  const Model m = PaperModel();
  EXPECT_NO_THROW(m.Validate());
  EXPECT_EQ(m.num_states, 2);
  EXPECT_EQ(m.num_inputs, 1);
  std::mt19937_64 gen(12345);
  std::uniform_real_distribution<double> d(-5.0, 5.0);
  for (int k = 0; k < 200; ++k) {
    const Eigen::Vector2d x(d(gen), d(gen));
    const Eigen::VectorXd ax = m.Evaluate(x).A * x;
    const Eigen::Vector2d want = PaperDrift(x);
    const double scale = std::max(1.0, want.cwiseAbs().maxCoeff());
    EXPECT_LE((ax - want).cwiseAbs().maxCoeff(), 1e-13 * scale) << "x = " << x.transpose();
    // The plant the simulation integrates (f if given, else A(x) x) is the paper's drift too.
    EXPECT_LE((m.PlantRhs(x, Eigen::VectorXd::Zero(1)) - want).cwiseAbs().maxCoeff(), 1e-13 * scale)
        << "x = " << x.transpose();
    if (m.f) {
      EXPECT_LE((m.PlantRhs(x, Eigen::VectorXd::Zero(1)) - want).cwiseAbs().maxCoeff(), 1e-13 * scale) << "x = " << x.transpose();
    }
  }
}

TEST(PaperModel, MatricesAreThePapers) {
  const Model m = PaperModel();
  const SdcMatrices s = m.Evaluate(Eigen::Vector2d(2.0, -3.0));
  Eigen::Matrix2d a;
  a << 1.0 - 4.0, 1.0, 1.0 - 6.0, -1.0;
  EXPECT_EQ(s.A, Eigen::MatrixXd(a));
  EXPECT_EQ(s.B, Eigen::MatrixXd::Ones(2, 1));
  EXPECT_EQ(s.Q, Eigen::MatrixXd::Identity(2, 2));
  EXPECT_EQ(s.R, Eigen::MatrixXd::Identity(1, 1));
  EXPECT_TRUE(s.AllFinite());
  // The true plant with an input: f(x) + B u.
  const Eigen::Vector2d x(0.7, -1.2);
  const Eigen::VectorXd u = Eigen::VectorXd::Constant(1, 0.3);
  const Eigen::Vector2d want = PaperDrift(x) + Eigen::Vector2d(0.3, 0.3);
  EXPECT_LE((m.PlantRhs(x, u) - want).cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_THAT(m.StateNames(), ElementsAre("x1", "x2"));
  EXPECT_THAT(m.InputNames(), ElementsAre("u"));
}

TEST(ModelValidate, AcceptsAMinimalModel) { EXPECT_NO_THROW(SmallModel().Validate()); }

TEST(ModelValidate, ThrowsForMissingFunctions) {
  Model m = SmallModel();
  m.A = nullptr;
  ExpectInvalid(m, "A(x)");
  m = SmallModel();
  m.B = nullptr;
  ExpectInvalid(m, "B(x)");
  m = SmallModel();
  m.Q = nullptr;
  ExpectInvalid(m, "Q(x)");
  m = SmallModel();
  m.R = nullptr;
  ExpectInvalid(m, "R(x)");
}

TEST(ModelValidate, ThrowsForBadSizes) {
  Model m = SmallModel();
  m.num_states = 0;
  ExpectInvalid(m, "num_states");
  m = SmallModel();
  m.num_inputs = 0;
  ExpectInvalid(m, "num_inputs");
}

TEST(ModelValidate, ThrowsForWrongNameCounts) {
  Model m = SmallModel();
  m.state_names = {"a", "b"};
  ExpectInvalid(m, "state_names");
  m = SmallModel();
  m.input_names = {"u1", "u2", "u3"};
  ExpectInvalid(m, "input_names");
  m = SmallModel();
  m.state_names = {"a", "b", "c"};
  m.input_names = {"p", "q"};
  EXPECT_NO_THROW(m.Validate());
}

TEST(ModelEvaluate, WrongSizedMatrixThrowsNamingTheFunction) {
  Model m = SmallModel();
  m.A = [](const Eigen::VectorXd&) { return Eigen::MatrixXd::Identity(2, 2).eval(); };
  try {
    m.Evaluate(Eigen::Vector3d(1.0, 2.0, 3.0));
    ADD_FAILURE() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("A(x)"));
    EXPECT_THAT(e.what(), HasSubstr("3 x 3"));
    EXPECT_THAT(e.what(), HasSubstr("2 x 2"));
  }
  m = SmallModel();
  m.R = [](const Eigen::VectorXd&) { return Eigen::MatrixXd::Identity(3, 3).eval(); };
  try {
    m.Evaluate(Eigen::Vector3d(1.0, 2.0, 3.0));
    ADD_FAILURE() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("R(x)"));
  }
}

TEST(ModelEvaluate, WrongSizedStateThrows) {
  const Model m = SmallModel();
  EXPECT_THROW(m.Evaluate(Eigen::Vector2d(1.0, 2.0)), std::invalid_argument);
}

TEST(ModelPlantRhs, DefaultsToSdcForm) {
  const Model m = SmallModel();
  const Eigen::Vector3d x(0.5, -1.5, 2.0);
  const Eigen::Vector2d u(0.25, -0.75);
  const Eigen::VectorXd want = m.Evaluate(x).A * x + m.Evaluate(x).B * u;
  EXPECT_LE((m.PlantRhs(x, u) - want).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(ModelPlantRhs, UsesTheTruePlantWhenGiven) {
  Model m = SmallModel();
  m.f = [](const Eigen::VectorXd& x) { return Eigen::VectorXd(2.0 * x); };
  m.g = [](const Eigen::VectorXd&) { return Eigen::MatrixXd::Ones(3, 2).eval(); };
  const Eigen::Vector3d x(0.5, -1.5, 2.0);
  const Eigen::Vector2d u(0.25, -0.75);
  const Eigen::Vector3d want = 2.0 * x + Eigen::Vector3d::Constant(-0.5);
  EXPECT_LE((m.PlantRhs(x, u) - want).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(ModelPlantRhs, WrongSizedPlantFunctionThrows) {
  Model m = SmallModel();
  m.f = [](const Eigen::VectorXd&) { return Eigen::VectorXd::Zero(2).eval(); };
  try {
    m.PlantRhs(Eigen::Vector3d(1, 2, 3), Eigen::Vector2d(0, 0));
    ADD_FAILURE() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("f(x)"));
  }
}

TEST(ModelNames, DefaultsFillIn) {
  Model m = SmallModel();
  EXPECT_THAT(m.StateNames(), ElementsAre("x1", "x2", "x3"));
  EXPECT_THAT(m.InputNames(), ElementsAre("u1", "u2"));
  m.num_inputs = 1;
  EXPECT_THAT(m.InputNames(), ElementsAre("u"));
  m.state_names = {"p", "v", "a"};
  m.input_names = {"thrust"};
  EXPECT_THAT(m.StateNames(), ElementsAre("p", "v", "a"));
  EXPECT_THAT(m.InputNames(), ElementsAre("thrust"));
}

}  // namespace
}  // namespace sdre
