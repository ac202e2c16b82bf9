#include <sdre/io/sweep.hpp>

#include <sdre/control/random.hpp>
#include <sdre/control/registry.hpp>
#include <sdre/io/number_format.hpp>
#include <sdre/io/output.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <atomic>
#include <charconv>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <mutex>
#include <numeric>
#include <sstream>
#include <optional>

#include "parallel.hpp"

namespace sdre {
namespace {

std::string Num(double v) { return FormatNumber(v, number_format::kExactUnsignedNan); }

bool ParseDouble(const std::string& text, double& v) {
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, v);
  return ec == std::errc() && ptr == end && std::isfinite(v);
}

bool ParseCount(const std::string& text, long long& v) {
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, v);
  return ec == std::errc() && ptr == end;
}

std::vector<std::string> Split(const std::string& s, char c) {
  std::vector<std::string> out;
  std::string item;
  std::stringstream ss(s);
  while (std::getline(ss, item, c)) out.push_back(item);
  if (!s.empty() && s.back() == c) out.push_back("");
  return out;
}

// A uniform double in [0, 1) from (seed, point, axis): splitmix64 steps over the three words.
double Uniform(std::uint64_t seed, std::uint64_t point, std::uint64_t axis) {
  const std::uint64_t z = SplitMix64(SplitMix64(SplitMix64(seed) ^ point) ^ axis);
  return static_cast<double>(z >> 11) * 0x1.0p-53;
}

int AxisRank(SweepAxis::Kind k) { return k == SweepAxis::Kind::kState ? 0 : k == SweepAxis::Kind::kConstant ? 1 : 2; }

std::string JoinNames(const std::vector<std::string>& names) {
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i) out += (i ? ", " : "") + names[i];
  return out;
}

}  // namespace

std::size_t SweepPlan::Points() const {
  std::size_t seeds = 1, grid = 1;
  for (const SweepAxis& a : axes) {
    if (a.kind == SweepAxis::Kind::kSeed) seeds = a.values.size();
    else grid *= a.values.size();
  }
  return samples > 0 ? samples * seeds : grid * seeds;
}

std::vector<double> SweepPlan::PointValues(std::size_t p) const {
  std::vector<double> v(axes.size());
  if (samples > 0) {
    std::size_t seeds = 1;
    for (const SweepAxis& a : axes)
      if (a.kind == SweepAxis::Kind::kSeed) seeds = a.values.size();
    const std::size_t sample = p / seeds, seed_index = p % seeds;
    for (std::size_t i = 0; i < axes.size(); ++i) {
      const SweepAxis& a = axes[i];
      if (a.kind == SweepAxis::Kind::kSeed) v[i] = a.values[seed_index];
      else v[i] = a.from + (a.to - a.from) * Uniform(sample_seed, sample, i);
    }
    return v;
  }
  // The grid, the first axis slowest (as nested loops in axis order).
  for (std::size_t i = axes.size(); i-- > 0;) {
    const std::size_t k = axes[i].values.size();
    v[i] = axes[i].values[p % k];
    p /= k;
  }
  return v;
}

SweepAxis GridAxis(const std::string& name, double from, double to, long long points, const std::string& what) {
  if (!std::isfinite(from) || !std::isfinite(to)) throw SweepError(what + ": FROM and TO must be finite numbers");
  if (points < 1) throw SweepError(what + ": POINTS must be >= 1, got " + std::to_string(points));
  if (points > 1 && !(from < to)) throw SweepError(what + ": FROM must be < TO, got " + Num(from) + " and " + Num(to));
  if (points > 100000000) throw SweepError(what + ": more than 10^8 points on one axis");
  SweepAxis axis;
  axis.name = name;
  axis.from = from;
  axis.to = points == 1 ? from : to;
  axis.values.reserve(static_cast<std::size_t>(points));
  for (long long i = 0; i < points; ++i)
    axis.values.push_back(points == 1 ? from
                          : i == points - 1
                              ? to
                              : from + (to - from) * static_cast<double>(i) / static_cast<double>(points - 1));
  return axis;
}

