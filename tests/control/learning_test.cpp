// The off-policy learners (KnownBLearner, ModelFreeLearner) against independent references:
// Kleinman's model-based iteration (Lyapunov solves) and the stabilizing CARE solution
// (SolveCare), on random systems and on Jiang & Jiang's engine example (docs/learning.md, whose
// figures come from the authors' published run and an independent implementation).
#include <sdre/control/interval_data.hpp>
#include <sdre/control/learning.hpp>
#include <sdre/linalg/care.hpp>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "support/test_support.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <random>

namespace sdre {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using test::M;
using test::RelErr;

// A random 3-state, 2-input system with R != I, made open-loop unstable, and a stabilizing K0
// (the CARE gain of other weights).
struct RandomProblem {
  MatrixXd A, B, Q, R, K0;
};

RandomProblem MakeRandomProblem(std::uint64_t seed) {
  test::NormalMatrices rnd(seed);
  RandomProblem p;
  p.A = rnd.Next(3, 3);
  p.A += (0.5 - p.A.eigenvalues().real().maxCoeff()) * MatrixXd::Identity(3, 3);  // abscissa 0.5: unstable
  p.B = rnd.Next(3, 2);
  const MatrixXd L = rnd.Next(3, 3);
  p.Q = L * L.transpose() + 0.1 * MatrixXd::Identity(3, 3);
  p.R = M({{2.0, 0.3}, {0.3, 0.5}});
  const CareResult other = SolveCare(p.A, p.B, 10.0 * MatrixXd::Identity(3, 3), MatrixXd::Identity(2, 2));
  EXPECT_EQ(other.status, CareStatus::kSolved);
  p.K0 = other.K;
  return p;
}

DataOptions Accurate() {
  DataOptions o;
  o.window = 0.05;
  o.integrator = DataIntegrator::kAdaptive;
  return o;
}

TEST(KnownBLearner, ReproducesKleinmanFromRolloutsWithoutExploration) {
  const RandomProblem p = MakeRandomProblem(11);
  LinearDataSource source(p.A, p.B);
  IntervalData data;
  ASSERT_TRUE(source.Rollouts(p.K0, RolloutStarts(3, 6), Exploration{}, Accurate(), data));
  LearnOptions o;
  o.iterations = 5;
  o.tolerance = 0.0;
  KnownBLearner learner(3, 2, o);
  const LearnResult& r = learner.Learn(data, p.B, p.Q, p.R, p.K0);
  ASSERT_EQ(r.status, LearnStatus::kCompleted) << r.message;
  EXPECT_EQ(r.rank, 6);
  EXPECT_EQ(r.unknowns, 6);
  const KleinmanIterates ref = Kleinman(p.A, p.B, p.Q, p.R, p.K0, 5);
  EXPECT_LT(RelErr(r.K, ref.K.back()), 1e-8);
  EXPECT_LT(RelErr(r.P, ref.P.back()), 1e-8);
}

TEST(ModelFreeLearner, ReproducesKleinmanIterateByIterate) {
  const RandomProblem p = MakeRandomProblem(12);
  LinearDataSource source(p.A, p.B);
  IntervalData data;
  const Exploration e = Exploration::SumOfSinusoids(2, 1.0, 20, 50.0, 3);
  ASSERT_TRUE(source.Trajectory(p.K0, VectorXd::Ones(3) / std::sqrt(3.0), 30, e, Accurate(), data));
  const KleinmanIterates ref = Kleinman(p.A, p.B, p.Q, p.R, p.K0, 6);
  for (int k = 1; k <= 6; ++k) {
    LearnOptions o;
    o.iterations = k;
    o.tolerance = 0.0;
    const LearnResult r = LearnModelFree(data, p.Q, p.R, p.K0, o);
    ASSERT_TRUE(r.usable()) << r.message;
    EXPECT_EQ(r.rank, 6 + 6);
    EXPECT_LT(RelErr(r.K, ref.K[static_cast<std::size_t>(k - 1)]), 1e-7) << "K_" << k;
  }
  const LearnResult full = LearnModelFree(data, p.Q, p.R, p.K0);
  ASSERT_TRUE(full.status == LearnStatus::kConverged || full.status == LearnStatus::kStalled) << full.message;
  const CareResult care = SolveCare(p.A, p.B, p.Q, p.R);
  EXPECT_LT(RelErr(full.P, care.P), 1e-8);
  EXPECT_LT(RelErr(full.K, care.K), 1e-8);
  EXPECT_EQ(full.history.size(), static_cast<std::size_t>(full.iterations));
  EXPECT_GT(full.history.front().condition, 1.0);
}

TEST(ModelFreeLearner, WithoutExplorationTheRankTestFailsAndSaysSo) {
  const RandomProblem p = MakeRandomProblem(13);
  LinearDataSource source(p.A, p.B);
  IntervalData data;
  ASSERT_TRUE(source.Trajectory(p.K0, VectorXd::Ones(3), 30, Exploration{}, Accurate(), data));
  const LearnResult r = LearnModelFree(data, p.Q, p.R, p.K0);
  EXPECT_EQ(r.status, LearnStatus::kRankDeficient);
  EXPECT_LT(r.rank, 12);
  EXPECT_THAT(r.message, testing::HasSubstr("rank " + std::to_string(r.rank) + " of"));
  EXPECT_THAT(r.message, testing::HasSubstr("exploration"));
}

TEST(ModelFreeLearner, TooFewIntervalsIsRankDeficient) {
  const RandomProblem p = MakeRandomProblem(14);
  LinearDataSource source(p.A, p.B);
  IntervalData data;
  const Exploration e = Exploration::SumOfSinusoids(2, 1.0);
  ASSERT_TRUE(source.Trajectory(p.K0, VectorXd::Ones(3), 8, e, Accurate(), data));
  const LearnResult r = LearnModelFree(data, p.Q, p.R, p.K0);
  EXPECT_EQ(r.status, LearnStatus::kRankDeficient);
  EXPECT_THAT(r.message, testing::HasSubstr("8 intervals cannot determine"));
}

TEST(Learners, ANonStabilizingK0IsNotPositiveDefinite) {
  const RandomProblem p = MakeRandomProblem(15);
  LinearDataSource source(p.A, p.B);
  IntervalData data;
  const Exploration e = Exploration::SumOfSinusoids(2, 1.0);
  ASSERT_TRUE(source.Trajectory(p.K0, VectorXd::Ones(3), 30, e, Accurate(), data));
  const MatrixXd K_bad = MatrixXd::Zero(2, 3);  // A is unstable
  const LearnResult r = LearnModelFree(data, p.Q, p.R, K_bad);
  EXPECT_EQ(r.status, LearnStatus::kNotPositiveDefinite) << r.message;
  const LearnResult rb = LearnKnownB(data, p.B, p.Q, p.R, K_bad);
  EXPECT_EQ(rb.status, LearnStatus::kNotPositiveDefinite) << rb.message;
}

TEST(Learners, BadArgumentsThrowNamingThem) {
  const RandomProblem p = MakeRandomProblem(16);
  LinearDataSource source(p.A, p.B);
  IntervalData data;
  ASSERT_TRUE(source.Rollouts(p.K0, RolloutStarts(3, 6), Exploration{}, Accurate(), data));
  EXPECT_THAT(test::ThrownMessage([&] { LearnKnownB(data, p.B, p.Q, p.R, MatrixXd::Zero(2, 2)); }),
              testing::HasSubstr("K0"));
  EXPECT_THAT(test::ThrownMessage([&] { LearnKnownB(data, p.B, p.Q, -p.R, p.K0); }),
              testing::HasSubstr("positive definite"));
  MatrixXd Qa = p.Q;
  Qa(0, 1) += 1.0;
  EXPECT_THAT(test::ThrownMessage([&] { LearnModelFree(data, Qa, p.R, p.K0); }), testing::HasSubstr("Q"));
  IntervalData broken = data;
  broken.S(0, 2) = std::nan("");
  EXPECT_THAT(test::ThrownMessage([&] { LearnModelFree(broken, p.Q, p.R, p.K0); }),
              testing::HasSubstr("S of row 2"));
  LearnOptions o;
  o.max_iterations = 0;
  EXPECT_THAT(test::ThrownMessage([&] { KnownBLearner(3, 2, o); }), testing::HasSubstr("max_iterations"));
}

// Jiang & Jiang's engine example (book example 2.2; docs/learning.md, last section).
struct Engine {
  MatrixXd A = M({{-0.4125, -0.0248, 0.0741, 0.0089, 0, 0},
                  {101.5873, -7.2651, 2.7608, 2.8068, 0, 0},
                  {0.0704, 0.0085, -0.0741, -0.0089, 0, 0.0200},
                  {0.0878, 0.2672, 0, -0.3674, 0.0044, 0.3962},
                  {-1.8414, 0.0990, 0, 0, -0.0343, -0.0330},
                  {0, 0, 0, -359.0, 187.5364, -87.0316}});
  MatrixXd B = M({{-0.0042, 0.0064}, {-1.0360, 1.5849}, {0.0042, 0}, {0.1261, 0}, {0, -0.0168}, {0, 0}});
  MatrixXd Q = VectorXd((VectorXd(6) << 100, 0, 0, 0, 0, 100).finished()).asDiagonal();
  MatrixXd R = MatrixXd::Identity(2, 2);
  VectorXd x0 = (VectorXd(6) << 20, 5, 10, 2, -1, -2).finished();

