// IRL policy iteration (SolveIrl) against the independent reference SolveCare: along the
// paper's SDRE trajectory, on random systems the solver never sees, and for every status and
// argument check. Tolerances come from the algorithm's known error sources
// (docs/paper-reproduction.md): the paper variant leaves out the last trapz interval (P about 0.991
// times CARE), the RK4 variant is limited only by RK4 and the exploration noise.
#include <sdre/control/data_source.hpp>
#include <sdre/control/irl.hpp>
#include <sdre/control/random.hpp>
#include <sdre/io/scenario.hpp>
#include <sdre/linalg/care.hpp>
#include <sdre/linalg/place.hpp>
#include <sdre/model/model.hpp>
#include <sdre/sim/simulate.hpp>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "support/test_support.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

namespace sdre {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using testing::HasSubstr;

using test::RelErr;

bool Identical(const MatrixXd& a, const MatrixXd& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() && (a.array() == b.array()).all();
}

// One problem of the IRL-SDRE controller: the frozen SDC model at a state, its CARE solution
// (the reference) and the paper's initial gain.
struct LocalProblem {
  VectorXd x;
  MatrixXd A, B, Q, R, K0, P_care;
};

// The states: every ~10th output point of the paper's SDRE run (ode45 at defaults).
class IrlAlongPaperTrajectory : public testing::Test {
 protected:
  static void SetUpTestSuite() {
    problems_ = new std::vector<LocalProblem>();
    const Scenario scenario = PaperScenario();
    const sdre::Run run = Simulate(scenario.model, SdreSpec{}, scenario.sim);
    ASSERT_EQ(run.status, RunStatus::kRegulated) << run.message;
    const size_t points = run.x.size();
    ASSERT_GE(points, 20u);
    for (size_t k = 0; k < 10; ++k) {
      const size_t idx = k * (points - 1) / 10;
      const SdcMatrices s = scenario.model.Evaluate(run.x[idx]);
      const PlaceResult place = Place(s.A, s.B, std::vector<double>{-1.0, -2.0});
      if (place.status == PlaceStatus::kNotControllable) continue;
      ASSERT_EQ(place.status, PlaceStatus::kPlaced) << place.message;
      const CareResult care = SolveCare(s.A, s.B, s.Q, s.R);
      ASSERT_TRUE(care.ok()) << care.message;
      problems_->push_back({run.x[idx], s.A, s.B, s.Q, s.R, place.K, care.P});
    }
  }
  static void TearDownTestSuite() {
    delete problems_;
    problems_ = nullptr;
  }
  static const std::vector<LocalProblem>& Problems() { return *problems_; }

  static IrlResult Learn(const LocalProblem& p, const IrlOptions& options, std::uint64_t seed) {
    NormalRng rng(seed);
    if (options.quadrature == IrlQuadrature::kSource)
      return SolveIrl(p.B, p.Q, p.R, p.K0, Rk4LocalModel(p.A, p.B), options, rng);
    return SolveIrl(p.B, p.Q, p.R, p.K0, EulerLocalModel(p.A, p.B), options, rng);
  }

