#include <sdre/control/random.hpp>

#include <bit>
#include <cmath>
#include <cstring>
#include <limits>

namespace sdre {
namespace detail {
namespace {

// ln 2 split into a head with zero low bits and a tail (as fdlibm), so that k ln2 is exact in the
// head for the reduction |k| < 2^11.
constexpr double kLn2Hi = 6.93147180369123816490e-01;
constexpr double kLn2Lo = 1.90821492927058770002e-10;
constexpr double kSqrt2 = 1.41421356237309504880;

// 2^k for -1022 <= k <= 1023.
constexpr double Pow2(int k) { return std::bit_cast<double>(static_cast<std::uint64_t>(k + 1023) << 52); }

constexpr double ExpImpl(double x) {
  if (!(x == x)) return x;
  if (x > 709.7) return std::numeric_limits<double>::infinity();
  if (x < -745.2) return 0.0;
  const double kd = x / (kLn2Hi + kLn2Lo);
  const int k = kd >= 0.0 ? static_cast<int>(kd + 0.5) : static_cast<int>(kd - 0.5);
  const double r = (x - k * kLn2Hi) - k * kLn2Lo;  // |r| <= ln2 / 2
  // Taylor series to degree 20 (the remainder is below 0.35^21 / 21! ~ 1e-29), by Horner's rule
  // from the highest term down, which keeps the rounding near one ulp.
  double sum = 1.0;
  for (int i = 20; i >= 1; --i) sum = 1.0 + sum * r / i;
  if (k < -1020) return sum * Pow2(k + 64) * Pow2(-64);
  if (k > 1023) return sum * Pow2(k - 1) * 2.0;
  return sum * Pow2(k);
}

constexpr double LogImpl(double y) {
  if (!(y > 0.0)) return y == 0.0 ? -std::numeric_limits<double>::infinity() : std::numeric_limits<double>::quiet_NaN();
  if (y == std::numeric_limits<double>::infinity()) return y;
  int e = 0;
  if (y < 0x1p-1000) {  // subnormal or tiny: scale into the normal range first
    y *= 0x1p600;
    e = -600;
  }
  const std::uint64_t bits = std::bit_cast<std::uint64_t>(y);
  e += static_cast<int>((bits >> 52) & 0x7ff) - 1023;
  double m = std::bit_cast<double>((bits & 0x000fffffffffffffULL) | (1023ULL << 52));  // in [1, 2)
  if (m > kSqrt2) {
    m *= 0.5;
    ++e;
  }
  // log m = 2 atanh(z), z = (m - 1) / (m + 1), |z| <= 0.172: the series to z^61 is exact to rounding.
  const double z = (m - 1.0) / (m + 1.0), z2 = z * z;
  double term = z, sum = z;
  for (int k = 1; k < 30; ++k) {
    term *= z2;
    sum += term / (2 * k + 1);
  }
  return (e * kLn2Lo + 2.0 * sum) + e * kLn2Hi;
}

constexpr double SqrtImpl(double v) {
  if (!(v > 0.0)) return 0.0;
  double x = v > 1.0 ? v : 1.0;
  for (int i = 0; i < 200; ++i) {
    const double next = 0.5 * (x + v / x);
    if (next == x) break;
    x = next;
  }
  return x;
}

// The 256-layer ziggurat for exp(-x^2 / 2) (Marsaglia & Tsang 2000): the base layer's right end
// R and the common area V of every layer. x[0] = V / f(R) is the base layer's width (its tail
// beyond R included), x[1] = R, x[i + 1] the width at which layer i's area is V, x[256] = 0.
constexpr int kLayers = 256;
constexpr double kR = 3.6541528853610088;
constexpr double kV = 4.92867323399e-3;

struct Ziggurat {
  std::array<double, kLayers + 1> x{};      // widths
  std::array<double, kLayers + 1> f{};      // exp(-x^2 / 2) at the widths
  std::array<double, kLayers> ratio{};      // x[i + 1] / x[i]: the fraction of layer i under the curve for sure
};

constexpr Ziggurat MakeZiggurat() {
  Ziggurat z;
  double f = ExpImpl(-0.5 * kR * kR);
  z.x[0] = kV / f;
  z.x[1] = kR;
  z.f[0] = 0.0;  // unused: the base layer's tail is sampled exactly
  z.f[1] = f;
  for (int i = 2; i < kLayers; ++i) {
    z.x[i] = SqrtImpl(-2.0 * LogImpl(kV / z.x[i - 1] + f));
    f = ExpImpl(-0.5 * z.x[i] * z.x[i]);
    z.f[i] = f;
  }
  z.x[kLayers] = 0.0;
  z.f[kLayers] = 1.0;
  for (int i = 0; i < kLayers; ++i) z.ratio[i] = z.x[i + 1] / z.x[i];
  return z;
}

constexpr Ziggurat kZig = MakeZiggurat();
static_assert(kZig.x[kLayers - 1] > 0.0 && kZig.x[kLayers - 1] < 0.5, "the ziggurat's layers close at the top");

// The splitmix64 generator's step: its output for the state, and the state advanced.
std::uint64_t SplitMix(std::uint64_t& state) {
  const std::uint64_t out = SplitMix64(state);
  state += 0x9e3779b97f4a7c15ULL;
  return out;
}

// A uniform in (0, 1] from 53 bits (never 0, so its log is finite).
// (53 bits fit a signed integer, whose conversion to double is one instruction on x86-64.)
inline double UniformOpenZero(std::uint64_t bits) {
  return static_cast<double>(static_cast<std::int64_t>((bits >> 11) + 1)) * 0x1.0p-53;
}

}  // namespace

double Exp(double x) { return ExpImpl(x); }
double Log(double x) { return LogImpl(x); }

// Constant-initialized (no code runs at start-up): the tables exist before any draw.
constexpr ZigguratTables kZigguratTables = [] {
  ZigguratTables t{};
  for (int i = 0; i <= kLayers; ++i) t.x[i] = kZig.x[i];
  for (int i = 0; i < kLayers; ++i) t.ratio[i] = kZig.ratio[i];
  return t;
}();

}  // namespace detail

NormalRng::NormalRng(std::uint64_t seed) {
  // xoshiro's authors seed it from splitmix64: a zero state is impossible this way.
  std::uint64_t sm = seed;
  for (auto& word : s_) word = detail::SplitMix(sm);
}

double NormalRng::Rare(int i, double u) {
  using detail::kZig;
  for (;;) {
    if (i == 0) {
      // The base layer beyond R: the normal tail, by Marsaglia's exponential rejection.
      double a, b;
      do {
        a = -detail::Log(detail::UniformOpenZero(Bits())) / detail::kR;
        b = -detail::Log(detail::UniformOpenZero(Bits()));
      } while (2.0 * b < a * a);
      return u < 0.0 ? -(detail::kR + a) : detail::kR + a;
    }
    // The wedge of layer i: accept x with probability (f(x) - f(x_i)) / (f(x_i+1) - f(x_i)).
    const double x = u * kZig.x[i];
    const double y = kZig.f[i] + detail::UniformOpenZero(Bits()) * (kZig.f[i + 1] - kZig.f[i]);
    if (y < detail::Exp(-0.5 * x * x)) return x;
    // Rejected: a fresh draw, as operator() makes it.
    const std::uint64_t bits = Bits();
    i = static_cast<int>(bits & 0xff);
    u = static_cast<double>(static_cast<std::int64_t>(bits >> 11)) * 0x1.0p-52 - 1.0;
    if (std::abs(u) < kZig.ratio[i]) return u * kZig.x[i];
  }
}

namespace {

std::uint64_t Bits(double v) {
  std::uint64_t b;
  std::memcpy(&b, &v, sizeof b);
  return b;
}

}  // namespace

std::uint64_t SeedAt(std::uint64_t seed, double t, const Eigen::Ref<const Eigen::VectorXd>& x) {
  std::uint64_t h = SplitMix64(seed);
  h = SplitMix64(h ^ Bits(t));
  for (Eigen::Index i = 0; i < x.size(); ++i) h = SplitMix64(h ^ Bits(x(i)));
  return h;
}

}  // namespace sdre
