// sdre sweep SCENARIO.toml: many runs of one scenario over initial states, constants and seeds.
#include <sdre/io/input_file.hpp>
#include <sdre/io/report.hpp>
#include <sdre/io/sweep.hpp>
#include <sdre/sim/sim_options.hpp>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <unistd.h>

#include <chrono>
#include <exception>
#include <filesystem>
#include <new>
#include <stdexcept>
#include <cmath>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "commands.hpp"
#include "figure_options.hpp"
#include "sim_flags.hpp"
#include "sweep_ranks.hpp"

namespace sdre::cli {
namespace {

struct SweepArgs {
  std::string file;
  std::vector<std::string> axes;  // --axis NAME=FROM:TO:POINTS
  std::optional<std::size_t> samples;
  std::optional<std::uint64_t> sample_seed;
  std::optional<std::string> seeds;  // --seeds A:B
  std::vector<std::string> controllers;
  int threads = 0;
  std::string out;
  double max_time = 0.0;
  bool quiet = false;
  std::optional<std::size_t> max_points;
  bool force = false;
  SimFlags sim;  // --t-final, --rel-tol, --abs-tol (SimOptions' table), for every run
  bool no_figures = false;
  bool no_table = false;
  std::optional<std::string> figure_size;  // --figure-size WxH (pixels)
  bool no_title = false;                   // --no-title
};

// The run settings of the flags, as `sdre run` takes them, on the file and on every point's re-read.
void ApplyRunFlags(const SweepArgs& a, Scenario& sc) {
  if ((a.sim.Given("rel_tol") || a.sim.Given("abs_tol")) && sc.sim.integrator != IntegratorKind::kOde45)
    throw std::invalid_argument("--rel-tol and --abs-tol apply to ode45, but the scenario integrates with a fixed step");
  for (const char* key : {"rel_tol", "abs_tol", "t_final"}) a.sim.Apply(key, sc.sim, sc.model.num_states);
}

// The file was valid, so what is wrong came with a flag: the key's own flag when the command
// line set it, else the one that was given (a shorter --t-final can leave output_times outside).
void CheckRunFlags(const SweepArgs& a, const Scenario& sc) {
  const std::optional<OptionError> e = CheckSimOptions(sc.sim, sc.model.num_states);
  if (!e) return;
  const std::string flag = a.sim.Given(e->key)      ? SimFlags::FlagOf(e->key)
                           : a.sim.Given("t_final") ? "--t-final"
                                                    : "--rel-tol/--abs-tol";
  throw std::invalid_argument(flag + ": " + e->Message());
}

// The plan: the file's [sweep], with flags over it. Any --axis replaces the table's state and
// constant axes; --seeds replaces its seeds.
SweepPlan PlanOf(const SweepArgs& a, const Scenario& base) {
  const bool table = base.sweep.has_value() && !a.no_table;
  SweepPlan plan = table ? *base.sweep : SweepPlan{};
  const std::string what = table ? a.file + ": [sweep]" : a.file;
  const auto keep = [&plan](bool seeds) {
    std::vector<SweepAxis> kept;
    for (const SweepAxis& ax : plan.axes)
      if ((ax.kind == SweepAxis::Kind::kSeed) == seeds) kept.push_back(ax);
    return kept;
  };
  if (!a.axes.empty()) {
    std::vector<SweepAxis> kept = keep(true);
    for (const std::string& spec : a.axes) {
      const auto eq = spec.find('=');
      if (eq == std::string::npos || eq == 0)
        throw SweepError("--axis: '" + spec + "': expected NAME=FROM:TO:POINTS");
      const std::string name = spec.substr(0, eq);
      if (name == "seed") throw SweepError("--axis: '" + spec + "': give the seeds with --seeds A:B");
      kept.push_back(ParseAxisRange(name, spec.substr(eq + 1), "--axis"));
    }
    plan.axes = kept;
  }
  if (a.seeds) {
    std::vector<SweepAxis> kept = keep(false);
    kept.push_back(ParseAxisRange("seed", *a.seeds, "--seeds"));
    plan.axes = kept;
  }
  if (a.samples) {
    if (*a.samples < 1) throw SweepError("--samples: must be >= 1");
    plan.samples = *a.samples;
  }
  if (a.sample_seed) plan.sample_seed = *a.sample_seed;
  if (!a.controllers.empty()) plan.controllers = a.controllers;
  if (a.max_points) plan.max_points = *a.max_points;
  plan.force = a.force;
  const std::string what_axes = !a.axes.empty() ? "--axis" : a.seeds ? "--seeds" : a.samples ? "--samples" : what;
  ResolveSweep(plan, base, what_axes, !a.controllers.empty() ? std::string("--controller") : what);
  return plan;
}

// Threads, budget, this rank's share and, on a terminal, the progress line.
SweepOptions OptionsOf(const SweepArgs& a, const SweepRanks& ranks, std::chrono::steady_clock::time_point start) {
  SweepOptions options;
  options.threads = a.threads;
  options.max_time = a.max_time;
  options.offset = static_cast<std::size_t>(ranks.rank());
  options.stride = static_cast<std::size_t>(ranks.size());
  const bool tty = isatty(STDERR_FILENO) == 1;
  const std::string share = ranks.size() > 1 ? fmt::format(" (rank 0's share of {} ranks)", ranks.size()) : "";
  if (!a.quiet && tty && ranks.rank() == 0)
    options.progress = [start, share](std::size_t done, std::size_t all) {
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      const double rate = s > 0.0 ? static_cast<double>(done) / s : 0.0;
      const double eta = rate > 0.0 ? static_cast<double>(all - done) / rate : 0.0;
      fmt::print(stderr, "\rsdre sweep: {}/{} points{}, {:.1f}/s, ETA {:.0f} s   ", done, all, share, rate, eta);
      if (done == all) fmt::print(stderr, "\n");
    };
  return options;
}

// The table on stdout: one line per controller.
void PrintSweepTable(const SweepResult& result, const std::string& summary, const std::string& name, int ranks) {
  const nlohmann::json j = nlohmann::json::parse(summary);
  fmt::print("sweep of {}: {} points x {} controllers, {}{} threads, {:.2f} s{}\n", name, result.points.size(),
             result.controllers.size(), ranks > 1 ? fmt::format("{} ranks x ", ranks) : "", result.threads,
             result.wall_s,
             result.not_run ? fmt::format(" ({} points not run: the time budget)", result.not_run) : "");
  for (const std::string& c : result.controllers) {
    const auto& s = j["controllers"][c];
    const auto show = [](const nlohmann::json& v) { return v.is_null() ? std::string("-") : fmt::format("{:.6g}", v.get<double>()); };
    fmt::print("  {:<14} regulated {:>6.1f} %  converging {:>5}  cost mean {}  std {}  min {}  max {}\n", c,
               100.0 * s["fraction_regulated"].get<double>(), s["converging"].get<long>(), show(s["cost_mean"]),
               show(s["cost_std"]), show(s["cost_min"]), show(s["cost_max"]));
  }
}

void WriteSweepOutput(const SweepArgs& a, const SweepResult& result, const SweepPlan& plan, const Scenario& base,
                      const PlotOptions& plot, int ranks) {
  const SweepFilesResult written =
      WriteSweepFiles(a.out, result, plan, base, ranks, a.no_figures ? std::nullopt : std::optional(plot));
  std::string figures;
  for (const auto& f : written.plots.files)
    if (f.extension() == ".png") figures += ", " + f.filename().string();
  if (!written.plots.warning.empty()) fmt::print(stderr, "sdre: warning: {}\n", OneLine(written.plots.warning));
  fmt::print("wrote {}: sweep.csv, timing.csv, summary.json, run.json{}{}\n", a.out, figures,
             written.removed.empty() ? std::string()
                                     : fmt::format(" (removed {} file(s) of the earlier run there)", written.removed.size()));
}

int RunSweepCommand(const SweepArgs& a, const SweepRanks& ranks) {
  const PlotOptions plot = FigureOptions(a.figure_size, a.no_title);  // a bad flag is refused before any run
  const std::string text = ReadInputFile(a.file, "scenario file");  // each point's scenario is this text re-read
  Scenario base = ParseScenario(text, a.file);
  ApplyRunFlags(a, base);
  CheckRunFlags(a, base);
  const SweepPlan plan = PlanOf(a, base);
  const auto start = std::chrono::steady_clock::now();
  const SweepOptions options = OptionsOf(a, ranks, start);
  SweepResult result;
  std::exception_ptr failure;
  try {
    result = RunSweep(
      base, plan,
      [&](const std::vector<std::pair<std::string, double>>& constants) {
        Scenario sc = ParseScenario(text, a.file, constants);
        ApplyRunFlags(a, sc);
        return sc;
      },
      options);
  } catch (...) {
    failure = std::current_exception();
  }
  if (!ranks.AllOk(failure == nullptr)) {
    if (failure) std::rethrow_exception(failure);
    throw std::runtime_error("sdre sweep: another rank failed (its message is on its stderr)");
  }
  ranks.Gather(result);
  if (ranks.rank() != 0) return 0;
  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const std::string summary = SweepSummaryJson(result, plan, base.name);
  PrintSweepTable(result, summary, base.name, ranks.size());
  if (!a.out.empty()) WriteSweepOutput(a, result, plan, base, plot, static_cast<int>(ranks.size()));
  return 0;
}

int RunSweepRanked(const SweepArgs& a) {
  int rank = 0, size = 1;
  bool launched = false;
  SweepRanks::FromEnvironment(&rank, &size, &launched);
  try {
    const SweepRanks ranks;
    rank = ranks.rank();
    return RunSweepCommand(a, ranks);
  } catch (...) {
    if (rank == 0) throw;  // main says it once
    return ExitCodeOf(std::current_exception());  // 70 for an internal error, as main()
  }
}

}  // namespace

Command RegisterSweep(CLI::App& app) {
  auto a = std::make_shared<SweepArgs>();
  CLI::App* sub = app.add_subcommand("sweep", "Run a scenario over a grid of initial states, constants and IRL seeds");
  sub->add_option("scenario", a->file, "Scenario file (its [sweep] table, if any, is the default plan)")->required();
  sub->add_option("--axis", a->axes, "NAME=FROM:TO:POINTS, repeatable: NAME a state or a [constants] name");
  sub->add_option("--samples", a->samples, "N random points in the box of the axes instead of their grid");
  sub->add_option("--sample-seed", a->sample_seed, "Seed of the random points");
  sub->add_option("--seeds", a->seeds, "A:B: the IRL-SDRE seeds A..B as an axis");
  sub->add_option("--controller", a->controllers, "Run only these controllers (repeatable)");
  sub->add_option("--threads", a->threads, "Worker threads (0: all cores)")->check(CLI::Range(0, 4096));
  sub->add_option("--out", a->out, "Write sweep.csv, timing.csv and summary.json into this directory");
  sub->add_option("--max-time", a->max_time, "Wall-clock budget in seconds; points not started are marked not_run")
      ->check(CLI::Range(0.0, 1e7));
  sub->add_option("--max-points", a->max_points, "Refuse sweeps with more points than this (default 10^6)")
      ->check(CLI::Range(static_cast<std::size_t>(1), static_cast<std::size_t>(1000000000000ULL)));
  sub->add_flag("--force", a->force, "Run a sweep above --max-points");
  sub->add_flag("--quiet", a->quiet, "No progress line");
  const std::map<std::string, CLI::Option*> run = a->sim.Add(sub, {"t_final", "rel_tol", "abs_tol"});
  run.at("rel_tol")->check(CLI::Range(1e-14, 0.999));  // a sweep's runs are many: a tighter range than run's
  run.at("abs_tol")->check(PositiveNumberBelow());
  sub->add_flag("--no-figures", a->no_figures, "Write the data files only");
  AddFigureOptions(sub, a->figure_size, a->no_title,
                   "Size of the figures in pixels: a region map is WIDTH x WIDTH, a cost map WIDTH x 4/5 WIDTH, the "
                   "cost line of one axis WIDTH x 3/5 HEIGHT");
  sub->add_flag("--no-table", a->no_table, "Leave the scenario's [sweep] table out: only the flags' axes");
  return [a]() { return RunSweepRanked(*a); };
}

}  // namespace sdre::cli