  static std::vector<LocalProblem>* problems_;
};
std::vector<LocalProblem>* IrlAlongPaperTrajectory::problems_ = nullptr;

void ExpectWellFormed(const IrlResult& r, const LocalProblem& p) {
  ASSERT_EQ(r.P.rows(), 2);
  ASSERT_EQ(r.P.cols(), 2);
  EXPECT_EQ(r.P(0, 1), r.P(1, 0));
  // K = R^-1 B' P
  EXPECT_LT((r.K - p.R.llt().solve(p.B.transpose() * r.P)).norm(), 1e-12 * std::max(1.0, r.K.norm()));
  EXPECT_LT(r.last_change, IrlOptions{}.tolerance);
  EXPECT_GE(r.condition_number, 1.0);
  EXPECT_TRUE(std::isfinite(r.condition_number));
}

// (a) the paper variant (defaults: Euler local model, trapz without the last interval).
TEST_F(IrlAlongPaperTrajectory, PaperVariantMatchesCareWithin1p5Percent) {
  ASSERT_GE(Problems().size(), 10u);
  for (const LocalProblem& p : Problems()) {
    const IrlResult r = Learn(p, IrlOptions{}, 7);
    ASSERT_EQ(r.status, IrlStatus::kConverged) << r.message << " at x = " << p.x.transpose();
    EXPECT_TRUE(r.usable());
    EXPECT_EQ(r.rank, 3);
    EXPECT_GE(r.iterations, 1);
    EXPECT_LT(r.iterations, IrlOptions{}.max_iterations);
    ExpectWellFormed(r, p);
    EXPECT_LT(RelErr(r.P, p.P_care), 0.015) << "x = " << p.x.transpose() << "\nP_irl =\n"
                                            << r.P << "\nP_care =\n" << p.P_care;
  }
}

// (b) RK4 local model with the cost integrated by the source: no left-out interval.
TEST_F(IrlAlongPaperTrajectory, Rk4VariantMatchesCareWithin1e3) {
  ASSERT_GE(Problems().size(), 10u);
  IrlOptions options;
  options.quadrature = IrlQuadrature::kSource;
  for (const LocalProblem& p : Problems()) {
    const IrlResult r = Learn(p, options, 7);
    ASSERT_EQ(r.status, IrlStatus::kConverged) << r.message << " at x = " << p.x.transpose();
    EXPECT_EQ(r.rank, 3);
    ExpectWellFormed(r, p);
    EXPECT_LT(RelErr(r.P, p.P_care), 1e-3) << "x = " << p.x.transpose();
  }
}

// (c) the reference code's quirk: leaving out [T - Ts, T] biases P low by about 0.9%
// (Octave: 0.991 times CARE). Integrating the whole window (kTrapz) removes most of it.
TEST_F(IrlAlongPaperTrajectory, PaperQuadratureBiasesPLowAndFullTrapzIsCloser) {
  ASSERT_GE(Problems().size(), 10u);
  IrlOptions full;
  full.quadrature = IrlQuadrature::kTrapz;
  double ratio_sum = 0.0, err_paper = 0.0, err_full = 0.0;
  for (const LocalProblem& p : Problems()) {
    const IrlResult paper = Learn(p, IrlOptions{}, 11);
    const IrlResult trapz = Learn(p, full, 11);
    ASSERT_TRUE(paper.usable()) << paper.message;
    ASSERT_TRUE(trapz.usable()) << trapz.message;
    const double ratio = paper.P.trace() / p.P_care.trace();
    EXPECT_LT(ratio, 1.0) << "x = " << p.x.transpose();  // biased low at every state
    ratio_sum += ratio;
    err_paper += RelErr(paper.P, p.P_care);
    err_full += RelErr(trapz.P, p.P_care);
  }
  const double n = static_cast<double>(Problems().size());
  const double mean_ratio = ratio_sum / n;
  EXPECT_GE(mean_ratio, 0.98);
  EXPECT_LE(mean_ratio, 0.997);
  EXPECT_LT(err_full / n, err_paper / n);
  // "fixing it leaves about 6e-4 relative": at least a factor 3 smaller
  EXPECT_LT(err_full, err_paper / 3.0);
}

// (d) the result is a function of the seed.
TEST_F(IrlAlongPaperTrajectory, DeterministicPerSeed) {
  ASSERT_GE(Problems().size(), 10u);
  for (const LocalProblem& p : {Problems().front(), Problems()[Problems().size() / 2]}) {
    const IrlResult a = Learn(p, IrlOptions{}, 2024);
    const IrlResult b = Learn(p, IrlOptions{}, 2024);
    const IrlResult c = Learn(p, IrlOptions{}, 2025);
    ASSERT_TRUE(a.usable() && b.usable() && c.usable());
    EXPECT_TRUE(Identical(a.P, b.P)) << a.P << "\nvs\n" << b.P;
    EXPECT_TRUE(Identical(a.K, b.K));
    EXPECT_EQ(a.iterations, b.iterations);
    EXPECT_FALSE(Identical(a.P, c.P));
    EXPECT_LT(RelErr(a.P, p.P_care), 0.015);
    EXPECT_LT(RelErr(c.P, p.P_care), 0.015);
  }
}

// A data source that forwards to another one and records what the solver asked for.
class RecordingSource final : public DataSource {
 public:
  explicit RecordingSource(const DataSource& inner) : inner_(inner) {}
  Rollout Collect(const MatrixXd& K, const VectorXd& x0, const MatrixXd& noise, double ts, const MatrixXd& Q,
                  const MatrixXd& R) const override {
    ++calls;
    if (calls == 1) {
      first_K = K;
      first_x0 = x0;
      first_noise = noise;
    }
    last_ts = ts;
    last_Q = Q;
    last_R = R;
    return inner_.Collect(K, x0, noise, ts, Q, R);
  }
  mutable int calls = 0;
  mutable MatrixXd first_K, first_noise, last_Q, last_R;
  mutable VectorXd first_x0;
  mutable double last_ts = 0.0;

