// sdre sweep SCENARIO.toml: many runs of one scenario over initial states, constants and seeds.
#include <sdre/io/input_file.hpp>
#include <sdre/io/report.hpp>
#include <sdre/io/sweep.hpp>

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
  std::optional<double> t_final, rel_tol, abs_tol;
  bool no_figures = false;
  bool no_table = false;
  std::optional<std::string> figure_size;  // --figure-size WxH (pixels)
  bool no_title = false;                   // --no-title
};

int RunSweepCommand(const SweepArgs& a, const SweepRanks& ranks) {
  const PlotOptions plot = FigureOptions(a.figure_size, a.no_title);  // a bad flag is refused before any run
  const std::string text = ReadInputFile(a.file, "scenario file");  // each point's scenario is this text re-read
  const Scenario base_file = ParseScenario(text, a.file);
  Scenario base = base_file;
  // The run settings of the flags, as `sdre run` takes them, on the file and on every point's re-read.
  const auto settings = [&a](Scenario& sc) {
    if ((a.rel_tol || a.abs_tol) && sc.sim.integrator != IntegratorKind::kOde45)
      throw std::invalid_argument("--rel-tol and --abs-tol apply to ode45, but the scenario integrates with a fixed step");
    if (a.rel_tol) sc.sim.ode45.rel_tol = *a.rel_tol;
    if (a.abs_tol) sc.sim.ode45.abs_tol = Eigen::VectorXd::Constant(1, *a.abs_tol);
    if (a.t_final) sc.sim.t_final = *a.t_final;
  };
  settings(base);
  {
    std::string why;
    if (!base.sim.IsValid(base.model.num_states, &why))
      throw std::invalid_argument(std::string(a.t_final ? "--t-final" : "--rel-tol/--abs-tol") + ": " + why);
  }
  // The plan: the file's [sweep], with flags over it. Any --axis replaces the table's state and
  // constant axes; --seeds replaces its seeds.
  const bool table = base.sweep.has_value() && !a.no_table;
  SweepPlan plan = table ? *base.sweep : SweepPlan{};
  const std::string what = table ? a.file + ": [sweep]" : a.file;
  if (!a.axes.empty()) {
    std::vector<SweepAxis> kept;
    for (const SweepAxis& ax : plan.axes)
      if (ax.kind == SweepAxis::Kind::kSeed) kept.push_back(ax);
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
    std::vector<SweepAxis> kept;
    for (const SweepAxis& ax : plan.axes)
      if (ax.kind != SweepAxis::Kind::kSeed) kept.push_back(ax);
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

  SweepOptions options;
  options.threads = a.threads;
  options.max_time = a.max_time;
  options.offset = static_cast<std::size_t>(ranks.rank());
  options.stride = static_cast<std::size_t>(ranks.size());
  const bool tty = isatty(STDERR_FILENO) == 1;
  const auto start = std::chrono::steady_clock::now();
  const std::string share = ranks.size() > 1 ? fmt::format(" (rank 0's share of {} ranks)", ranks.size()) : "";
  if (!a.quiet && tty && ranks.rank() == 0)
    options.progress = [start, share](std::size_t done, std::size_t all) {
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      const double rate = s > 0.0 ? static_cast<double>(done) / s : 0.0;
      const double eta = rate > 0.0 ? static_cast<double>(all - done) / rate : 0.0;
      fmt::print(stderr, "\rsdre sweep: {}/{} points{}, {:.1f}/s, ETA {:.0f} s   ", done, all, share, rate, eta);
      if (done == all) fmt::print(stderr, "\n");
    };
  const std::string source = a.file;
  SweepResult result;
  std::exception_ptr failure;
  try {
    result = RunSweep(
      base, plan,
      [&](const std::vector<std::pair<std::string, double>>& constants) {
        Scenario sc = ParseScenario(text, source, constants);
        settings(sc);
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

  // The table on stdout: one line per controller.
  const std::string summary = SweepSummaryJson(result, plan, base.name);
  const nlohmann::json j = nlohmann::json::parse(summary);
  fmt::print("sweep of {}: {} points x {} controllers, {}{} threads, {:.2f} s{}\n", base.name, result.points.size(),
             result.controllers.size(), ranks.size() > 1 ? fmt::format("{} ranks x ", ranks.size()) : "",
             result.threads, result.wall_s,
             result.not_run ? fmt::format(" ({} points not run: the time budget)", result.not_run) : "");
  for (const std::string& c : result.controllers) {
    const auto& s = j["controllers"][c];
    const auto show = [](const nlohmann::json& v) { return v.is_null() ? std::string("-") : fmt::format("{:.6g}", v.get<double>()); };
    fmt::print("  {:<14} regulated {:>6.1f} %  converging {:>5}  cost mean {}  std {}  min {}  max {}\n", c,
               100.0 * s["fraction_regulated"].get<double>(), s["converging"].get<long>(), show(s["cost_mean"]),
               show(s["cost_std"]), show(s["cost_min"]), show(s["cost_max"]));
  }
  if (!a.out.empty()) {
    const SweepFilesResult written =
        WriteSweepFiles(a.out, result, plan, base, ranks.size(), a.no_figures ? std::nullopt : std::optional(plot));
    std::string figures;
    for (const auto& f : written.plots.files)
      if (f.extension() == ".png") figures += ", " + f.filename().string();
    if (!written.plots.warning.empty()) fmt::print(stderr, "sdre: warning: {}\n", OneLine(written.plots.warning));
    fmt::print("wrote {}: sweep.csv, timing.csv, summary.json, run.json{}{}\n", a.out, figures,
               written.removed.empty() ? std::string()
                                       : fmt::format(" (removed {} file(s) of the earlier run there)", written.removed.size()));
  }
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
  sub->add_option("--t-final", a->t_final, "Final time of every run");
  sub->add_option("--rel-tol", a->rel_tol, "ode45 RelTol of every run, in (0, 1)")->check(CLI::Range(1e-14, 0.999));
  sub->add_option("--abs-tol", a->abs_tol, "ode45 AbsTol of every run (all states)")->check(PositiveNumberBelow());
  sub->add_flag("--no-figures", a->no_figures, "Write the data files only");
  AddFigureOptions(sub, a->figure_size, a->no_title,
                   "Size of the figures in pixels: a region map is WIDTH x WIDTH, a cost map WIDTH x 4/5 WIDTH, the "
                   "cost line of one axis WIDTH x 3/5 HEIGHT");
  sub->add_flag("--no-table", a->no_table, "Leave the scenario's [sweep] table out: only the flags' axes");
  return [a]() { return RunSweepRanked(*a); };
}

}  // namespace sdre::cli