SweepAxis SeedAxis(long long a, long long b, const std::string& what) {
  if (a < 0 || b < a) throw SweepError(what + ": expected seeds A..B with 0 <= A <= B, got " + std::to_string(a) + ".." + std::to_string(b));
  if (b - a >= 100000000) throw SweepError(what + ": more than 10^8 seeds");
  SweepAxis axis;
  axis.name = "seed";
  axis.kind = SweepAxis::Kind::kSeed;
  for (long long s = a; s <= b; ++s) axis.values.push_back(static_cast<double>(s));
  axis.from = static_cast<double>(a);
  axis.to = static_cast<double>(b);
  return axis;
}

SweepAxis ParseAxisRange(const std::string& name, const std::string& range, const std::string& what) {
  const std::vector<std::string> parts = Split(range, ':');
  const std::string shown = what + ": '" + name + "=" + range + "'";
  if (name == "seed") {
    long long a = 0, b = 0;
    if (parts.size() != 2 || !ParseCount(parts[0], a) || !ParseCount(parts[1], b))
      throw SweepError(shown + ": expected the seeds as A:B, two whole numbers");
    return SeedAxis(a, b, shown);
  }
  double from = 0.0, to = 0.0;
  long long points = 0;
  if (parts.size() != 3 || !ParseDouble(parts[0], from) || !ParseDouble(parts[1], to) || !ParseCount(parts[2], points))
    throw SweepError(shown + ": expected FROM:TO:POINTS (two finite numbers and a whole number)");
  return GridAxis(name, from, to, points, shown);
}

void ResolveSweep(SweepPlan& plan, const Scenario& sc, const std::string& what, const std::string& what_controllers) {
  const std::vector<std::string> states = sc.model.StateNames();
  std::vector<std::string> constants;
  for (const auto& [k, v] : sc.constants) constants.push_back(k);
  if (plan.axes.empty()) throw SweepError(what + ": no axis to sweep (give --axis NAME=FROM:TO:POINTS or --seeds A:B)");
  for (SweepAxis& a : plan.axes) {
    if (a.values.empty()) throw SweepError(what + ": axis '" + a.name + "' has no values");
    if (a.name == "seed") {
      a.kind = SweepAxis::Kind::kSeed;
      for (double v : a.values)
        if (!(v >= 0.0 && v == std::floor(v) && v < 1.8e19))
          throw SweepError(what + ": seed " + Num(v) + " is not a whole number >= 0");
      continue;
    }
    const auto s = std::find(states.begin(), states.end(), a.name);
    if (s != states.end()) {
      a.kind = SweepAxis::Kind::kState;
      a.state = static_cast<int>(s - states.begin());
    } else if (sc.constants.count(a.name) != 0) {
      a.kind = SweepAxis::Kind::kConstant;
    } else {
      throw SweepError(what + ": unknown axis '" + a.name + "': not a state (" + JoinNames(states) + "), a constant of [constants] (" +
                       (constants.empty() ? std::string("the scenario has none") : JoinNames(constants)) + ") or seed");
    }
    for (double v : a.values)
      if (!std::isfinite(v)) throw SweepError(what + ": axis '" + a.name + "' has a value that is not finite");
  }
  std::stable_sort(plan.axes.begin(), plan.axes.end(), [](const SweepAxis& x, const SweepAxis& y) {
    if (AxisRank(x.kind) != AxisRank(y.kind)) return AxisRank(x.kind) < AxisRank(y.kind);
    if (x.kind == SweepAxis::Kind::kState) return x.state < y.state;
    return x.name < y.name;
  });
  for (std::size_t i = 1; i < plan.axes.size(); ++i)
    if (plan.axes[i].name == plan.axes[i - 1].name) throw SweepError(what + ": axis '" + plan.axes[i].name + "' is given twice");
  if (plan.samples > 0)
    for (const SweepAxis& a : plan.axes)
      if (a.kind != SweepAxis::Kind::kSeed && !(a.from < a.to))
        throw SweepError(what + ": samples need a box: axis '" + a.name + "' spans no interval (FROM < TO)");
  // Points, without overflow.
  long double count = plan.samples > 0 ? static_cast<long double>(plan.samples) : 1.0L;
  for (const SweepAxis& a : plan.axes)
    if (plan.samples == 0 || a.kind == SweepAxis::Kind::kSeed) count *= static_cast<long double>(a.values.size());
  if (count > static_cast<long double>(plan.max_points) && !plan.force)
    throw SweepError(what + ": " + Num(static_cast<double>(count)) + " points exceed the limit of " +
                     std::to_string(plan.max_points) + " (raise it with --max-points N, or give --force)");
  if (count > 1e12L) throw SweepError(what + ": " + Num(static_cast<double>(count)) + " points: more than 10^12");
  // The controllers: the selection must exist, and a seed axis needs an irl_sdre controller.
  std::vector<std::string> names;
  for (const ControllerSpec& spec : sc.controllers) names.push_back(ControllerName(spec));
  for (const std::string& c : plan.controllers)
    if (FindController(c) == nullptr)
      throw SweepError(what_controllers + ": unknown controller '" + c + "'; known: " + ControllerNameList());
  const std::vector<std::string>& run = plan.controllers.empty() ? names : plan.controllers;
  const bool seeded = std::any_of(plan.axes.begin(), plan.axes.end(), [](const SweepAxis& a) { return a.kind == SweepAxis::Kind::kSeed; });
  const auto has_seed = [](const ControllerEntry& e) { return e.seed != nullptr; };
  if (seeded && std::none_of(run.begin(), run.end(), [&](const std::string& c) { return has_seed(*FindController(c)); }))
    throw SweepError(what_controllers + ": a seed axis needs the " + ControllerNamesWhere(has_seed) +
                     " controller, and the sweep runs " + JoinNames(run));
}

