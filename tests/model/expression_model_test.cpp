#include <sdre/io/expression_model.hpp>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <random>
#include <string>
#include <thread>
#include <vector>

namespace sdre {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

constexpr double kPi = 3.14159265358979323846;

// The paper's system (Section V) written as text.
ExpressionModelSpec PaperSpec() {
  ExpressionModelSpec s;
  s.name = "paper";
  s.states = {"x1", "x2"};
  s.inputs = {"u"};
  s.A = {{"1 - x1^2", "1"}, {"1 + x1*x2", "-1"}};
  s.B = {{"1"}, {"1"}};
  s.Q = {{"1", "0"}, {"0", "1"}};
  s.R = {{"1"}};
  return s;
}

// One state x and a 1 x 1 A(x) = `text`: evaluates the expression at x.
double Eval1(const std::string& text, double x, const std::map<std::string, double>& constants = {}) {
  ExpressionModelSpec s;
  s.states = {"x"};
  s.inputs = {"u"};
  s.constants = constants;
  s.A = {{text}};
  s.B = {{"1"}};
  s.Q = {{"1"}};
  s.R = {{"1"}};
  const Model m = MakeExpressionModel(s);
  return m.Evaluate(Eigen::VectorXd::Constant(1, x)).A(0, 0);
}

// Expects MakeExpressionModel(spec) to throw an ExpressionError for `entry` whose message
// contains every fragment.
void ExpectError(const ExpressionModelSpec& spec, const std::string& entry, const std::vector<std::string>& fragments) {
  try {
    MakeExpressionModel(spec);
    ADD_FAILURE() << "expected an ExpressionError for " << entry;
  } catch (const ExpressionError& e) {
    EXPECT_EQ(e.entry(), entry) << e.what();
    for (const std::string& f : fragments) EXPECT_THAT(e.what(), HasSubstr(f));
  }
}

double RelativeDifference(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).norm() / std::max(1.0, b.norm());
}

TEST(ExpressionModel, PaperModelEqualsTheCompiledOneAtRandomStates) {
  const Model e = MakeExpressionModel(PaperSpec());
  const Model c = PaperModel();
  ASSERT_NO_THROW(e.Validate());
  EXPECT_EQ(e.num_states, 2);
  EXPECT_EQ(e.num_inputs, 1);
  EXPECT_EQ(e.name, "paper");
  EXPECT_EQ(e.StateNames(), c.StateNames());
  EXPECT_EQ(e.InputNames(), c.InputNames());
  std::mt19937_64 gen(2024);
  std::uniform_real_distribution<double> d(-5.0, 5.0);
  for (int k = 0; k < 500; ++k) {
    const Eigen::Vector2d x(d(gen), d(gen));
    const Eigen::VectorXd u = Eigen::VectorXd::Constant(1, d(gen));
    const SdcMatrices se = e.Evaluate(x), sc = c.Evaluate(x);
    EXPECT_LE(RelativeDifference(se.A, sc.A), 1e-15) << "x = " << x.transpose();
    EXPECT_LE(RelativeDifference(se.B, sc.B), 1e-15);
    EXPECT_LE(RelativeDifference(se.Q, sc.Q), 1e-15);
    EXPECT_LE(RelativeDifference(se.R, sc.R), 1e-15);
    EXPECT_LE(RelativeDifference(e.PlantRhs(x, u), c.PlantRhs(x, u)), 1e-15);
    // The plant from the section's equations, independently of both factorizations.
    const Eigen::Vector2d rhs(x(0) - x(0) * x(0) * x(0) + x(1) + u(0), x(0) + x(0) * x(0) * x(1) - x(1) + u(0));
    EXPECT_LE(RelativeDifference(e.PlantRhs(x, u), rhs), 1e-14);
  }
}

