#pragma once
/// @file
/// Closed-loop simulation x' = f(x, t) + g(x, t) u with a controller's u = -K x, in one of three
/// ways of closing the loop, and its cost.
///
/// - continuous: the paper's way. The gain is computed at every right-hand-side evaluation of the
///   integrator, from the state of that evaluation.
/// - sampled: a digital controller. The gain is computed at t_j = t0 + j h_c from the measured
///   x(t_j); between sample instants the integrator never calls the controller. Hold `input`
///   applies u_j = -K_j x(t_j) on [t_j, t_j + h_c) (zero-order hold); hold `gain` applies
///   u = -K_j x(t) (the gain updated at the sample rate).
/// - triggered: the gain is held, u = -K_j x(t), until a trigger fires (Triggers); the event is
///   located on the integrator's continuous extension and the gain recomputed there.
///
/// Every output point carries the u and K that were applied there. At a gain update (sampled,
/// triggered) the output has two rows with the same t: the values held before the update and the
/// new ones, so plots show the held gains as steps and trapz treats the jump exactly.
///
/// Actuator limits (Model::u_min, u_max): in every mode the plant is driven by the controller's
/// u clamped entry-wise to [u_min, u_max]. Run::u and the running cost are those of the applied
/// (clamped) input; Run::K stays the controller's gain, so u = -K x holds only where no input is
/// at a limit.
///
/// Output times (SimOptions::output_times): one row per requested time instead, taken from the
/// integrator's continuous extension of the same steps (the integration, x_end, cost and the
/// saturation times are those of the run without them). At a requested time that is a gain update
/// the row carries the u and K applied from there on (the new ones); at t_final, the ones that
/// acted up to it. A run that stops early has the rows of the requested times it reached and a
/// last row at t_end (its last good point), unless t_end was requested.
///
/// Two costs are reported. cost_trapz is the paper's figure: trapz of x'Qx + u'Ru over the output
/// rows (with output_times: over those rows only). cost is the running cost integrated with the
/// integrator's own stages along the same trajectory (a quadrature component of the state outside
/// the step-size control, so the steps are those of the state alone): the cost of exactly the
/// trajectory reported, with the u applied at every stage. With ode45 each step's Dormand-Prince
/// increment is checked against its embedded 4th-order one and replaced by the trapezoid over the
/// step's output points when it is negative, or off by more than rel_tol of the cost and by more
/// than the trapezoid's own estimate (src/sim/loop_observers.cpp, CostQuadrature), so cost is >= 0
/// (for x'Qx + u'Ru >= 0) and comes with an error estimate (Run::cost_error_estimate); cost_status
/// says in_doubt when that estimate, the tolerance check or the trapz comparison puts it more than
/// 1 % off.

#include <sdre/control/registry.hpp>
#include <sdre/ode/fixed_step.hpp>
#include <sdre/ode/ode45.hpp>
#include <sdre/util/enum_names.hpp>

#include <optional>
#include <string>
#include <vector>