 private:
  const DataSource& inner_;
};

// (e) IRL never reads A: the solver gets B, Q, R, K0 and the source, nothing else. It still
// learns the CARE solution of an A only the data source knows (n = 3: 6 unknowns, M = 15).
TEST(Irl, LearnsCareOfADriftItNeverSees) {
  std::mt19937_64 gen(314159);
  std::normal_distribution<double> normal(0.0, 1.0);
  int checked = 0;
  for (int trial = 0; trial < 6; ++trial) {
    const int m = trial % 2 == 0 ? 1 : 2;
    MatrixXd A(3, 3), B(3, m);
    for (Eigen::Index i = 0; i < A.size(); ++i) A.data()[i] = normal(gen);
    for (Eigen::Index i = 0; i < B.size(); ++i) B.data()[i] = normal(gen);
    const MatrixXd Q = MatrixXd::Identity(3, 3);
    const MatrixXd R = MatrixXd::Identity(m, m);
    const PlaceResult place = Place(A, B, std::vector<double>{-1.0, -2.0, -3.0});
    ASSERT_EQ(place.status, PlaceStatus::kPlaced) << place.message;
    const CareResult care = SolveCare(A, B, Q, R);
    ASSERT_TRUE(care.ok()) << care.message;

    // paper variant through the recording wrapper
    const EulerLocalModel euler(A, B);
    RecordingSource source(euler);
    IrlOptions options;  // rollouts = 15 >= 6
    NormalRng rng(100 + trial);
    const IrlResult r = SolveIrl(B, Q, R, place.K, source, options, rng);
    ASSERT_EQ(r.status, IrlStatus::kConverged) << r.message;
    EXPECT_EQ(r.rank, 6);
    EXPECT_EQ(source.calls, r.iterations * options.rollouts);
    EXPECT_TRUE(Identical(source.first_K, place.K));
    EXPECT_EQ(source.first_noise.rows(), m);
    EXPECT_EQ(source.first_noise.cols(), options.Samples() - 1);
    EXPECT_EQ(source.last_ts, options.sample_time);
    EXPECT_TRUE(Identical(source.last_Q, Q));
    EXPECT_TRUE(Identical(source.last_R, R));
    EXPECT_LT(RelErr(r.P, care.P), 0.015) << "trial " << trial << ", eig(A) = "
                                          << Eigen::EigenSolver<MatrixXd>(A, false).eigenvalues().transpose();
    EXPECT_LT(Eigen::EigenSolver<MatrixXd>(A - B * r.K, false).eigenvalues().real().maxCoeff(), 0.0);

    // RK4 variant, also through the wrapper
    const Rk4LocalModel rk4(A, B);
    RecordingSource source4(rk4);
    IrlOptions options4;
    options4.quadrature = IrlQuadrature::kSource;
    NormalRng rng4(200 + trial);
    const IrlResult r4 = SolveIrl(B, Q, R, place.K, source4, options4, rng4);
    ASSERT_EQ(r4.status, IrlStatus::kConverged) << r4.message;
    EXPECT_EQ(source4.calls, r4.iterations * options4.rollouts);
    EXPECT_LT(RelErr(r4.P, care.P), 1e-3) << "trial " << trial;
    ++checked;
  }
  EXPECT_EQ(checked, 6);
}

// The documented order of the draws: per rollout n draws for x(0), then m per sample for the
// noise (scaled by options.noise), in time order.
TEST(Irl, ConsumesDrawsInTheDocumentedOrder) {
  const MatrixXd A = (MatrixXd(2, 2) << 0.0, 1.0, 2.0, -1.0).finished();
  const MatrixXd B = (MatrixXd(2, 1) << 0.0, 1.0).finished();
  const MatrixXd K0 = Place(A, B, std::vector<double>{-1.0, -2.0}).K;
  const EulerLocalModel euler(A, B);
  RecordingSource source(euler);
  IrlOptions options;
  options.noise = 0.5;
  NormalRng rng(77), replay(77);
  SolveIrl(B, MatrixXd::Identity(2, 2), MatrixXd::Identity(1, 1), K0, source, options, rng);
  ASSERT_GE(source.calls, 1);
  for (int i = 0; i < 2; ++i) EXPECT_EQ(source.first_x0(i), replay()) << i;
  for (int k = 0; k < source.first_noise.cols(); ++k) EXPECT_EQ(source.first_noise(0, k), 0.5 * replay()) << k;
}

// A source that ignores x0 and always starts from the same state: no excitation of the
// quadratic basis beyond one direction when the exploration noise is zero.
class FixedStartSource final : public DataSource {
 public:
  FixedStartSource(const MatrixXd& A, const MatrixXd& B, const VectorXd& start) : inner_(A, B), start_(start) {}
  Rollout Collect(const MatrixXd& K, const VectorXd&, const MatrixXd& noise, double ts, const MatrixXd& Q,
                  const MatrixXd& R) const override {
    return inner_.Collect(K, start_, noise, ts, Q, R);
  }