TEST(ExpressionModel, FunctionsMatchTheCLibrary) {
  const double x = 0.37;
  EXPECT_DOUBLE_EQ(Eval1("sin(x)", x), std::sin(x));
  EXPECT_DOUBLE_EQ(Eval1("cos(x)", x), std::cos(x));
  EXPECT_DOUBLE_EQ(Eval1("tan(x)", x), std::tan(x));
  EXPECT_DOUBLE_EQ(Eval1("asin(x)", x), std::asin(x));
  EXPECT_DOUBLE_EQ(Eval1("acos(x)", x), std::acos(x));
  EXPECT_DOUBLE_EQ(Eval1("atan(x)", x), std::atan(x));
  EXPECT_DOUBLE_EQ(Eval1("atan2(x, -2)", x), std::atan2(x, -2.0));
  EXPECT_DOUBLE_EQ(Eval1("sinh(x)", x), std::sinh(x));
  EXPECT_DOUBLE_EQ(Eval1("cosh(x)", x), std::cosh(x));
  EXPECT_DOUBLE_EQ(Eval1("tanh(x)", x), std::tanh(x));
  EXPECT_DOUBLE_EQ(Eval1("exp(x)", x), std::exp(x));
  EXPECT_DOUBLE_EQ(Eval1("sqrt(x)", x), std::sqrt(x));
  EXPECT_DOUBLE_EQ(Eval1("abs(x)", -x), x);
  EXPECT_DOUBLE_EQ(Eval1("x^3", x), x * x * x);
  EXPECT_DOUBLE_EQ(Eval1("2^-x", x), std::pow(2.0, -x));
  EXPECT_DOUBLE_EQ(Eval1("-x^2", x), -(x * x));  // unary minus binds looser than ^, as in MATLAB
  EXPECT_DOUBLE_EQ(Eval1("pi * x", x), kPi * x);
  EXPECT_DOUBLE_EQ(Eval1("(x + 1) / (x - 1)", x), (x + 1) / (x - 1));
  // log is the natural logarithm, as in C and MATLAB (not log10).
  EXPECT_DOUBLE_EQ(Eval1("log(x)", x), std::log(x));
  EXPECT_DOUBLE_EQ(Eval1("log(x)", std::exp(1.0)), 1.0);
}

