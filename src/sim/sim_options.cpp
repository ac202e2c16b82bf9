// The table of SimOptions' keys and the checks of SimOptions::IsValid as data (sim_options.hpp).
#include <sdre/sim/sim_options.hpp>

#include <climits>
#include <cmath>
#include <sstream>

#include "detail/checks.hpp"

namespace sdre {

namespace {

using Key = OptionKey<SimOptions>;
using Error = std::optional<OptionError>;

double AsNumber(const OptionValue& v) {
  if (const auto* i = std::get_if<long long>(&v)) return static_cast<double>(*i);
  return std::get<double>(v);
}

template <typename E>
Error SetEnum(E& into, const OptionValue& v, std::string_view key, const char* what) {
  const std::string& text = std::get<std::string>(v);
  if (const auto e = EnumFromName<E>(text)) {
    into = *e;
    return std::nullopt;
  }
  return OptionError{std::string(key), "", std::nullopt, text,
                     std::string("unknown ") + what + " \"" + text + "\"; known: " + EnumNameList<E>()};
}

OptionValue Vector(const Eigen::VectorXd& v) { return std::vector<double>(v.data(), v.data() + v.size()); }

Error SetTriggers(SimOptions& o, const OptionValue& v) {
  o.control.triggers = Triggers{};
  for (const auto& [name, value] : std::get<std::vector<std::pair<std::string, double>>>(v)) {
    const auto kind = EnumFromName<TriggerKind>(name);
    if (!kind)
      return OptionError{"triggers", name, std::nullopt, name,
                         "unknown trigger '" + name + "'; known: " + EnumNameList<TriggerKind>()};
    o.control.triggers.Set(*kind, value);
  }
  return std::nullopt;
}

OptionValue GetTriggers(const SimOptions& o) {
  std::vector<std::pair<std::string, double>> out;
  for (const auto& [kind, name] : EnumNames<TriggerKind>::kNames)
    if (const auto v = o.control.triggers.Get(kind)) out.emplace_back(std::string(name), *v);
  return out;
}

bool Ode45(const SimOptions& o) { return o.integrator == IntegratorKind::kOde45; }
bool FixedStep(const SimOptions& o) { return o.integrator != IntegratorKind::kOde45; }
bool Sampled(const SimOptions& o) { return o.control.mode == ControlMode::kSampled; }
bool Triggered(const SimOptions& o) { return o.control.mode == ControlMode::kTriggered; }

// A member of SimOptions as a number key, an integer key or a flag: the setter and getter.
#define SDRE_NUMBER(member) \
  [](SimOptions& o, const OptionValue& v) -> Error { o.member = AsNumber(v); return std::nullopt; }, \
  [](const SimOptions& o) -> OptionValue { return o.member; }
#define SDRE_INTEGER(member, type) \
  [](SimOptions& o, const OptionValue& v) -> Error { o.member = static_cast<type>(std::get<long long>(v)); return std::nullopt; }, \
  [](const SimOptions& o) -> OptionValue { return static_cast<long long>(o.member); }
#define SDRE_BOOL(member) \
  [](SimOptions& o, const OptionValue& v) -> Error { o.member = std::get<bool>(v); return std::nullopt; }, \
  [](const SimOptions& o) -> OptionValue { return o.member; }
#define SDRE_ENUM(member, key, what) \
  [](SimOptions& o, const OptionValue& v) -> Error { return SetEnum(o.member, v, key, what); }, \
  [](const SimOptions& o) -> OptionValue { return std::string(NameOf(o.member)); }

std::vector<Key> MakeKeys() {
  using T = OptionType;
  return {
      {"x0", "--x0", T::kNumbers, "required", "n finite numbers", "the initial state", 0, 0,
       "x0", nullptr, [](SimOptions& o, const OptionValue& v) -> Error {
         const auto& x = std::get<std::vector<double>>(v);
         o.x0 = Eigen::Map<const Eigen::VectorXd>(x.data(), static_cast<Eigen::Index>(x.size()));
         return std::nullopt;
       },
       [](const SimOptions& o) { return Vector(o.x0); }},
      {"t0", "", T::kNumber, "0", "finite", "the initial time", 0, 0, "t0", nullptr, SDRE_NUMBER(t0)},
      {"t_final", "--t-final", T::kNumber, "required", "finite, > t0", "the final time", 0, 0, "t_final", nullptr, SDRE_NUMBER(t_final)},
      {"integrator", "", T::kEnum, "ode45", "ode45, rk4, euler", "the integrator", 0, 0,
       "integrator", nullptr, SDRE_ENUM(integrator, "integrator", "integrator")},
      {"rel_tol", "--rel-tol", T::kNumber, "1e-3", "in (0, 1)", "ode45 only: RelTol", 0, 0, "rel_tol", &Ode45, SDRE_NUMBER(ode45.rel_tol)},
      {"abs_tol", "--abs-tol", T::kTolerance, "1e-6", "> 0, a number or n numbers", "ode45 only: AbsTol", 0, 0,
       "abs_tol", &Ode45, [](SimOptions& o, const OptionValue& v) -> Error {
         const auto& x = std::get<std::vector<double>>(v);
         o.ode45.abs_tol = Eigen::Map<const Eigen::VectorXd>(x.data(), static_cast<Eigen::Index>(x.size()));
         return std::nullopt;
       },
       [](const SimOptions& o) { return Vector(o.ode45.abs_tol); }},
      {"refine", "", T::kInteger, "4", "in [1, 100]", "ode45 only: output points per step", 1, 1000,
       "", nullptr, SDRE_INTEGER(ode45.refine, int)},
      {"max_step", "", T::kNumber, "0", ">= 0 (0: automatic)", "ode45 only: MaxStep", 0, 0, "", nullptr, SDRE_NUMBER(ode45.max_step)},
      {"initial_step", "", T::kNumber, "0", ">= 0 (0: automatic)", "ode45 only: InitialStep", 0, 0,
       "", nullptr, SDRE_NUMBER(ode45.initial_step)},
      {"step", "", T::kNumber, "required", "> 0, at most 10^6 steps", "rk4 and euler only: the fixed step", 0, 0,
       "fixed_step", &FixedStep, SDRE_NUMBER(fixed_step)},
      {"regulation_tolerance", "", T::kNumber, "1e-2", "> 0", "the tolerance of the rule for regulated", 0, 0,
       "", nullptr, SDRE_NUMBER(regulation_tolerance)},
      {"regulation_scale_max", "", T::kNumber, "1e6", ">= 1", "the ||x0|| beyond which tol stops growing", 0, 0,
       "", nullptr, SDRE_NUMBER(regulation_scale_max)},
      {"regulation_trend_multiple", "", T::kNumber, "2", ">= 1", "the multiple of tol within which the trend counts",
       0, 0, "", nullptr, SDRE_NUMBER(regulation_trend_multiple)},
      {"regulation_trend_decay", "", T::kNumber, "0.75", "in (0, 1)", "the decay factor the trend needs", 0, 0,
       "", nullptr, SDRE_NUMBER(regulation_trend_decay)},
      {"output_times", "--output-times", T::kTimes, "none", "increasing, within [t0, t_final]",
       "output rows at these times only", 0, 0,
       "output_times", nullptr, [](SimOptions& o, const OptionValue& v) -> Error {
         o.output_times = std::get<std::vector<double>>(v);
         return std::nullopt;
       },
       [](const SimOptions& o) -> OptionValue { return o.output_times; }},
      {"max_rhs_evaluations", "", T::kInteger, "0", "in [0, 1e8] (0: automatic)", "the evaluation budget", 1, LONG_MAX,
       "", nullptr, SDRE_INTEGER(max_rhs_evaluations, long)},
      {"max_time", "--max-time", T::kNumber, "0", "in [0, 1e7] seconds (0: none)", "a wall-clock budget per run", 0, 0,
       "", nullptr, SDRE_NUMBER(max_time)},
      {"divergence_ratio", "", T::kNumber, "1e3", "> 1", "an early stop this far out is diverged", 0, 0,
       "", nullptr, SDRE_NUMBER(divergence_ratio)},
      {"true_cost", "", T::kBool, "true", "true, false", "integrate the running cost along the trajectory", 0, 0,
       "", nullptr, SDRE_BOOL(true_cost)},
      {"tolerance_check", "", T::kBool, "true", "true, false", "run once more 100 times more accurately", 0, 0,
       "", nullptr, SDRE_BOOL(tolerance_check)},
      {"control", "--control", T::kEnum, "continuous", "continuous, sampled, triggered", "how the loop is closed", 0,
       0, "control.mode", nullptr, SDRE_ENUM(control.mode, "control", "control mode")},
      {"control_period", "--control-period", T::kNumber, "none", "> 0", "sampled: the control period h_c", 0, 0,
       "control.options.control_period", &Sampled, SDRE_NUMBER(control.period)},
      {"hold", "--hold", T::kEnum, "input", "input, gain", "sampled: what is held between samples", 0, 0,
       "control.options.hold", &Sampled, SDRE_ENUM(control.hold, "hold", "hold")},
      {"triggers", "--trigger", T::kTriggers, "none", "sdc, state, periodic > 0; lyapunov in (0, 1)",
       "triggered: the triggers", 0, 0, "control.options.triggers", &Triggered, &SetTriggers, &GetTriggers},
      {"min_update_gap", "--min-update-gap", T::kNumber, "0", ">= 0", "triggered: the least time between updates",
       0, 0, "control.options.min_update_gap", &Triggered, SDRE_NUMBER(control.min_update_gap)},
  };
}

#undef SDRE_NUMBER
#undef SDRE_INTEGER
#undef SDRE_BOOL
#undef SDRE_ENUM

OptionError At(std::string key, double value, std::string reason) {
  return {std::move(key), "", std::nullopt, ShowOptionNumber(value), std::move(reason)};
}

// ode45's own checks (Ode45Options::IsValid, its messages), one key at a time: the key at fault
// is the member the probe varies, so no message is read back. The value is shown only for a key
// at fault: formatting it costs more than the checks (every Simulate() runs them).
Error CheckOde45(const SimOptions& o, int n) {
  const Ode45Options& x = o.ode45;
  const auto probe = [&](const char* key, auto&& set, auto&& show) -> Error {
    Ode45Options one;
    set(one);
    std::string why;
    if (one.IsValid(n, &why)) return std::nullopt;
    return OptionError{key, "", std::nullopt, show(), why};
  };
  const auto number = [](double v) { return [v] { return ShowOptionNumber(v); }; };
  if (Error e = probe("rel_tol", [&](Ode45Options& p) { p.rel_tol = x.rel_tol; }, number(x.rel_tol))) return e;
  if (Error e = probe("abs_tol", [&](Ode45Options& p) { p.abs_tol = x.abs_tol; },
                      [&] { return detail::ShowVector(x.abs_tol); }))
    return e;
  if (Error e = probe("refine", [&](Ode45Options& p) { p.refine = x.refine; }, [&] { return std::to_string(x.refine); }))
    return e;
  if (Error e = probe("max_step", [&](Ode45Options& p) { p.max_step = x.max_step; }, number(x.max_step))) return e;
  if (Error e = probe("initial_step", [&](Ode45Options& p) { p.initial_step = x.initial_step; },
                      number(x.initial_step)))
    return e;
  std::string why;  // what no key sets (max_steps, max_evaluations): the struct as a whole
  if (!x.IsValid(n, &why)) return OptionError{"", "", std::nullopt, "", why};
  return std::nullopt;
}

Error CheckIntegrator(const SimOptions& o, int n) {
  if (o.integrator == IntegratorKind::kOde45) return CheckOde45(o, n);
  const double step = o.fixed_step;
  if (!(step > 0.0) || !std::isfinite(step)) return At("step", step, "step must be finite and > 0, got " + std::to_string(step));
  if (!((o.t_final - o.t0) / step <= SimOptions::kMaxFixedSteps))  // every step is a row of the CSV
    return At("step", step,
              "step = " + ShowOptionNumber(step) + " is too small for the span [t0, t_final]: " +
                  ShowOptionNumber((o.t_final - o.t0) / step) + " steps, at most " +
                  ShowOptionNumber(SimOptions::kMaxFixedSteps) + " (a larger step or a shorter span)");
  return std::nullopt;
}

Error CheckRegulation(const SimOptions& o) {
  const auto& S = ShowOptionNumber;
  if (!(o.regulation_tolerance > 0.0 && std::isfinite(o.regulation_tolerance)))
    return At("regulation_tolerance", o.regulation_tolerance,
              "regulation_tolerance must be > 0 and finite, got " + S(o.regulation_tolerance));
  if (!(o.regulation_scale_max >= 1.0 && std::isfinite(o.regulation_scale_max)))
    return At("regulation_scale_max", o.regulation_scale_max,
              "regulation_scale_max must be finite and >= 1 (1: the tolerance is absolute), got " +
                  S(o.regulation_scale_max));
  if (!(o.regulation_trend_multiple >= 1.0 && std::isfinite(o.regulation_trend_multiple)))
    return At("regulation_trend_multiple", o.regulation_trend_multiple,
              "regulation_trend_multiple must be finite and >= 1 (1: the trend never counts), got " +
                  S(o.regulation_trend_multiple));
  if (!(o.regulation_trend_decay > 0.0 && o.regulation_trend_decay < 1.0))
    return At("regulation_trend_decay", o.regulation_trend_decay,
              "regulation_trend_decay must be in (0, 1), got " + S(o.regulation_trend_decay));
  return std::nullopt;
}

Error CheckOutputTimes(const SimOptions& o) {
  const auto& S = ShowOptionNumber;
  const std::vector<double>& times = o.output_times;
  for (std::size_t i = 0; i < times.size(); ++i) {
    const double t = times[i];
    const std::string at = "output_times[" + std::to_string(i) + "] = " + S(t);
    const auto fail = [&](const std::string& why) { return OptionError{"output_times", "", i, S(t), at + why}; };
    if (!std::isfinite(t)) return fail(" is not finite");
    if (t < o.t0 || t > o.t_final) return fail(" lies outside [t0, t_final] = [" + S(o.t0) + ", " + S(o.t_final) + "]");
    if (i > 0 && !(t > times[i - 1]))
      return fail(" does not follow output_times[" + std::to_string(i - 1) + "] = " + S(times[i - 1]) +
                  ": the output times must be strictly increasing");
  }
  return std::nullopt;
}

Error CheckBudgets(const SimOptions& o) {
  const auto& S = ShowOptionNumber;
  if (o.max_rhs_evaluations < 0 || o.max_rhs_evaluations > SimOptions::kMaxRhsEvaluations)
    return OptionError{"max_rhs_evaluations", "", std::nullopt, std::to_string(o.max_rhs_evaluations),
                       "max_rhs_evaluations must be in [0, " + std::to_string(SimOptions::kMaxRhsEvaluations) +
                           "] (0: automatic), got " + std::to_string(o.max_rhs_evaluations)};
  if (!(o.max_time >= 0.0 && o.max_time <= SimOptions::kMaxTime))
    return At("max_time", o.max_time,
              "max_time must be in [0, " + S(SimOptions::kMaxTime) + "] seconds (0: no budget), got " + S(o.max_time));
  if (!(o.divergence_ratio > 1.0))
    return At("divergence_ratio", o.divergence_ratio, "divergence_ratio must be > 1, got " + S(o.divergence_ratio));
  return std::nullopt;
}

// A trigger's parameter out of its range: the entry of the triggers table at fault.
Error CheckTriggers(const Triggers& t) {
  const auto& S = ShowOptionNumber;
  const auto fail = [&](const char* name, double v, const std::string& why) {
    return OptionError{"triggers", name, std::nullopt, S(v), why + S(v)};
  };
  if (t.sdc && !(*t.sdc > 0.0 && std::isfinite(*t.sdc))) return fail("sdc", *t.sdc, "delta_A must be finite and > 0, got ");
  if (t.state && !(*t.state > 0.0 && std::isfinite(*t.state)))
    return fail("state", *t.state, "delta must be finite and > 0, got ");
  if (t.lyapunov && !(*t.lyapunov > 0.0 && *t.lyapunov < 1.0))
    return fail("lyapunov", *t.lyapunov, "sigma must be in (0, 1), got ");
  if (t.periodic && !(*t.periodic > 0.0 && std::isfinite(*t.periodic)))
    return fail("periodic", *t.periodic, "h must be finite and > 0, got ");
  return std::nullopt;
}

}  // namespace

const std::vector<OptionKey<SimOptions>>& SimOptionKeys() {
  static const std::vector<Key> keys = MakeKeys();
  return keys;
}

const OptionKey<SimOptions>* FindSimOption(std::string_view name) {
  for (const Key& k : SimOptionKeys())
    if (k.name == name) return &k;
  return nullptr;
}

std::optional<OptionError> CheckControl(const ControlOptions& c) {
  const auto& S = ShowOptionNumber;
  const std::string mode(NameOf(c.mode));
  const bool sampled = c.mode == ControlMode::kSampled, triggered = c.mode == ControlMode::kTriggered;
  if (sampled && c.period == 0.0)  // the default: nobody set it
    return OptionError{"control_period", "", std::nullopt, "",
                       "control_period is missing: control = sampled needs the time between samples (finite and > 0)"};
  if (sampled && !(c.period > 0.0 && std::isfinite(c.period)))
    return At("control_period", c.period, "control_period must be finite and > 0 for control = sampled, got " + S(c.period));
  if (!sampled && c.period != 0.0)
    return At("control_period", c.period, "control_period applies to control = sampled, not " + mode);
  if (!sampled && c.hold != Hold::kInput)
    return OptionError{"hold", "", std::nullopt, std::string(NameOf(c.hold)), "hold applies to control = sampled, not " + mode};
  if (triggered && !c.triggers.any())
    return OptionError{"triggers", "", std::nullopt, "",
                       "triggers: control = triggered needs at least one of sdc, state, lyapunov, periodic"};
  if (!triggered && c.triggers.any())
    return OptionError{"triggers", "", std::nullopt, "", "triggers apply to control = triggered, not " + mode};
  if (!triggered && c.min_update_gap != 0.0)
    return At("min_update_gap", c.min_update_gap, "min_update_gap applies to control = triggered, not " + mode);
  if (!(c.min_update_gap >= 0.0 && std::isfinite(c.min_update_gap)))
    return At("min_update_gap", c.min_update_gap, "min_update_gap must be finite and >= 0, got " + S(c.min_update_gap));
  return CheckTriggers(c.triggers);
}

std::optional<OptionError> CheckSimOptions(const SimOptions& o, int n) {
  if (o.x0.size() != n)
    return OptionError{"x0", "", std::nullopt, detail::ShowVector(o.x0),
                       "x0 must have " + std::to_string(n) + " entries, got " + std::to_string(o.x0.size())};
  if (!o.x0.allFinite())
    return OptionError{"x0", "", std::nullopt, detail::ShowVector(o.x0), "x0 must be finite, got " + detail::ShowVector(o.x0)};
  if (!std::isfinite(o.t0) || !std::isfinite(o.t_final) || !(o.t_final > o.t0))
    return At(std::isfinite(o.t0) ? "t_final" : "t0", std::isfinite(o.t0) ? o.t_final : o.t0,
              "t_final must be finite and > t0 = " + std::to_string(o.t0) + ", got " + std::to_string(o.t_final));
  if (Error e = CheckIntegrator(o, n)) return e;
  if (Error e = CheckRegulation(o)) return e;
  if (Error e = CheckOutputTimes(o)) return e;
  if (Error e = CheckBudgets(o)) return e;
  if (Error e = CheckControl(o.control)) return e;
  if (o.control.mode == ControlMode::kSampled && !((o.t_final - o.t0) / o.control.period < 1e9))
    return At("control_period", o.control.period,
              "control_period = " + ShowOptionNumber(o.control.period) +
                  " gives more than 1e9 sample instants on [t0, t_final]");
  return std::nullopt;
}

}  // namespace sdre