std::string SweepOutcome(const Run& run) {
  // The run's own rule decides (sdre/sim/regulation.hpp), so the outcome never contradicts its verdict.
  return run.status == RunStatus::kNotRegulated && run.converging ? "converging" : ToString(run.status);
}

namespace {

using MakePoint = std::function<Scenario(const std::vector<std::pair<std::string, double>>&)>;

/// The plan's controllers, with a scenario's own settings of them (the registry's defaults for
/// one the scenario does not list); a constant's point takes them from its re-read file.
std::vector<ControllerSpec> SelectControllers(const SweepPlan& plan, const std::vector<ControllerSpec>& own) {
  if (plan.controllers.empty()) return own;
  std::vector<ControllerSpec> out;
  for (const std::string& name : plan.controllers) {
    bool found = false;
    for (const ControllerSpec& s : own)
      if (ControllerName(s) == name) {
        out.push_back(s);
        found = true;
      }
    if (!found) out.push_back(FindController(name)->defaults);
  }
  return out;
}

/// A run's row of sweep.csv.
void FillRow(const Run& run, SweepRow& row) {
  row.status = ToString(run.status);
  row.outcome = SweepOutcome(run);
  row.cause = ToString(run.cause);
  row.cost_trapz = run.cost_trapz;
  row.cost = run.cost;
  row.cost_status = NameOf(run.cost_status);
  row.t_end = run.t_end;
  row.x_end_norm = run.x_end.size() ? run.x_end.norm() : std::numeric_limits<double>::quiet_NaN();
  row.rhs_evaluations = run.stats.rhs_evaluations;
  row.accepted_steps = run.stats.accepted_steps;
  row.rejected_steps = run.stats.rejected_steps;
  row.gain_updates = run.stats.gain_updates;
  row.time_s = run.time_s;
  if (run.status != RunStatus::kRegulated) row.message = run.message;
}

/// What every point of one sweep shares: the plan, the scenario, the controllers, the clock.
/// Run(j) runs the rank's j-th point into its own slots of the result (threads write disjoint
/// rows, so the files do not depend on which thread ran a point).
class PointRunner {
 public:
  PointRunner(const Scenario& base, const SweepPlan& plan, const MakePoint& make_point, const SweepOptions& options,
              SweepResult* result)
      : base_(base), plan_(plan), make_point_(make_point), options_(options), result_(result),
        specs_(SelectControllers(plan, base.controllers)),
        by_constant_(std::any_of(plan.axes.begin(), plan.axes.end(),
                                 [](const SweepAxis& a) { return a.kind == SweepAxis::Kind::kConstant; })),
        start_(std::chrono::steady_clock::now()) {}

