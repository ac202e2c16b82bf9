#include <sdre/io/report.hpp>
#include <sdre/io/sim_options_json.hpp>

#include <sdre/io/number_format.hpp>

#include <sdre/control/spec_options.hpp>
#include <sdre/version.hpp>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <openssl/evp.h>


#include <algorithm>
#include <cmath>
#include <ctime>
#include <stdexcept>

namespace sdre {
namespace {

namespace nf = number_format;

// A cost in its 14-character column, always leaving a space before it: fixed with 7 decimals
// (the paper's Table I) up to 1e4, in exponent form beyond (a cost of 2.6e22 in fixed form ran
// into the next column and the row read as one number that is not one).
std::string Cost(double v) {
  return FormatNumber(v, std::abs(v) < 1e4 ? nf::kTableCost : nf::kTableLargeCost);
}

nlohmann::json NumberOrNull(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

nlohmann::json DiagnosticValue(const Diagnostic& d) {
  if (d.integer && std::isfinite(d.value)) return nlohmann::json(static_cast<long long>(std::llround(d.value)));
  return NumberOrNull(d.value);
}

// The table's work column: the controller's headline numbers, "care_solves=224".
std::string Work(const Run& r) {
  std::string out;
  for (const Diagnostic& d : r.diagnostics)
    if (d.headline) out += (out.empty() ? "" : " ") + d.name + "=" + FormatNumber(d.value, d.integer ? nf::kTableCount : nf::kTable);
  return out.empty() ? "-" : out;
}

std::string StatusText(const Run& r) {
  std::string s(NameOf(r.status));
  if (!r.cause.none()) s += " (" + r.cause.Name() + ")";
  // A cost figure that may be more than 1 % off is said where the figure is read.
  if (r.cost_status == CostStatus::kInDoubt) s += ", cost in_doubt";
  return s;
}

// How the loop was closed, in one phrase: "continuous", "sampled h_c = 0.01 (input hold)",
// "triggered sdc = 0.1 + lyapunov = 0.5".
std::string ControlText(const ControlOptions& c) {
  switch (c.mode) {
    case ControlMode::kContinuous: return "continuous";
    case ControlMode::kSampled:
      return "sampled h_c = " + FormatNumber(c.period, nf::kShort) + " (" + std::string(NameOf(c.hold)) + " hold)";
    case ControlMode::kTriggered: {
      std::string s = "triggered";
      const char* sep = " ";
      for (const auto& entry : EnumNames<TriggerKind>::kNames)
        if (const auto v = c.triggers.Get(entry.first)) {
          s += sep + std::string(entry.second) + " = " + FormatNumber(*v, nf::kShort);
          sep = " + ";
        }
      if (c.min_update_gap > 0.0) s += ", min gap " + FormatNumber(c.min_update_gap, nf::kShort);
      return s;
    }
  }
  return "unknown";
}

// The options of the control mode, with the keys of a scenario's [simulation] table.
nlohmann::json ControlOptionsJson(const ControlOptions& c) {
  nlohmann::json options = nlohmann::json::object();
  if (c.mode == ControlMode::kSampled) {
    options["control_period"] = c.period;
    options["hold"] = NameOf(c.hold);
  }
  if (c.mode == ControlMode::kTriggered) {
    nlohmann::json triggers = nlohmann::json::object();
    for (const auto& entry : EnumNames<TriggerKind>::kNames)
      if (const auto v = c.triggers.Get(entry.first)) triggers[std::string(entry.second)] = *v;
    options["triggers"] = triggers;
    options["min_update_gap"] = c.min_update_gap;
  }
  return options;
}

nlohmann::json VectorJson(const Eigen::VectorXd& v) {
  nlohmann::json a = nlohmann::json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(NumberOrNull(v(i)));
  return a;
}

nlohmann::json RowsJson(const Eigen::MatrixXd& m) {
  nlohmann::json rows = nlohmann::json::array();
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    nlohmann::json row = nlohmann::json::array();
    for (Eigen::Index j = 0; j < m.cols(); ++j) row.push_back(NumberOrNull(m(i, j)));
    rows.push_back(row);
  }
  return rows;
}

nlohmann::json OptionJson(const SpecOptionValue& value) {
  return std::visit(
      [](const auto& v) -> nlohmann::json {
        using T = std::decay_t<decltype(v)>;
        if constexpr (std::is_same_v<T, double>) return NumberOrNull(v);
        else return nlohmann::json(v);
      },
      value);
}

// A spec's options as nested objects: "care.min_rcond" is options["care"]["min_rcond"].
nlohmann::json SpecOptionsJson(const ControllerSpec& spec) {
  nlohmann::json options = nlohmann::json::object();
  for (const SpecOption& o : SpecOptions(spec)) {
    nlohmann::json* at = &options;
    std::string_view key = o.key;
    for (std::size_t dot = key.find('.'); dot != std::string_view::npos; dot = key.find('.')) {
      at = &(*at)[std::string(key.substr(0, dot))];
      key.remove_prefix(dot + 1);
    }
    (*at)[std::string(key)] = OptionJson(o.value);
  }
  return options;
}

nlohmann::json ProvenanceJson(const Provenance& p) {
  nlohmann::json j;
  j["program_version"] = p.program_version;
  j["scenario_path"] = p.scenario_path;
  j["scenario_sha256"] = p.scenario_sha256;
  j.update(SimOptionsJson(p.sim));  // x0, t0, t_final, integrator, tolerances, output_times, control: its table's
  j["Q"] = RowsJson(p.Q);
  j["R"] = RowsJson(p.R);
  j["input_limits"] = p.u_min.size() == 0 && p.u_max.size() == 0
                          ? nlohmann::json(nullptr)
                          : nlohmann::json{{"u_min", VectorJson(p.u_min)}, {"u_max", VectorJson(p.u_max)}};
  j["controllers"] = nlohmann::json::array();
  for (const ControllerSpec& spec : p.controllers)
    j["controllers"].push_back({{"name", ControllerName(spec)}, {"options", SpecOptionsJson(spec)}});
  j["date"] = p.date;
  return j;
}

}  // namespace

std::string Sha256Hex(std::string_view bytes) {
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int size = 0;
  if (EVP_Digest(bytes.data(), bytes.size(), digest, &size, EVP_sha256(), nullptr) != 1 || size != 32)
    throw std::runtime_error("Sha256Hex: OpenSSL's EVP_Digest failed");
  std::string hex;
  for (unsigned int i = 0; i < size; ++i) hex += fmt::format("{:02x}", digest[i]);
  return hex;
}

std::string IsoDateUtc(std::chrono::system_clock::time_point when) {
  const std::time_t t = std::chrono::system_clock::to_time_t(when);
  std::tm utc{};
  gmtime_r(&t, &utc);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", &utc);
  return text;
}

Provenance MakeProvenance(const Scenario& sc, std::chrono::system_clock::time_point when) {
  Provenance p;
  p.program_version = kVersion;
  p.scenario_path = sc.source;
  p.scenario_sha256 = sc.source_text.empty() ? std::string() : Sha256Hex(sc.source_text);
  p.sim = sc.sim;
  if (sc.sim.x0.size() == sc.model.num_states) {
    const SdcMatrices at_x0 = sc.model.Evaluate(sc.sim.x0, sc.sim.t0);
    p.Q = at_x0.Q;
    p.R = at_x0.R;
  }
  p.u_min = sc.model.u_min;
  p.u_max = sc.model.u_max;
  p.controllers = sc.controllers;
  p.date = IsoDateUtc(when);
  return p;
}

std::string FormatTable(const ReportHeader& h, const std::vector<Run>& runs) {
  std::string out = fmt::format("scenario {}  seed {}  RelTol {}  AbsTol {}  time: median of {} run(s)\n", h.scenario,
                                h.seed, FormatNumber(h.rel_tol, nf::kShort), FormatNumber(h.abs_tol, nf::kShort),
                                h.repeats);
  if (!runs.empty()) out += "control: " + ControlText(runs.front().control) + "\n";
  out += "\n";
  // The name with the learner when it is not the paper's ("irl_sdre[known_b]"), and the work
  // column as wide as its widest entry.
  const auto name = [](const Run& r) {
    const ControllerEntry* c = FindController(r.controller);
    for (const auto& [key, word] : r.labels)
      if (c != nullptr && !c->variant_label.empty() && key == c->variant_label && word != c->default_variant)
        return r.controller + "[" + word + "]";
    return r.controller;
  };
  std::size_t name_width = 14, work_width = 22;
  for (const Run& r : runs) {
    name_width = std::max(name_width, name(r).size() + 2);
    work_width = std::max(work_width, Work(r).size() + 2);
  }
  // The saturation column only for a model with actuator limits (the simulation fills the
  // per-input times exactly then).
  const bool limits = std::any_of(runs.begin(), runs.end(), [](const Run& r) { return !r.stats.input_saturation_time.empty(); });
  const auto saturated = [&](const Run& r) -> std::string {
    if (!limits) return "";
    return fmt::format("{:>10}", r.stats.input_saturation_time.empty() ? "-" : FormatNumber(r.stats.saturation_time, nf::kTableSaturation));
  };
  out += fmt::format("{:<{}}{:>14}{:>14}{:>12}{:>8}{:>8}{:>9}{}  {:<{}}{}\n", "approach", name_width, "cost(trapz)",
                     "cost(true)", "time[s]", "points", "rhs", "updates", limits ? fmt::format("{:>10}", "sat[s]") : "",
                     "work", work_width, "status");
  bool learned = false;
  for (const Run& r : runs) {
    out += fmt::format("{:<{}}{:>14}{:>14}{:>12}{:>8}{:>8}{:>9}{}  {:<{}}{}\n", name(r), name_width,
                       Cost(r.cost_trapz), Cost(r.cost), FormatNumber(r.time_s, nf::kTableTime),
                       r.stats.output_points, r.stats.rhs_evaluations, r.stats.gain_updates, saturated(r), Work(r),
                       work_width, StatusText(r));
    learned = learned || r.Find("gain_error_max") != nullptr;
  }
  out += "\ncost(trapz): the paper's figure, trapz of x'Qx + u'Ru over the output points (with the u applied there).\n"
         "cost(true):  the running cost integrated with the integrator's own stages along the same trajectory\n"
         "             (a step whose increment is negative or off its 4th-order estimate takes the trapezoid).\n"
         "time:        the whole simulation (set-up, integration, post-processing).\n"
         "updates:     gains computed to drive the loop (per rhs evaluation, sample instant or trigger).\n";
  if (limits)
    out += "sat:         the time any input was at its limit (u_min, u_max); per input in summary.json.\n";
  if (learned)
    out += "gain_error_max: a learned gain's largest ||K - K_care||_F / ||K_care||_F along the trajectory (its distance "
           "to SDRE at the same state; the mean is in summary.json).\n";
  for (const Run& r : runs) {
    if (!r.message.empty()) out += fmt::format("{}: {}\n", r.controller, r.message);
    for (const std::string& w : r.warnings) out += fmt::format("{}: warning: {}\n", r.controller, w);
  }
  return out;
}

namespace {

nlohmann::json SummaryObject(const ReportHeader& h, const std::vector<Run>& runs) {
  nlohmann::json j;
  j["scenario"] = h.scenario;
  j["seed"] = h.seed;
  j["rel_tol"] = h.rel_tol;
  j["abs_tol"] = h.abs_tol;
  j["repeats"] = h.repeats;
  j["provenance"] = h.provenance ? ProvenanceJson(*h.provenance) : nlohmann::json(nullptr);
  j["results"] = nlohmann::json::array();
  for (const Run& r : runs) {
    nlohmann::json e;
    e["approach"] = r.controller;
    e["control"] = NameOf(r.control.mode);
    e["status"] = NameOf(r.status);
    e["cause"] = r.cause.Name();
    e["message"] = r.message;
    e["cost_trapz"] = NumberOrNull(r.cost_trapz);
    e["cost"] = NumberOrNull(r.cost);
    e["cost_status"] = NameOf(r.cost_status);
    e["cost_check"] = NumberOrNull(r.cost_check);
    e["cost_error_estimate"] = NumberOrNull(r.cost_error_estimate);
    e["cost_replaced_steps"] = r.stats.cost_replaced_steps;
    e["cost_negative_steps"] = r.stats.cost_negative_steps;
    e["time_s"] = r.time_s;
    e["output_points"] = r.stats.output_points;
    e["rhs_evaluations"] = r.stats.rhs_evaluations;
    e["accepted_steps"] = r.stats.accepted_steps;
    e["rejected_steps"] = r.stats.rejected_steps;
    e["gain_updates"] = r.stats.gain_updates;
    e["last_update_t"] = NumberOrNull(r.stats.last_update_t);
    e["min_update_gap"] = NumberOrNull(r.stats.min_update_gap);
    // Actuator limits: the time each input was at a limit (none without limits) and any of them.
    e["input_saturation_time"] = r.stats.input_saturation_time;
    e["saturation_time"] = NumberOrNull(r.stats.saturation_time);
    if (r.control.mode == ControlMode::kTriggered) {
      nlohmann::json fired = nlohmann::json::object();
      for (const auto& entry : EnumNames<TriggerKind>::kNames)
        if (r.control.triggers.Get(entry.first))
          fired[std::string(entry.second)] = r.stats.trigger_fired[static_cast<int>(entry.first)];
      e["trigger_fired"] = fired;
      e["deferred_updates"] = r.stats.deferred_updates;
      if (r.control.triggers.lyapunov) e["guard_fired"] = r.stats.guard_fired();
    }
    e["control_options"] = ControlOptionsJson(r.control);
    nlohmann::json diagnostics = nlohmann::json::object();
    for (const Diagnostic& d : r.diagnostics) {
      diagnostics[d.name] = DiagnosticValue(d);
      if (d.result_key) e[d.name] = DiagnosticValue(d);
    }
    e["diagnostics"] = diagnostics;
    for (const auto& [key, word] : r.labels) e[key] = word;
    e["warnings"] = r.warnings;
    e["t_end"] = r.t_end;
    e["x_end"] = nlohmann::json::array();
    for (Eigen::Index i = 0; i < r.x_end.size(); ++i) e["x_end"].push_back(NumberOrNull(r.x_end(i)));
    j["results"].push_back(e);
  }
  return j;
}

}  // namespace

std::string SummaryJson(const ReportHeader& h, const std::vector<Run>& runs) { return SummaryObject(h, runs).dump(2) + "\n"; }

std::string RunCsv(const Model& model, const Run& run) {
  std::string out = "t";
  for (const auto& s : model.StateNames()) out += "," + s;
  for (const auto& s : model.InputNames()) out += "," + s;
  const int n = model.num_states, m = model.num_inputs;
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < n; ++j) out += m == 1 ? fmt::format(",K{}", j + 1) : fmt::format(",K{}_{}", i + 1, j + 1);
  out += "\n";
  for (std::size_t k = 0; k < run.t.size(); ++k) {
    const auto cell = [&out](double v) {
      out += ',';
      AppendNumber(out, v, nf::kExact);
    };
    AppendNumber(out, run.t[k], nf::kExact);
    for (int i = 0; i < n; ++i) cell(run.x[k](i));
    for (int i = 0; i < m; ++i) cell(run.u[k](i));
    for (int i = 0; i < m; ++i)
      for (int j = 0; j < n; ++j) cell(run.K[k](i, j));
    out += "\n";
  }
  return out;
}

ReportResult WriteReport(const std::filesystem::path& dir, const ReportHeader& header, const Model& model,
                         const std::vector<Run>& runs, const ReportOptions& options) {
  for (const Run& r : runs)
    if (!OutputFolder::PlainFileName(r.controller + ".csv") || r.controller.empty() || r.controller == "..")
      throw std::invalid_argument("WriteReport: the controller name '" + r.controller + "' cannot name a file in " +
                                  dir.string());
  OutputFolder folder(dir);
  ReportResult result;
  for (const Run& r : runs) folder.Write(r.controller + ".csv", RunCsv(model, r));
  if (options.figures) result.plots = WriteFigures(folder.staging(), model, runs, *options.figures);
  for (std::filesystem::path& f : result.plots.files) f = dir / f.filename();
  // "the data are in DIR", not in the staging folder that is gone when this returns.
  result.plots.warning = folder.Unstaged(result.plots.warning);
  const OutputFolder::Committed committed = folder.Commit("summary.json", [&](const std::vector<std::string>& files) {
    nlohmann::json summary = SummaryObject(header, runs);
    summary["files"] = files;
    return summary.dump(2) + "\n";
  });
  result.files = committed.files;
  result.removed = committed.removed;
  return result;
}

}  // namespace sdre
