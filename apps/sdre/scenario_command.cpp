#include "scenario_command.hpp"

#include "commands.hpp"
#include "figure_options.hpp"

#include <sdre/io/output_times.hpp>
#include <sdre/io/plot.hpp>
#include <sdre/io/report.hpp>
#include <sdre/sim/sim_options.hpp>
#include <sdre/util/did_you_mean.hpp>

#include <fmt/format.h>

#include <cmath>
#include <regex>
#include <sstream>
#include <stdexcept>

namespace sdre::cli {
namespace {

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
ControlOptions MergeControl(ControlOptions c, const SimFlags& flags) {
  SimOptions o;
  if (flags.Given("control")) {
    const std::string text = std::get<std::string>(flags.Value("control", 0));
    const auto mode = EnumFromName<ControlMode>(text);
    if (!mode)
      throw std::invalid_argument("--control: unknown control mode '" + text + "'; known: " + EnumNameList<ControlMode>());
    if (*mode != c.mode) c = ControlOptions{};
    c.mode = *mode;
  }
  if (flags.Given("control_period")) {
    const double period = std::get<double>(flags.Value("control_period", 0));
    if (!(period > 0.0 && std::isfinite(period)))
      throw std::invalid_argument("--control-period: must be finite and > 0, got " + Show(period));
  }
  if (flags.Given("hold")) {
    const std::string text = std::get<std::string>(flags.Value("hold", 0));
    if (!EnumFromName<Hold>(text))
      throw std::invalid_argument("--hold: unknown hold '" + text + "'; known: " + EnumNameList<Hold>());
  }
  o.control = c;
  for (const char* key : {"control_period", "hold", "triggers", "min_update_gap"}) flags.Apply(key, o, 0);
  c = o.control;
  if (c.mode == ControlMode::kSampled && c.period == 0.0)  // neither the flag nor the scenario set it
    throw std::invalid_argument("--control-period: missing: --control sampled needs --control-period H, the time "
                                "between samples (> 0), when the scenario's [simulation] has no control_period");
  if (const std::optional<OptionError> e = CheckControl(c)) {
    const OptionKey<SimOptions>* key = FindSimOption(e->key);
    throw std::invalid_argument((key != nullptr ? std::string(key->flag) : "--control") + ": " + e->Message());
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
  const std::map<std::string, CLI::Option*> sim =
      a.sim.Add(sub, {"x0", "t_final", "rel_tol", "abs_tol", "max_time", "output_times", "control", "control_period",
                      "hold", "triggers", "min_update_gap"});
  // Refused as the command line is parsed, in its short words (the table's check says it again
  // with the scenario; 1 or more lets every step be as wrong as the solution is large).
  sim.at("rel_tol")->check(PositiveNumberBelow(1.0, " (MATLAB's default is 1e-3)"));
  sim.at("abs_tol")->check(PositiveNumberBelow());
  sim.at("max_time")->check(CLI::Range(0.0, SimOptions::kMaxTime));
  sub->add_option("--repeat", a.repeat, "Report the median time of K runs (at most 1000)")->capture_default_str()->check(CLI::Range(1, 1000));
  AddControllerFlags(sub, a);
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
  if ((a.sim.Given("rel_tol") || a.sim.Given("abs_tol")) && sc.sim.integrator != IntegratorKind::kOde45)
    throw std::invalid_argument("--rel-tol and --abs-tol apply to ode45, but the scenario integrates with a fixed step");
  for (const char* key : {"rel_tol", "abs_tol", "t_final", "max_time", "x0"}) a.sim.Apply(key, sc.sim, n);
  sc.sim.control = MergeControl(sc.sim.control, a.sim);
  ApplyControllerFlags(sc.controllers, GivenControllerFlags(a), n);
  a.sim.Apply("output_times", sc.sim, n);
  const PlotOptions plot = FigureOptions(a.figure_size, a.no_title);
  // An option the command line set is refused at its flag; one of the scenario's, in its words.
  if (const std::optional<OptionError> e = CheckSimOptions(sc.sim, n))
    throw std::invalid_argument(a.sim.Given(e->key) ? SimFlags::FlagOf(e->key) + ": " + e->Message() : e->Message());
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