  const std::vector<ControllerSpec>& specs() const { return specs_; }
  std::chrono::steady_clock::time_point start() const { return start_; }
  /// The points of this rank (p = offset, offset + stride, ...).
  std::size_t Mine(std::size_t points) const {
    return points > options_.offset ? (points - options_.offset + options_.stride - 1) / options_.stride : 0;
  }
  /// Runs point p (its rows stay not_run when the time budget is spent); false when it did not run.
  bool Run(std::size_t p) const;

 private:
  double Elapsed() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(); }
  void MarkRows(SweepRow* rows, const std::string& status, const std::string& cause, const std::string& message) const;
  std::optional<Scenario> PointScenario(const std::vector<double>& values, SweepRow* rows) const;
  void ApplyAxes(const std::vector<double>& values, Scenario& sc) const;

  const Scenario& base_;
  const SweepPlan& plan_;
  const MakePoint& make_point_;
  const SweepOptions& options_;
  SweepResult* result_;
  std::vector<ControllerSpec> specs_;
  bool by_constant_;
  std::chrono::steady_clock::time_point start_;
};

void PointRunner::MarkRows(SweepRow* rows, const std::string& status, const std::string& cause,
                           const std::string& message) const {
  for (std::size_t c = 0; c < specs_.size(); ++c) {
    rows[c].status = rows[c].outcome = status;
    rows[c].cause = cause;
    rows[c].message = message;
  }
}

/// The point's scenario: the base, or for a constant's point the file read again with that value
/// (nothing when the file refuses it: the rows are invalid_point).
std::optional<Scenario> PointRunner::PointScenario(const std::vector<double>& values, SweepRow* rows) const {
  if (!by_constant_) {
    Scenario sc = base_;
    sc.controllers = specs_;
    return sc;
  }
  std::vector<std::pair<std::string, double>> constants;
  for (std::size_t i = 0; i < plan_.axes.size(); ++i)
    if (plan_.axes[i].kind == SweepAxis::Kind::kConstant) constants.emplace_back(plan_.axes[i].name, values[i]);
  try {
    Scenario sc = make_point_(constants);
    sc.controllers = SelectControllers(plan_, sc.controllers);
    return sc;
  } catch (const std::invalid_argument& e) {
    MarkRows(rows, "invalid_point", "scenario", e.what());
    return std::nullopt;
  }
}

/// The point's x0 components and seed, and what is left of the time budget.
void PointRunner::ApplyAxes(const std::vector<double>& values, Scenario& sc) const {
  for (std::size_t i = 0; i < plan_.axes.size(); ++i) {
    const SweepAxis& a = plan_.axes[i];
    if (a.kind == SweepAxis::Kind::kState) sc.sim.x0(a.state) = values[i];
    if (a.kind == SweepAxis::Kind::kSeed)
      for (ControllerSpec& s : sc.controllers)
        SetSeed(s, static_cast<std::uint64_t>(values[i]));
  }
  if (options_.max_time > 0.0) {
    const double budget = std::max(options_.max_time - Elapsed(), 1e-3);
    sc.sim.max_time = sc.sim.max_time > 0.0 ? std::min(sc.sim.max_time, budget) : budget;
  }
}

