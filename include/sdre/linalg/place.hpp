#pragma once
/// @file
/// Pole placement by state feedback: find K with eig(A - B K) = the requested poles.

#include <sdre/util/enum_names.hpp>

#include <Eigen/Dense>
#include <complex>
#include <string>
#include <vector>

namespace sdre {

/// Outcome of Place().
enum class PlaceStatus {
  kNotRun,             ///< no placement has filled the result in
  kPlaced,             ///< eig(A - BK) match the requested poles
  kNotControllable,    ///< (A, B) is (numerically) uncontrollable: the poles cannot be placed freely
  kInaccurate,         ///< a gain was computed but eig(A - BK) miss the poles by more than the tolerance
};

template <>
struct EnumNames<PlaceStatus> {
  static constexpr std::pair<PlaceStatus, std::string_view> kNames[] = {
      {PlaceStatus::kNotRun, "not_run"},
      {PlaceStatus::kPlaced, "placed"},
      {PlaceStatus::kNotControllable, "not_controllable"},
      {PlaceStatus::kInaccurate, "inaccurate"},
  };
};

/// Short snake_case name of a status.
inline const char* ToString(PlaceStatus status) { return NameOf(status).data(); }

/// Options of Place().
struct PlaceOptions {
  /// (A, B) counts as uncontrollable when min over the requested poles and the eigenvalues of A of
  /// sigma_min([A - s I, B]) / max(1, ||[A, B]||) is below this.
  double controllability_tolerance = 1e-10;
  /// Relative accuracy required of the placed poles: |achieved - requested| <= tol * max(1, |requested|).
  /// A pole requested k > 1 times (one input only) is a k x k Jordan block of A - BK whose computed
  /// eigenvalues scatter by about eps^(1/k); for it the mean of its k eigenvalues must be within tol
  /// and each of them within tol^(1/k).
  double pole_tolerance = 1e-6;
};

/// Result of Place(): the gain, the poles it achieves and a status.
struct PlaceResult {
  PlaceStatus status = PlaceStatus::kNotRun;
  Eigen::MatrixXd K;                               ///< m x n (empty unless kPlaced or kInaccurate)
  std::vector<std::complex<double>> achieved;      ///< eig(A - B K); achieved[i] matched to poles[i]
  /// max relative distance achieved vs requested (for a k-fold pole: the larger of the mean's
  /// distance and the largest distance to the k-th power), compared with pole_tolerance
  double max_pole_error = 0.0;
  double controllability_measure = 0.0;            ///< the measure compared with controllability_tolerance
  std::string message;
};

/// Pole placement u = -K x so that eig(A - B K) = poles.
/// Single input (m = 1): any set of poles closed under conjugation (Ackermann's formula, solved
/// without inverting the controllability matrix). Several inputs: distinct real poles
/// (eigenvector assignment in the spirit of Kautsky, Nichols & Van Dooren 1985, method 0).
/// A (n x n), B (n x m), poles: n values.
/// @throws std::invalid_argument on wrong sizes, non-finite entries, poles not closed under
///   conjugation, (m > 1) complex or repeated poles, or negative / non-finite option tolerances.
PlaceResult Place(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                  const std::vector<std::complex<double>>& poles, const PlaceOptions& options = {});

/// Convenience overload for real poles.
PlaceResult Place(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const std::vector<double>& poles,
                  const PlaceOptions& options = {});

}  // namespace sdre
