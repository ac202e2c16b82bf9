#pragma once
// Matrices as JSON arrays of rows, [[a, b], [c, d]], for the subcommands that read or print them.

#include <Eigen/Dense>
#include <cmath>
#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

namespace sdre::cli {

/// The matrix of a JSON array of equally long rows of numbers; `where` names the value in the
/// messages (a file and key, or a flag).
inline Eigen::MatrixXd MatrixFromJson(const nlohmann::json& m, const std::string& where) {
  if (!m.is_array() || m.empty()) throw std::invalid_argument(where + " must be a non-empty array of rows");
  const std::size_t rows = m.size();
  if (!m[0].is_array() || m[0].empty()) throw std::invalid_argument(where + "[0] must be a non-empty array of numbers");
  const std::size_t cols = m[0].size();
  Eigen::MatrixXd out(rows, cols);
  for (std::size_t i = 0; i < rows; ++i) {
    if (!m[i].is_array() || m[i].size() != cols)
      throw std::invalid_argument(fmt::format("{}[{}] must be an array of {} numbers like row 0", where, i, cols));
    for (std::size_t k = 0; k < cols; ++k) {
      if (!m[i][k].is_number())
        throw std::invalid_argument(fmt::format("{}[{}][{}] must be a number, got {}", where, i, k, m[i][k].dump()));
      out(i, k) = m[i][k].get<double>();
      if (!std::isfinite(out(i, k))) throw std::invalid_argument(fmt::format("{}[{}][{}] is not finite", where, i, k));
    }
  }
  return out;
}

inline nlohmann::json MatrixToJson(const Eigen::MatrixXd& M) {
  nlohmann::json rows = nlohmann::json::array();
  for (Eigen::Index i = 0; i < M.rows(); ++i) {
    nlohmann::json row = nlohmann::json::array();
    for (Eigen::Index k = 0; k < M.cols(); ++k) row.push_back(M(i, k));
    rows.push_back(row);
  }
  return rows;
}

}  // namespace sdre::cli