bool PointRunner::Run(std::size_t p) const {
  const std::size_t nc = specs_.size();
  const std::vector<double> values = plan_.PointValues(p);
  result_->points[p] = values;
  SweepRow* rows = &result_->rows[p * nc];
  for (std::size_t c = 0; c < nc; ++c) {
    rows[c].point = p;
    rows[c].controller = result_->controllers[c];
  }
  if (options_.max_time > 0.0 && Elapsed() >= options_.max_time) {
    MarkRows(rows, "not_run", "", "");
    return false;
  }
  std::optional<Scenario> sc = PointScenario(values, rows);
  if (!sc) return true;
  ApplyAxes(values, *sc);
  for (std::size_t c = 0; c < nc; ++c) {
    try {
      FillRow(Simulate(sc->model, sc->controllers[c], sc->sim), rows[c]);
    } catch (const std::invalid_argument& e) {
      // Settings that do not fit this point (an x0 outside the state limit, ...).
      rows[c].status = rows[c].outcome = "invalid_point";
      rows[c].cause = "settings";
      rows[c].message = e.what();
    }
  }
  return true;
}

}  // namespace

SweepResult RunSweep(const Scenario& base, const SweepPlan& plan, const MakePoint& make_point,
                     const SweepOptions& options) {
  if (options.threads < 0) throw std::invalid_argument("sweep: threads must be >= 0, got " + std::to_string(options.threads));
  if (!(options.max_time >= 0.0)) throw std::invalid_argument("sweep: max_time must be >= 0");
  if (options.stride < 1 || options.offset >= options.stride) throw std::invalid_argument("sweep: offset must be < stride");
  SweepResult result;
  const PointRunner runner(base, plan, make_point, options, &result);
  for (const SweepAxis& a : plan.axes) result.axis_names.push_back(a.name);
  for (const ControllerSpec& s : runner.specs()) result.controllers.push_back(ControllerName(s));
  const std::size_t points = plan.Points(), mine = runner.Mine(points);
  result.points.resize(points);
  result.rows.resize(points * runner.specs().size());
  result.threads = detail::WorkerCount(options.threads, points);
  std::atomic<std::size_t> done{0}, skipped{0};
  std::mutex progress_mutex;
  detail::ParallelFor(mine, result.threads, [&](std::size_t j) {
    if (!runner.Run(options.offset + j * options.stride)) {
      skipped.fetch_add(1);
      return;
    }
    const std::size_t d = done.fetch_add(1) + 1;
    if (options.progress) {
      const std::lock_guard<std::mutex> lock(progress_mutex);
      options.progress(d, mine);
    }
  });
  result.not_run = skipped.load();
  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - runner.start()).count();
  return result;
}

std::string SweepCsv(const SweepResult& r) {
  std::string out = "point";
  for (const std::string& a : r.axis_names) out += "," + a;
  out += ",controller,status,outcome,cause,cost_trapz,cost,cost_status,t_end,x_end_norm,rhs_evaluations,"
         "accepted_steps,rejected_steps,gain_updates\n";
  for (const SweepRow& row : r.rows) {
    if (row.status.empty()) continue;  // another rank's point
    out += std::to_string(row.point);
    for (double v : r.points[row.point]) out += "," + Num(v);
    out += "," + row.controller + "," + row.status + "," + row.outcome + "," + row.cause;
    const bool ran = row.status != "not_run" && row.status != "invalid_point";
    if (ran) {
      for (double v : {row.cost_trapz, row.cost}) out.append(",").append(Num(v));
      out.append(",").append(row.cost_status);
      for (double v : {row.t_end, row.x_end_norm}) out.append(",").append(Num(v));
      for (long v : {row.rhs_evaluations, row.accepted_steps, row.rejected_steps, row.gain_updates})
        out.append(",").append(std::to_string(v));
    } else {
      out += ",,,,,,,,,";
    }
    out += "\n";
  }
  return out;
}

std::string SweepTimingCsv(const SweepResult& r) {
  std::string out = "point,controller,time_s\n";
  for (const SweepRow& row : r.rows)
    if (!row.status.empty() && row.status != "not_run" && row.status != "invalid_point")
      out += std::to_string(row.point) + "," + row.controller + "," + Num(row.time_s) + "\n";
  return out;
}

