// `sdre learn` on logs of known linear systems: the log is produced here by the exact
// zero-order-hold discretization (matrix exponential of the augmented [A B; 0 0]), so the only
// errors are the tool's (quadrature of the integrals from samples, the least squares); the
// reference is the LQR gain of the true (A, B, Q, R) by SolveCare.
#include <sdre/linalg/care.hpp>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "support/cli_support.hpp"
#include "support/test_support.hpp"

#include <Eigen/Eigenvalues>
#include <unsupported/Eigen/MatrixFunctions>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <string>

namespace sdre {
namespace {

namespace fs = std::filesystem;
using Eigen::MatrixXd;
using Eigen::VectorXd;
using test::RunCli;
using testing::HasSubstr;

std::string JsonMatrix(const MatrixXd& M) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < M.rows(); ++i) {
    s += i ? ",[" : "[";
    for (Eigen::Index k = 0; k < M.cols(); ++k) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "%s%.17g", k ? "," : "", M(i, k));
      s += buf;
    }
    s += "]";
  }
  return s + "]";
}

MatrixXd FromJson(const nlohmann::json& j) {
  MatrixXd M(static_cast<Eigen::Index>(j.size()), static_cast<Eigen::Index>(j[0].size()));
  for (Eigen::Index i = 0; i < M.rows(); ++i)
    for (Eigen::Index k = 0; k < M.cols(); ++k) M(i, k) = j[static_cast<std::size_t>(i)][static_cast<std::size_t>(k)].get<double>();
  return M;
}

struct System {
  MatrixXd A, B, K0;
};

// Open-loop unstable, with a known stabilizing K0: A = Acl + B K0 with Acl stable and A not.
System RandomSystem(Eigen::Index n, Eigen::Index m, std::uint64_t seed) {
  test::NormalMatrices rnd(seed);
  for (;;) {
    System s;
    s.B = rnd.Next(n, m);
    s.K0 = rnd.Next(m, n);
    MatrixXd Acl = rnd.Next(n, n);
    Acl -= (Acl.eigenvalues().real().maxCoeff() + 1.0) * MatrixXd::Identity(n, n);  // abscissa -1
    s.A = Acl + s.B * s.K0;
    if (s.A.eigenvalues().real().maxCoeff() > 0.1) return s;
  }
}

// Samples at `rate` over `duration` of x' = A x + B u, u_k = -K0 x_k + e(t_k) held on [t_k, t_k+1),
// e a sum of sinusoids (amplitude per channel, frequencies from U(-w, w)); written as CSV.
void WriteLog(const fs::path& file, const System& s, double rate, double duration, double amplitude, double w,
              int count, std::uint64_t seed) {
  const Eigen::Index n = s.A.rows(), m = s.B.cols();
  const double ts = 1.0 / rate;
  MatrixXd aug = MatrixXd::Zero(n + m, n + m);
  aug.topLeftCorner(n, n) = s.A * ts;
  aug.topRightCorner(n, m) = s.B * ts;
  const MatrixXd E = aug.exp();
  const MatrixXd Phi = E.topLeftCorner(n, n), Gamma = E.topRightCorner(n, m);
  std::mt19937_64 gen(seed);
  std::uniform_real_distribution<double> uni(-w, w);
  MatrixXd freq(m, count);
  for (Eigen::Index i = 0; i < freq.size(); ++i) freq.data()[i] = uni(gen);
  std::ofstream out(file);
  out << "t";
  for (Eigen::Index i = 0; i < n; ++i) out << ",x" << i + 1;
  for (Eigen::Index c = 0; c < m; ++c) out << ",u" << c + 1;
  out << "\n";
  VectorXd x = VectorXd::Ones(n) / std::sqrt(static_cast<double>(n));
  const long N = std::lround(duration * rate) + 1;
  char buf[64];
  for (long k = 0; k < N; ++k) {
    const double t = static_cast<double>(k) * ts;
    VectorXd u = -s.K0 * x;
    for (Eigen::Index c = 0; c < m; ++c)
      for (int j = 0; j < count; ++j) u(c) += amplitude / count * std::sin(freq(c, j) * t);
    std::snprintf(buf, sizeof buf, "%.17g", t);
    out << buf;
    for (Eigen::Index i = 0; i < n; ++i) {
      std::snprintf(buf, sizeof buf, ",%.17g", x(i));
      out << buf;
    }
    for (Eigen::Index c = 0; c < m; ++c) {
      std::snprintf(buf, sizeof buf, ",%.17g", u(c));
      out << buf;
    }
    out << "\n";
    x = Phi * x + Gamma * u;
  }
}

