#pragma once
// What the closed-loop driver (closed_loop.cpp) hands out: every accepted step, every point of
// the trajectory with the law applied there, every gain update, and the end of the run. Whatever
// a run reports besides the integration itself (the rows, the cost, the saturation times, the
// regulation trend, the wall-clock deadline) is an observer of these; adding one does not touch
// the driver (docs/architecture.md, "The loop").

#include <sdre/ode/stepper.hpp>

#include <Eigen/Core>

namespace sdre {
class Ode45Stepper;
}

namespace sdre::detail {

struct LoopOutput;

/// A point of the trajectory. With the law (has_law()): the controller's u (v, before the
/// actuator limits), the applied u, the gain and the running cost x'Qx + u'Ru with the applied u.
/// Interior points of a continuous step come without it when no observer asks for it
/// (LoopObserver::WantsLaw).
struct LoopPoint {
  double t = 0.0;
  const double* x = nullptr;  ///< n entries
  const double* v = nullptr;  ///< m entries, or null: no law here
  const double* u = nullptr;  ///< m entries, or null
  const Eigen::MatrixXd* K = nullptr;
  double running = 0.0;
  /// The run has reached this point with this law: a run that stops early ends its rows here.
  bool reached = false;
  bool has_law() const { return u != nullptr; }
};

/// What the driver lets an observer see and ask during a run. What does not change during a run
/// (the stepper, the sizes, whether steps are cut) is plain data the driver sets once, not a
/// virtual call: the observers ask for it at every step.
class LoopView {
 public:
  virtual ~LoopView() = default;
  /// The integrator: the last step (t_previous(), t()], its continuous extension.
  const Stepper& stepper() const { return *view_stepper_; }
  /// The ode45 stepper when the run integrates with it, else null (its stages: the cost's check).
  const Ode45Stepper* ode45() const { return view_ode45_; }
  int num_states() const { return view_n_; }
  /// Whether a step can end before the stepper's own end (Stepper::CutAt at an event: the
  /// triggered mode); otherwise x() after Accepted is the step's end until the next step.
  bool cuts_steps() const { return view_cuts_steps_; }
  /// The state at t in the last step (at its start, exactly), n + 1 entries (the cost last).
  virtual const Eigen::VectorXd& StateAt(double t) = 0;
  /// The law the mode applies at (t, x) inside the last step, not committed: false when the
  /// controller has no gain there (the run then ends, the driver says why).
  virtual bool LawAt(double t, const double* x, LoopPoint& point) = 0;

 protected:
  const Stepper* view_stepper_ = nullptr;
  const Ode45Stepper* view_ode45_ = nullptr;
  int view_n_ = 0;
  bool view_cuts_steps_ = false;
};

/// An observer of the closed loop. Every call has a default that does nothing, so an observer
/// implements what it needs. Calls come in time order: for each step BeforeStep, Accepted, its
/// points (and, at the end of a continuous step or at a gain update, Committed), Requested and
/// StepDone; Finish once at the end.
class LoopObserver {
 public:
  /// The calls below, as bits of Hooks().
  enum Hook : unsigned {
    kBeforeStep = 1u << 0,
    kAccepted = 1u << 1,
    kPoint = 1u << 2,
    kCommitted = 1u << 3,
    kSettled = 1u << 4,
    kStepDone = 1u << 5,
    kAllHooks = (1u << 6) - 1,
  };
  virtual ~LoopObserver() = default;
  /// The calls it implements (Finish always comes): the driver makes only those, which keeps the
  /// paper rows' hundreds of points from paying for calls that do nothing. All by default.
  virtual unsigned Hooks() const { return kAllHooks; }
  /// Whether it needs the law at the interior points of a continuous step (an evaluation each).
  virtual bool WantsLaw() const { return false; }
  /// Before each step; false stops the run, with out.status and out.message set by the observer.
  virtual bool BeforeStep(const LoopView& /*view*/, LoopOutput& /*out*/) { return true; }
  /// The step (t_previous(), t()] was accepted, before any of its points.
  virtual void Accepted(const LoopView& /*view*/) {}
  /// A point of the trajectory: t0, each step's interior points and end, each gain update.
  virtual void Point(const LoopPoint& /*point*/) {}
  /// The law at t was committed (t0 and each step's end in the continuous mode, each gain update).
  virtual void Committed(double /*t*/) {}
  /// The part of the last step before t_hi is final: what lies in it may be read (LawAt, StateAt).
  /// False stops the run (LawAt failed).
  virtual bool Settled(LoopView& /*view*/, double /*t_hi*/) { return true; }
  /// All of the last step's points are in.
  virtual void StepDone(LoopView& /*view*/) {}
  /// The run ended (status set): the observer's results into out.
  virtual void Finish(const LoopView& /*view*/, LoopOutput& /*out*/) {}
};

}  // namespace sdre::detail
