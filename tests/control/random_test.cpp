// NormalRng: determinism per seed, value semantics, and the first moments of N(0, 1) checked
// statistically (bounds of 5 standard errors, so a correct generator fails with probability
// below 1e-6 per check; the seeds are fixed, so the outcome is reproducible anyway).
#include <sdre/control/random.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

namespace sdre {
namespace {

std::vector<double> Draw(NormalRng& rng, int count) {
  std::vector<double> out(count);
  for (double& v : out) v = rng();
  return out;
}

// The streams are the project's own (written by hand so that they are the same on every machine,
// compiler and thread count): their first 1000 draws for seeds 1 and 2 are pinned, bit for bit,
// by tests/data/normal_rng_golden.csv (generated once; see its header). A change to the generator,
// its seeding or its exp/log fails here before it silently moves every IRL and noise result.
TEST(NormalRng, GoldenStreams) {
  std::ifstream in(std::string(SDRE_TEST_DATA_DIR) + "/normal_rng_golden.csv");
  ASSERT_TRUE(in) << "tests/data/normal_rng_golden.csv";
  std::string line;
  int checked = 0;
  NormalRng rng1(1), rng2(2);
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#' || line.rfind("seed,", 0) == 0) continue;
    const std::size_t a = line.find(','), b = line.find(',', a + 1);
    const int seed = std::stoi(line.substr(0, a));
    const double golden = std::strtod(line.c_str() + b + 1, nullptr);  // C99 hex float: exact
    const double drawn = seed == 1 ? rng1() : rng2();
    EXPECT_EQ(std::bit_cast<std::uint64_t>(drawn), std::bit_cast<std::uint64_t>(golden)) << line;
    ++checked;
  }
  EXPECT_EQ(checked, 2000);
}

TEST(NormalRng, SameSeedSameStream) {
  for (std::uint64_t seed : {0ull, 1ull, 42ull, 0xdeadbeefcafef00dull}) {
    NormalRng a(seed), b(seed);
    EXPECT_EQ(Draw(a, 1001), Draw(b, 1001)) << "seed " << seed;
  }
}

TEST(NormalRng, DifferentSeedsDiffer) {
  NormalRng a(1), b(2);
  const std::vector<double> x = Draw(a, 100), y = Draw(b, 100);
  int equal = 0;
  for (int i = 0; i < 100; ++i) equal += x[i] == y[i];
  EXPECT_EQ(equal, 0);
}

TEST(NormalRng, DrawsAreFiniteAndNotConstant) {
  NormalRng rng(7);
  const std::vector<double> x = Draw(rng, 1000);
  for (double v : x) ASSERT_TRUE(std::isfinite(v));
  int repeats = 0;
  for (size_t i = 1; i < x.size(); ++i) repeats += x[i] == x[i - 1];
  EXPECT_EQ(repeats, 0);
}

TEST(NormalRng, MomentsOfStandardNormal) {
  constexpr int kN = 200000;
  NormalRng rng(12345);
  double sum = 0.0, sum2 = 0.0, sum4 = 0.0, lag = 0.0, prev = 0.0;
  int within_one = 0, positive = 0;
  for (int i = 0; i < kN; ++i) {
    const double v = rng();
    sum += v;
    sum2 += v * v;
    sum4 += v * v * v * v;
    if (i > 0) lag += v * prev;
    prev = v;
    within_one += std::abs(v) < 1.0;
    positive += v > 0.0;
  }
  const double mean = sum / kN;
  const double var = sum2 / kN - mean * mean;
  // standard errors for N(0, 1): mean 1/sqrt(N); variance sqrt(2/N); E[x^4] = 3 with
  // Var[x^4] = 105 - 9 = 96; lag-1 product mean 0 with variance 1; a proportion p: sqrt(p(1-p)/N)
  const double se_mean = 1.0 / std::sqrt(kN);
  EXPECT_NEAR(mean, 0.0, 5.0 * se_mean);
  EXPECT_NEAR(var, 1.0, 5.0 * std::sqrt(2.0 / kN));
  EXPECT_NEAR(sum4 / kN, 3.0, 5.0 * std::sqrt(96.0 / kN));
  EXPECT_NEAR(lag / (kN - 1), 0.0, 5.0 / std::sqrt(kN - 1.0));  // consecutive draws uncorrelated
  const double p1 = std::erf(1.0 / std::sqrt(2.0));              // P(|x| < 1) = 0.6827
  EXPECT_NEAR(static_cast<double>(within_one) / kN, p1, 5.0 * std::sqrt(p1 * (1 - p1) / kN));
  EXPECT_NEAR(static_cast<double>(positive) / kN, 0.5, 5.0 * std::sqrt(0.25 / kN));
}

TEST(NormalRng, CopyContinuesTheSameStream) {
  NormalRng original(99);
  Draw(original, 3);  // odd: a cached spare value is pending
  NormalRng copy = original;
  EXPECT_EQ(Draw(copy, 50), Draw(original, 50));
}

TEST(NormalRng, CopyIsIndependentOfTheOriginal) {
  NormalRng original(5);
  Draw(original, 10);
  NormalRng copy(original);
  const std::vector<double> reference = Draw(copy, 20);  // what the original will produce next
  NormalRng copy2(0);
  copy2 = original;  // copy assignment
  Draw(copy2, 1000); // advancing a copy does not advance the original
  EXPECT_EQ(Draw(original, 20), reference);
}

TEST(NormalRng, CopyAtEvenPositionAlsoMatches) {
  NormalRng original(2024);
  Draw(original, 4);
  const NormalRng snapshot = original;
  const std::vector<double> first = Draw(original, 7);
  NormalRng replay = snapshot;
  EXPECT_EQ(Draw(replay, 7), first);
}

}  // namespace
}  // namespace sdre