struct Learned {
  int code;
  nlohmann::json j;
  std::string output;
};

Learned Learn(const fs::path& log, const System& s, const MatrixXd& Q, const MatrixXd& R, const std::string& extra) {
  const test::Outcome o = RunCli("learn " + log.string() + " --Q '" + JsonMatrix(Q) + "' --R '" + JsonMatrix(R) +
                                 "' --K0 '" + JsonMatrix(s.K0) + "' --json " + extra);
  Learned l{o.code, {}, o.output};
  if (o.code == 0 || o.code == 1) l.j = nlohmann::json::parse(o.output, nullptr, false);
  return l;
}

class LearnRandomSystems : public testing::TestWithParam<std::tuple<int, int>> {};

TEST_P(LearnRandomSystems, ModelFreeGainWithin1e4At1kHzAnd1e6At10kHz) {
  const auto [n, m] = GetParam();
  const System s = RandomSystem(n, m, 100 + 10 * n + m);
  const MatrixXd Q = MatrixXd::Identity(n, n), R = MatrixXd::Identity(m, m);
  const CareResult lqr = SolveCare(s.A, s.B, Q, R);
  ASSERT_TRUE(lqr.ok());
  const fs::path dir = test::FreshDir("learn_" + std::to_string(n) + "_" + std::to_string(m));
  fs::create_directories(dir);
  for (const double rate : {1000.0, 10000.0}) {
    const fs::path log = dir / "log.csv";
    WriteLog(log, s, rate, 4.0, 1.0, 20.0, 40, 7 * n + m);
    const Learned l = Learn(log, s, Q, R, "--method model_free");
    ASSERT_EQ(l.code, 0) << l.output;
    const double err = test::RelErr(FromJson(l.j["K"]), lqr.K);
    EXPECT_LT(err, rate < 5000.0 ? 1e-4 : 1e-6) << "rate " << rate << ": " << l.j.dump();
    std::cout << "n = " << n << ", m = " << m << ", " << rate << " Hz: relerr(K) = " << err << ", "
              << l.j["status"].get<std::string>() << ", cond " << l.j["condition"] << "\n";
  }
  fs::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(Sizes, LearnRandomSystems,
                         testing::Values(std::make_tuple(2, 1), std::make_tuple(2, 2), std::make_tuple(4, 1),
                                         std::make_tuple(4, 2), std::make_tuple(6, 1), std::make_tuple(6, 2)));

TEST(Learn, KnownBMatchesAndChecksTheClosedLoop) {
  const System s = RandomSystem(4, 2, 5);
  const MatrixXd Q = MatrixXd::Identity(4, 4), R = MatrixXd::Identity(2, 2);
  const CareResult lqr = SolveCare(s.A, s.B, Q, R);
  const fs::path dir = test::FreshDir("learn_known_b");
  fs::create_directories(dir);
  WriteLog(dir / "log.csv", s, 1000.0, 4.0, 1.0, 10.0, 10, 3);
  const Learned l = Learn(dir / "log.csv", s, Q, R, "--method known_b --B '" + JsonMatrix(s.B) + "'");
  ASSERT_EQ(l.code, 0) << l.output;
  EXPECT_LT(test::RelErr(FromJson(l.j["K"]), lqr.K), 1e-4);
  EXPECT_LT(l.j["check"]["closed_loop_abscissa"].get<double>(), 0.0);
  EXPECT_NEAR(l.j["check"]["open_loop_abscissa"].get<double>(), s.A.eigenvalues().real().maxCoeff(), 1e-3);
  EXPECT_LT(l.j["check"]["care_gain_distance"].get<double>(), 1e-3);
  fs::remove_all(dir);
}

TEST(Learn, EngineExampleLoggedAt1kHz) {
  System s;
  s.A = test::M({{-0.4125, -0.0248, 0.0741, 0.0089, 0, 0},
                 {101.5873, -7.2651, 2.7608, 2.8068, 0, 0},
                 {0.0704, 0.0085, -0.0741, -0.0089, 0, 0.0200},
                 {0.0878, 0.2672, 0, -0.3674, 0.0044, 0.3962},
                 {-1.8414, 0.0990, 0, 0, -0.0343, -0.0330},
                 {0, 0, 0, -359.0, 187.5364, -87.0316}});
  s.B = test::M({{-0.0042, 0.0064}, {-1.0360, 1.5849}, {0.0042, 0}, {0.1261, 0}, {0, -0.0168}, {0, 0}});
  s.K0 = MatrixXd::Zero(2, 6);
  MatrixXd Q = MatrixXd::Zero(6, 6);
  Q(0, 0) = Q(5, 5) = 100.0;
  const MatrixXd R = MatrixXd::Identity(2, 2);
  const CareResult lqr = SolveCare(s.A, s.B, Q, R);
  const fs::path dir = test::FreshDir("learn_engine");
  fs::create_directories(dir);
  // 4 s (400 intervals of 0.01 s); noise sum_j sin(w_j t), 100 frequencies from U(-50, 50)
  WriteLog(dir / "log.csv", s, 1000.0, 4.0, 100.0, 50.0, 100, 2012);
  const Learned l = Learn(dir / "log.csv", s, Q, R, "");
  ASSERT_EQ(l.code, 0) << l.output;
  const double err = test::RelErr(FromJson(l.j["K"]), lqr.K);
  EXPECT_LT(err, 5e-4);
  std::cout << "engine at 1 kHz: relerr(K) = " << err << ", " << l.j["status"].get<std::string>() << ", cond "
            << l.j["condition"] << "\n";
  fs::remove_all(dir);
}

TEST(Learn, WithoutExplorationExitsOneNamingTheRank) {
  const System s = RandomSystem(2, 1, 9);
  const fs::path dir = test::FreshDir("learn_no_exploration");
  fs::create_directories(dir);
  WriteLog(dir / "log.csv", s, 1000.0, 4.0, 0.0, 10.0, 10, 1);
  const Learned l = Learn(dir / "log.csv", s, MatrixXd::Identity(2, 2), MatrixXd::Identity(1, 1), "");
  EXPECT_EQ(l.code, 1) << l.output;
  EXPECT_EQ(l.j["status"], "rank_deficient");
  EXPECT_THAT(l.j["message"].get<std::string>(), HasSubstr("rank 3 of n(n+1)/2 + mn = 5"));
  EXPECT_TRUE(l.j["K"].is_null());
  fs::remove_all(dir);
}

// Issue 23, item 6: a log with one row in seven dropped was accepted without a word (and gave K
// 3 % off). The rows expected in the warning are counted here from the file as written.
TEST(Learn, IrregularSamplingIsAWarningNamingTheRows) {
  const System s = RandomSystem(2, 1, 11);
  const fs::path dir = test::FreshDir("learn_irregular");
  fs::create_directories(dir);
  WriteLog(dir / "full.csv", s, 1000.0, 4.0, 1.0, 20.0, 40, 3);
  std::ifstream full(dir / "full.csv");
  std::ofstream dropped(dir / "dropped.csv");
  std::string line;
  std::getline(full, line);
  dropped << line << "\n";
  std::vector<int> gap_rows;  // the file rows of dropped.csv that follow a left-out sample
  int sample = 0, row = 1;
  bool after_gap = false;
  while (std::getline(full, line)) {
    if (sample++ % 7 == 6) {
      after_gap = true;
      continue;
    }
    dropped << line << "\n";
    ++row;
    if (after_gap) gap_rows.push_back(row);
    after_gap = false;
  }
  dropped.close();
  ASSERT_EQ(gap_rows.size(), 571u);  // 4001 samples, k = 6, 13, ..., 3996 left out
  const MatrixXd Q = MatrixXd::Identity(2, 2), R = MatrixXd::Identity(1, 1);
  const std::string flags = " --Q '[[1,0],[0,1]]' --R '[[1]]' --K0 '" + JsonMatrix(s.K0) + "'";
  std::string rows = "rows ";
  for (int i = 0; i < 5; ++i) rows += std::to_string(gap_rows[static_cast<std::size_t>(i)]) + ", ";
  const std::string expect = "warning: irregular sampling: 571 of " + std::to_string(4001 - 571 - 1) +
                             " time steps differ from the median step 0.001 s by more than 0.1 % of it (" + rows +
                             "...; largest deviation 100 %)";
  const test::Outcome text = RunCli("learn " + (dir / "dropped.csv").string() + flags);
  EXPECT_EQ(text.code, 0) << text.output;  // a warning, not an error: the gain is still learned
  EXPECT_THAT(text.output, HasSubstr("\n" + expect)) << text.output;
  // --json: in "warnings" and "sampling", and on stderr (first: stdout is flushed at exit)
  const test::Outcome json = RunCli("learn " + (dir / "dropped.csv").string() + flags + " --json");
  ASSERT_EQ(json.code, 0) << json.output;
  const std::string tag = "sdre learn: warning: ";
  ASSERT_EQ(json.output.rfind(tag, 0), 0u) << json.output;
  const std::size_t eol = json.output.find('\n');
  const nlohmann::json j = nlohmann::json::parse(json.output.substr(eol + 1));
  ASSERT_EQ(j["warnings"].size(), 1u);
  EXPECT_EQ(j["warnings"][0].get<std::string>(), json.output.substr(tag.size(), eol - tag.size()));
  EXPECT_THAT(j["warnings"][0].get<std::string>(), HasSubstr(expect.substr(std::string("warning: ").size())));
  EXPECT_EQ(j["sampling"]["irregular_steps"], 571);
  EXPECT_EQ(j["sampling"]["first_irregular_rows"],
            nlohmann::json(std::vector<int>(gap_rows.begin(), gap_rows.begin() + 5)));
  EXPECT_NEAR(j["sampling"]["max_relative_deviation"].get<double>(), 1.0, 1e-9);  // times k / 1000 to 4 s: rounding
  // the full log: regular, no warning anywhere
  const test::Outcome regular = RunCli("learn " + (dir / "full.csv").string() + flags + " --json");
  ASSERT_EQ(regular.code, 0) << regular.output;
  const nlohmann::json r = nlohmann::json::parse(regular.output);
  EXPECT_TRUE(r["warnings"].empty());
  EXPECT_EQ(r["sampling"]["irregular_steps"], 0);
  EXPECT_LT(r["sampling"]["max_relative_deviation"].get<double>(), 1e-9);
  fs::remove_all(dir);
}

TEST(Learn, BadInputExitsTwoNamingFileRowOrFlag) {
  const fs::path dir = test::FreshDir("learn_bad");
  fs::create_directories(dir);
  const auto write = [&](const std::string& name, const std::string& text) {
    std::ofstream(dir / name) << text;
    return (dir / name).string();
  };
  const std::string good = " --Q '[[1,0],[0,1]]' --R '[[1]]' --K0 '[[1,1]]'";
  const std::string rows = "t,x1,x2,u\n0,1,0,0\n0.001,1,0.1,0\n";
  struct Case {
    std::string args, expect;
  };
  const std::vector<Case> cases = {
      {write("nonmono.csv", "t,x1,x2,u\n0,1,0,0\n0.002,1,0,0\n0.001,1,0,0\n") + good, "row 4: t = 0.001 does not increase"},
      // a repeated time stays an error (a zero step), not an irregular-sampling warning
      {write("repeat.csv", "t,x1,x2,u\n0,1,0,0\n0.001,1,0,0\n\n0.001,1,0,0\n") + good, "row 5: t = 0.001 does not increase"},
      {write("missing.csv", "t,x1,x2,u\n0,1,0\n") + good, "row 2 has 3 columns"},
      {write("text.csv", "t,x1,x2,u\n0,1,abc,0\n") + good, "row 2, column 3 (\"x2\"): not a number"},
      {write("nan.csv", "t,x1,x2,u\n0,1,nan,0\n") + good, "row 2, column 3 (\"x2\"): not finite"},
      {write("header.csv", "t,x1,u\n0,1,0\n") + good, "the header has 3 columns, but K0 (1 x 2) asks for"},
      {write("few.csv", rows) + good, "fewer than the 5 unknowns"},
      {write("k0.csv", rows) + " --Q '[[1,0],[0,1]]' --R '[[1]]' --K0 '[[1,1],[2,2]]'", "--R: must be 2 x 2"},
      {write("q.csv", rows) + " --Q '[[1,2],[0,1]]' --R '[[1]]' --K0 '[[1,1]]'", "--Q: must be symmetric"},
      {write("r.csv", rows) + " --Q '[[1,0],[0,1]]' --R '[[-1]]' --K0 '[[1,1]]'", "--R: must be positive definite"},
      {write("qs.csv", rows) + " --Q '[[1,0,0],[0,1,0],[0,0,1]]' --R '[[1]]' --K0 '[[1,1]]'", "--Q: must be 2 x 2"},
      {write("b.csv", rows) + good + " --method known_b", "--B: --method known_b needs"},
      {write("m.csv", rows) + good + " --method magic", "--method: unknown method \"magic\""},
      {write("flag.csv", rows) + " --Q '[[1,0],[0,1]' --R '[[1]]' --K0 '[[1,1]]'", "--Q: not a JSON array"},
      {(dir / "absent.csv").string() + good, "absent.csv: cannot be read"},
      // Found by fuzzing (tests/fuzz_regressions/learn_log): finite samples whose integrals
      // overflow reached the learner, which refused them without naming the log.
      {write("huge.csv", "t,x1,x2,u\n0,1e200,0,0\n0.01,1,0,0\n0.02,1,0,0\n0.03,1,0,0\n0.04,1,0,0\n0.05,1,0,0\n") + good,
       "huge.csv: the integrals of x x' and x u' over interval 1 (t = 0 to 0.01) are not finite"},
      // An interval far longer than the log overflowed llround into intervals of one sample.
      {write("long.csv", "t,x1,x2,u\n0,1,0,0\n0.01,1,0,1\n0.02,0,1,0\n0.03,1,1,1\n0.04,1,0,0\n0.05,0,1,1\n") + good +
           " --interval 1e300",
       "long.csv: 6 rows give 0 intervals of 1e+302 samples"},
  };
  for (const Case& c : cases) {
    const test::Outcome o = RunCli("learn " + c.args);
    EXPECT_EQ(o.code, 2) << c.args << "\n" << o.output;
    EXPECT_THAT(o.output, HasSubstr(c.expect)) << c.args;
    EXPECT_EQ(std::count(o.output.begin(), o.output.end(), '\n'), 1) << o.output;
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace sdre

namespace sdre {
namespace {

// The LQR gain that scripts/make_learn_log.py writes as a comment into LOG.toml.
MatrixXd LqrFromToml(const fs::path& toml) {
  std::ifstream in(toml);
  std::string line;
  const std::string tag = "# LQR gain of (A, B, Q, R), by Kleinman's iteration: ";
  while (std::getline(in, line))
    if (line.rfind(tag, 0) == 0) return FromJson(nlohmann::json::parse(line.substr(tag.size())));
  return {};
}

TEST(Learn, ShippedExampleAndTheLogScript) {
  const fs::path example = fs::path(SDRE_SOURCE_DIR) / "examples" / "learn" / "random2";
  const test::Outcome shipped = RunCli("learn " + example.string() + ".csv --config " + example.string() + ".toml --json");
  ASSERT_EQ(shipped.code, 0) << shipped.output;
  const MatrixXd lqr = LqrFromToml(example.string() + ".toml");
  ASSERT_EQ(lqr.cols(), 2);
  EXPECT_LT(test::RelErr(FromJson(nlohmann::json::parse(shipped.output)["K"]), lqr), 1e-6);
  // the script itself, on a 4-state, 2-input system (needs python3-numpy, installed by scripts/deps.sh)
  const fs::path dir = test::FreshDir("learn_script");
  fs::create_directories(dir);
  const std::string script = (fs::path(SDRE_SOURCE_DIR) / "scripts" / "make_learn_log.py").string();
  ASSERT_EQ(std::system(("/usr/bin/python3 " + script + " --n 4 --m 2 --seed 5 --out " + (dir / "log.csv").string()).c_str()), 0);
  const test::Outcome o = RunCli("learn " + (dir / "log.csv").string() + " --config " + (dir / "log.toml").string() + " --json");
  ASSERT_EQ(o.code, 0) << o.output;
  EXPECT_LT(test::RelErr(FromJson(nlohmann::json::parse(o.output)["K"]), LqrFromToml(dir / "log.toml")), 1e-4);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace sdre
