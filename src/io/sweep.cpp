#include <sdre/io/sweep.hpp>

#include <sdre/control/registry.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <atomic>
#include <charconv>
#include <chrono>
#include <cmath>
#include <exception>
#include <limits>
#include <map>
#include <mutex>
#include <numeric>
#include <sstream>
#include <thread>

namespace sdre {
namespace {

std::string Num(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  const auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, 17);
  return ec == std::errc() ? std::string(buf, ptr) : std::to_string(v);
}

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
  auto mix = [](std::uint64_t z) {
    z += 0x9e3779b97f4a7c15ULL;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  };
  const std::uint64_t z = mix(mix(mix(seed) ^ point) ^ axis);
  return static_cast<double>(z >> 11) * 0x1.0p-53;
}

/// A run not regulated at t_final is "converging" when the peak of ||x|| over the last fifth of
/// the horizon is below this fraction of its peak over the fifth before.
constexpr double kConvergingRatio = 0.9;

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
  if (run.status != RunStatus::kNotRegulated) return ToString(run.status);
  const std::size_t k = run.t.size();
  if (k < 4 || run.x.size() != k) return ToString(run.status);
  // The envelope of ||x||: its peak over the last fifth of the horizon against its peak over the
  // fifth before. A decaying oscillation (a spiral into the origin) falls this way although ||x||
  // itself rises and falls within each period.
  const double t0 = run.t.front(), t1 = run.t.back();
  const double a = t0 + 0.6 * (t1 - t0), b = t0 + 0.8 * (t1 - t0);
  double before = 0.0, last = 0.0;
  std::size_t n_before = 0, n_last = 0;
  for (std::size_t j = 0; j < k; ++j) {
    if (run.t[j] < a) continue;
    const double nj = run.x[j].norm();
    if (!std::isfinite(nj)) return ToString(run.status);
    if (run.t[j] < b) {
      before = std::max(before, nj);
      ++n_before;
    } else {
      last = std::max(last, nj);
      ++n_last;
    }
  }
  if (n_before < 2 || n_last < 2) return ToString(run.status);
  return last < kConvergingRatio * before ? "converging" : ToString(run.status);
}