 private:
  EulerLocalModel inner_;
  VectorXd start_;
};

struct PaperPoint {
  MatrixXd A, B, Q, R, K0;
};
PaperPoint PaperAt(double x1, double x2) {
  const SdcMatrices s = PaperModel().Evaluate(Eigen::Vector2d(x1, x2));
  return {s.A, s.B, s.Q, s.R, Place(s.A, s.B, std::vector<double>{-1.0, -2.0}).K};
}

// (f) statuses
TEST(Irl, MaxIterationsIsUsable) {
  const PaperPoint p = PaperAt(3.0, 1.0);
  IrlOptions options;
  options.max_iterations = 1;
  options.tolerance = 1e-12;
  NormalRng rng(3);
  const IrlResult r = SolveIrl(p.B, p.Q, p.R, p.K0, EulerLocalModel(p.A, p.B), options, rng);
  EXPECT_EQ(r.status, IrlStatus::kMaxIterations);
  EXPECT_TRUE(r.usable());
  EXPECT_EQ(r.iterations, 1);
  EXPECT_EQ(r.rank, 3);
  ASSERT_EQ(r.P.rows(), 2);
  EXPECT_TRUE(r.P.allFinite());
  EXPECT_TRUE(r.K.allFinite());
  EXPECT_GE(r.last_change, options.tolerance);
  EXPECT_THAT(r.message, HasSubstr("1 iterations"));
  EXPECT_STREQ(ToString(r.status), "max_iterations");
}

TEST(Irl, ZeroExcitationIsRankDeficient) {
  const PaperPoint p = PaperAt(3.0, 1.0);
  IrlOptions options;
  options.noise = 0.0;
  NormalRng rng(3);
  const FixedStartSource source(p.A, p.B, Eigen::Vector2d(1.0, -0.5));
  const IrlResult r = SolveIrl(p.B, p.Q, p.R, p.K0, source, options, rng);
  EXPECT_EQ(r.status, IrlStatus::kRankDeficient) << r.message;
  EXPECT_FALSE(r.usable());
  EXPECT_LT(r.rank, 3);
  EXPECT_THAT(r.message, HasSubstr("rank"));
  EXPECT_STREQ(ToString(r.status), "rank_deficient");

  // The contrast: zero noise but fresh initial states is enough excitation.
  NormalRng rng2(3);
  const IrlResult fresh = SolveIrl(p.B, p.Q, p.R, p.K0, EulerLocalModel(p.A, p.B), options, rng2);
  EXPECT_EQ(fresh.status, IrlStatus::kConverged) << fresh.message;
  EXPECT_EQ(fresh.rank, 3);
}

TEST(Irl, DivergingRolloutsAreNonFinite) {
  // x' = 1000 x + B u with u = +10 (x1 + x2) + noise: forward Euler multiplies x by about 2 per
  // sample, so a 2 s window (2000 samples) overflows double.
  const MatrixXd A = 1000.0 * MatrixXd::Identity(2, 2);
  const MatrixXd B = MatrixXd::Ones(2, 1);
  const MatrixXd K0 = (MatrixXd(1, 2) << -10.0, -10.0).finished();
  IrlOptions options;
  options.window = 2.0;
  NormalRng rng(5);
  const IrlResult r =
      SolveIrl(B, MatrixXd::Identity(2, 2), MatrixXd::Identity(1, 1), K0, EulerLocalModel(A, B), options, rng);
  EXPECT_EQ(r.status, IrlStatus::kNonFinite) << r.message;
  EXPECT_FALSE(r.usable());
  EXPECT_EQ(r.iterations, 1);
  EXPECT_THAT(r.message, HasSubstr("not finite"));
  EXPECT_STREQ(ToString(r.status), "non_finite");
}

using test::ThrownMessage;

// (g) caller mistakes throw std::invalid_argument naming the option or argument.
TEST(Irl, InvalidArgumentsThrowNamingTheOption) {
  const PaperPoint p = PaperAt(3.0, 1.0);
  const EulerLocalModel euler(p.A, p.B);
  auto solve = [&](const IrlOptions& o, const MatrixXd& K0, const MatrixXd& R) {
    return ThrownMessage([&] {
      NormalRng rng(1);
      SolveIrl(p.B, p.Q, R, K0, euler, o, rng);
    });
  };
  auto with = [](auto change) {
    IrlOptions o;
    change(o);
    return o;
  };
  EXPECT_THAT(solve(with([](IrlOptions& o) { o.rollouts = 2; }), p.K0, p.R), HasSubstr("rollouts"));
  EXPECT_THAT(solve(with([](IrlOptions& o) { o.window = 0.1005; }), p.K0, p.R), HasSubstr("window"));
  EXPECT_THAT(solve(with([](IrlOptions& o) { o.sample_time = 0.003; }), p.K0, p.R), HasSubstr("window"));
  EXPECT_THAT(solve(with([](IrlOptions& o) { o.noise = -0.01; }), p.K0, p.R), HasSubstr("noise"));
  EXPECT_THAT(solve(with([](IrlOptions& o) { o.max_iterations = 0; }), p.K0, p.R), HasSubstr("max_iterations"));
  EXPECT_THAT(solve(with([](IrlOptions& o) { o.tolerance = 0.0; }), p.K0, p.R), HasSubstr("tolerance"));
  EXPECT_THAT(solve(with([](IrlOptions& o) { o.sample_time = -1e-3; }), p.K0, p.R), HasSubstr("sample_time"));
  EXPECT_THAT(solve(IrlOptions{}, MatrixXd::Zero(2, 2), p.R), HasSubstr("K0"));
  EXPECT_THAT(solve(IrlOptions{}, MatrixXd::Zero(1, 3), p.R), HasSubstr("K0"));
  EXPECT_THAT(solve(IrlOptions{}, p.K0, MatrixXd::Zero(1, 1)), HasSubstr("R must be positive definite"));
  EXPECT_THAT(solve(IrlOptions{}, p.K0, -MatrixXd::Identity(1, 1)), HasSubstr("R must be positive definite"));
  EXPECT_THAT(solve(IrlOptions{}, p.K0, MatrixXd::Identity(2, 2)), HasSubstr("R"));
  EXPECT_THAT(ThrownMessage([&] {
                NormalRng rng(1);
                SolveIrl(p.B, MatrixXd({{1.0, 2.0}, {0.0, 1.0}}), p.R, p.K0, euler, IrlOptions{}, rng);
              }),
              HasSubstr("SolveIrl: Q must be symmetric"));
  {  // two inputs: R must be symmetric (LLT reads only its lower triangle and would not notice)
    const MatrixXd B2 = MatrixXd::Identity(2, 2), R2 = MatrixXd({{1.0, 0.5}, {0.0, 1.0}});
    const EulerLocalModel euler2(p.A, B2);
    EXPECT_THAT(ThrownMessage([&] {
                  NormalRng rng(1);
                  SolveIrl(B2, p.Q, R2, MatrixXd::Identity(2, 2), euler2, IrlOptions{}, rng);
                }),
                HasSubstr("SolveIrl: R must be symmetric"));
  }
  MatrixXd K_nan = p.K0;
  K_nan(0, 1) = std::nan("");
  EXPECT_THAT(solve(IrlOptions{}, K_nan, p.R), HasSubstr("K0"));
  // quadrature = source, but the Euler model measures no integral
  EXPECT_THAT(solve(with([](IrlOptions& o) { o.quadrature = IrlQuadrature::kSource; }), p.K0, p.R),
              HasSubstr("quadrature"));

  // IsValid agrees and explains
  std::string why;
  EXPECT_TRUE(IrlOptions{}.IsValid(2, &why));
  EXPECT_FALSE(with([](IrlOptions& o) { o.rollouts = 5; }).IsValid(3, &why));  // 6 unknowns for n = 3
  EXPECT_THAT(why, HasSubstr("rollouts"));
  EXPECT_TRUE(with([](IrlOptions& o) { o.rollouts = 6; }).IsValid(3, nullptr));
  EXPECT_EQ(IrlOptions{}.Samples(), 101);  // T / Ts + 1 = 0.1 / 0.001 + 1
}

}  // namespace
}  // namespace sdre

