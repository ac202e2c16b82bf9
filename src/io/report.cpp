#include <sdre/io/report.hpp>
#include <sdre/io/sim_options_json.hpp>

#include <sdre/control/spec_options.hpp>
#include <sdre/version.hpp>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <openssl/evp.h>

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <ctime>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

namespace sdre {
namespace {

std::string Num(double v, const char* spec = "{:.6g}") {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  if (std::isnan(v)) return "n/a";
  return fmt::format(fmt::runtime(spec), v);
}

// A cost in its 14-character column, always leaving a space before it: fixed with 7 decimals
// (the paper's Table I) up to 1e4, in exponent form beyond (a cost of 2.6e22 in fixed form ran
// into the next column and the row read as one number that is not one).
std::string Cost(double v) {
  return std::abs(v) < 1e4 ? Num(v, "{:.7f}") : Num(v, "{:.6e}");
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
    if (d.headline) out += (out.empty() ? "" : " ") + d.name + "=" + (d.integer ? fmt::format("{:.0f}", d.value) : Num(d.value));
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
      return fmt::format("sampled h_c = {:g} ({} hold)", c.period, NameOf(c.hold));
    case ControlMode::kTriggered: {
      std::string s = "triggered";
      const char* sep = " ";
      for (const auto& entry : EnumNames<TriggerKind>::kNames)
        if (const auto v = c.triggers.Get(entry.first)) {
          s += fmt::format("{}{} = {:g}", sep, entry.second, *v);
          sep = " + ";
        }
      if (c.min_update_gap > 0.0) s += fmt::format(", min gap {:g}", c.min_update_gap);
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

void WriteFileAtomically(const std::filesystem::path& path, const std::string& text) {
  const std::filesystem::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw WriteError("cannot write " + tmp.string());
    out << text;
    out.close();
    if (!out) throw WriteError("cannot write " + tmp.string());
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw WriteError("cannot rename " + tmp.string() + " to " + path.string() + ": " + ec.message());
}


std::string FormatTable(const ReportHeader& h, const std::vector<Run>& runs) {
  std::string out = fmt::format("scenario {}  seed {}  RelTol {:g}  AbsTol {:g}  time: median of {} run(s)\n", h.scenario,
                                h.seed, h.rel_tol, h.abs_tol, h.repeats);
  if (!runs.empty()) out += "control: " + ControlText(runs.front().control) + "\n";
  out += "\n";
  // The name with the learner when it is not the paper's ("irl_sdre[known_b]"), and the work
  // column as wide as its widest entry.
  const auto name = [](const Run& r) {
    for (const auto& [key, word] : r.labels)
      if (key == "learner" && word != "paper") return r.controller + "[" + word + "]";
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
    return fmt::format("{:>10}", r.stats.input_saturation_time.empty() ? "-" : Num(r.stats.saturation_time, "{:.4g}"));
  };
  out += fmt::format("{:<{}}{:>14}{:>14}{:>12}{:>8}{:>8}{:>9}{}  {:<{}}{}\n", "approach", name_width, "cost(trapz)",
                     "cost(true)", "time[s]", "points", "rhs", "updates", limits ? fmt::format("{:>10}", "sat[s]") : "",
                     "work", work_width, "status");
  bool learned = false;
  for (const Run& r : runs) {
    out += fmt::format("{:<{}}{:>14}{:>14}{:>12}{:>8}{:>8}{:>9}{}  {:<{}}{}\n", name(r), name_width,
                       Cost(r.cost_trapz), Cost(r.cost), Num(r.time_s, "{:.3e}"),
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
    out += fmt::format("{:.17g}", run.t[k]);
    for (int i = 0; i < n; ++i) out += fmt::format(",{:.17g}", run.x[k](i));
    for (int i = 0; i < m; ++i) out += fmt::format(",{:.17g}", run.u[k](i));
    for (int i = 0; i < m; ++i)
      for (int j = 0; j < n; ++j) out += fmt::format(",{:.17g}", run.K[k](i, j));
    out += "\n";
  }
  return out;
}

namespace {

namespace fs = std::filesystem;

constexpr const char* kManifest = ".sdre-manifest";
constexpr const char* kStaging = ".sdre-staging";

// A name the manifest may hold: a plain file name in the folder, nothing that leads out of it.
bool PlainName(const std::string& name) {
  return !name.empty() && name != "." && name != ".." && name.find('/') == std::string::npos &&
         name.find('\0') == std::string::npos;
}

// The earlier report's files (one name a line); none when there is no manifest.
std::set<std::string> ReadManifest(const fs::path& dir) {
  std::set<std::string> names;
  std::ifstream in(dir / kManifest);
  for (std::string line; std::getline(in, line);)
    if (PlainName(line)) names.insert(line);
  return names;
}

void WriteManifest(const fs::path& dir, const std::set<std::string>& names) {
  std::string text;
  for (const std::string& n : names) text += n + "\n";
  WriteFileAtomically(dir / kManifest, text);
}

// flock(2) on the folder's descriptor: no file of its own, and the kernel drops it with the process.
class FolderLock {
 public:
  explicit FolderLock(const fs::path& dir) : fd_(open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC)) {
    if (fd_ < 0) throw WriteError("cannot open the output directory " + dir.string() + ": " + std::strerror(errno));
    while (flock(fd_, LOCK_EX) != 0)
      if (errno != EINTR) {
        const int error = errno;
        close(fd_);
        throw WriteError("cannot lock the output directory " + dir.string() + ": " + std::strerror(error));
      }
  }
  ~FolderLock() { close(fd_); }
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;

 private:
  int fd_;
};

void Remove(const fs::path& path) {
  std::error_code ec;
  fs::remove(path, ec);
  if (ec) throw WriteError("cannot remove " + path.string() + ": " + ec.message());
}

}  // namespace

ReportResult WriteReport(const fs::path& dir, const ReportHeader& header, const Model& model,
                         const std::vector<Run>& runs, const ReportOptions& options) {
  for (const Run& r : runs)
    if (!PlainName(r.controller + ".csv") || r.controller.empty() || r.controller == "..")
      throw std::invalid_argument("WriteReport: the controller name '" + r.controller + "' cannot name a file in " +
                                  dir.string());
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw WriteError("cannot create the output directory " + dir.string() + ": " + ec.message());
  // Two sdre writing into one folder at once take turns (a lock on the folder itself, released
  // when the process ends, however it ends), so neither removes the other's staging folder.
  const FolderLock lock(dir);
  // 1. Everything but summary.json, complete, in the staging folder (a crash's leftover first
  //    removed): until it is all there, the folder itself is untouched.
  const fs::path staging = dir / kStaging;
  fs::remove_all(staging, ec);
  if (ec) throw WriteError("cannot remove " + staging.string() + ": " + ec.message());
  fs::create_directory(staging, ec);
  if (ec) throw WriteError("cannot create " + staging.string() + ": " + ec.message());
  ReportResult result;
  try {
    for (const Run& r : runs) WriteFileAtomically(staging / (r.controller + ".csv"), RunCsv(model, r));
    if (options.figures) result.plots = WriteFigures(staging, model, runs, *options.figures);
  } catch (...) {
    fs::remove_all(staging, ec);
    throw;
  }
  std::set<std::string> written;
  for (const fs::directory_entry& e : fs::directory_iterator(staging, ec))
    if (e.is_regular_file()) written.insert(e.path().filename().string());
  if (ec) throw WriteError("cannot list " + staging.string() + ": " + ec.message());
  for (fs::path& f : result.plots.files) f = dir / f.filename();
  // The figures' warning names the folder they were drawn in; the files end up in dir, and the
  // staging folder is gone when this returns ("the data are in DIR").
  std::string& warning = result.plots.warning;
  for (std::size_t at = 0; (at = warning.find(staging.string(), at)) != std::string::npos; at += dir.string().size())
    warning.replace(at, staging.string().size(), dir.string());

  // 2. No summary.json while the files change; the manifest names both reports' files, so a
  //    later run can finish the clean-up after a crash from here on.
  const std::set<std::string> earlier = ReadManifest(dir);
  if (fs::exists(dir / "summary.json", ec)) Remove(dir / "summary.json");
  std::set<std::string> both = earlier;
  both.insert(written.begin(), written.end());
  both.insert("summary.json");
  WriteManifest(dir, both);

  // 3. The new files in, the earlier report's others out.
  for (const std::string& name : written) {
    fs::rename(staging / name, dir / name, ec);
    if (ec) throw WriteError("cannot rename " + (staging / name).string() + " to " + (dir / name).string() + ": " + ec.message());
  }
  for (const std::string& name : earlier) {
    if (written.count(name) != 0 || name == "summary.json" || name == kManifest) continue;
    const fs::path old = dir / name;
    if (fs::is_regular_file(fs::symlink_status(old, ec))) {
      Remove(old);
      result.removed.push_back(name);
    }
  }

  // 4. summary.json last: when it is there, it describes the files that are.
  nlohmann::json summary = SummaryObject(header, runs);
  summary["files"] = std::vector<std::string>(written.begin(), written.end());
  WriteFileAtomically(dir / "summary.json", summary.dump(2) + "\n");
  written.insert("summary.json");
  WriteManifest(dir, written);
  fs::remove_all(staging, ec);
  result.files.assign(written.begin(), written.end());
  return result;
}

}  // namespace sdre