namespace sdre {

/// Which integrator a simulation uses.
enum class IntegratorKind { kOde45, kRk4, kEuler };

template <>
struct EnumNames<IntegratorKind> {
  static constexpr std::pair<IntegratorKind, std::string_view> kNames[] = {
      {IntegratorKind::kOde45, "ode45"}, {IntegratorKind::kRk4, "rk4"}, {IntegratorKind::kEuler, "euler"}};
};

/// How the loop is closed (see the file comment).
enum class ControlMode { kContinuous, kSampled, kTriggered };

template <>
struct EnumNames<ControlMode> {
  static constexpr std::pair<ControlMode, std::string_view> kNames[] = {
      {ControlMode::kContinuous, "continuous"}, {ControlMode::kSampled, "sampled"}, {ControlMode::kTriggered, "triggered"}};
};

/// What a sampled controller holds between sample instants.
enum class Hold {
  kInput,  ///< u_j = -K_j x(t_j) (zero-order hold of the input: a digital controller)
  kGain,   ///< K_j, with u = -K_j x(t) (the gain updated at the sample rate)
};

template <>
struct EnumNames<Hold> {
  static constexpr std::pair<Hold, std::string_view> kNames[] = {{Hold::kInput, "input"}, {Hold::kGain, "gain"}};
};

/// The gain-update triggers. Between updates the gain is held, u = -K_j x(t), with K_j, P_j computed
/// at the last update (t_j, x_j). A trigger is a function g(t, x) with g < 0 right after an
/// update; the gain is updated when g crosses zero upwards.
enum class TriggerKind {
  kSdc,       ///< g = ||A(x) - A(x_j)||_F - delta_A: the frozen model has changed
  kState,     ///< g = ||x - x_j|| - delta ||x||: the state has moved (relative to its size)
  kLyapunov,  ///< g = 2 x'P_j x' + sigma x'Q(x)x: V_j = x'P_j x no longer decreases at rate sigma x'Qx
  kPeriodic,  ///< g = t - t_j - h: at most h between updates
};

template <>
struct EnumNames<TriggerKind> {
  static constexpr std::pair<TriggerKind, std::string_view> kNames[] = {{TriggerKind::kSdc, "sdc"},
                                                                        {TriggerKind::kState, "state"},
                                                                        {TriggerKind::kLyapunov, "lyapunov"},
                                                                        {TriggerKind::kPeriodic, "periodic"}};
};

/// The triggers of the triggered mode, each off unless set; with several, an update fires when
/// the first of them fires. What each guarantees is in docs/control-modes.md.
struct Triggers {
  std::optional<double> sdc;       ///< delta_A > 0
  std::optional<double> state;     ///< delta > 0
  std::optional<double> lyapunov;  ///< sigma in (0, 1); needs a controller with P (sdre, irl_sdre)
  std::optional<double> periodic;  ///< h > 0
  bool any() const { return sdc || state || lyapunov || periodic; }
  /// The parameter of a trigger, if set.
  std::optional<double> Get(TriggerKind kind) const;
  /// Sets the parameter of a trigger.
  void Set(TriggerKind kind, double value);
};

/// How the loop is closed. Validated by IsValid(); the messages name the option.
struct ControlOptions {
  ControlMode mode = ControlMode::kContinuous;
  double period = 0.0;          ///< sampled: the control period h_c > 0
  Hold hold = Hold::kInput;     ///< sampled
  Triggers triggers;            ///< triggered: at least one
  /// triggered: no update earlier than this after the previous one (>= 0; 0: none). A trigger that
  /// fires sooner is deferred to the end of the gap (counted in RunStats::deferred_updates and
  /// warned about).
  double min_update_gap = 0.0;
  bool IsValid(std::string* why) const;
};

/// Options of Simulate().
struct SimOptions {
  /// Limits that keep a run's time and memory bounded (IsValid refuses larger values by name).
  static constexpr double kMaxFixedSteps = 1e6;       ///< (t_final - t0) / step of rk4 / euler
  static constexpr long kMaxRhsEvaluations = 100000000;  ///< an explicit max_rhs_evaluations
  static constexpr double kMaxTime = 1e7;                ///< max_time, seconds (about 4 months)
  Eigen::VectorXd x0;                 ///< initial state, n entries
  double t0 = 0.0;
  double t_final = 10.0;
  IntegratorKind integrator = IntegratorKind::kOde45;
  Ode45Options ode45;                 ///< used with kOde45 (its max_evaluations is set from max_rhs_evaluations)
  double fixed_step = 1e-3;           ///< used with kRk4 / kEuler
  ControlOptions control;             ///< how the loop is closed
  bool true_cost = true;              ///< report cost (the stage-wise quadrature); false: NaN, "skipped"
  /// Also simulate once more with the integrator 100 times more accurate (ode45: rel_tol and
  /// abs_tol / 100; rk4, euler: step / 4) and warn when the cost moves by more than 1 % or the
  /// run ends otherwise: the cost of an inaccurate trajectory (a chaotic or stiff system at loose
  /// tolerances) is then not silently reported as the answer. The check's run is not part of the
  /// result (its data, work and time are left out); its cost is Run::cost_check.
  bool tolerance_check = true;
  /// When a run that reached t_final = T counts as regulated. With tol = RegulationTolerance() =
  /// regulation_tolerance * min(max(1, ||x0||), regulation_scale_max) and E_1 .. E_6 the maxima of ||x(t)|| over six equal windows of the last half
  /// of the run ([T - 6w, T - 5w], ..., [T - w, T], w = (T - t0) / 12; sampled at the integrator's
  /// output points and 12 points of the continuous extension per window), a run is regulated when
  ///  (a) ||x(T)|| <= tol, or
  ///  (b) by its trend: E_6 <= regulation_trend_multiple * tol (the last twelfth of the run stays
  ///      near the tolerance, whatever the phase at T), E_1 >= E_2 >= ... >= E_6 (the envelope of
  ///      ||x|| never rises), E_4 <= regulation_trend_decay * E_1 and E_6 <= regulation_trend_decay
  ///      * E_4 (it falls clearly in the second-to-last quarter and again within the last one).
  /// Otherwise it is not_regulated, and the message says which condition failed. What (b) rules
  /// out: a limit cycle or any motion whose ||x|| is periodic with period up to 5/12 of the run
  /// (some later window then holds E_1 again, so E_4 = E_1), a growing oscillation or a drift away
  /// (a window rises), a steady offset or a slow drift (the maxima fall by less than the factor), an
  /// offset or a cycle larger than regulation_trend_multiple * tol (E_6 is above it). What it cannot
  /// tell from the data: a periodic ||x|| slower than 5/12 of the run that happens to fall through
  /// the last half and end within the multiple, or a state still approaching an offset below
  /// regulation_trend_multiple * tol. A run classified by (b) has a message and a warning
  /// "converging: ...".
  ///
  /// tol is absolute for a small start and relative to it for a large one: regulation_tolerance
  /// itself when ||x0|| <= 1 (in the state's own units, so with states in m a start at 0.004 m
  /// still needs ||x(T)|| <= 0.01 m; write the states in mm to make it relative), the fraction
  /// regulation_tolerance of ||x0|| up to ||x0|| = regulation_scale_max, and
  /// regulation_tolerance * regulation_scale_max (1e4 by default) beyond: "regulated" always means
  /// small in absolute terms too, so a start at 1e150 that ends at 6e134 is not regulated.
  double regulation_tolerance = 1e-2;
  /// The ||x0|| beyond which tol stops growing with the start (finite, >= 1; 1: tol is absolute).
  double regulation_scale_max = 1e6;
  /// The multiple of the tolerance within which the trend counts (>= 1; 1: the trend never counts).
  double regulation_trend_multiple = 2.0;
  /// The decay factor the trend needs, in (0, 1).
  double regulation_trend_decay = 0.75;
  /// A run that stops before t_final with ||x(t_end)|| > divergence_ratio * max(1, ||x0||) counts
  /// as "diverged" (a finite escape or a blow-up), whatever stopped it: an integrator failure
  /// (otherwise "tolerance_not_met" or "integration_failed") or a controller without a gain at a
  /// state that large (otherwise "controller_failed"; the cause is then the controller's).
  double divergence_ratio = 1e3;
  /// Stop (status kIntegrationFailed, cause integrator.max_evaluations) rather than exceed this
  /// many right-hand-side evaluations. A controller whose gain is random at every call (IRL-SDRE)
  /// makes an adaptive integrator at tight tolerances shrink its steps to the noise level, and a
  /// chattering trigger makes updates without end; this bounds that work. 0 (the default) means
  /// automatic: 50,000, plus 7 per sample instant in the sampled mode, plus the planned
  /// evaluations of a fixed-step integrator.
  long max_rhs_evaluations = 0;
  /// A wall-clock budget in seconds for the whole Simulate() call, its tolerance check included
  /// (0, the default: none). When it runs out the run stops at the next step with status
  /// kIntegrationFailed, cause integrator.max_time, and the trajectory up to there. Unlike every
  /// other limit this one depends on the machine, so a run that reaches it is not reproducible;
  /// it is for interactive use and for bounding a batch's time.
  double max_time = 0.0;
  /// Output at these times only (MATLAB's tspan vector): finite, strictly increasing, within
  /// [t0, t_final]. The integration is the same as without (the points are taken from the
  /// integrator's continuous extension; see the file comment for the rows at gain updates and of a
  /// run that stops early); empty (the default): the integrator's own points.
  std::vector<double> output_times;