namespace sdre {
namespace {

// A source that only has Collect(): the learner's batch goes through the default, one rollout
// at a time, which is what EulerLocalModel's batched loop must reproduce to the bit.
class OneByOne final : public DataSource {
 public:
  explicit OneByOne(const DataSource& inner) : inner_(inner) {}
  Rollout Collect(const MatrixXd& K, const VectorXd& x0, const MatrixXd& noise, double ts, const MatrixXd& Q,
                  const MatrixXd& R) const override {
    return inner_.Collect(K, x0, noise, ts, Q, R);
  }

 private:
  const DataSource& inner_;
};

TEST(Irl, BatchedEulerRolloutsAreTheOneByOneRolloutsToTheBit) {
  for (const auto [n, m] : {std::pair{2, 1}, std::pair{3, 1}, std::pair{3, 2}}) {
    std::mt19937_64 gen(5 + n + m);
    std::normal_distribution<double> normal(0.0, 1.0);
    MatrixXd A(n, n), B(n, m), K(m, n), L(n, n);
    for (Eigen::Index i = 0; i < A.size(); ++i) A.data()[i] = normal(gen);
    for (Eigen::Index i = 0; i < B.size(); ++i) B.data()[i] = normal(gen);
    for (Eigen::Index i = 0; i < K.size(); ++i) K.data()[i] = normal(gen);
    for (Eigen::Index i = 0; i < L.size(); ++i) L.data()[i] = normal(gen);
    const MatrixXd Q = L * L.transpose(), R = MatrixXd::Identity(m, m) * 2.0;
    const EulerLocalModel euler(A, B);
    const OneByOne one(euler);
    for (const IrlQuadrature quadrature : {IrlQuadrature::kPaperTrapz, IrlQuadrature::kTrapz}) {
      RolloutBatch a;
      a.x0 = MatrixXd(n, 7);
      a.noise = MatrixXd(m, 7 * 50);
      for (Eigen::Index i = 0; i < a.x0.size(); ++i) a.x0.data()[i] = normal(gen);
      for (Eigen::Index i = 0; i < a.noise.size(); ++i) a.noise.data()[i] = 0.01 * normal(gen);
      a.x_end = MatrixXd(n, 7);
      a.cost = VectorXd(7);
      RolloutBatch b = a;
      ASSERT_TRUE(euler.CollectBatch(K, 1e-3, Q, R, quadrature, a));
      ASSERT_TRUE(one.CollectBatch(K, 1e-3, Q, R, quadrature, b));
      EXPECT_TRUE((a.x_end.array() == b.x_end.array()).all()) << n << "x" << m;
      EXPECT_TRUE((a.cost.array() == b.cost.array()).all()) << n << "x" << m << ": " << a.cost.transpose() << " vs "
                                                            << b.cost.transpose();
    }
    RolloutBatch c;
    c.x0 = MatrixXd::Zero(n, 1);
    c.noise = MatrixXd::Zero(m, 10);
    c.x_end = MatrixXd::Zero(n, 1);
    c.cost = VectorXd::Zero(1);
    EXPECT_FALSE(euler.CollectBatch(K, 1e-3, Q, R, IrlQuadrature::kSource, c));  // Euler measures no integral
  }
}

}  // namespace
}  // namespace sdre
