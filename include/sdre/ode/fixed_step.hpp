#pragma once
/// @file
/// Fixed-step integrators: forward Euler and the classical fourth-order Runge-Kutta method.

#include <sdre/ode/stepper.hpp>
#include <sdre/ode/trajectory.hpp>

namespace sdre {

/// Fixed-step method.
enum class FixedStepMethod { kEuler, kRk4 };

/// Options of IntegrateFixedStep().
struct FixedStepOptions {
  FixedStepMethod method = FixedStepMethod::kRk4;
  double step = 1e-3;  ///< > 0; the last step before a stop time is shortened to land on it
  /// Stop with kMaxEvaluations rather than start a step that would take the right-hand-side
  /// evaluations beyond this (0: no limit).
  long max_evaluations = 0;
};

/// A fixed-step method as a Stepper. Steps are counted from the last Start(): step k ends at
/// t_start + k step, and the step that comes within 1e-12 step of t_stop ends on t_stop exactly.
/// The continuous extension is RK4's own cubic one (its stages with weights b_i(s): order 3,
/// no extra evaluation) or Euler's straight line.
class FixedStepper final : public Stepper {
 public:
  /// @throws std::invalid_argument on a step that is not finite and > 0, or a bad size.
  FixedStepper(const FixedStepOptions& options, Eigen::Index n, Eigen::Index error_components);

  IntegrationStatus Start(OdeSystem& f, double t, const Eigen::Ref<const Eigen::VectorXd>& x) override;
  IntegrationStatus Step(OdeSystem& f, double t_stop) override;
  void Interpolate(double t, Eigen::Ref<Eigen::VectorXd> x) const override;

 private:
  bool Evaluate(OdeSystem& f, double t, const Eigen::VectorXd& x, Eigen::VectorXd& dx);

  FixedStepMethod method_;
  double step_;
  double t_start_ = 0.0;  // the grid origin: the last Start()
  long steps_since_start_ = 0;
  double h_ = 0.0;        // the last step
  Eigen::VectorXd k1_, k2_, k3_, k4_, x_stage_, x_new_;
};

/// Integrates x' = rhs(t, x) from (t0, x0) to t_final with constant steps, output at every step.
/// Stops with kNonFiniteDerivative / kNonFiniteState when the rhs or the state is not finite.
/// The hooks add an observer of steps and event functions, as for Ode45().
/// @throws std::invalid_argument if x0 is empty or not finite, t_final <= t0, step <= 0 or not
///         finite, or rhs returns a vector whose size differs from x0's.
IntegrationResult IntegrateFixedStep(const OdeRhs& rhs, double t0, double t_final,
                                     const Eigen::VectorXd& x0, const FixedStepOptions& options = {},
                                     const OdeHooks& hooks = {});

}  // namespace sdre
