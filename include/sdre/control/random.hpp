#pragma once
/// @file
/// A seedable, portable source of standard-normal draws. std::normal_distribution is
/// implementation-defined, so it would give different streams on different standard libraries;
/// this one is fixed: std::mt19937_64 (whose output the standard specifies) and the Marsaglia
/// polar method.

#include <Eigen/Dense>
#include <cstdint>
#include <random>

namespace sdre {

/// Standard-normal generator; a value type (copying it copies the stream position).
class NormalRng {
 public:
  explicit NormalRng(std::uint64_t seed) : engine_(seed) {}
  /// One draw from N(0, 1).
  double operator()();

 private:
  std::mt19937_64 engine_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

/// A seed for the draws of one request at (t, x): the splitmix64 finalizer folded over the seed
/// and the bits of t and of every entry of x. Equal inputs give equal seeds; any change of one
/// bit gives an unrelated one.
std::uint64_t SeedAt(std::uint64_t seed, double t, const Eigen::Ref<const Eigen::VectorXd>& x);

}  // namespace sdre
