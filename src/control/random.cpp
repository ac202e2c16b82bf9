#include <sdre/control/random.hpp>

#include <cmath>
#include <cstring>

namespace sdre {

double NormalRng::operator()() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  // 53 random bits -> uniform in [0, 1), mapped to (-1, 1).
  auto uniform = [this] { return static_cast<double>(engine_() >> 11) * 0x1.0p-53 * 2.0 - 1.0; };
  double u, v, s;
  do {
    u = uniform();
    v = uniform();
    s = u * u + v * v;
  } while (s >= 1.0 || s == 0.0);
  const double factor = std::sqrt(-2.0 * std::log(s) / s);
  spare_ = v * factor;
  has_spare_ = true;
  return u * factor;
}

namespace {

std::uint64_t SplitMix(std::uint64_t z) {
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

std::uint64_t Bits(double v) {
  std::uint64_t b;
  std::memcpy(&b, &v, sizeof b);
  return b;
}

}  // namespace

std::uint64_t SeedAt(std::uint64_t seed, double t, const Eigen::Ref<const Eigen::VectorXd>& x) {
  std::uint64_t h = SplitMix(seed);
  h = SplitMix(h ^ Bits(t));
  for (Eigen::Index i = 0; i < x.size(); ++i) h = SplitMix(h ^ Bits(x(i)));
  return h;
}

}  // namespace sdre
