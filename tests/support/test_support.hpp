#pragma once
// Small helpers shared by the tests.

#include <Eigen/Dense>

#include <initializer_list>
#include <stdexcept>
#include <string>

namespace sdre::test {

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