  IntervalData Data(Eigen::Index rows) const {
    // noise sum_j sin(w_j t), 100 frequencies from U(-50, 50) per input: amplitude N_f = 100
    const Exploration e = Exploration::SumOfSinusoids(2, 100.0, 100, 50.0, 2012);
    DataOptions o;
    o.window = 0.01;
    o.integrator = DataIntegrator::kAdaptive;
    LinearDataSource source(A, B);
    IntervalData data;
    EXPECT_TRUE(source.Trajectory(MatrixXd::Zero(2, 6), x0, rows, e, o, data));
    return data;
  }
};

TEST(EngineExample, FourSecondsOfAccurateDataGiveTheCareSolution) {
  const Engine eng;
  const IntervalData data = eng.Data(400);
  const LearnResult r = LearnModelFree(data, eng.Q, eng.R, MatrixXd::Zero(2, 6));
  ASSERT_TRUE(r.usable()) << r.message;
  const CareResult care = SolveCare(eng.A, eng.B, eng.Q, eng.R);
  ASSERT_EQ(care.status, CareStatus::kSolved);
  EXPECT_LT(RelErr(r.P, care.P), 1e-8) << ToString(r.status) << ", cond " << r.condition;
  std::cout << "engine l = 400: " << ToString(r.status) << " after " << r.iterations
            << " iterations, relerr(P) = " << RelErr(r.P, care.P) << ", rank-test cond = " << r.condition << "\n";
  // K_1 .. K_5 follow the model-based iterates from K0 = 0
  const KleinmanIterates ref = Kleinman(eng.A, eng.B, eng.Q, eng.R, MatrixXd::Zero(2, 6), 5);
  for (int k = 1; k <= 5; ++k) {
    LearnOptions o;
    o.iterations = k;
    o.tolerance = 0.0;
    const LearnResult rk = LearnModelFree(data, eng.Q, eng.R, MatrixXd::Zero(2, 6), o);
    EXPECT_LT(RelErr(rk.K, ref.K[static_cast<std::size_t>(k - 1)]), 1e-6) << "K_" << k;
  }
}

TEST(EngineExample, OneSecondOfDataStallsAtThePublishedRunsLevel) {
  const Engine eng;
  const IntervalData data = eng.Data(100);
  const LearnResult r = LearnModelFree(data, eng.Q, eng.R, MatrixXd::Zero(2, 6));
  EXPECT_EQ(r.status, LearnStatus::kStalled) << r.message;
  const CareResult care = SolveCare(eng.A, eng.B, eng.Q, eng.R);
  const double err = RelErr(r.P, care.P);
  // the published run: 1.5e-5, from the conditioning of 1 s of data (cond about 3.6e10)
  EXPECT_GT(err, 1e-7);
  EXPECT_LT(err, 1e-4);
  std::cout << "engine l = 100: relerr(P) = " << err << ", rank-test cond = " << r.condition
            << ", last iteration cond = " << r.history.back().condition << "\n";
}

// CheckSampling (issue 23, item 6: `sdre learn` accepted a log with one row in seven dropped
// without a word). The references are computed here from the times alone.
std::vector<Eigen::Index> StepsOffBy(const VectorXd& t, double h, double bound) {
  std::vector<Eigen::Index> out;
  for (Eigen::Index k = 0; k + 1 < t.size(); ++k)
    if (std::abs(t(k + 1) - t(k) - h) > bound * h) out.push_back(k + 1);
  return out;
}

TEST(CheckSampling, ARegularGridIsRegularToRounding) {
  const Eigen::Index N = 40001;
  const VectorXd t = VectorXd::LinSpaced(N, 0.0, 4.0);  // 10 kHz for 4 s, as the learner tests log
  const SamplingCheck c = CheckSampling(t);
  EXPECT_TRUE(c.regular());
  EXPECT_EQ(c.steps, N - 1);
  EXPECT_NEAR(c.median_step, 1e-4, 1e-15);
  EXPECT_LT(c.max_deviation, 1e-9);
  EXPECT_EQ(c.Warning("rows", {}), "");
}

TEST(CheckSampling, DroppedRowsAreNamedAndCounted) {
  // 1 kHz, every 7th sample left out: each gap is a step of 2 ms against a median of 1 ms.
  std::vector<double> kept;
  for (int k = 0; k <= 2000; ++k)
    if (k % 7 != 6) kept.push_back(1e-3 * k);
  const VectorXd t = Eigen::Map<const VectorXd>(kept.data(), static_cast<Eigen::Index>(kept.size()));
  const std::vector<Eigen::Index> want = StepsOffBy(t, 1e-3, 1e-3);
  ASSERT_EQ(want.size(), 285u);  // 2001 samples, 285 of them (k = 6, 13, ..., 1994) dropped
  const SamplingCheck c = CheckSampling(t);
  EXPECT_EQ(c.irregular, static_cast<Eigen::Index>(want.size()));
  EXPECT_NEAR(c.median_step, 1e-3, 1e-15);
  EXPECT_NEAR(c.max_deviation, 1.0, 1e-9);  // a step of twice the median
  ASSERT_EQ(c.first.size(), SamplingCheck::kFirst);
  for (std::size_t i = 0; i < c.first.size(); ++i) EXPECT_EQ(c.first[i], want[i]);
  const std::string w = c.Warning("rows", {"8", "14", "20", "26", "32"});
  EXPECT_THAT(w, testing::StartsWith("irregular sampling: 285 of " + std::to_string(t.size() - 1) +
                                         " time steps differ from the median step 0.001 s by more than 0.1 % of it "
                                         "(rows 8, 14, 20, 26, 32, ...; largest deviation 100 %)"));
  EXPECT_EQ(std::count(w.begin(), w.end(), '\n'), 0);
}

TEST(CheckSampling, JitterWithinTheBoundIsRegularBeyondItIsNot) {
  // t_k = k h + d_k: a step deviates by d_k+1 - d_k, at most 2 max|d| (relative to h).
  std::mt19937_64 gen(23);
  const double h = 1e-3;
  for (const double amplitude : {0.4e-3, 5e-3}) {
    std::uniform_real_distribution<double> d(-amplitude * h, amplitude * h);
    VectorXd t(3001);
    for (Eigen::Index k = 0; k < t.size(); ++k) t(k) = static_cast<double>(k) * h + (k > 0 ? d(gen) : 0.0);
    const SamplingCheck c = CheckSampling(t);
    // The median of the steps is h to within the jitter's own size; count against it as computed here.
    std::vector<double> steps(static_cast<std::size_t>(t.size() - 1));
    for (Eigen::Index k = 0; k + 1 < t.size(); ++k) steps[static_cast<std::size_t>(k)] = t(k + 1) - t(k);
    std::sort(steps.begin(), steps.end());
    const double median = steps[steps.size() / 2 - 1] * 0.5 + steps[steps.size() / 2] * 0.5;  // 3000 steps: even
    EXPECT_DOUBLE_EQ(c.median_step, median);
    EXPECT_EQ(c.irregular, static_cast<Eigen::Index>(StepsOffBy(t, median, 1e-3).size())) << amplitude;
    if (amplitude < 0.5e-3) EXPECT_TRUE(c.regular()) << c.max_deviation;
    else EXPECT_GT(c.irregular, 1000) << c.irregular;
  }
}

TEST(CheckSampling, BadArgumentsThrow) {
  EXPECT_THROW(CheckSampling(VectorXd::Zero(1)), std::invalid_argument);
  EXPECT_THROW(CheckSampling(VectorXd::LinSpaced(5, 0.0, 1.0), 0.0), std::invalid_argument);
}

}  // namespace
}  // namespace sdre
