#pragma once
/// @file
/// The one rule for "regulated" (SimOptions::regulation_tolerance states it): Simulate() sets a
/// run's status by it, `--strict` counts the runs it did not call regulated, and a sweep's
/// "converging" outcome is the property it computes (Run::converging), so the three never
/// disagree about a run.

#include <Eigen/Core>

#include <array>
#include <limits>
#include <string>

namespace sdre {

struct SimOptions;

/// The trend of ||x|| over the last half of [t0, T]: its maxima over six equal windows
/// [T - 6w, T - 5w], ..., [T - w, T], w = (T - t0) / 12, from the points it is given (the loop
/// gives it every integrator point and kGridPoints + 1 points of the continuous extension).
class RegulationTrend {
 public:
  /// Grid points of the continuous extension over the last half (12 per window), t_final included.
  static constexpr int kGridPoints = 72;

  RegulationTrend(double t0, double t_final);

  /// ||x|| at t into the maxima of the windows that hold t (a window's ends belong to both).
  void Add(double t, const double* x, int n);
  /// The k-th grid point, k = 0 .. kGridPoints (the last is t_final itself).
  double GridPoint(int k) const;
  /// Where the last half starts: earlier points are not part of the trend.
  double from() const { return from_; }
  /// The maxima, -inf for a window with no point.
  std::array<double, 6> maxima() const;

 private:
  double t_final_, from_, width_;
  /// The maxima of ||x||^2: sqrt is correctly rounded and monotone, so the square root of the
  /// largest square is the largest norm, bit for bit, and a point costs no square root.
  std::array<double, 6> max2_;
};

/// What the rule says about a run that reached t_final.
struct RegulationVerdict {
  bool regulated = false;
  /// Regulated by its trend (b), not by its final state (a).
  bool by_trend = false;
  /// Not regulated, but decaying clearly: the maxima never rise and fall by
  /// regulation_trend_decay twice, as (b) asks, while the last window is still above
  /// regulation_trend_multiple x the tolerance. A longer run would likely be regulated.
  bool converging = false;
  std::string message;  ///< why not regulated, or (by_trend) the numbers of the trend; empty for (a)
  std::string warning;  ///< by_trend: the warning that the final state alone would not pass
};

/// The rule applied to the final state and the trend's maxima.
RegulationVerdict JudgeRegulation(const std::array<double, 6>& maxima, double t_end, const Eigen::VectorXd& x_end,
                                  const SimOptions& options);

}  // namespace sdre
