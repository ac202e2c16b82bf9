#pragma once
// The integration part of Simulate(): the driver that closes the loop in the continuous, sampled
// or triggered mode and hands its steps, points and updates to observers (loop_observer.hpp),
// and the raw output that classification turns into a Run.

#include <sdre/control/controller.hpp>
#include <sdre/model/model.hpp>
#include <sdre/sim/simulate.hpp>

#include <array>
#include <limits>
#include <string>
#include <vector>

namespace sdre::detail {

/// What the loop produced: the output rows and how the integration ended.
struct LoopOutput {
  std::vector<double> t;
  VectorSeries x, u;
  MatrixSeries K;
  std::vector<double> running;  ///< x'Q(x)x + u'R(x)u at each row, with the u of the row
  double cost = std::numeric_limits<double>::quiet_NaN();  ///< the checked quadrature at the last row (CostQuadrature)
  /// Its estimated error bound (ode45; NaN for a fixed step), and the steps it took: all, with
  /// the Dormand-Prince increment replaced by the trapezoid, with that increment negative.
  double cost_error = std::numeric_limits<double>::quiet_NaN();
  long cost_steps = 0, cost_replaced_steps = 0, cost_negative_steps = 0;
  double cost_moved = 0.0;  ///< how far the replaced steps moved the cost from the Dormand-Prince one

  IntegrationStatus status = IntegrationStatus::kNotRun;
  std::string message;  ///< the integrator's, when status is a failure

  bool controller_failed = false;  ///< the first point without a gain
  double fail_t = 0.0;
  Eigen::VectorXd fail_x;
  Cause fail_cause;
  std::string fail_message;

  long evaluations = 0, accepted = 0, rejected = 0;
  long gain_updates = 0;
  std::vector<double> update_times;  ///< sampled, triggered: the instant of every gain update (Run::update_times)
  double last_update_t = std::numeric_limits<double>::quiet_NaN();
  double min_update_gap = std::numeric_limits<double>::quiet_NaN();
  long trigger_fired[4] = {0, 0, 0, 0};
  long deferred_updates = 0;
  std::vector<std::string> warnings;

  /// The last point the run reached (t_final when it succeeded, whatever output_times asks).
  double t_end = 0.0;
  Eigen::VectorXd x_end;
  /// Time at a limit per input (empty without limits) and of any input (RunStats).
  std::vector<double> input_saturation_time;
  double saturation_time = 0.0;
  /// The maxima of ||x|| over the six windows of the last half of [t0, t_final]
  /// (RegulationTrend); -inf for a window the run did not reach.
  std::array<double, 6> trend_max{};
};

class LoopObserver;

/// Integrates the closed loop of `model` under `controller` as options.control says, with the
/// standard observers (loop_observers.hpp) and then `extra` ones (called after them, in order).
/// The controller is fresh (nothing committed yet); options are valid for the model.
LoopOutput RunClosedLoop(const Model& model, Controller& controller, const SimOptions& options,
                         const std::vector<LoopObserver*>& extra = {});

}  // namespace sdre::detail
