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
#include <cstdint>

namespace sdre {

namespace detail {

/// exp and log for doubles in plain IEEE arithmetic (argument reduction and a series): the same
/// result on every platform and at compile time; relative error below 1e-15 on the ranges the
/// ziggurat uses.
double Exp(double x);
double Log(double x);

}  // namespace detail

/// Standard-normal generator; a value type (copying it copies the stream position).
class NormalRng {
 public:
  explicit NormalRng(std::uint64_t seed);
  /// One draw from N(0, 1).
  double operator()();
  /// A uniform 64-bit word of the underlying generator (xoshiro256++).
  std::uint64_t Bits();

 private:
  std::array<std::uint64_t, 4> s_;
};

/// A seed for the draws of one request at (t, x): the splitmix64 finalizer folded over the seed
/// and the bits of t and of every entry of x. Equal inputs give equal seeds; any change of one
/// bit gives an unrelated one.
std::uint64_t SeedAt(std::uint64_t seed, double t, const Eigen::Ref<const Eigen::VectorXd>& x);

}  // namespace sdre