SweepResult RunSweep(const Scenario& base, const SweepPlan& plan,
                     const std::function<Scenario(const std::vector<std::pair<std::string, double>>&)>& make_point,
                     const SweepOptions& options) {
  if (options.threads < 0) throw std::invalid_argument("sweep: threads must be >= 0, got " + std::to_string(options.threads));
  if (!(options.max_time >= 0.0)) throw std::invalid_argument("sweep: max_time must be >= 0");
  if (options.stride < 1 || options.offset >= options.stride) throw std::invalid_argument("sweep: offset must be < stride");
  const auto start = std::chrono::steady_clock::now();
  SweepResult result;
  for (const SweepAxis& a : plan.axes) result.axis_names.push_back(a.name);
  // The plan's controllers, with a scenario's own settings of them (the registry's defaults for
  // one the scenario does not list); a constant's point takes them from its re-read file.
  const auto select = [&plan](const std::vector<ControllerSpec>& own) {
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
  };
  const std::vector<ControllerSpec> specs = select(base.controllers);
  for (const ControllerSpec& s : specs) result.controllers.push_back(ControllerName(s));
  const std::size_t points = plan.Points(), nc = specs.size();
  result.points.resize(points);
  result.rows.resize(points * nc);
  const bool by_constant = std::any_of(plan.axes.begin(), plan.axes.end(),
                                       [](const SweepAxis& a) { return a.kind == SweepAxis::Kind::kConstant; });
  unsigned hw = std::thread::hardware_concurrency();
  int threads = options.threads > 0 ? options.threads : static_cast<int>(hw > 0 ? hw : 1);
  threads = static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(threads), std::max<std::size_t>(points, 1)));
  result.threads = threads;

  std::atomic<std::size_t> next{0}, done{0}, skipped{0};
  std::mutex progress_mutex;
  std::exception_ptr failure;
  std::mutex failure_mutex;
  const auto deadline_reached = [&] {
    return options.max_time > 0.0 &&
           std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() >= options.max_time;
  };
  const std::size_t mine = points > options.offset ? (points - options.offset + options.stride - 1) / options.stride : 0;
  auto work = [&] {
    for (;;) {
      const std::size_t j = next.fetch_add(1);
      if (j >= mine) return;
      const std::size_t p = options.offset + j * options.stride;
      const std::vector<double> values = plan.PointValues(p);
      result.points[p] = values;
      SweepRow* rows = &result.rows[p * nc];
      for (std::size_t c = 0; c < nc; ++c) {
        rows[c].point = p;
        rows[c].controller = result.controllers[c];
      }
      if (deadline_reached()) {
        for (std::size_t c = 0; c < nc; ++c) rows[c].status = rows[c].outcome = "not_run";
        skipped.fetch_add(1);
        continue;
      }
      try {
        Scenario sc;
        if (by_constant) {
          std::vector<std::pair<std::string, double>> constants;
          for (std::size_t i = 0; i < plan.axes.size(); ++i)
            if (plan.axes[i].kind == SweepAxis::Kind::kConstant) constants.emplace_back(plan.axes[i].name, values[i]);
          try {
            sc = make_point(constants);
          } catch (const std::invalid_argument& e) {
            for (std::size_t c = 0; c < nc; ++c) {
              rows[c].status = rows[c].outcome = "invalid_point";
              rows[c].cause = "scenario";
              rows[c].message = e.what();
            }
            continue;
          }
        } else {
          sc = base;
        }
        sc.controllers = by_constant ? select(sc.controllers) : specs;
        for (std::size_t i = 0; i < plan.axes.size(); ++i) {
          const SweepAxis& a = plan.axes[i];
          if (a.kind == SweepAxis::Kind::kState) sc.sim.x0(a.state) = values[i];
          if (a.kind == SweepAxis::Kind::kSeed)
            for (ControllerSpec& s : sc.controllers) SetSeed(s, static_cast<std::uint64_t>(values[i]));
        }
        if (options.max_time > 0.0) {
          const double left =
              options.max_time - std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
          const double budget = std::max(left, 1e-3);
          sc.sim.max_time = sc.sim.max_time > 0.0 ? std::min(sc.sim.max_time, budget) : budget;
        }
        for (std::size_t c = 0; c < nc; ++c) {
          SweepRow& row = rows[c];
          try {
            const Run run = Simulate(sc.model, sc.controllers[c], sc.sim);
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
          } catch (const std::invalid_argument& e) {
            // Settings that do not fit this point (an x0 outside the state limit, ...).
            row.status = row.outcome = "invalid_point";
            row.cause = "settings";
            row.message = e.what();
          }
        }
      } catch (...) {
        std::lock_guard<std::mutex> lock(failure_mutex);
        if (!failure) failure = std::current_exception();
        next.store(mine);
        return;
      }
      const std::size_t d = done.fetch_add(1) + 1;
      if (options.progress) {
        std::lock_guard<std::mutex> lock(progress_mutex);
        options.progress(d, mine);
      }
    }
  };
  if (threads <= 1) work();
  else {
    std::vector<std::thread> pool;
    for (int i = 0; i < threads; ++i) pool.emplace_back(work);
    for (std::thread& t : pool) t.join();
  }
  if (failure) std::rethrow_exception(failure);
  result.not_run = skipped.load();
  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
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

