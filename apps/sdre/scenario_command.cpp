#include "scenario_command.hpp"

#include "commands.hpp"
#include "figure_options.hpp"

#include <sdre/io/output_times.hpp>
#include <sdre/io/plot.hpp>
#include <sdre/io/report.hpp>
#include <sdre/util/did_you_mean.hpp>

#include <fmt/format.h>

#include <cmath>
#include <regex>
#include <sstream>
#include <stdexcept>

namespace sdre::cli {
namespace {

Eigen::VectorXd ParseVector(const std::string& text, int n) {
  std::vector<double> values;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    std::size_t used = 0;
    double v = 0.0;
    try {
      v = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    while (used < item.size() && std::isspace(static_cast<unsigned char>(item[used]))) ++used;
    if (item.empty() || used != item.size() || !std::isfinite(v))
      throw std::invalid_argument("--x0: '" + item + "' is not a finite number (expected a,b,... with " +
                                  std::to_string(n) + " numbers)");
    values.push_back(v);
  }
  if (static_cast<int>(values.size()) != n)
    throw std::invalid_argument("--x0: expected " + std::to_string(n) + " numbers (one per state), got " +
                                std::to_string(values.size()));
  return Eigen::Map<Eigen::VectorXd>(values.data(), n);
}

// Keeps the scenario's controllers named on the command line, in the command line's order. A
// known controller that the scenario does not configure runs with its defaults.
std::vector<ControllerSpec> SelectControllers(const std::vector<ControllerSpec>& configured,
                                              const std::vector<std::string>& names) {
  if (names.empty()) return configured;
  std::vector<ControllerSpec> out;
  for (const std::string& name : names) {
    bool found = false;
    for (const ControllerSpec& spec : configured)
      if (ControllerName(spec) == name) {
        out.push_back(spec);
        found = true;
      }
    if (found) continue;
    const ControllerEntry* entry = FindController(name);
    if (entry == nullptr) {
      std::vector<std::string> known;
      for (const ControllerEntry& e : Controllers()) known.push_back(e.name);
      throw std::invalid_argument("--controller: unknown controller '" + name + "'; " + DidYouMean(name, known) +
                                  "known: " + ControllerNameList());
    }
    out.push_back(entry->defaults);
  }
  return out;
}

std::string Show(double v) {
  std::ostringstream os;
  os.precision(17);
  os << v;
  return os.str();
}

// The command line's control flags over the scenario's [simulation] settings. Choosing another
// mode drops the scenario's settings of the old one; --trigger replaces the scenario's triggers.
ControlOptions MergeControl(ControlOptions c, const ScenarioArgs& a) {
  if (a.control) {
    const auto mode = EnumFromName<ControlMode>(*a.control);
    if (!mode)
      throw std::invalid_argument("--control: unknown control mode '" + *a.control + "'; known: " +
                                  EnumNameList<ControlMode>());
    if (*mode != c.mode) c = ControlOptions{};
    c.mode = *mode;
  }
  if (a.control_period) {
    if (!(*a.control_period > 0.0 && std::isfinite(*a.control_period)))
      throw std::invalid_argument("--control-period: must be finite and > 0, got " + Show(*a.control_period));
    c.period = *a.control_period;
  }
  if (a.hold) {
    const auto hold = EnumFromName<Hold>(*a.hold);
    if (!hold) throw std::invalid_argument("--hold: unknown hold '" + *a.hold + "'; known: " + EnumNameList<Hold>());
    c.hold = *hold;
  }
  if (!a.triggers.empty()) {
    c.triggers = Triggers{};
    for (const std::string& t : a.triggers) {
      const auto eq = t.find('=');
      const std::string name = t.substr(0, eq);
      const auto kind = EnumFromName<TriggerKind>(name);
      if (!kind)
        throw std::invalid_argument("--trigger: unknown trigger '" + name + "' in '" + t + "'; known: " +
                                    EnumNameList<TriggerKind>() + " (write NAME=VALUE, e.g. --trigger sdc=0.1)");
      if (eq == std::string::npos)
        throw std::invalid_argument("--trigger: '" + t + "' has no value; write " + name + "=VALUE");
      const std::string text = t.substr(eq + 1);
      std::size_t used = 0;
      double v = 0.0;
      try {
        v = std::stod(text, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (text.empty() || used != text.size() || !std::isfinite(v))
        throw std::invalid_argument("--trigger: the value of " + name + " in '" + t + "' is not a finite number");
      c.triggers.Set(*kind, v);
    }
  }
  if (a.min_update_gap) c.min_update_gap = *a.min_update_gap;
  if (c.mode == ControlMode::kSampled && c.period == 0.0)  // neither the flag nor the scenario set it
    throw std::invalid_argument("--control-period: missing: --control sampled needs --control-period H, the time "
                                "between samples (> 0), when the scenario's [simulation] has no control_period");
  std::string why;
  if (!c.IsValid(&why)) {
    // Name the flag the message is about.
    const std::pair<const char*, const char*> flags[] = {{"control_period", "--control-period"},
                                                         {"hold", "--hold"},
                                                         {"triggers", "--trigger"},
                                                         {"min_update_gap", "--min-update-gap"}};
    for (const auto& [option, flag] : flags)
      if (why.compare(0, std::string(option).size(), option) == 0) throw std::invalid_argument(std::string(flag) + ": " + why);
    throw std::invalid_argument("--control: " + why);
  }
  return c;
}

// What --strict counts as a failed run: a controller's run that did not end regulated. The
// uncontrolled baseline is left out: it is the plant without control (it diverges in the paper
// by design), not a controller that failed.
std::vector<std::string> FailedRuns(const std::vector<Run>& runs) {
  std::vector<std::string> failed;
  for (const Run& r : runs)
    if (const ControllerEntry* c = FindController(r.controller);
        (c == nullptr || !c->baseline) && r.status != RunStatus::kRegulated)
      failed.push_back(r.controller + " (" + std::string(NameOf(r.status)) + ")");
  return failed;
}

// Every controller's own flags (the registry's), each into its slot of a.controller_flags.
void AddControllerFlags(CLI::App* sub, ScenarioArgs& a) {
  for (const ControllerEntry& e : Controllers())
    for (const ControllerFlag& f : e.flags) {
      CLI::Option* option = sub->add_option(f.name, a.controller_flags[f.name], f.help);
      // The kind checked as CLI11 checks a typed option, and shown as it shows one (INT, FLOAT).
      if (f.kind == ControllerFlagKind::kInteger) option->check(CLI::TypeValidator<int>().description(""))->type_name("INT");
      if (f.kind == ControllerFlagKind::kNumber) option->check(CLI::TypeValidator<double>().description(""))->type_name("FLOAT");
    }
}

}  // namespace

void AddScenarioOptions(CLI::App* sub, ScenarioArgs& a) {
  sub->add_option("--controller", a.controllers, "Run only these controllers (repeatable): " + ControllerNameList());
  sub->add_option("--out", a.out, "Write summary.json, one CSV per controller and the figures into this directory")
      ->check(CLI::Validator(
          [](std::string& dir) -> std::string {
            if (dir.empty()) return "an empty directory name (leave --out out to write no files)";
            if (dir[0] == '-') return "'" + dir + "' looks like an option, not a directory (write ./" + dir + " for such a name)";
            return {};
          },
          "DIR"));
  sub->add_flag("--json", a.json, "Print summary.json on stdout instead of the table");
  sub->add_option("--seed", a.seed, "Seed of the IRL-SDRE random stream");
  // (1 or more lets every step be as wrong as the solution is large)
  sub->add_option("--rel-tol", a.rel_tol, "ode45 RelTol, in (0, 1)")
      ->check(PositiveNumberBelow(1.0, " (MATLAB's default is 1e-3)"));
  sub->add_option("--abs-tol", a.abs_tol, "ode45 AbsTol (all states)")->check(PositiveNumberBelow());
  sub->add_option("--t-final", a.t_final, "Final time");
  sub->add_option("--x0", a.x0, "Initial state a,b,...");
  sub->add_option("--max-time", a.max_time,
                  "Wall-clock budget in seconds of each controller's run (its tolerance check included); a run "
                  "that reaches it stops with status integration_failed (integrator.max_time)")
      ->check(CLI::Range(0.0, SimOptions::kMaxTime));
  sub->add_option("--repeat", a.repeat, "Report the median time of K runs (at most 1000)")->capture_default_str()->check(CLI::Range(1, 1000));
  sub->add_option("--control", a.control, "How the loop is closed: " + EnumNameList<ControlMode>(" | "));
  sub->add_option("--control-period", a.control_period, "Sampled: the control period h_c > 0");
  sub->add_option("--hold", a.hold, "Sampled: what is held between samples: " + EnumNameList<Hold>(" | "));
  sub->add_option("--trigger", a.triggers,
                  "Triggered: NAME=VALUE, repeatable (sdc=delta_A, state=delta, lyapunov=sigma, periodic=h)");
  sub->add_option("--min-update-gap", a.min_update_gap, "Triggered: the least time between two gain updates (>= 0)");
  AddControllerFlags(sub, a);
  sub->add_option("--output-times", a.output_times,
                  "Report the runs at these times only, a grid FROM:STEP:TO or a list A,B,C (MATLAB's tspan); "
                  "the integration is the same");
  sub->add_flag("--strict", a.strict,
                "Exit with code " + std::to_string(kExitRunFailed) +
                    " when a controller's run does not end 'regulated' (after printing and writing everything); "
                    "the uncontrolled baseline does not count");
  AddFigureOptions(sub, a.figure_size, a.no_title, "Size of a two-panel figure in pixels");
}

namespace {

// The controllers' own flags that were given, in the registry's order.
ControllerFlagValues GivenControllerFlags(const ScenarioArgs& a) {
  ControllerFlagValues given;
  for (const ControllerEntry& e : Controllers())
    for (const ControllerFlag& f : e.flags)
      if (const auto at = a.controller_flags.find(f.name); at != a.controller_flags.end() && at->second)
        given.emplace_back(f.name, *at->second);
  return given;
}

}  // namespace

int RunScenarioCommand(Scenario sc, const ScenarioArgs& a) {
  const int n = sc.model.num_states;
  sc.controllers = SelectControllers(sc.controllers, a.controllers);
  if ((a.rel_tol || a.abs_tol) && sc.sim.integrator != IntegratorKind::kOde45)
    throw std::invalid_argument("--rel-tol and --abs-tol apply to ode45, but the scenario integrates with a fixed step");
  if (a.rel_tol) sc.sim.ode45.rel_tol = *a.rel_tol;
  if (a.abs_tol) sc.sim.ode45.abs_tol = Eigen::VectorXd::Constant(1, *a.abs_tol);
  if (a.t_final) sc.sim.t_final = *a.t_final;
  if (a.max_time) sc.sim.max_time = *a.max_time;
  if (!a.x0.empty()) sc.sim.x0 = ParseVector(a.x0, n);
  sc.sim.control = MergeControl(sc.sim.control, a);
  ApplyControllerFlags(sc.controllers, GivenControllerFlags(a), n);
  if (a.output_times) {
    try {
      sc.sim.output_times = ParseOutputTimes(*a.output_times);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(std::string("--output-times: ") + e.what());
    }
  }
  const PlotOptions plot = FigureOptions(a.figure_size, a.no_title);
  std::string why;
  if (!sc.sim.IsValid(n, &why)) {
    if (a.output_times && why.rfind("output_times", 0) == 0) throw std::invalid_argument("--output-times: " + why);
    throw std::invalid_argument(why);
  }
  if (sc.sim.control.mode == ControlMode::kTriggered && sc.sim.control.triggers.lyapunov)
    for (const ControllerSpec& spec : sc.controllers)
      if (!FindController(ControllerName(spec))->has_P)
        throw std::invalid_argument("--trigger lyapunov: the " + ControllerName(spec) +
                                    " controller has no P for the Lyapunov trigger (" +
                                    ControllerNamesWhere([](const ControllerEntry& e) { return e.has_P; }, "and") +
                                    " have one; "
                                    "leave it out with --controller)");

  ReportHeader header;
  header.scenario = sc.name;
  header.rel_tol = sc.sim.ode45.rel_tol;
  header.abs_tol = sc.sim.ode45.abs_tol.minCoeff();
  header.repeats = a.repeat;
  header.seed = 1;
  for (ControllerSpec& spec : sc.controllers) {
    if (a.seed) SetSeed(spec, *a.seed);
    if (const auto seed = SeedOf(spec)) header.seed = *seed;
  }
  if (a.seed) header.seed = *a.seed;
  header.provenance = MakeProvenance(sc);

  const std::vector<Run> runs = RunScenario(sc, a.repeat);
  if (a.json) fmt::print("{}", SummaryJson(header, runs));
  else fmt::print("{}", FormatTable(header, runs));
  if (!a.out.empty()) {
    try {
      const ReportResult written = WriteReport(a.out, header, sc.model, runs, ReportOptions{plot});
      if (!written.plots.warning.empty()) fmt::print(stderr, "sdre: warning: {}\n", OneLine(written.plots.warning));
      if (!a.json)
        fmt::print("wrote {}: summary.json, one CSV per controller, figures{}\n", a.out,
                   written.removed.empty() ? std::string()
                                           : fmt::format(" (removed {} file(s) of the earlier run there)",
                                                         written.removed.size()));
    } catch (const WriteError& e) {
      fmt::print(stderr, "sdre: error: {}\n", OneLine(e.what()));
      return kExitUnwritable;
    }
  }
  if (a.strict) {
    const std::vector<std::string> failed = FailedRuns(runs);
    if (!failed.empty()) {
      std::string list;
      for (const std::string& f : failed) list += (list.empty() ? "" : ", ") + f;
      fmt::print(stderr, "sdre: --strict: not regulated: {}\n", list);
      return kExitRunFailed;
    }
  }
  return 0;
}

}  // namespace sdre::cli
