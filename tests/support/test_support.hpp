#pragma once
#include <cstdlib>
#include <string>
// Small helpers shared by the tests.

#include <Eigen/Dense>

#include <cstdint>
#include <initializer_list>
#include <random>
#include <stdexcept>
#include <string>

namespace sdre::test {

/// True where a missing peer or data file must fail rather than skip: scripts/test.sh (the
/// README's test command, which CI runs) sets SDRE_REQUIRE_PEERS=1.
inline bool PeersRequired() {
  const char* v = std::getenv("SDRE_REQUIRE_PEERS");
  return v != nullptr && std::string(v) == "1";
}

/// A matrix from rows: M({{1, 2}, {3, 4}}).
inline Eigen::MatrixXd M(std::initializer_list<std::initializer_list<double>> rows) {
  Eigen::MatrixXd out(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(rows.begin()->size()));
  Eigen::Index i = 0;
  for (auto r : rows) {
    Eigen::Index j = 0;
    for (double v : r) out(i, j++) = v;
    ++i;
  }
  return out;
}

/// Matrices of independent standard normal entries from one seeded stream, filled in storage
/// (column-major) order.
class NormalMatrices {
 public:
  explicit NormalMatrices(std::uint64_t seed) : gen_(seed) {}
  Eigen::MatrixXd Next(Eigen::Index rows, Eigen::Index cols) {
    Eigen::MatrixXd out(rows, cols);
    for (Eigen::Index i = 0; i < out.size(); ++i) out.data()[i] = nd_(gen_);
    return out;
  }

 private:
  std::mt19937_64 gen_;
  std::normal_distribution<double> nd_;
};

/// ||X - X_ref||_F / ||X_ref||_F.
inline double RelErr(const Eigen::MatrixXd& X, const Eigen::MatrixXd& X_ref) {
  return (X - X_ref).norm() / X_ref.norm();
}

/// The message of the std::invalid_argument that f throws, or "<no exception>" /
/// "<other exception>".
template <typename F>
std::string ThrownMessage(F&& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  } catch (...) {
    return "<other exception>";
  }
  return "<no exception>";
}

}  // namespace sdre::test