TEST(ExpressionModel, TernarySincIsFiniteAtZero) {
  const std::string sinc = "abs(x) < 1e-8 ? 1 : sin(x)/x";
  EXPECT_EQ(Eval1(sinc, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(Eval1(sinc, 0.5), std::sin(0.5) / 0.5);
  EXPECT_DOUBLE_EQ(Eval1(sinc, -2.0), std::sin(-2.0) / -2.0);
}

TEST(ExpressionModel, SeveralConditionalEntriesInOneMatrixEvaluateIndependently) {
  // The non-constant entries of a matrix are evaluated by one parser as a comma-separated list.
  ExpressionModelSpec s;
  s.states = {"a", "b"};
  s.inputs = {"u"};
  s.A = {{"a > 0 ? b : -b", "a < 0 ? 10 : a*b"}, {"b > a ? sin(a)/a : 3", "a^2 + b"}};
  s.B = {{"0"}, {"1"}};
  s.Q = {{"1", "0"}, {"0", "1"}};
  s.R = {{"1"}};
  const Model m = MakeExpressionModel(s);
  for (const Eigen::Vector2d& x : {Eigen::Vector2d(0.5, 2.0), Eigen::Vector2d(-0.5, 2.0), Eigen::Vector2d(3.0, -1.0)}) {
    const double a = x(0), b = x(1);
    const Eigen::MatrixXd A = m.Evaluate(x).A;
    EXPECT_DOUBLE_EQ(A(0, 0), a > 0 ? b : -b);
    EXPECT_DOUBLE_EQ(A(0, 1), a < 0 ? 10 : a * b);
    EXPECT_DOUBLE_EQ(A(1, 0), b > a ? std::sin(a) / a : 3);
    EXPECT_DOUBLE_EQ(A(1, 1), a * a + b);
  }
}

// muParser takes at most 100 characters in a name and fewer than 20000 in an expression
// (muParserDef.h); a longer name is refused when the model is read (it used to abort in the
// parser), and a matrix whose entries together are longer is evaluated in several pieces.
TEST(ExpressionModel, NamesLongerThanTheParserTakesAreRefusedByName) {
  ExpressionModelSpec s = PaperSpec();
  s.states[0] = std::string(101, 'a');
  ExpectError(s, "states[0]", {"101 characters is too long (at most 100)"});
  s = PaperSpec();
  s.constants[std::string(101, 'c')] = 1.0;
  ExpectError(s, "constants." + std::string(101, 'c'), {"too long"});
  s = PaperSpec();
  s.states[0] = std::string(100, 'a');  // the longest it takes
  s.A[0][0] = "1 - " + s.states[0] + "^2";
  s.A[1][0] = "1 + " + s.states[0] + "*x2";
  const Eigen::MatrixXd A = MakeExpressionModel(s).Evaluate(Eigen::Vector2d(3.0, 1.0)).A;
  EXPECT_DOUBLE_EQ(A(0, 0), -8.0);
  EXPECT_DOUBLE_EQ(A(1, 0), 4.0);
}

TEST(ExpressionModel, EntriesLongerTogetherThanOneParserExpressionAreEvaluatedInPieces) {
  // Each entry is x1 + x2 + ... (k terms of 0.001*x1): about 7000 characters, four of them.
  ExpressionModelSpec s = PaperSpec();
  std::string sum = "x2";
  for (int k = 0; k < 700; ++k) sum += " + 0.001*x1";
  s.A = {{sum, "1 + " + sum}, {"2*(" + sum + ")", sum + " - x2"}};
  const Model m = MakeExpressionModel(s);
  const Eigen::Vector2d x(2.0, -1.0);
  const double v = 0.7 * x(0) + x(1);
  const Eigen::MatrixXd A = m.Evaluate(x).A;
  EXPECT_NEAR(A(0, 0), v, 1e-12);
  EXPECT_NEAR(A(0, 1), 1 + v, 1e-12);
  EXPECT_NEAR(A(1, 0), 2 * v, 1e-12);
  EXPECT_NEAR(A(1, 1), v - x(1), 1e-12);
}

TEST(ExpressionModel, ConstantsAndConstantExpressions) {
  const std::map<std::string, double> c = {{"g", 9.81}, {"l", 0.5}};
  EXPECT_DOUBLE_EQ(Eval1("g/l * x", 2.0, c), 9.81 / 0.5 * 2.0);
  EXPECT_DOUBLE_EQ(Eval1("2*pi", 7.0), 2.0 * kPi);
  EXPECT_DOUBLE_EQ(Eval1("  -2.5e-3 ", 7.0), -2.5e-3);
  EXPECT_EQ(Eval1("0.1", 7.0), 0.1);  // a number is read exactly
}

TEST(ExpressionModel, PlantFAndGAreUsedWhenGiven) {
  ExpressionModelSpec s = PaperSpec();
  s.f = {"x2", "-x1 + 2*x2"};
  s.g = {{"0"}, {"1 + x1^2"}};
  const Model m = MakeExpressionModel(s);
  ASSERT_TRUE(static_cast<bool>(m.f));
  ASSERT_TRUE(static_cast<bool>(m.g));
  const Eigen::Vector2d x(0.5, -1.5);
  const Eigen::VectorXd u = Eigen::VectorXd::Constant(1, 2.0);
  const Eigen::VectorXd rhs = m.PlantRhs(x, u);
  EXPECT_DOUBLE_EQ(rhs(0), -1.5);
  EXPECT_DOUBLE_EQ(rhs(1), -0.5 - 3.0 + (1 + 0.25) * 2.0);
  // The SDC model itself is unchanged.
  EXPECT_DOUBLE_EQ(m.Evaluate(x).A(1, 0), 1 + 0.5 * -1.5);
  // Without f and g the plant is A(x) x + B(x) u.
  const Model p = MakeExpressionModel(PaperSpec());
  EXPECT_FALSE(static_cast<bool>(p.f));
  EXPECT_FALSE(static_cast<bool>(p.g));
}

TEST(ExpressionModel, StateDependentWeights) {
  ExpressionModelSpec s = PaperSpec();
  s.Q = {{"1 + x2^2", "0"}, {"0", "1"}};
  s.R = {{"1 + x1^2"}};
  const Model m = MakeExpressionModel(s);
  const Eigen::Vector2d x(2.0, 3.0);
  EXPECT_DOUBLE_EQ(m.Evaluate(x).Q(0, 0), 10.0);
  EXPECT_DOUBLE_EQ(m.Evaluate(x).Q(1, 1), 1.0);
  EXPECT_DOUBLE_EQ(m.Evaluate(x).R(0, 0), 5.0);
}

TEST(ExpressionModel, CopiesAndSeparateModelsGiveTheSameValues) {
  const Model a = MakeExpressionModel(PaperSpec());
  const Model copy = a;
  const Model b = MakeExpressionModel(PaperSpec());
  const Eigen::Vector2d x(1.5, -0.25), y(-3.0, 2.0);
  const Eigen::MatrixXd ax = a.Evaluate(x).A;
  const Eigen::MatrixXd by = b.Evaluate(y).A;
  const Eigen::MatrixXd cy = copy.Evaluate(y).A;
  EXPECT_EQ(a.Evaluate(x).A, ax);  // interleaved calls do not disturb each other
  EXPECT_EQ(by, cy);
  EXPECT_DOUBLE_EQ(ax(0, 0), 1 - 1.5 * 1.5);
  EXPECT_DOUBLE_EQ(by(1, 0), 1 + -3.0 * 2.0);
}

TEST(ExpressionModel, WrongStateSizeThrows) {
  const Model m = MakeExpressionModel(PaperSpec());
  EXPECT_THROW(m.Evaluate(Eigen::VectorXd::Zero(3)).A, std::invalid_argument);
}

TEST(ExpressionModelErrors, UnknownVariableNamesEntryStatesAndConstants) {
  ExpressionModelSpec s = PaperSpec();
  s.constants = {{"k", 2.0}};
  s.A[1][0] = "1 + y";
  ExpectError(s, "A[1][0]", {"unknown variable 'y'", "'1 + y'", "x1, x2", "k", "pi"});
}

TEST(ExpressionModelErrors, UnknownFunction) {
  ExpressionModelSpec s = PaperSpec();
  s.B[0][0] = "foo(x1)";
  ExpectError(s, "B[0][0]", {"unknown function 'foo'", "sin"});
  s.B[0][0] = "sin x1";
  ExpectError(s, "B[0][0]", {"function 'sin' must be followed by '('"});
}

TEST(ExpressionModelErrors, SyntaxErrorsGiveMuParsersMessageAndPosition) {
  ExpressionModelSpec s = PaperSpec();
  s.A[0][1] = "1 +* x2";
  ExpectError(s, "A[0][1]", {"syntax error", "'1 +* x2'", "position 3"});
  s.A[0][1] = "(1 + x2";
  ExpectError(s, "A[0][1]", {"syntax error", "parenthesis"});
  s.A[0][1] = "   ";
  ExpectError(s, "A[0][1]", {"empty expression"});
  s.A[0][1] = "1, x2";
  ExpectError(s, "A[0][1]", {"2 comma-separated expressions"});
  s.A[0][1] = "x1 = 3";
  ExpectError(s, "A[0][1]", {"assignment"});
}

TEST(ExpressionModelErrors, NonFiniteConstantEntry) {
  ExpressionModelSpec s = PaperSpec();
  s.Q[1][1] = "1/0";
  ExpectError(s, "Q[1][1]", {"evaluates to inf"});
}

TEST(ExpressionModelErrors, SizesNameTheMatrixAndTheExpectedSize) {
  ExpressionModelSpec s = PaperSpec();
  s.A.push_back({"0", "0"});
  ExpectError(s, "A", {"must be 2 x 2", "got 3 rows"});
  s = PaperSpec();
  s.A[1].push_back("0");
  ExpectError(s, "A[1]", {"must have 2 entries", "got 3"});
  s = PaperSpec();
  s.B = {{"1", "0"}, {"1", "0"}};
  ExpectError(s, "B[0]", {"must have 1 entries", "2 x 1"});
  s = PaperSpec();
  s.Q = {{"1"}};
  ExpectError(s, "Q", {"must be 2 x 2"});
  s = PaperSpec();
  s.R = {{"1", "0"}, {"0", "1"}};
  ExpectError(s, "R", {"must be 1 x 1"});
  s = PaperSpec();
  s.f = {"x1"};
  ExpectError(s, "f", {"must have 2 entries", "got 1"});
  s = PaperSpec();
  s.g = {{"1"}};
  ExpectError(s, "g", {"must be 2 x 1"});
}

TEST(ExpressionModelErrors, Names) {
  ExpressionModelSpec s = PaperSpec();
  s.states = {"x1", "2x"};
  ExpectError(s, "states[1]", {"'2x' is not a valid name"});
  s.states = {"x1", "x1"};
  ExpectError(s, "states[1]", {"used twice"});
  s.states = {"x1", "sin"};
  ExpectError(s, "states[1]", {"built-in"});
  s.states = {"pi", "x2"};
  ExpectError(s, "states[0]", {"built-in"});
  s = PaperSpec();
  s.inputs = {"x1"};
  ExpectError(s, "inputs[0]", {"used twice"});
  s.inputs = {};
  ExpectError(s, "inputs", {"at least one input"});
  s = PaperSpec();
  s.states = {};
  ExpectError(s, "states", {"at least one state"});
}

TEST(ExpressionModelErrors, Constants) {
  ExpressionModelSpec s = PaperSpec();
  s.constants = {{"x2", 1.0}};
  ExpectError(s, "constants.x2", {"also a state or input"});
  s.constants = {{"k", std::numeric_limits<double>::infinity()}};
  ExpectError(s, "constants.k", {"must be finite"});
  s.constants = {{"exp", 1.0}};
  ExpectError(s, "constants.exp", {"built-in"});
  s.constants = {{"my-k", 1.0}};
  ExpectError(s, "constants.my-k", {"not a valid name"});
}


// Every evaluator evaluates through parsers of its own; the parsers of one that ended are handed to
// the next (expression_model.hpp). A reused set must give the bits a fresh one gives, whatever it
// evaluated before: another state, another time, sub-expressions left at other values (B needs
// only w and D, so c and s stay at what an earlier evaluation of A left in its set).
ExpressionModelSpec ReuseSpec() {
  ExpressionModelSpec s;
  s.states = {"x1", "x2"};
  s.inputs = {"u"};
  s.time = TimeUse::kEverywhere;
  s.expressions = {{"w", "x1*x2 + t"}, {"D", "1 + w^2"}, {"c", "cos(x1)"}, {"s", "sin(x2)*c"}};
  s.A = {{"1 - x1^2", "s"}, {"-c/D", "w"}};
  s.B = {{"0"}, {"1/D"}};
  s.Q = {{"1 + x2^2", "0"}, {"0", "1"}};
  s.R = {{"1 + t^2"}};
  s.f = {"x2 + s", "-sin(x1) + w"};
  s.g = {{"0"}, {"1 + x1^2 + t"}};
  return s;
}

// A, B, Q, R and the plant's right-hand side at (t, x) with u = 0.5, as one column of numbers.
Eigen::VectorXd Everything(ModelEvaluator& ev, double t, const Eigen::Vector2d& x) {
  const SdcMatrices& sdc = ev.Sdc(t, x);
  Eigen::VectorXd dx(2);
  ev.PlantRhs(t, x, sdc, Eigen::VectorXd::Constant(1, 0.5), dx);
  Eigen::VectorXd out(4 + 2 + 4 + 1 + 2);
  out << sdc.A.reshaped(), sdc.B.reshaped(), sdc.Q.reshaped(), sdc.R.reshaped(), dx;
  return out;
}

// Bitwise equality (EXPECT_EQ on doubles would also take -0.0 for 0.0).
void ExpectSameBits(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  ASSERT_EQ(a.size(), b.size());
  for (Eigen::Index i = 0; i < a.size(); ++i)
    EXPECT_EQ(std::bit_cast<std::uint64_t>(a(i)), std::bit_cast<std::uint64_t>(b(i))) << "entry " << i;
}

TEST(ExpressionModelReuse, AnEvaluatorAfterAnotherGivesTheBitsOfAFreshModel) {
  const Model m = MakeExpressionModel(ReuseSpec());
  const Eigen::Vector2d x(0.9, -1.7), y(-0.35, 2.25);
  {
    ModelEvaluator first(m);
    Everything(first, 3.5, x);
  }
  ModelEvaluator second(m);  // takes the parsers the first one left
  const Eigen::VectorXd reused = Everything(second, 0.25, y);
  ModelEvaluator fresh(MakeExpressionModel(ReuseSpec()));  // a model of its own: nothing reused
  ExpectSameBits(reused, Everything(fresh, 0.25, y));
  // and the values are the formulas' (an independent check that the reused set is not stale)
  const double w = y(0) * y(1) + 0.25, D = 1 + w * w, c = std::cos(y(0));
  EXPECT_DOUBLE_EQ(reused(3), w);                        // A(1, 1)
  EXPECT_DOUBLE_EQ(reused(5), 1 / D);                    // B(1, 0)
  EXPECT_DOUBLE_EQ(reused(2), std::sin(y(1)) * c);       // A(0, 1)
  EXPECT_DOUBLE_EQ(reused(10), 1 + 0.25 * 0.25);         // R
  EXPECT_DOUBLE_EQ(reused(12), -std::sin(y(0)) + w + (1 + y(0) * y(0) + 0.25) * 0.5);  // dx2
}

TEST(ExpressionModelReuse, EvaluatorsAliveAtOnceDoNotShareParsers) {
  const Model m = MakeExpressionModel(ReuseSpec());
  const Eigen::Vector2d x(0.9, -1.7), y(-0.35, 2.25);
  ModelEvaluator a(m), b(m);
  const Eigen::VectorXd ax = Everything(a, 1.0, x);
  const Eigen::VectorXd by = Everything(b, 2.0, y);
  ExpectSameBits(Everything(a, 1.0, x), ax);  // b's evaluation did not move a's state
  ModelEvaluator fresh(MakeExpressionModel(ReuseSpec()));
  ExpectSameBits(by, Everything(fresh, 2.0, y));
}

TEST(ExpressionModelReuse, AnEvaluatorMayOutliveItsModel) {
  std::optional<ModelEvaluator> ev;
  {
    const Model m = MakeExpressionModel(ReuseSpec());
    ev.emplace(m);
  }
  const Eigen::Vector2d x(0.4, 0.6);
  const Eigen::VectorXd v = Everything(*ev, 0.0, x);
  ev.reset();  // hands its parsers to a pool only it kept alive
  ModelEvaluator fresh(MakeExpressionModel(ReuseSpec()));
  ExpectSameBits(v, Everything(fresh, 0.0, x));
}

TEST(ExpressionModelReuse, ThreadsMakingEvaluatorsOfOneModelGetTheSerialBits) {
  const Model m = MakeExpressionModel(ReuseSpec());
  constexpr int kThreads = 4, kRounds = 40;
  auto state = [](int thread, int round) {
    return Eigen::Vector2d(0.1 * thread - 0.7 + 0.013 * round, 1.3 - 0.05 * round + 0.2 * thread);
  };
  std::vector<std::vector<Eigen::VectorXd>> got(kThreads);
  std::vector<std::thread> pool;
  for (int k = 0; k < kThreads; ++k)
    pool.emplace_back([&, k] {
      for (int r = 0; r < kRounds; ++r) {
        ModelEvaluator ev(m);  // a fresh binding each round, through the shared pool
        got[static_cast<std::size_t>(k)].push_back(Everything(ev, 0.1 * r, state(k, r)));
      }
    });
  for (std::thread& t : pool) t.join();
  const Model reference = MakeExpressionModel(ReuseSpec());
  ModelEvaluator serial(reference);
  for (int k = 0; k < kThreads; ++k)
    for (int r = 0; r < kRounds; ++r)
      ExpectSameBits(got[static_cast<std::size_t>(k)][static_cast<std::size_t>(r)],
                     Everything(serial, 0.1 * r, state(k, r)));
}

}  // namespace
}  // namespace sdre
