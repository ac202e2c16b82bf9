// The model language of issue 13: named sub-expressions, constants defined by expressions,
// the added functions, the time t, and the errors of each. Values are checked against the same
// formulas computed directly in C++.

#include <sdre/io/expression_model.hpp>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace sdre {
namespace {

using ::testing::HasSubstr;

ExpressionModelSpec TwoStates() {
  ExpressionModelSpec s;
  s.states = {"x1", "x2"};
  s.inputs = {"u"};
  s.A = {{"0", "1"}, {"-1", "0"}};
  s.B = {{"0"}, {"1"}};
  s.Q = {{"1", "0"}, {"0", "1"}};
  s.R = {{"1"}};
  return s;
}

std::string ErrorOf(const ExpressionModelSpec& s, std::string* entry = nullptr) {
  try {
    MakeExpressionModel(s);
  } catch (const ExpressionError& e) {
    if (entry != nullptr) *entry = e.entry();
    return e.what();
  }
  return "(no error)";
}

TEST(ExpressionLanguage, SubExpressionsAreEvaluatedInOrderAtEveryState) {
  ExpressionModelSpec s = TwoStates();
  s.expressions = {{"w", "x1*x2"}, {"D", "1 + w^2"}, {"c", "cos(x1)"}};
  s.A = {{"0", "1"}, {"-c/D", "w"}};
  s.B = {{"0"}, {"1/D"}};
  const Model m = MakeExpressionModel(s);
  EXPECT_FALSE(m.B.is_constant());
  for (const auto& [x1, x2] : {std::pair{0.3, -1.2}, std::pair{2.0, 0.5}, std::pair{0.0, 0.0}}) {
    const SdcMatrices v = m.Evaluate(Eigen::Vector2d(x1, x2));
    const double w = x1 * x2, D = 1 + w * w;
    EXPECT_DOUBLE_EQ(v.A(1, 0), -std::cos(x1) / D);
    EXPECT_DOUBLE_EQ(v.A(1, 1), w);
    EXPECT_DOUBLE_EQ(v.B(1, 0), 1 / D);
  }
}

TEST(ExpressionLanguage, AnExpressionWithoutStateIsAConstant) {
  ExpressionModelSpec s = TwoStates();
  s.constants = {{"k", 2.0}};
  s.expressions = {{"k2", "k^2 + pi"}};
  s.B = {{"0"}, {"k2"}};
  const Model m = MakeExpressionModel(s);
  EXPECT_TRUE(m.B.is_constant());  // evaluated once, not per state
  EXPECT_DOUBLE_EQ(m.Evaluate(Eigen::Vector2d(1, 2)).B(1, 0), 4.0 + M_PI);
}

TEST(ExpressionLanguage, SelfAndForwardReferencesAreRefused) {
  ExpressionModelSpec s = TwoStates();
  s.expressions = {{"a", "a + x1"}};
  std::string entry;
  EXPECT_THAT(ErrorOf(s, &entry), HasSubstr("refers to itself"));
  EXPECT_EQ(entry, "expressions.a");
  s.expressions = {{"a", "2*b"}, {"b", "x1"}};
  EXPECT_THAT(ErrorOf(s, &entry), HasSubstr("'b', which is defined after it"));
  EXPECT_EQ(entry, "expressions.a");
  s.expressions = {{"x1", "2"}};
  EXPECT_THAT(ErrorOf(s, &entry), HasSubstr("also a state"));
  s.expressions = {{"t", "2"}};
  EXPECT_THAT(ErrorOf(s, &entry), HasSubstr("'t' is the time"));
}

TEST(ExpressionLanguage, UnknownNamesGetADidYouMean) {
  ExpressionModelSpec s = TwoStates();
  s.A = {{"0", "1"}, {"-x3", "0"}};
  std::string entry;
  const std::string e = ErrorOf(s, &entry);
  EXPECT_EQ(entry, "A[1][0]");
  EXPECT_THAT(e, HasSubstr("unknown variable 'x3'"));
  EXPECT_THAT(e, HasSubstr("did you mean 'x1'?"));
  s.A = {{"0", "1"}, {"sinx(x1)", "0"}};
  EXPECT_THAT(ErrorOf(s), HasSubstr("unknown function 'sinx'"));
  EXPECT_THAT(ErrorOf(s), HasSubstr("did you mean 'sin'?"));
}

TEST(ExpressionLanguage, AddedFunctions) {
  ExpressionModelSpec s = TwoStates();
  s.A = {{"sinc(x1)", "hypot(x1, x2)"}, {"clamp(x2, -1, 1)", "atan2(x2, x1)"}};
  const Model m = MakeExpressionModel(s);
  const SdcMatrices at0 = m.Evaluate(Eigen::Vector2d(0.0, 3.0));
  EXPECT_EQ(at0.A(0, 0), 1.0);  // sinc(0) = 1 exactly
  EXPECT_EQ(at0.A(1, 0), 1.0);
  const SdcMatrices v = m.Evaluate(Eigen::Vector2d(0.7, -4.0));
  EXPECT_DOUBLE_EQ(v.A(0, 0), std::sin(0.7) / 0.7);
  EXPECT_DOUBLE_EQ(v.A(0, 1), std::hypot(0.7, -4.0));
  EXPECT_EQ(v.A(1, 0), -1.0);
  EXPECT_DOUBLE_EQ(v.A(1, 1), std::atan2(-4.0, 0.7));
  for (const char* f : {"sinc", "hypot", "atan2", "sec", "csc", "cot", "clamp"})
    EXPECT_THAT(ExpressionFunctionNames(), ::testing::Contains(std::string(f)));
}

TEST(ExpressionLanguage, TimeInThePlantByDefault) {
  ExpressionModelSpec s = TwoStates();
  s.expressions = {{"d", "0.5*cos(1.2*t)"}};
  s.f = {"x2", "-x1 + d"};
  const Model m = MakeExpressionModel(s);
  const Eigen::VectorXd dx = m.PlantRhs(Eigen::Vector2d(1.0, 2.0), Eigen::VectorXd::Zero(1), 3.0);
  EXPECT_DOUBLE_EQ(dx(0), 2.0);
  EXPECT_DOUBLE_EQ(dx(1), -1.0 + 0.5 * std::cos(1.2 * 3.0));
}

TEST(ExpressionLanguage, TimeInTheSdcModelOnlyWhenDeclared) {
  ExpressionModelSpec s = TwoStates();
  s.A = {{"0", "1"}, {"-1 - 0.1*t", "0"}};
  std::string entry;
  EXPECT_THAT(ErrorOf(s, &entry), HasSubstr("time_varying = true"));
  EXPECT_EQ(entry, "A[1][0]");
  // through a sub-expression too
  s.A = {{"0", "1"}, {"-k", "0"}};
  s.expressions = {{"k", "1 + 0.1*t"}};
  EXPECT_THAT(ErrorOf(s, &entry), HasSubstr("depends on the time t"));
  s.time = TimeUse::kEverywhere;
  const Model m = MakeExpressionModel(s);
  EXPECT_DOUBLE_EQ(m.Evaluate(Eigen::Vector2d(1, 1), 2.0).A(1, 0), -1.2);
  // declared time-free: not even in f
  s = TwoStates();
  s.time = TimeUse::kNowhere;
  s.f = {"x2", "-x1 + cos(t)"};
  EXPECT_THAT(ErrorOf(s, &entry), HasSubstr("time_varying = false"));
  EXPECT_EQ(entry, "f[1]");
}

TEST(ExpressionLanguage, ConstantsFromEarlierConstants) {
  const auto v = EvaluateConstants({{"l", "2"}, {"lc", "l/2"}, {"I", "lc^2/3 + pi"}});
  EXPECT_EQ(v.at("lc"), 1.0);
  EXPECT_DOUBLE_EQ(v.at("I"), 1.0 / 3 + M_PI);
  // an override changes what comes after it
  const auto w = EvaluateConstants({{"l", "2"}, {"lc", "l/2"}}, {{"l", 6.0}});
  EXPECT_EQ(w.at("lc"), 3.0);
  const auto error = [](const std::vector<NamedExpression>& c) {
    try {
      EvaluateConstants(c);
    } catch (const ExpressionError& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_THAT(error({{"a", "b + 1"}, {"b", "2"}}), HasSubstr("'b', which is defined after it"));
  EXPECT_THAT(error({{"a", "a"}}), HasSubstr("refers to itself"));
  EXPECT_THAT(error({{"a", "log(0) - 1"}}), HasSubstr("must be finite"));
  EXPECT_THAT(error({{"a", "foo + 1"}}), HasSubstr("unknown name 'foo'"));
}

}  // namespace
}  // namespace sdre