namespace sdre {
namespace {

// The ziggurat's distribution against the normal CDF: a Kolmogorov-Smirnov statistic on 10^6
// draws (sqrt(N) D above 1.95 has probability below 0.1 % for a correct generator), and the
// mass beyond the base layer's edge R = 3.6541528853610088, which only the tail algorithm draws
// (2 Phi(-R) = 2.5816e-4; five standard errors 8e-5).
TEST(NormalRng, ZigguratMatchesTheNormalDistribution) {
  constexpr int kN = 1000000;
  NormalRng rng(2718);
  std::vector<double> v(kN);
  long beyond = 0;
  for (double& x : v) {
    x = rng();
    beyond += std::abs(x) > 3.6541528853610088;
  }
  std::sort(v.begin(), v.end());
  double d = 0.0;
  for (int i = 0; i < kN; ++i) {
    const double F = 0.5 * std::erfc(-v[i] / std::sqrt(2.0));
    d = std::max({d, std::abs(F - static_cast<double>(i) / kN), std::abs(F - static_cast<double>(i + 1) / kN)});
  }
  EXPECT_LT(std::sqrt(static_cast<double>(kN)) * d, 1.95);
  EXPECT_NEAR(static_cast<double>(beyond) / kN, 2.5816e-4, 8e-5);
}

// The library's own exp and log (used for the tables at compile time and the rare draws) against
// the C library: the same to the 1e-15 relative error random.hpp promises (the last bit may
// differ, which is why the generator does not use the C library's).
TEST(NormalRng, OwnExpAndLogAreAccurate) {
  for (double x = -40.0; x <= 40.0; x += 0.37) EXPECT_NEAR(detail::Exp(x), std::exp(x), 1e-15 * std::exp(x)) << x;
  for (double y = 1e-300; y < 1e300; y *= 7.3)
    EXPECT_NEAR(detail::Log(y), std::log(y), 1e-15 * std::abs(std::log(y))) << y;
  EXPECT_EQ(detail::Log(1.0), 0.0);
  EXPECT_EQ(detail::Exp(0.0), 1.0);
}

// The one splitmix64 against the published outputs of Vigna's reference generator seeded with 0
// (prng.di.unimi.it/splitmix64.c: 0xe220a8397b1dcdaf, 0x6e789e6aa1b965f4, 0x06c45d188009454f):
// SplitMix64(z) is the output for the state z, and the state advances by the golden increment.
TEST(SplitMix64, GivesTheReferenceGeneratorsOutputs) {
  constexpr std::uint64_t kGolden = 0x9e3779b97f4a7c15ULL;
  EXPECT_EQ(SplitMix64(0), 0xe220a8397b1dcdafULL);
  EXPECT_EQ(SplitMix64(kGolden), 0x6e789e6aa1b965f4ULL);
  EXPECT_EQ(SplitMix64(2 * kGolden), 0x06c45d188009454fULL);
  static_assert(SplitMix64(0) == 0xe220a8397b1dcdafULL, "usable at compile time");
}

}  // namespace
}  // namespace sdre