namespace {

using nlohmann::ordered_json;

ordered_json NumberOrNull(double v) { return std::isfinite(v) ? ordered_json(v) : ordered_json(nullptr); }

ordered_json AxesJson(const SweepPlan& plan) {
  ordered_json axes = ordered_json::array();
  for (const SweepAxis& a : plan.axes) {
    ordered_json ax;
    ax["name"] = a.name;
    ax["kind"] = a.kind == SweepAxis::Kind::kState ? "state" : a.kind == SweepAxis::Kind::kConstant ? "constant" : "seed";
    ax["points"] = a.values.size();
    ax["from"] = a.from;
    ax["to"] = a.to;
    axes.push_back(ax);
  }
  return axes;
}

/// One controller's rows that ran, by outcome, in point order.
struct OutcomeRows {
  std::vector<const SweepRow*> regulated, failing;
  std::size_t ran = 0, converging = 0;
  std::map<std::string, std::size_t> outcomes;
};

OutcomeRows RowsOf(const SweepResult& r, std::size_t c) {
  OutcomeRows o;
  const std::size_t nc = r.controllers.size();
  for (std::size_t p = 0; p < r.points.size(); ++p) {
    const SweepRow& row = r.rows[p * nc + c];
    if (row.status.empty() || row.status == "not_run") continue;
    ++o.ran;
    ++o.outcomes[row.outcome];
    if (row.outcome == "regulated") o.regulated.push_back(&row);
    else if (row.outcome == "converging") ++o.converging;
    else o.failing.push_back(&row);
  }
  return o;
}

/// The cost statistics over `costed` into s: mean, sample standard deviation (Welford, in point
/// order), least, largest, the trapz cost's mean.
void CostStatistics(const std::vector<const SweepRow*>& costed, ordered_json& s) {
  double mean = 0.0, m2 = 0.0, lo = std::numeric_limits<double>::infinity(), hi = -lo, tmean = 0.0;
  std::size_t k = 0;
  for (const SweepRow* row : costed) {
    ++k;
    const double d = row->cost - mean;
    mean += d / static_cast<double>(k);
    m2 += d * (row->cost - mean);
    lo = std::min(lo, row->cost);
    hi = std::max(hi, row->cost);
    tmean += (row->cost_trapz - tmean) / static_cast<double>(k);
  }
  s["cost_mean"] = k ? NumberOrNull(mean) : ordered_json(nullptr);
  s["cost_std"] = k > 1 ? NumberOrNull(std::sqrt(m2 / static_cast<double>(k - 1))) : ordered_json(nullptr);
  s["cost_min"] = k ? NumberOrNull(lo) : ordered_json(nullptr);
  s["cost_max"] = k ? NumberOrNull(hi) : ordered_json(nullptr);
  s["cost_trapz_mean"] = k ? NumberOrNull(tmean) : ordered_json(nullptr);
}

ordered_json PointJson(const SweepResult& r, const SweepRow& row) {
  ordered_json pj;
  pj["point"] = row.point;
  for (std::size_t i = 0; i < r.axis_names.size(); ++i) pj[r.axis_names[i]] = r.points[row.point][i];
  pj["outcome"] = row.outcome;
  if (!row.cause.empty()) pj["cause"] = row.cause;
  pj["cost"] = NumberOrNull(row.cost);
  pj["cost_status"] = row.cost_status;
  return pj;
}

/// The first five of `rows` as points, each with `extra` added.
template <typename Extra>
ordered_json FirstFive(const SweepResult& r, const std::vector<const SweepRow*>& rows, Extra extra) {
  ordered_json out = ordered_json::array();
  for (std::size_t i = 0; i < std::min<std::size_t>(5, rows.size()); ++i) {
    ordered_json pj = PointJson(r, *rows[i]);
    extra(*rows[i], pj);
    out.push_back(pj);
  }
  return out;
}

ordered_json ControllerSummary(const SweepResult& r, std::size_t c) {
  const OutcomeRows o = RowsOf(r, c);
  ordered_json s;
  s["points_run"] = o.ran;
  s["regulated"] = o.regulated.size();
  s["converging"] = o.converging;
  s["fraction_regulated"] = o.ran ? static_cast<double>(o.regulated.size()) / static_cast<double>(o.ran) : 0.0;
  s["outcomes"] = o.outcomes;
  // The cost statistics are over the regulated points whose cost is not in doubt (CostStatus):
  // a figure that may be more than 1 % off is counted and listed, not averaged in.
  std::vector<const SweepRow*> costed, doubtful;
  for (const SweepRow* row : o.regulated) (row->cost_status == "in_doubt" ? doubtful : costed).push_back(row);
  s["cost_points"] = costed.size();
  s["cost_in_doubt"] = doubtful.size();
  CostStatistics(costed, s);
  std::vector<const SweepRow*> costliest = costed;
  std::stable_sort(costliest.begin(), costliest.end(), [](const SweepRow* a, const SweepRow* b) { return a->cost > b->cost; });
  s["costliest_regulated"] = FirstFive(r, costliest, [](const SweepRow&, ordered_json&) {});
  s["first_cost_in_doubt"] =
      FirstFive(r, doubtful, [](const SweepRow& row, ordered_json& pj) { pj["cost_trapz"] = NumberOrNull(row.cost_trapz); });
  s["first_not_regulated"] = FirstFive(r, o.failing, [](const SweepRow& row, ordered_json& pj) { pj["message"] = row.message; });
  return s;
}

}  // namespace

