// What a failed CARE says (issue 13): a pair (A(x), B(x)) that loses stabilizability at a state
// is named as such, exactly at the loss (status not_stabilizable) and near it (the status of the
// method's failure, with the distance to uncontrollability in the words); a well-posed but
// ill-conditioned problem is not called unstabilizable; a method that falls back says so. The
// distances expected below come from left eigenvectors derived by hand in the comments, not from
// the solver.
#include <sdre/linalg/care.hpp>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "support/cli_support.hpp"
#include "support/test_support.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>

namespace sdre {
namespace {

using Eigen::MatrixXd;
using test::M;
using testing::HasSubstr;
using testing::Not;
namespace fs = std::filesystem;

// The relative distance the message states ("uncontrollable to within D relative"), or -1.
double StatedDistance(const std::string& message) {
  static const std::regex re("uncontrollable \\(?to within ([0-9.eE+-]+) relative");
  std::smatch m;
  return std::regex_search(message, m, re) ? std::stod(m[1]) : -1.0;
}

// n = 2: A = diag(1, -1), B = [d; 1]. The unstable mode 1 has the left eigenvector y = [1, 0], so
// its coupling ||y B|| / (||y|| ||B||) is |d| / sqrt(1 + d^2); at d = 0 it is uncontrollable.
struct Pair2 {
  MatrixXd A = M({{1, 0}, {0, -1}}), B, Q = MatrixXd::Identity(2, 2), R = M({{1}});
  explicit Pair2(double d) : B(M({{d}, {1}})) {}
  double coupling() const { return std::abs(B(0, 0)) / B.norm(); }
};

// n = 4: the cart-pole's SDC form (scenarios/cart_pole.toml, omega = 0) at the angle theta:
//   A = [[0, 0, 1, 0], [0, 0, 0, 1], [0, a32, 0, 0], [0, a42, 0, 0]], B = [0; 0; 1/D; -cos/(l D)].
// For the unstable mode lambda = sqrt(a42), y A = lambda y gives y = [0, lambda, 0, 1], so the
// coupling is |cos(theta)| / (l D) / (sqrt(lambda^2 + 1) ||B||): zero at theta = pi/2.
struct CartPole {
  MatrixXd A = MatrixXd::Zero(4, 4), B = MatrixXd::Zero(4, 1), Q = MatrixXd::Identity(4, 4), R = M({{1}});
  double lambda = 0.0;
  explicit CartPole(double theta) {
    const double g = 9.81, mc = 1.0, mp = 0.1, l = 0.5;
    const double D = mc + mp * std::sin(theta) * std::sin(theta), sinc = std::sin(theta) / theta;
    A(0, 2) = A(1, 3) = 1.0;
    A(2, 1) = -mp * g * std::cos(theta) * sinc / D;
    A(3, 1) = (mc + mp) * g * sinc / (l * D);
    B(2, 0) = 1.0 / D;
    B(3, 0) = -std::cos(theta) / (l * D);
    Q(1, 1) = 10.0;
    lambda = std::sqrt(A(3, 1));
  }
  double coupling() const { return std::abs(B(3, 0)) / (std::sqrt(lambda * lambda + 1.0) * B.norm()); }
};

TEST(CareMessages, ExactLossOfStabilizabilityIsNotStabilizable) {
  for (CareMethod method : {CareMethod::kAuto, CareMethod::kSchur, CareMethod::kPencil}) {
    SCOPED_TRACE(ToString(method));
    CareOptions o;
    o.method = method;
    const Pair2 p(0.0);
    const CareResult r2 = SolveCare(p.A, p.B, p.Q, p.R, o);
    EXPECT_EQ(r2.status, CareStatus::kNotStabilizable) << r2.message;
    EXPECT_THAT(r2.message, HasSubstr("(A, B) is not stabilizable: the mode 1 with Re >= 0 is uncontrollable"));
    // The structural reason is the data's: no method's second opinion is appended to it.
    EXPECT_THAT(r2.message, Not(HasSubstr("extended pencil")));
    // cos(pi/2) rounds to 6.1e-17: uncontrollable to rounding.
    const CartPole c(M_PI / 2);
    const CareResult r4 = SolveCare(c.A, c.B, c.Q, c.R, o);
    EXPECT_EQ(r4.status, CareStatus::kNotStabilizable) << r4.message;
    EXPECT_THAT(r4.message, HasSubstr("(A, B) is not stabilizable: the mode 3.53"));
    const double stated = StatedDistance(r4.message);
    EXPECT_NEAR(stated, c.coupling(), 0.01 * c.coupling()) << r4.message;
  }
}

// Near the loss a stabilizing solution exists, with P of order 1 / coupling^2 along the mode: below
// a coupling of about 1e-8 (n = 2, LAPACK's ordered Schur form) the subspace basis is singular to working precision. The status stays
// the method's (nothing is proven), and the message says which mode is nearly uncontrollable and
// how nearly.
TEST(CareMessages, NearLossSaysNearlyNotStabilizableAndKeepsTheStatus) {
  {
    // At a coupling of 1e-8 LAPACK's ordered Schur form (dgees, at every order since issue 24)
    // still gives a basis that is not singular to working precision, and the answer is right:
    // P(0,0) = 2.9142135623730951e16 from the Hamiltonian's stable subspace in 60-digit
    // arithmetic (mpmath), and it comes with the small-margin warning.
    const Pair2 p(1e-8);
    const CareResult r = SolveCare(p.A, p.B, p.Q, p.R);
    ASSERT_TRUE(r.ok()) << r.message;
    EXPECT_NEAR(r.P(0, 0) / 2.9142135623730951e16, 1.0, 1e-12);
    EXPECT_NEAR(r.P(0, 1) / -5e7, 1.0, 1e-8);
    EXPECT_THAT(r.warning, HasSubstr("small stability margin"));
  }
  for (double d : {1e-9}) {
    SCOPED_TRACE("n = 2, d = " + std::to_string(d));
    const Pair2 p(d);
    const CareResult r = SolveCare(p.A, p.B, p.Q, p.R);
    EXPECT_FALSE(r.ok());
    EXPECT_NE(r.status, CareStatus::kNotStabilizable) << r.message;
    EXPECT_THAT(r.message, HasSubstr("care: (A, B) is nearly not stabilizable: the mode 1 with Re >= 0"));
    EXPECT_NEAR(StatedDistance(r.message), p.coupling(), 0.01 * p.coupling()) << r.message;
    // The method's own reason follows.
    EXPECT_THAT(r.message, HasSubstr("singular to working precision"));
  }
  for (double d : {1e-7, 1e-9}) {
    SCOPED_TRACE("n = 4, theta = pi/2 - " + std::to_string(d));
    const CartPole c(M_PI / 2 - d);
    const CareResult r = SolveCare(c.A, c.B, c.Q, c.R);
    EXPECT_EQ(r.status, CareStatus::kIllConditioned) << r.message;
    EXPECT_THAT(r.message, HasSubstr("care: (A, B) is nearly not stabilizable: the mode 3.53"));
    EXPECT_NEAR(StatedDistance(r.message), c.coupling(), 0.01 * c.coupling()) << r.message;
  }
}

// A coupling within 1e-10 (kUncontrollable in src/linalg/care.cpp) counts as uncontrollable; the
// distance is stated.
TEST(CareMessages, CouplingWithinTheToleranceIsNotStabilizableWithTheDistance) {
  const Pair2 p(1e-12);
  const CareResult r = SolveCare(p.A, p.B, p.Q, p.R);
  EXPECT_EQ(r.status, CareStatus::kNotStabilizable) << r.message;
  EXPECT_NEAR(StatedDistance(r.message), p.coupling(), 0.01 * p.coupling()) << r.message;
}

// Away from the loss the same pairs solve.
TEST(CareMessages, AwayFromTheLossTheSamePairsSolve) {
  const Pair2 p(1e-4);
  const CareResult r = SolveCare(p.A, p.B, p.Q, p.R);
  EXPECT_TRUE(r.ok()) << r.message;
  const CartPole c(M_PI / 2 - 1e-3);
  EXPECT_TRUE(SolveCare(c.A, c.B, c.Q, c.R).ok());
}

// Well posed but ill-conditioned, with every mode far from uncontrollable: the old status, no
// word of stabilizability. (1) A = diag(1e16, 1), B = [1; 1]: the left eigenvectors are e1 and
// e2, so both modes have coupling 1/sqrt(2), but p11 ~ 2e16 next to O(1) entries leaves the
// subspace basis singular to working precision. (2) CareLadder's A = V diag(1e16, -1e3) V', B = I.
// (A weak input is not a lost one: B = [1e-12; 0] on A = diag(1, -1) has coupling 1, and solves.)
TEST(CareMessages, IllConditionedButControllableKeepsItsStatus) {
  {
    const CareResult r = SolveCare(M({{1e16, 0}, {0, 1}}), M({{1}, {1}}), MatrixXd::Identity(2, 2), M({{1}}));
    EXPECT_EQ(r.status, CareStatus::kIllConditioned) << r.message;
    EXPECT_THAT(r.message, Not(HasSubstr("stabilizable"))) << r.message;
    const CareResult weak = SolveCare(M({{1, 0}, {0, -1}}), M({{1e-12}, {0}}), MatrixXd::Identity(2, 2), M({{1}}));
    EXPECT_TRUE(weak.ok()) << weak.message;
  }
  {
    const double a = 1e16, b = 1e3;
    MatrixXd A(2, 2);
    A << (a - b) / 2, (a + b) / 2, (a + b) / 2, (a - b) / 2;
    const CareResult r = SolveCare(A, MatrixXd::Identity(2, 2), 1e-3 * MatrixXd::Identity(2, 2),
                                   MatrixXd::Identity(2, 2));
    EXPECT_EQ(r.status, CareStatus::kIllConditioned) << r.message;
    EXPECT_THAT(r.message, Not(HasSubstr("stabilizable"))) << r.message;
  }
}

TEST(CareMethodNote, SaysWhyAnotherMethodWasUsed) {
  const CartPole c(0.3);
  CareOptions o;
  o.method = CareMethod::kClosedForm;
  const CareResult r = SolveCare(c.A, c.B, c.Q, c.R, o);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_EQ(r.method, CareMethod::kSchur);
  EXPECT_EQ(CareMethodNote(CareMethod::kClosedForm, r, 4, 1),
            "closed_form applies only to n = 1, or n = 2 with m = 1 (here n = 4, m = 1): the result is from schur");
  EXPECT_EQ(CareMethodNote(CareMethod::kAuto, r, 4, 1), "");
  EXPECT_EQ(CareMethodNote(CareMethod::kSchur, r, 4, 1), "");
  // The double integrator, where the closed form applies and is used: nothing to say.
  const CareResult di = SolveCare(M({{0, 1}, {0, 0}}), M({{0}, {1}}), MatrixXd::Identity(2, 2), M({{1}}), o);
  ASSERT_TRUE(di.ok()) << di.message;
  EXPECT_EQ(di.method, CareMethod::kClosedForm);
  EXPECT_EQ(CareMethodNote(CareMethod::kClosedForm, di, 2, 1), "");
}

fs::path WriteFile(const std::string& name, const std::string& text) {
  const fs::path p = test::FreshDir(name).string() + "." + (text[0] == '{' ? "json" : "toml");
  std::ofstream(p) << text;
  return p;
}

TEST(CliCareMethod, ClosedFormFallbackIsSaidOnStderrAndInTheJson) {
  const fs::path f = WriteFile("care_note", R"({"A": [[0, 0, 1, 0], [0, 0, 0, 1], [0, -1, 0, 0], [0, 20, 0, 0]],
      "B": [[0], [0], [1], [-2]], "Q": [[1, 0, 0, 0], [0, 10, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]], "R": [[1]]})");
  const std::string run = "care " + f.string() + " --method closed_form";
  const test::Outcome both = test::RunCli(run);
  ASSERT_EQ(both.code, 0) << both.output;
  EXPECT_THAT(both.output, HasSubstr("sdre care: note: closed_form applies only to n = 1, or n = 2 with m = 1 "
                                     "(here n = 4, m = 1): the result is from schur\n"));
  // stdout alone is the JSON (stderr thrown away: RunCli's own 2>&1 comes last, so send it first).
  const test::Outcome out = test::RunCli(run + " 2>/dev/null >" + f.string() + ".out; cat " + f.string() + ".out");
  const nlohmann::json j = nlohmann::json::parse(out.output);
  EXPECT_EQ(j["method"], "schur");
  EXPECT_EQ(j["method_requested"], "closed_form");
  EXPECT_THAT(j["note"].get<std::string>(), HasSubstr("closed_form applies only to n = 1, or n = 2 with m = 1"));
  // No note when the method asked for is the one used.
  const test::Outcome schur = test::RunCli("care " + f.string() + " --method schur");
  EXPECT_THAT(schur.output, Not(HasSubstr("note")));
  fs::remove(f);
  fs::remove(f.string() + ".out");
}

TEST(CliCareMethod, UnknownMethodGetsADidYouMean) {
  const test::Outcome r = test::RunCli("care /dev/null --method shur");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.output, HasSubstr("--method: unknown CARE method 'shur'; did you mean 'schur'? known: auto"));
  const test::Outcome far = test::RunCli("care /dev/null --method magic");
  EXPECT_THAT(far.output, Not(HasSubstr("did you mean")));
}

