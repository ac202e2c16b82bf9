// Simulate() in three parts: integrate (closed_loop.cpp), post-process (the trapz cost), classify
// (status, cause, message, warnings).
#include <sdre/sim/simulate.hpp>

#include <sdre/sim/cost.hpp>
#include <sdre/sim/regulation.hpp>
#include <sdre/sim/sim_options.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "detail/checks.hpp"
#include "sim/closed_loop.hpp"

namespace sdre {

std::optional<double> Triggers::Get(TriggerKind kind) const {
  switch (kind) {
    case TriggerKind::kSdc: return sdc;
    case TriggerKind::kState: return state;
    case TriggerKind::kLyapunov: return lyapunov;
    case TriggerKind::kPeriodic: return periodic;
  }
  return std::nullopt;
}

void Triggers::Set(TriggerKind kind, double value) {
  switch (kind) {
    case TriggerKind::kSdc: sdc = value; break;
    case TriggerKind::kState: state = value; break;
    case TriggerKind::kLyapunov: lyapunov = value; break;
    case TriggerKind::kPeriodic: periodic = value; break;
  }
}

// The checks are data (sim_options.cpp, CheckControl / CheckSimOptions): the front ends format
// the error at its key; here it is the sentence.
bool ControlOptions::IsValid(std::string* why) const {
  const std::optional<OptionError> e = CheckControl(*this);
  if (e && why != nullptr) *why = e->Message();
  return !e;
}

bool SimOptions::IsValid(int n, std::string* why) const {
  const std::optional<OptionError> e = CheckSimOptions(*this, n);
  if (e && why != nullptr) *why = e->Message();
  return !e;
}

double SimOptions::RegulationTolerance() const {
  return regulation_tolerance * std::min(std::max(1.0, x0.norm()), regulation_scale_max);
}

long SimOptions::EvaluationBudget() const {
  if (max_rhs_evaluations > 0) return max_rhs_evaluations;
  const double span = t_final - t0;
  double budget = 50000.0;
  if (control.mode == ControlMode::kSampled) budget += 7.0 * std::ceil(span / control.period);
  if (integrator != IntegratorKind::kOde45)
    budget += (integrator == IntegratorKind::kRk4 ? 4.0 : 1.0) * std::ceil(span / fixed_step);
  return budget < 9e18 ? static_cast<long>(budget) : std::numeric_limits<long>::max();
}

const Diagnostic* Run::Find(const std::string& name) const {
  for (const Diagnostic& d : diagnostics)
    if (d.name == name) return &d;
  return nullptr;
}

namespace {

using Clock = std::chrono::steady_clock;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

std::string Where(double t, const Eigen::VectorXd& x) {
  return "t = " + detail::FormatG(t, 8) + ", x = " + detail::ShowVector(x);
}

std::string G(double v) { return detail::FormatG(v, 3); }

// The state beyond which a run that stops early has diverged (SimOptions::divergence_ratio).
double DivergenceBound(const SimOptions& o) { return o.divergence_ratio * std::max(1.0, o.x0.norm()); }

// Regulated or not for a run that reached t_final: the one rule (regulation.hpp).
void ClassifyEnd(Run& run, const detail::LoopOutput& lo, const SimOptions& o) {
  RegulationVerdict verdict = JudgeRegulation(lo.trend_max, run.t_end, run.x_end, o);
  run.status = verdict.regulated ? RunStatus::kRegulated : RunStatus::kNotRegulated;
  run.converging = verdict.converging;
  run.message = std::move(verdict.message);
  if (!verdict.warning.empty()) run.warnings.push_back(std::move(verdict.warning));
}

// A run that stopped early whose state had grown past the divergence bound: diverged, whatever
// part gave up first. A controller asked for a gain at such a state often fails (the SDC pair is
// nearly uncontrollable there: a ball and beam at omega = -2768 rad/s), but the blow-up came
// first; the cause stays the part that stopped the run, the message says both.
void ClassifyControllerFailure(Run& run, const detail::LoopOutput& lo, const SimOptions& o) {
  run.cause = lo.fail_cause;
  const std::string no_gain = run.controller + ": no gain at " + Where(lo.fail_t, lo.fail_x) + ": " + lo.fail_message;
  const double bound = DivergenceBound(o), end = run.x_end.norm();
  if (!(end > bound)) {
    run.status = RunStatus::kControllerFailed;
    run.message = no_gain;
    return;
  }
  run.status = RunStatus::kDiverged;
  run.message = "the state grew past the divergence bound before the controller failed: ||x|| = " + G(end) + " at t = " +
                detail::FormatG(run.t_end, 8) + " > " + G(bound) + " (divergence_ratio x max(1, ||x0||)); " + no_gain;
}

// The run's status, cause and message from how the loop ended and where the state is.
void Classify(Run& run, const detail::LoopOutput& lo, const SimOptions& o) {
  const bool escaped = run.x_end.norm() > DivergenceBound(o);
  if (lo.controller_failed) {
    ClassifyControllerFailure(run, lo, o);
    return;
  }
  run.cause = lo.status;
  switch (lo.status) {
    case IntegrationStatus::kSuccess:
      run.cause = Cause();
      ClassifyEnd(run, lo, o);
      return;
    case IntegrationStatus::kToleranceNotMet:
      run.status = escaped ? RunStatus::kDiverged : RunStatus::kToleranceNotMet;
      run.message = lo.message + " (" + Where(run.t_end, run.x_end) + ")";
      return;
    case IntegrationStatus::kNonFiniteDerivative:
    case IntegrationStatus::kNonFiniteState:
      // A blow-up, or a plant that cannot be evaluated at a moderate state (a user's f(x)).
      run.status = escaped ? RunStatus::kDiverged : RunStatus::kIntegrationFailed;
      run.message = lo.message + " (" + Where(run.t_end, run.x_end) + ")";
      return;
    case IntegrationStatus::kMaxEvaluations:
      run.status = escaped ? RunStatus::kDiverged : RunStatus::kIntegrationFailed;
      run.message = "stopped at the evaluation budget of " + std::to_string(o.EvaluationBudget()) +
                    " right-hand-side evaluations (max_rhs_evaluations) at " + Where(run.t_end, run.x_end);
      if (const ControllerEntry* c = FindController(run.controller);
          c != nullptr && c->noisy_gain && o.control.mode == ControlMode::kContinuous)
        run.message += " (IRL-SDRE's gain is random at every call, so an adaptive integrator at tight tolerances "
                       "cannot step over the noise: use looser tolerances, a fixed-step integrator or the sampled mode)";
      return;
    case IntegrationStatus::kMaxTime:
      run.status = RunStatus::kIntegrationFailed;
      run.message = lo.message + ": the trajectory ends there (" + Where(run.t_end, run.x_end) + ")";
      return;
    case IntegrationStatus::kMaxStepsReached:
    case IntegrationStatus::kNotRun:
    case IntegrationStatus::kStopped:
      run.status = RunStatus::kIntegrationFailed;
      run.message = lo.message.empty() ? "the integration stopped early" : lo.message;
      return;
  }
}

// The warning of a run whose inputs were at their limits: how long, and what fraction of the run.
void SaturationWarning(Run& run, const Model& model, const SimOptions& o) {
  if (!(run.stats.saturation_time > 0.0)) return;
  const double span = run.t_end - o.t0;
  const std::vector<std::string> names = model.InputNames();
  auto part = [&](double time) {
    std::ostringstream os;
    os.precision(4);
    os << time << " s (" << std::setprecision(3) << 100.0 * time / span << " % of the run)";
    return os.str();
  };
  std::string s = "actuator limits: ";
  if (names.size() == 1) {
    s += names[0] + " was at a limit for " + part(run.stats.saturation_time);
  } else {
    s += "some input was at a limit for " + part(run.stats.saturation_time) + ":";
    for (std::size_t i = 0; i < names.size(); ++i)
      if (run.stats.input_saturation_time[i] > 0.0) s += " " + names[i] + " " + part(run.stats.input_saturation_time[i]) + ";";
    s.pop_back();
  }
  s += "; u = -K x holds only where no input is at a limit (Run::u is the applied, clamped input)";
  run.warnings.push_back(s);
}

/// The fraction of the cost beyond which the figure is in doubt: its error estimate, the tolerance
/// check's change or (with no check) its distance to cost_trapz (CostStatus::kInDoubt).
constexpr double kCostDoubt = 0.01;

std::string Percent(double part, double whole) { return detail::FormatG(100.0 * part / whole, 3) + " %"; }

// The costs as the status allows; cost in doubt when its own error estimate says so.
void Costs(Run& run, const detail::LoopOutput& lo, const SimOptions& o) {
  run.cost_error_estimate = kNaN;
  if (run.status == RunStatus::kDiverged) {
    run.cost_trapz = kInf;
    run.cost = kInf;
    run.cost_status = CostStatus::kDiverged;
    run.message = "diverged: " + run.message;
    return;
  }
  if (run.status != RunStatus::kRegulated && run.status != RunStatus::kNotRegulated) {
    run.cost_trapz = kNaN;
    run.cost = kNaN;
    run.cost_status = CostStatus::kUnavailable;
    return;
  }
  if (!o.true_cost) {
    run.cost = kNaN;
    run.cost_status = CostStatus::kSkipped;
    return;
  }
  run.cost = lo.cost;
  run.cost_error_estimate = std::isfinite(lo.cost) ? lo.cost_error : kNaN;
  run.stats.cost_replaced_steps = lo.cost_replaced_steps;
  run.stats.cost_negative_steps = lo.cost_negative_steps;
  run.cost_status = CostStatus::kOk;
  const bool doubt = run.cost_error_estimate > kCostDoubt * run.cost;
  if (doubt) run.cost_status = CostStatus::kInDoubt;
  // Said when it matters: the figure is in doubt, or the Dormand-Prince one would have been more
  // than 1 % off (a few negative increments of a state at rest are not worth a line).
  const bool moved = lo.cost_moved > kCostDoubt * run.cost;
  if (!moved && !doubt) return;
  std::ostringstream os;
  os << "cost: in " << lo.cost_replaced_steps << " of " << lo.cost_steps << " ode45 steps the Dormand-Prince "
     << "increment of the running cost was negative (" << lo.cost_negative_steps << ") or off its embedded "
     << "4th-order estimate by more than rel_tol of the cost (the running cost jumps between the stages: an input "
     << "crossing its limit, or stage states of a fast transient far from the trajectory); those steps took the "
     << "trapezoid over their output points, which moved the cost by " << G(lo.cost_moved) << " ("
     << (run.cost > 0.0 ? Percent(lo.cost_moved, run.cost) : std::string("of a zero cost"))
     << "). cost's estimated error is " << G(run.cost_error_estimate) << " ("
     << (run.cost > 0.0 ? Percent(run.cost_error_estimate, run.cost) : std::string("of a zero cost")) << ")";
  if (doubt) os << ", more than 1 %: cost_status in_doubt; tighten rel_tol and abs_tol until it settles";
  run.warnings.push_back(os.str());
}

// After the tolerance check (or without one): cost and cost_trapz more than 1 % apart. With a check
// that compared the costs, the check has decided about cost and the gap is trapz's; without one
// nothing decides which figure is off, so cost is in doubt.
void CompareTrapz(Run& run, bool checked) {
  if (!(run.cost_status == CostStatus::kOk || run.cost_status == CostStatus::kInDoubt)) return;
  if (!(std::isfinite(run.cost) && std::isfinite(run.cost_trapz))) return;
  const double gap = std::abs(run.cost_trapz - run.cost);
  if (!(gap > kCostDoubt * std::abs(run.cost))) return;
  std::ostringstream os;
  os.precision(6);
  os << "cost(trapz) = " << run.cost_trapz << " and cost = " << run.cost << " differ by " << Percent(gap, std::abs(run.cost));
  if (run.cost_status == CostStatus::kInDoubt) {
    os << "; cost itself is in doubt (the warnings above say why), so neither figure is settled";
  } else if (checked) {
    os << ": cost agrees with the tolerance check and its error estimate is " << G(run.cost_error_estimate)
       << ", so the gap is trapz's: the running cost varies between the output points more than trapz over them "
          "resolves (more output points, output_times or Refine, narrow it)";
  } else {
    run.cost_status = CostStatus::kInDoubt;
    os << ", and no tolerance check ran to decide which is off: cost_status in_doubt (run with tolerance_check, or "
          "tighten rel_tol and abs_tol until both settle)";
  }
  run.warnings.push_back(os.str());
}

// The options of the tolerance check: the integrator 100 times more accurate (ode45's error per
// step scales with the tolerances, RK4's global error with step^4).
// Its work is bounded by three times the run's (ode45's steps grow like the tolerance ratio to the
// 1/5, 100^(1/5) = 2.5; RK4's by 4 here) plus 100 evaluations: a check that needs more is
// inconclusive rather than slow.
SimOptions Tighter(const SimOptions& o, long evaluations) {
  SimOptions t = o;
  t.tolerance_check = false;
  t.true_cost = true;
  t.max_rhs_evaluations = std::min(o.EvaluationBudget(), 3 * evaluations + 100);
  if (o.integrator == IntegratorKind::kOde45) {
    t.ode45.rel_tol = o.ode45.rel_tol / 100.0;
    t.ode45.abs_tol = o.ode45.abs_tol / 100.0;
  } else {
    t.fixed_step = o.fixed_step / 4.0;
  }
  return t;
}

std::string Tightened(const SimOptions& o) {
  return o.integrator == IntegratorKind::kOde45 ? "rel_tol and abs_tol 100 times smaller" : "a step 4 times smaller";
}

// Compares the run with the tolerance check's run and warns about what the tolerances decide; a
// cost the check moves by more than 1 % is in doubt. Returns whether the two costs were compared.
bool CheckTolerances(Run& run, const Run& check, const SimOptions& o) {
  run.cost_check = check.cost;
  const bool ended = run.status == RunStatus::kRegulated || run.status == RunStatus::kNotRegulated;
  const bool check_ended = check.status == RunStatus::kRegulated || check.status == RunStatus::kNotRegulated;
  std::ostringstream os;
  os.precision(6);
  if (ended && check_ended && std::isfinite(run.cost) && std::isfinite(check.cost) &&
      std::abs(run.cost - check.cost) > 0.01 * std::abs(check.cost)) {
    os << "the cost depends on the integrator's accuracy: " << run.cost << " here, " << check.cost << " with "
       << Tightened(o) << " (" << 100.0 * std::abs(run.cost - check.cost) / std::abs(check.cost)
       << " % apart): the trajectory or its quadrature is not accurate enough for its cost (a chaotic or stiff "
       << "system, a fast transient, inputs at their limits?): cost_status in_doubt; tighten "
       << (o.integrator == IntegratorKind::kOde45 ? "rel_tol and abs_tol" : "the step") << " until it settles";
    run.warnings.push_back(os.str());
    if (run.cost_status == CostStatus::kOk) run.cost_status = CostStatus::kInDoubt;
    return true;
  }
  const bool compared = ended && check_ended && std::isfinite(run.cost) && std::isfinite(check.cost);
  if (compared) return true;
  if ((check.cause == Cause(IntegrationStatus::kMaxEvaluations) ||
              check.cause == Cause(IrlStatus::kLearningBudget)) && ended) {
    os << "the tolerance check (" << Tightened(o) << ") needed more than three times this run's work and "
       << "stopped: the cost's accuracy is not checked (an adaptive integrator that cannot settle: a random "
          "gain at every call, or a stiff system)";
    run.warnings.push_back(os.str());
  } else if (ended != check_ended || (ended && run.status != check.status)) {
    os << "the outcome depends on the integrator's accuracy: " << NameOf(run.status) << " here, "
       << NameOf(check.status) << (check.cause.none() ? "" : " (" + check.cause.Name() + ")") << " with "
       << Tightened(o) << "; tighten " << (o.integrator == IntegratorKind::kOde45 ? "rel_tol and abs_tol" : "the step");
    run.warnings.push_back(os.str());
  }
  return false;
}

// One run of the driver under a fresh controller, its output classified: everything Simulate()
// does but the tolerance check. The options are valid for the model.
Run RunOnce(const Model& model, const ControllerSpec& spec, const SimOptions& options) {
  Run run;
  run.controller = ControllerName(spec);
  run.control = options.control;
  std::unique_ptr<Controller> controller = MakeController(spec, model);
  if (options.control.mode == ControlMode::kTriggered && options.control.triggers.lyapunov && !controller->EnableP())
    throw std::invalid_argument("Simulate: the lyapunov trigger needs the controller's P, and the " + run.controller +
                                " controller has none (use " +
                                ControllerNamesWhere([](const ControllerEntry& e) { return e.has_P; }) + ")");

  detail::LoopOutput lo = detail::RunClosedLoop(model, *controller, options);

  run.cost_trapz = Trapz(lo.t, lo.running);  // the paper's figure over the rows
  run.t = std::move(lo.t);
  run.x = std::move(lo.x);
  run.u = std::move(lo.u);
  run.K = std::move(lo.K);
  run.running = std::move(lo.running);
  run.t_end = lo.t_end;
  run.x_end = lo.x_end;
  run.stats.rhs_evaluations = lo.evaluations;
  run.stats.output_points = static_cast<long>(run.t.size());
  run.stats.accepted_steps = lo.accepted;
  run.stats.rejected_steps = lo.rejected;
  run.stats.gain_updates = lo.gain_updates;
  run.stats.last_update_t = lo.last_update_t;
  run.update_times = std::move(lo.update_times);
  run.stats.min_update_gap = lo.min_update_gap;
  std::copy(lo.trigger_fired, lo.trigger_fired + 4, run.stats.trigger_fired);
  run.stats.deferred_updates = lo.deferred_updates;
  run.stats.input_saturation_time = lo.input_saturation_time;
  run.stats.saturation_time = lo.saturation_time;

  ControllerReport report = controller->Report();
  run.diagnostics = std::move(report.values);
  run.labels = std::move(report.labels);
  Classify(run, lo, options);
  Costs(run, lo, options);
  run.warnings.insert(run.warnings.end(), report.warnings.begin(), report.warnings.end());
  run.warnings.insert(run.warnings.end(), lo.warnings.begin(), lo.warnings.end());
  SaturationWarning(run, model, options);
  return run;
}

// The tolerance check as a step of its own: the driver once more, with the integrator 100 times
// more accurate (Tighter) and the same controller as its registry entry makes it for a check
// (ControllerEntry::tighter), compared with the run. Returns whether the two costs were compared.
bool ToleranceCheck(Run& run, const Model& model, const ControllerSpec& spec, const SimOptions& options,
                    Clock::time_point t_start) {
  // A run stopped by a budget is not checked: the tighter run needs more work than the budget
  // allowed this one, so it would stop there too (having spent the same again) and tell nothing.
  const bool budget_stopped =
      run.cause == Cause(IntegrationStatus::kMaxEvaluations) || run.cause == Cause(IntegrationStatus::kMaxTime) ||
      run.cause == Cause(IrlStatus::kLearningBudget);
  if (budget_stopped) return false;
  SimOptions tighter = Tighter(options, run.stats.rhs_evaluations);
  if (options.max_time > 0.0) {  // the check spends what is left of the budget
    const double left = options.max_time - std::chrono::duration<double>(Clock::now() - t_start).count();
    tighter.max_time = std::max(left, 1e-9);
  }
  const ControllerSpec check_spec = ControllerEntryOf(spec).tighter(spec, run.diagnostics);
  const Run check = RunOnce(model, check_spec, tighter);
  if (check.cause == Cause(IntegrationStatus::kMaxTime)) {
    run.warnings.push_back("the tolerance check (" + Tightened(options) +
                           ") stopped at the wall-clock budget max_time: the cost's accuracy is not checked");
    return false;
  }
  return CheckTolerances(run, check, options);
}

}  // namespace

Run Simulate(const Model& model, const ControllerSpec& spec, const SimOptions& options) {
  model.Validate();
  std::string why;
  if (!options.IsValid(model.num_states, &why)) throw std::invalid_argument("Simulate: " + why);

  const auto t_start = Clock::now();
  Run run = RunOnce(model, spec, options);
  run.time_s = std::chrono::duration<double>(Clock::now() - t_start).count();
  run.cost_check = kNaN;
  const bool checked = options.tolerance_check && ToleranceCheck(run, model, spec, options, t_start);
  CompareTrapz(run, checked);
  return run;
}

Run SimulateTimed(const Model& model, const ControllerSpec& spec, const SimOptions& options, int repeats) {
  if (repeats < 1) throw std::invalid_argument("SimulateTimed: repeats must be >= 1, got " + std::to_string(repeats));
  Run first = Simulate(model, spec, options);
  std::vector<double> times{first.time_s};
  SimOptions quick = options;
  quick.tolerance_check = false;  // the repeats are for the time only, which leaves the check out anyway
  for (int r = 1; r < repeats; ++r) times.push_back(Simulate(model, spec, quick).time_s);
  std::sort(times.begin(), times.end());
  const std::size_t mid = times.size() / 2;
  first.time_s = times.size() % 2 ? times[mid] : 0.5 * (times[mid - 1] + times[mid]);
  return first;
}

}  // namespace sdre
