#pragma once
/// @file
/// MATLAB-compatible ode45: the Dormand-Prince 5(4) pair with MATLAB's step-size control,
/// initial step, and Refine output (Dormand & Prince 1980; Shampine & Reichelt, "The MATLAB
/// ODE Suite", SIAM J. Sci. Comput. 18(1), 1997).

#include <sdre/ode/stepper.hpp>
#include <sdre/ode/trajectory.hpp>

#include <string>

namespace sdre {

namespace detail {
struct Ode45Access;
}

/// Options of Ode45(). Defaults are MATLAB's.
struct Ode45Options {
  double rel_tol = 1e-3;             ///< RelTol, > 0
  Eigen::VectorXd abs_tol = Eigen::VectorXd::Constant(1, 1e-6);  ///< AbsTol: size 1 (scalar) or n, each > 0
  int refine = 4;                    ///< output points per step (>= 1); refine-1 interpolated + the step end
  double max_step = 0.0;             ///< MaxStep; 0 means 0.1 * |t_final - t0|
  double initial_step = 0.0;         ///< InitialStep; 0 means MATLAB's automatic choice
  long max_steps = 10'000'000;       ///< safety limit on attempted steps
  /// Stop with kMaxEvaluations rather than start a step that would take the right-hand-side
  /// evaluations beyond this (0: no limit).
  long max_evaluations = 0;

  /// True when the options are usable for a problem with n states; otherwise false and a
  /// message naming the offending option in *why (when why is not null).
  bool IsValid(int n, std::string* why) const;
};

/// The ode45 algorithm as a Stepper. t0 and t_final fix MaxStep's default (0.1 |t_final - t0|)
/// and the span of the initial-step choice; steps may still be cut short by any t_stop.
/// The first error_components of the state are under step-size control (abs_tol of size 1 or
/// error_components); the rest are quadratures.
class Ode45Stepper final : public Stepper {
 public:
  /// @throws std::invalid_argument on invalid options or sizes, or t_final <= t0.
  Ode45Stepper(const Ode45Options& options, Eigen::Index n, Eigen::Index error_components, double t0,
               double t_final);

  IntegrationStatus Start(OdeSystem& f, double t, const Eigen::Ref<const Eigen::VectorXd>& x) override;
  IntegrationStatus Step(OdeSystem& f, double t_stop) override;
  int InteriorPoints() const override { return refine_ - 1; }
  double InteriorPoint(int k, Eigen::Ref<Eigen::VectorXd> x) const override;
  void Interpolate(double t, Eigen::Ref<Eigen::VectorXd> x) const override;

 private:
  friend struct detail::Ode45Access;
  bool Stage(OdeSystem& f, double t, const Eigen::VectorXd& y, int col);
  template <typename Rhs>
  IntegrationStatus StepDispatch(Rhs& f, double t_stop);
  template <int N, typename Rhs>
  IntegrationStatus StepN(Rhs& f, double t_stop);  // N: the state size, 0 for any

  double rtol_ = 0.0, hmax_ = 0.0, span_ = 0.0, initial_step_ = 0.0;
  int refine_ = 4;
  long max_steps_ = 0;
  Eigen::VectorXd threshold_;  // per error component
  double absh_ = 0.0;          // the step size to try next
  bool have_absh_ = false;
  double h_ = 0.0;             // the last accepted step
  Eigen::MatrixXd f_;          // stages f1..f7 as columns
  Eigen::MatrixXd q_;          // F * (h * BI): the continuous extension of the last step
  Eigen::VectorXd y_stage_, y_new_;
};

/// Integrates x' = rhs(t, x) from (t0, x0) to t_final with MATLAB's ode45 algorithm: output
/// (t0, x0), then Refine points per accepted step. Never throws on numerical trouble: the status
/// says how it ended and the trajectory holds every point computed until then. The hooks add an
/// observer of accepted steps and event functions (MATLAB's OutputFcn and Events).
/// @throws std::invalid_argument if x0 is empty or not finite, t_final <= t0, the options are
///         invalid, or rhs returns a vector whose size differs from x0's.
IntegrationResult Ode45(const OdeRhs& rhs, double t0, double t_final, const Eigen::VectorXd& x0,
                        const Ode45Options& options = {}, const OdeHooks& hooks = {});

}  // namespace sdre