std::string SweepSummaryJson(const SweepResult& r, const SweepPlan& plan, const std::string& scenario_name) {
  using nlohmann::ordered_json;
  auto number = [](double v) -> ordered_json { return std::isfinite(v) ? ordered_json(v) : ordered_json(nullptr); };
  ordered_json j;
  j["scenario"] = scenario_name;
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
  j["axes"] = axes;
  if (plan.samples > 0) {
    j["samples"] = plan.samples;
    j["sample_seed"] = plan.sample_seed;
  }
  j["points"] = r.points.size();
  j["not_run"] = r.not_run;
  ordered_json controllers = ordered_json::object();
  const std::size_t nc = r.controllers.size();
  for (std::size_t c = 0; c < nc; ++c) {
    std::vector<const SweepRow*> regulated, failing;
    std::size_t ran = 0, converging = 0;
    std::map<std::string, std::size_t> outcomes;
    for (std::size_t p = 0; p < r.points.size(); ++p) {
      const SweepRow& row = r.rows[p * nc + c];
      if (row.status.empty() || row.status == "not_run") continue;
      ++ran;
      ++outcomes[row.outcome];
      if (row.outcome == "regulated") regulated.push_back(&row);
      else if (row.outcome == "converging") ++converging;
      else failing.push_back(&row);
    }
    ordered_json s;
    s["points_run"] = ran;
    s["regulated"] = regulated.size();
    s["converging"] = converging;
    s["fraction_regulated"] = ran ? static_cast<double>(regulated.size()) / static_cast<double>(ran) : 0.0;
    s["outcomes"] = outcomes;
    // The cost statistics are over the regulated points whose cost is not in doubt (CostStatus):
    // a figure that may be more than 1 % off is counted and listed, not averaged in.
    std::vector<const SweepRow*> costed, doubtful;
    for (const SweepRow* row : regulated) (row->cost_status == "in_doubt" ? doubtful : costed).push_back(row);
    s["cost_points"] = costed.size();
    s["cost_in_doubt"] = doubtful.size();
    double mean = 0.0, m2 = 0.0, lo = std::numeric_limits<double>::infinity(), hi = -lo, tmean = 0.0;
    std::size_t k = 0;
    for (const SweepRow* row : costed) {  // Welford, in point order
      ++k;
      const double d = row->cost - mean;
      mean += d / static_cast<double>(k);
      m2 += d * (row->cost - mean);
      lo = std::min(lo, row->cost);
      hi = std::max(hi, row->cost);
      tmean += (row->cost_trapz - tmean) / static_cast<double>(k);
    }
    s["cost_mean"] = k ? number(mean) : ordered_json(nullptr);
    s["cost_std"] = k > 1 ? number(std::sqrt(m2 / static_cast<double>(k - 1))) : ordered_json(nullptr);
    s["cost_min"] = k ? number(lo) : ordered_json(nullptr);
    s["cost_max"] = k ? number(hi) : ordered_json(nullptr);
    s["cost_trapz_mean"] = k ? number(tmean) : ordered_json(nullptr);
    auto point_json = [&](const SweepRow& row) {
      ordered_json pj;
      pj["point"] = row.point;
      for (std::size_t i = 0; i < r.axis_names.size(); ++i) pj[r.axis_names[i]] = r.points[row.point][i];
      pj["outcome"] = row.outcome;
      if (!row.cause.empty()) pj["cause"] = row.cause;
      pj["cost"] = number(row.cost);
      pj["cost_status"] = row.cost_status;
      return pj;
    };
    std::vector<const SweepRow*> costliest = costed;
    std::stable_sort(costliest.begin(), costliest.end(), [](const SweepRow* a, const SweepRow* b) { return a->cost > b->cost; });
    ordered_json worst = ordered_json::array(), fails = ordered_json::array();
    for (std::size_t i = 0; i < std::min<std::size_t>(5, costliest.size()); ++i) worst.push_back(point_json(*costliest[i]));
    for (std::size_t i = 0; i < std::min<std::size_t>(5, failing.size()); ++i) {
      ordered_json pj = point_json(*failing[i]);
      pj["message"] = failing[i]->message;
      fails.push_back(pj);
    }
    ordered_json doubts = ordered_json::array();
    for (std::size_t i = 0; i < std::min<std::size_t>(5, doubtful.size()); ++i) {
      ordered_json pj = point_json(*doubtful[i]);
      pj["cost_trapz"] = number(doubtful[i]->cost_trapz);
      doubts.push_back(pj);
    }
    s["costliest_regulated"] = worst;
    s["first_cost_in_doubt"] = doubts;
    s["first_not_regulated"] = fails;
    controllers[r.controllers[c]] = s;
  }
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

}  // namespace sdre