std::string SweepSummaryJson(const SweepResult& r, const SweepPlan& plan, const std::string& scenario_name) {
  ordered_json j;
  j["scenario"] = scenario_name;
  j["axes"] = AxesJson(plan);
  if (plan.samples > 0) {
    j["samples"] = plan.samples;
    j["sample_seed"] = plan.sample_seed;
  }
  j["points"] = r.points.size();
  j["not_run"] = r.not_run;
  ordered_json controllers = ordered_json::object();
  for (std::size_t c = 0; c < r.controllers.size(); ++c) controllers[r.controllers[c]] = ControllerSummary(r, c);
  j["controllers"] = controllers;
  return j.dump(2) + "\n";
}

std::string SweepRunJson(const SweepResult& r, int ranks) {
  nlohmann::ordered_json j;
  double run_s = 0.0;
  std::size_t runs = 0;
  for (const SweepRow& row : r.rows)
    if (!row.status.empty() && row.status != "not_run" && row.status != "invalid_point") {
      run_s += row.time_s;
      ++runs;
    }
  j["wall_s"] = r.wall_s;
  j["runs"] = runs;
  j["runs_time_s"] = run_s;
  j["threads_per_rank"] = r.threads;
  j["ranks"] = ranks;
  j["not_run"] = r.not_run;
  return j.dump(2) + "\n";
}

SweepFilesResult WriteSweepFiles(const std::filesystem::path& dir, const SweepResult& result, const SweepPlan& plan,
                                 const Scenario& base, int ranks, const std::optional<PlotOptions>& figures) {
  OutputFolder folder(dir);
  folder.Write("sweep.csv", SweepCsv(result));
  folder.Write("timing.csv", SweepTimingCsv(result));
  folder.Write("run.json", SweepRunJson(result, ranks));
  SweepFilesResult written;
  if (figures) written.plots = WriteSweepFigures(folder.staging(), result, plan, base, *figures);
  for (std::filesystem::path& f : written.plots.files) f = dir / f.filename();
  written.plots.warning = folder.Unstaged(written.plots.warning);
  const std::string summary = SweepSummaryJson(result, plan, base.name);
  const OutputFolder::Committed committed =
      folder.Commit("summary.json", [&summary](const std::vector<std::string>&) { return summary; });
  written.files = committed.files;
  written.removed = committed.removed;
  return written;
}

}  // namespace sdre
