#pragma once
/// @file
/// Many runs of one scenario: a grid (or random samples) over initial-state components, constants
/// of the scenario file and IRL seeds; each point one RunScenario() exactly as `sdre run` does it
/// with that x0, constant and seed. Points run in parallel; the results do not depend on the
/// number of threads (each point carries its own seed, and rows are kept in point order).
#include <sdre/io/plot.hpp>
#include <sdre/io/scenario.hpp>
#include <sdre/io/sweep_plan.hpp>

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace sdre {

/// Resolves axis names against the scenario (state, [constants] name, or "seed") and sorts the
/// axes into their order. @throws SweepError naming `what` for an unknown name, a repeated axis,
/// a seed axis without an irl_sdre controller, or too many points.
void ResolveSweep(SweepPlan& plan, const Scenario& scenario, const std::string& what,
                  const std::string& what_controllers);
inline void ResolveSweep(SweepPlan& plan, const Scenario& scenario, const std::string& what) {
  ResolveSweep(plan, scenario, what, what);
}

/// How a run ended, as a sweep reports it: the run's status, except that a not_regulated run
/// still converging at t_final is "converging" (Run::converging: the rule for regulated finds the
/// maxima of ||x|| over the last half never rising and falling clearly, but the last window still
/// above regulation_trend_multiple x the tolerance; an envelope, so that a spiral into the origin
/// counts although ||x|| rises and falls within each turn).
std::string SweepOutcome(const Run& run);

/// One row: one point and one controller.
struct SweepRow {
  std::size_t point = 0;
  std::string controller;
  std::string status;   ///< RunStatus name, or "invalid_point" (the point's scenario was refused), "not_run"
  std::string outcome;  ///< SweepOutcome(), or status for rows without a run
  std::string cause;    ///< the run's cause ("none"), or why the point did not run
  double cost_trapz = 0.0, cost = 0.0, t_end = 0.0, x_end_norm = 0.0;
  std::string cost_status;  ///< CostStatus name of a run ("in_doubt": cost may be > 1 % off); empty without a run
  long rhs_evaluations = 0, accepted_steps = 0, rejected_steps = 0, gain_updates = 0;
  double time_s = 0.0;  ///< wall time of the run (not in sweep.csv: it differs between runs)
  std::string message;  ///< one line, for rows that are not regulated
};

struct SweepResult {
  std::vector<std::string> axis_names;
  std::vector<std::string> controllers;
  std::vector<std::vector<double>> points;  ///< axis values of each point
  std::vector<SweepRow> rows;               ///< point-major, controllers in order
  std::size_t not_run = 0;                  ///< points the time budget left out
  double wall_s = 0.0;
  int threads = 1;
};

struct SweepOptions {
  int threads = 0;        ///< 0: all cores
  double max_time = 0.0;  ///< wall-clock budget in seconds; 0: none. Points not started are not_run.
  /// Called after each point with (points done, points in all); from the worker threads, serialized.
  std::function<void(std::size_t, std::size_t)> progress;
  /// Run only the points p with p % stride == offset (the others are left empty): a rank's share.
  std::size_t offset = 0, stride = 1;
};

/// Runs the sweep. `make_point` gives the scenario of a point with the given constant values
/// (name, value) — re-read from the file, so that derived settings follow; it may throw
/// ScenarioError, which makes the point's rows invalid_point. Never throws for a point's failure.
/// @throws std::invalid_argument for invalid options.
SweepResult RunSweep(const Scenario& base, const SweepPlan& plan,
                     const std::function<Scenario(const std::vector<std::pair<std::string, double>>&)>& make_point,
                     const SweepOptions& options);

/// sweep.csv: a header, then one row per point and controller in point order; numbers with 17
/// significant digits, so that two sweeps can be compared byte for byte.
std::string SweepCsv(const SweepResult& result);
/// timing.csv: point, controller, time_s.
std::string SweepTimingCsv(const SweepResult& result);
/// summary.json: per controller the fraction regulated (and converging), cost statistics over the
/// regulated points, the costliest and the first failing points; the plan. Nothing that depends on
/// the machine or the thread count (the wall time is in SweepRunJson), so that two sweeps of the
/// same plan give the same file.
std::string SweepSummaryJson(const SweepResult& result, const SweepPlan& plan, const std::string& scenario_name);
/// run.json: how the sweep ran (wall and CPU time of the runs, threads, ranks, points run).
std::string SweepRunJson(const SweepResult& result, int ranks);

/// What WriteSweepFiles() did.
struct SweepFilesResult {
  std::vector<std::string> files;    ///< the file names written into the folder, sorted
  std::vector<std::string> removed;  ///< files of an earlier sweep (or run) there that this one did not write again
  PlotResult plots;                  ///< the figures' result (paths in the folder); not drawn without figures
};

/// Writes a sweep's files into `dir` through an OutputFolder (sdre/io/output.hpp), as WriteReport
/// writes a run's: sweep.csv, timing.csv, run.json (SweepRunJson(result, ranks)), the figures when
/// `figures` is given (WriteSweepFigures()), and summary.json (SweepSummaryJson()) last; the files
/// of the earlier sweep or run in dir that this one does not write are removed, the user's others
/// left alone. @throws WriteError naming the path; std::invalid_argument as WriteSweepFigures().
SweepFilesResult WriteSweepFiles(const std::filesystem::path& dir, const SweepResult& result, const SweepPlan& plan,
                                 const Scenario& base, int ranks, const std::optional<PlotOptions>& figures);

/// The nominal value of each axis: the scenario's x0 component, [constants] value, or the axis's
/// first value (the seed). The slices of WriteSweepFigures() go through it.
std::vector<double> SweepNominal(const SweepPlan& plan, const Scenario& base);
/// The sweep's figures in dir (gnuplot, as WriteFigures()): for one axis "cost" (cost against the
/// axis, every controller, the points not regulated marked); for two, per controller
/// "roa_<controller>" (the outcome of every point, a legend of the outcomes with their counts)
/// and "cost_<controller>" (the cost of the regulated points as a colour map); for more, the same
/// for each pair of the first four axes ("roa_<controller>_<a>_<b>") through the nominal values of
/// the others (SweepNominal(plan, base); sampled axes are projected instead).
/// A state axis is labelled with the scenario's state label (its unit included) as the initial
/// state, "initial p [mm]". A map's axes are scaled equally only when both are states of the
/// same unit (detail::LabelUnit; none counts as one) whose spans differ by less than a factor 3;
/// otherwise each axis spans its own range over a square plot area, so that [-9, 9] mm against
/// [-400, 400] mm/s is a square, not a sliver. Sizes: options.width_px wide, a region map as
/// high, a cost map 4/5 of it, the line plot 3/5 options.height_px.
PlotResult WriteSweepFigures(const std::filesystem::path& dir, const SweepResult& result, const SweepPlan& plan,
                             const Scenario& base, const PlotOptions& options = {});

namespace detail {
/// The figures WriteSweepFigures() draws, as scripts (exposed for its tests).
/// @throws std::invalid_argument when the plan and the result do not match.
std::vector<GnuplotFigure> SweepFigures(const SweepResult& result, const SweepPlan& plan, const Scenario& base,
                                        const PlotOptions& options);
}  // namespace detail

}  // namespace sdre