  /// True when usable for n states; otherwise false and a message in *why (if not null).
  bool IsValid(int n, std::string* why) const;
  /// tol of the rule for regulated: regulation_tolerance * min(max(1, ||x0||), regulation_scale_max).
  double RegulationTolerance() const;
  /// The evaluation budget max_rhs_evaluations stands for (resolving 0 = automatic).
  long EvaluationBudget() const;
};

/// How a simulation ended.
enum class RunStatus {
  kNotRun,            ///< not simulated (a result nobody filled in)
  kRegulated,         ///< reached t_final with the state near the origin, or converging to it (SimOptions::regulation_tolerance)
  kNotRegulated,      ///< reached t_final, neither near the origin nor clearly converging to it
  kDiverged,          ///< the state escaped (blow-up) before t_final, also when a controller then failed (SimOptions::divergence_ratio)
  kToleranceNotMet,   ///< the integrator could not meet its tolerances (no blow-up)
  kControllerFailed,  ///< the controller had no gain at some point (the cause says why)
  kIntegrationFailed, ///< the integrator stopped for another reason (evaluation budget, ...)
};

template <>
struct EnumNames<RunStatus> {
  static constexpr std::pair<RunStatus, std::string_view> kNames[] = {
      {RunStatus::kNotRun, "not_run"},
      {RunStatus::kRegulated, "regulated"},
      {RunStatus::kNotRegulated, "not_regulated"},
      {RunStatus::kDiverged, "diverged"},
      {RunStatus::kToleranceNotMet, "tolerance_not_met"},
      {RunStatus::kControllerFailed, "controller_failed"},
      {RunStatus::kIntegrationFailed, "integration_failed"},
  };
};

/// snake_case name of a status.
inline const char* ToString(RunStatus status) { return NameOf(status).data(); }

/// What Run::cost is.
enum class CostStatus {
  kNotRun,       ///< not computed
  kOk,           ///< the cost of the trajectory up to t_final, with no sign that it is off by more than 1 %
  /// The cost of the trajectory up to t_final, but the figure may be off by more than 1 %: its error
  /// estimate exceeds 1 % of it (Run::cost_error_estimate), or the tolerance check moved it by more
  /// than 1 %, or (with no tolerance check to decide) cost and cost_trapz are more than 1 % apart.
  /// A warning says which.
  kInDoubt,
  kSkipped,      ///< SimOptions::true_cost was false
  kDiverged,     ///< +inf: the state escaped
  kUnavailable,  ///< the run stopped before t_final for another reason: NaN
};

template <>
struct EnumNames<CostStatus> {
  static constexpr std::pair<CostStatus, std::string_view> kNames[] = {{CostStatus::kNotRun, "not_run"},
                                                                       {CostStatus::kOk, "ok"},
                                                                       {CostStatus::kInDoubt, "in_doubt"},
                                                                       {CostStatus::kSkipped, "skipped"},
                                                                       {CostStatus::kDiverged, "diverged"},
                                                                       {CostStatus::kUnavailable, "unavailable"}};
};

/// Work counts of a run and, for the sampled and triggered modes, its gain updates.
struct RunStats {
  long rhs_evaluations = 0;
  long output_points = 0;
  long accepted_steps = 0;
  long rejected_steps = 0;
  /// Gains computed to drive the loop: one per right-hand-side evaluation (continuous), per sample
  /// instant (sampled), per update (triggered, the one at t0 included).
  long gain_updates = 0;
  double last_update_t = 0.0;  ///< time of the last gain update (NaN when there was none)
  /// Smallest time between two consecutive gain updates (NaN for the continuous mode and for
  /// fewer than two updates).
  double min_update_gap = 0.0;
  /// Triggered mode: updates fired by each trigger (TriggerKind order), the one at t0 not counted.
  long trigger_fired[4] = {0, 0, 0, 0};
  long deferred_updates = 0;  ///< triggered: updates that had to wait for min_update_gap
  /// Actuator limits (Model::u_min, u_max): the time during which input i was at one of its limits
  /// (m entries; empty for a model without limits), and the time during which any input was.
  /// Measured on the integrator's own output points (ode45's Refine points and step ends, a fixed
  /// step's ends; the same with or without output_times): between two of them the controller's
  /// unclamped u is taken as linear (as held, for the input hold) and the instants where it crosses
  /// a limit are located on that line, so the error is second order in the spacing of the points.
  std::vector<double> input_saturation_time;
  double saturation_time = 0.0;
  /// The cost's quadrature (ode45): the steps whose Dormand-Prince cost increment was replaced by
  /// the trapezoid over their output points (negative, or off its embedded 4th-order estimate by
  /// more than rel_tol of the cost), and how many of those had a negative increment.
  long cost_replaced_steps = 0;
  long cost_negative_steps = 0;
  /// The Lyapunov trigger's count (trigger_fired[kLyapunov]): how often it was the one that fired.
  long guard_fired() const { return trigger_fired[static_cast<int>(TriggerKind::kLyapunov)]; }
};

/// Result of one simulation.
struct Run {
  std::string controller;            ///< "sdre", "irl_sdre", "uncontrolled", ...
  ControlOptions control;            ///< how the loop was closed
  RunStatus status = RunStatus::kNotRun;
  /// not_regulated, but decaying clearly by the rule for regulated (RegulationVerdict::converging):
  /// a sweep's outcome "converging".
  bool converging = false;
  Cause cause;                       ///< what stopped it, when it did not end regulated or not_regulated
  std::string message;               ///< one line: what happened, when, where
  std::vector<double> t;             ///< output times, non-decreasing (equal at gain updates)
  VectorSeries x;                    ///< states at t
  VectorSeries u;                    ///< inputs applied to the plant at t (clamped to the actuator limits)
  MatrixSeries K;                    ///< the controller's gains at t (before any clamping of its u)
  /// The running cost x'Q(x)x + u'R(x)u at each row, with the row's applied u: what cost_trapz
  /// integrates and the figures accumulate (AccumulatedCost), evaluated once, in the loop.
  std::vector<double> running;
  /// Sampled and triggered modes: the instants of the gain updates, t0's included, in order
  /// (RunStats::gain_updates of them); empty in the continuous mode, where the gain is computed at
  /// every evaluation. Kept apart from t because output_times may leave the update rows out; the
  /// figures mark them.
  std::vector<double> update_times;
  double cost_trapz = 0.0;           ///< paper style: trapz of x'Qx + u'Ru over the rows t (+inf when diverged)
  double cost = 0.0;                 ///< the stage-wise cost of the trajectory (+inf diverged, NaN unavailable)
  CostStatus cost_status = CostStatus::kNotRun;
  /// An estimated bound on cost's quadrature error along this trajectory (ode45: the sum over the
  /// steps of each increment's discrepancy with a lower-order rule; NaN for a fixed step and when
  /// cost is not finite). It does not include the trajectory's own error: the tolerance check does.
  double cost_error_estimate = 0.0;
  /// The cost of the tolerance check's run (SimOptions::tolerance_check); NaN when not run.
  double cost_check = 0.0;
  double t_end = 0.0;                ///< last time reached
  Eigen::VectorXd x_end;             ///< state at t_end
  double time_s = 0.0;               ///< wall time of the simulation (set-up, integration, post-processing)
  RunStats stats;
  std::vector<Diagnostic> diagnostics;  ///< the controller's own numbers (care_solves, irl_iterations, ...)
  std::vector<std::pair<std::string, std::string>> labels;  ///< the controller's named words (learner)
  std::vector<std::string> warnings;    ///< one line each
  /// The diagnostic named `name`, or null.
  const Diagnostic* Find(const std::string& name) const;
};

/// Simulates the model under a fresh controller built from spec. Never throws on numerical
/// trouble: the run's status and cause say what happened. Safe to call from several threads at
/// once, on the same model too.
/// @throws std::invalid_argument on invalid options, model or spec, or a trigger that needs P with
/// a controller that has none.
Run Simulate(const Model& model, const ControllerSpec& spec, const SimOptions& options);

/// Runs Simulate() `repeats` times (same seed, so the same numbers) and returns the first run
/// with time_s replaced by the median over the repeats. @throws std::invalid_argument if repeats < 1.
Run SimulateTimed(const Model& model, const ControllerSpec& spec, const SimOptions& options, int repeats);

}  // namespace sdre
