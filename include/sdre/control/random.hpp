#pragma once
/// @file
/// A seedable, portable and fast source of standard-normal draws, fully specified so that a seed
/// gives the same stream on every platform: the xoshiro256++ generator (Blackman & Vigna 2021,
/// seeded through splitmix64) and the ziggurat method with 256 layers (Marsaglia & Tsang 2000, in
/// Doornik's 2005 form that draws the horizontal coordinate from the same uniform). The layer
/// tables are computed at compile time, and the rare wedge and tail draws use the library's own
/// exp and log (detail::Exp, detail::Log), so no platform's libm enters the stream.
/// (std::normal_distribution is implementation-defined: its stream differs between standard
/// libraries.) About 3 ns a draw.

#include <Eigen/Dense>
#include <array>
#include <cmath>
#include <cstdint>

namespace sdre {

namespace detail {

/// exp and log for doubles in plain IEEE arithmetic (argument reduction and a series): the same
/// result on every platform and at compile time; relative error below 1e-15 on the ranges the
/// ziggurat uses.
double Exp(double x);
double Log(double x);

/// The ziggurat's layers (computed at compile time in random.cpp): widths x[0..256] and the
/// fractions ratio[i] = x[i + 1] / x[i] of each layer that lies under the curve for sure.
struct ZigguratTables {
  std::array<double, 257> x;
  std::array<double, 256> ratio;
};
extern const ZigguratTables kZigguratTables;

}  // namespace detail

/// Standard-normal generator; a value type (copying it copies the stream position).
class NormalRng {
 public:
  explicit NormalRng(std::uint64_t seed);
  /// One draw from N(0, 1). The common case (98.8 % of draws: a point inside a layer's core) is
  /// inline; the wedges and the tail are out of line.
  double operator()() {
    const std::uint64_t bits = Bits();
    const int i = static_cast<int>(bits & 0xff);
    const double u = static_cast<double>(static_cast<std::int64_t>(bits >> 11)) * 0x1.0p-52 - 1.0;
    if (std::abs(u) < detail::kZigguratTables.ratio[i]) return u * detail::kZigguratTables.x[i];
    return Rare(i, u);
  }
  /// A uniform 64-bit word of the underlying generator (xoshiro256++, Blackman & Vigna).
  std::uint64_t Bits() {
    const std::uint64_t result = Rotl(s_[0] + s_[3], 23) + s_[0];
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = Rotl(s_[3], 45);
    return result;
  }

 private:
  static std::uint64_t Rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  // The draw that began in layer i at position u fell outside the layer's core: the tail (i = 0)
  // or the wedge test, then new draws as needed.
  double Rare(int i, double u);

  std::array<std::uint64_t, 4> s_;
};

/// splitmix64 (Steele, Lea & Flood 2014; Vigna's reference code): the output for the state z,
/// that is the state advanced by the golden-ratio increment 0x9e3779b97f4a7c15 and finalized by
/// two xor-shift-multiply rounds. The one copy of it: NormalRng's seeding, SeedAt() and the
/// sweep's random points (sdre/io/sweep_plan.hpp) use it.
constexpr std::uint64_t SplitMix64(std::uint64_t z) {
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

/// A seed for the draws of one request at (t, x): the splitmix64 finalizer folded over the seed
/// and the bits of t and of every entry of x. Equal inputs give equal seeds; any change of one
/// bit gives an unrelated one.
std::uint64_t SeedAt(std::uint64_t seed, double t, const Eigen::Ref<const Eigen::VectorXd>& x);

}  // namespace sdre