// Through a simulation: the cart-pole (the SDC form of CartPole above, as a scenario file of its
// own, SDRE only) started at theta = pi/2 (exactly, to rounding) and 1e-9 short of it. The run's
// message names the pair at the state.
TEST(CareMessages, SimulationAtTheLossNamesThePairAtTheState) {
  const std::string scenario = R"toml(name = "cart_pole_at_the_loss"
[constants]
g = 9.81
mc = 1.0
mp = 0.1
l = 0.5
[model]
states = ["p", "theta", "v", "omega"]
inputs = ["force"]
A = [[0, 0, 1, 0],
     [0, 0, 0, 1],
     [0, "-mp*g*cos(theta)*(sin(theta)/theta)/(mc + mp*sin(theta)^2)", 0, "mp*l*omega*sin(theta)/(mc + mp*sin(theta)^2)"],
     [0, "(mc + mp)*g*(sin(theta)/theta)/(l*(mc + mp*sin(theta)^2))", 0, "-mp*omega*sin(theta)*cos(theta)/(mc + mp*sin(theta)^2)"]]
B = [[0], [0], ["1/(mc + mp*sin(theta)^2)"], ["-cos(theta)/(l*(mc + mp*sin(theta)^2))"]]
[cost]
Q = [[1, 0, 0, 0], [0, 10, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]
R = [[1]]
[simulation]
x0 = [0.0, THETA, 0.0, 0.0]
t_final = 1.0
integrator = "ode45"
[controllers.sdre]
)toml";
  auto run = [&](const std::string& theta) {
    std::string text = scenario;
    text.replace(text.find("THETA"), 5, theta);
    const fs::path f = WriteFile("cart_pole_" + theta, text);
    const test::Outcome r = test::RunCli("run " + f.string() + " --json");
    fs::remove(f);
    return r;
  };
  const test::Outcome exact = run("1.5707963267948966");
  EXPECT_THAT(exact.output, HasSubstr("care.not_stabilizable")) << exact.output;
  EXPECT_THAT(exact.output, HasSubstr("no gain at t = 0, x = [0, 1.5708, 0, 0]: care: (A(x), B(x)) is not "
                                      "stabilizable: the mode 3.53"))
      << exact.output;
  const test::Outcome near = run("1.570796325794896");  // pi/2 - 1e-9
  EXPECT_THAT(near.output, HasSubstr("care.ill_conditioned")) << near.output;
  EXPECT_THAT(near.output, HasSubstr("care: (A(x), B(x)) is nearly not stabilizable: the mode 3.53")) << near.output;
}

}  // namespace
}  // namespace sdre
