#pragma once
/// @file
/// Integrators as steppers: an object that holds the solution so far and advances it one
/// accepted step at a time, with the step's continuous extension for output and event location.
/// The closed loop (sim/simulate.hpp) drives a stepper directly; Ode45() and IntegrateFixedStep()
/// are loops over one.

#include <sdre/ode/trajectory.hpp>

#include <Eigen/Dense>
#include <functional>
#include <string>
#include <vector>

namespace sdre {

/// The right-hand side of x' = F(t, x), written into storage the caller owns (no allocation).
class OdeSystem {
 public:
  virtual ~OdeSystem() = default;
  /// Writes F(t, x) into dx (the size of x). Returns false when F cannot be evaluated at (t, x)
  /// (a controller with no gain there, say); a non-finite dx counts the same. The integrator then
  /// stops with kNonFiniteDerivative at its last good point.
  virtual bool Evaluate(double t, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> dx) = 0;
};

/// A one-step integrator with state: the current point, the last accepted step and its
/// continuous extension. The loop that drives it decides where steps may end (t_stop: sample
/// instants, t_final), cuts a step at an event (CutAt) and restarts after a discontinuity of the
/// right-hand side (Start). The state may carry quadrature components after the first
/// error_components() ones: they are advanced by the same stages but take no part in the step
/// size control (as SUNDIALS' quadratures with errconQ off), so adding them leaves the step
/// sequence of the others unchanged.
class Stepper {
 public:
  virtual ~Stepper() = default;

  /// Starts at (t, x), or restarts there after the right-hand side changed (a new held input, a
  /// new gain): evaluates F(t, x). A restart keeps the step size the integrator would have used.
  /// Returns kSuccess, or kNonFiniteDerivative / kMaxEvaluations.
  virtual IntegrationStatus Start(OdeSystem& f, double t, const Eigen::Ref<const Eigen::VectorXd>& x) = 0;

  /// One accepted step from t() towards t_stop > t(), landing exactly on t_stop when it is within
  /// reach. Returns kSuccess when a step was accepted; otherwise the failure (t() and x() stay at
  /// the last good point, message() says what happened).
  virtual IntegrationStatus Step(OdeSystem& f, double t_stop) = 0;

  /// Output points strictly inside the last accepted step: ode45's Refine - 1, none for fixed steps.
  virtual int InteriorPoints() const { return 0; }
  /// The k-th interior point (0-based): returns its time and writes its state into x.
  virtual double InteriorPoint(int k, Eigen::Ref<Eigen::VectorXd> x) const;

  /// The state at t in [t_previous(), t()] from the last step's continuous extension.
  virtual void Interpolate(double t, Eigen::Ref<Eigen::VectorXd> x) const = 0;

  /// Ends the last step at t_cut in (t_previous(), t()] instead (an event was located there):
  /// t() = t_cut and x() = Interpolate(t_cut). Start() must follow before the next Step().
  void CutAt(double t_cut);

  double t() const { return t_; }
  const Eigen::VectorXd& x() const { return x_; }
  double t_previous() const { return t_prev_; }
  const Eigen::VectorXd& x_previous() const { return x_prev_; }
  /// Components under step-size control (the rest are quadratures).
  Eigen::Index error_components() const { return n_error_; }
  long evaluations() const { return evaluations_; }
  long accepted_steps() const { return accepted_; }
  long rejected_steps() const { return rejected_; }
  /// One line on what ended the last failed Start() or Step(); empty otherwise.
  const std::string& message() const { return message_; }

 protected:
  Stepper(Eigen::Index n, Eigen::Index n_error, long max_evaluations);

  Eigen::Index n_ = 0, n_error_ = 0;
  long max_evaluations_ = 0;  // 0: no limit
  double t_ = 0.0, t_prev_ = 0.0;
  Eigen::VectorXd x_, x_prev_;
  long evaluations_ = 0, accepted_ = 0, rejected_ = 0;
  bool started_ = false;
  std::string message_;
};

/// Direction of the zero crossings an event function reports.
enum class EventDirection { kRising, kFalling, kEither };

/// An event: g(t, x) crossing zero, located on the continuous extension (as MATLAB's Events).
struct EventFunction {
  std::function<double(double t, const Eigen::VectorXd& x)> g;
  EventDirection direction = EventDirection::kRising;
  bool terminal = true;  ///< stop the integration at the event (status kStopped)
};

/// What an observer tells the integrator after an accepted step.
enum class ObserverAction { kContinue, kStop };

/// Hooks of Ode45() and IntegrateFixedStep(), as MATLAB's OutputFcn and Events.
struct OdeHooks {
  /// Called after every accepted step (with the stepper: its step, continuous extension and
  /// counts); kStop ends the integration there with status kStopped.
  std::function<ObserverAction(const Stepper& step)> observer;
  /// Checked at every output point of each accepted step; each crossing is located to
  /// event_tolerance and reported in IntegrationResult::events; a terminal one ends the
  /// integration at its time (the last output point) with status kStopped.
  std::vector<EventFunction> events;
  /// Events are located to |dt| <= event_tolerance * max(|t_event|, h) (h: the step).
  double event_tolerance = 1e-12;
};

namespace detail {

/// The root of g on [a, b] with ga = g(a) and gb = g(b) of opposite signs (or gb == 0), by the
/// Illinois variant of regula falsi, to |b - a| <= tol: returns the end of the final bracket on
/// gb's side (where g has crossed). g is called with times in (a, b).
double LocateCrossing(const std::function<double(double)>& g, double a, double ga, double b, double gb, double tol);

/// Integrates with a stepper from (t0, x0) to t_final with the hooks, collecting every output
/// point (the common loop of Ode45() and IntegrateFixedStep()).
IntegrationResult IntegrateWith(Stepper& stepper, const OdeRhs& rhs, double t0, double t_final,
                                const Eigen::VectorXd& x0, const OdeHooks& hooks, const char* who);

}  // namespace detail

}  // namespace sdre
