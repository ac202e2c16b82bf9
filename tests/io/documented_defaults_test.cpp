// The documentation against the code (issue 13, item 5): every default that scenarios/README.md
// states is the value the reader gives for a file that leaves the key out; every key the reader
// accepts is documented there and every documented key is accepted; every status name of the
// EnumNames tables has a meaning in README.md's "Statuses and exit codes".
//
// The independent reference is the text a user reads: the README's tables (key | default |
// meaning; status | meaning). The values are read back through the public reader
// (ParseScenario), the registry and the options structs, never copied from them into the test.
// The keys the reader accepts come from the reader itself: a file with an unknown key is refused
// with the list of the known ones, so a key added to the reader without a line in the README
// fails here.
#include <sdre/control/registry.hpp>
#include <sdre/io/scenario.hpp>
#include <sdre/linalg/care.hpp>
#include <sdre/linalg/place.hpp>
#include <sdre/sim/simulate.hpp>
#include <sdre/util/enum_names.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <variant>
#include <vector>

namespace sdre {
namespace {

std::string ReadText(const std::string& relative) {
  const std::string path = std::string(SDRE_SOURCE_DIR) + "/" + relative;
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << "cannot read " << path;
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string Trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t");
  return s.substr(b, e - b + 1);
}

// The text inside each pair of backticks, in order.
std::vector<std::string> Backticked(const std::string& s) {
  std::vector<std::string> out;
  std::size_t p = 0;
  while (true) {
    const auto a = s.find('`', p);
    if (a == std::string::npos) break;
    const auto b = s.find('`', a + 1);
    if (b == std::string::npos) break;
    out.push_back(s.substr(a + 1, b - a - 1));
    p = b + 1;
  }
  return out;
}

// One row of a Markdown table under a heading.
struct Row {
  std::string section;  // the heading's backticked words joined by spaces, or its text
  std::string heading;  // the heading as written
  std::vector<std::string> cells;
  int line = 0;
};

// Every table row (header and separator rows left out) of a Markdown text, with its heading.
std::vector<Row> TableRows(const std::string& text) {
  std::vector<Row> rows;
  std::istringstream in(text);
  std::string line, section, heading;
  bool header_next = false;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (line.rfind("#", 0) == 0) {
      heading = Trim(line.substr(line.find_first_not_of('#')));
      const std::vector<std::string> words = Backticked(heading);
      section.clear();
      for (const std::string& w : words) section += (section.empty() ? "" : " ") + w;
      if (section.empty()) section = heading;
      header_next = true;
      continue;
    }
    if (line.rfind("|", 0) != 0) {
      header_next = true;  // a table starts with its header row
      continue;
    }
    std::vector<std::string> cells;
    std::string cell;
    for (std::size_t i = 1; i < line.size(); ++i) {
      if (line[i] == '\\' && i + 1 < line.size() && line[i + 1] == '|') {
        cell += '|';
        ++i;
      } else if (line[i] == '|') {
        cells.push_back(Trim(cell));
        cell.clear();
      } else {
        cell += line[i];
      }
    }
    if (header_next) {  // the header row; the separator row follows
      header_next = false;
      continue;
    }
    if (!cells.empty() && cells[0].rfind("---", 0) == 0) continue;
    rows.push_back({section, heading, cells, number});
  }
  return rows;
}

// ---------------------------------------------------------------------------------------------
// Minimal scenarios: one state, one input, the sdre controller; a test adds or removes keys.

struct Toml {
  // [table name, keys in order]; "" is the top level.
  std::vector<std::pair<std::string, std::vector<std::pair<std::string, std::string>>>> tables = {
      {"", {}},
      {"model", {{"states", "[\"x1\"]"}, {"inputs", "[\"u\"]"}, {"A", "[[1.0]]"}, {"B", "[[1.0]]"}}},
      {"cost", {{"Q", "[[1.0]]"}, {"R", "[[1.0]]"}}},
      {"simulation", {{"x0", "[1.0]"}, {"t_final", "1.0"}}},
      {"controllers.sdre", {}},
  };

  std::vector<std::pair<std::string, std::string>>& Table(const std::string& name) {
    for (auto& t : tables)
      if (t.first == name) return t.second;
    tables.push_back({name, {}});
    return tables.back().second;
  }
  void Set(const std::string& table, const std::string& key, const std::string& value) {
    auto& t = Table(table);
    for (auto& kv : t)
      if (kv.first == key) {
        kv.second = value;
        return;
      }
    t.push_back({key, value});
  }
  // Removes a key, or a whole table when key is "" (the top-level key of a table is its name).
  void Remove(const std::string& table, const std::string& key) {
    if (table.empty()) {
      tables.erase(std::remove_if(tables.begin(), tables.end(),
                                  [&](const auto& t) { return t.first == key || t.first.rfind(key + ".", 0) == 0; }),
                   tables.end());
      auto& top = Table("");
      top.erase(std::remove_if(top.begin(), top.end(), [&](const auto& kv) { return kv.first == key; }), top.end());
      return;
    }
    auto& t = Table(table);
    t.erase(std::remove_if(t.begin(), t.end(), [&](const auto& kv) { return kv.first == key; }), t.end());
  }
  std::string Text() const {
    std::string out;
    for (const auto& [name, keys] : tables) {
      if (!name.empty()) out += "[" + name + "]\n";
      for (const auto& [k, v] : keys) out += k + " = " + v + "\n";
    }
    return out;
  }
};

const char* const kSource = "docs_probe.toml";

Scenario Parse(const Toml& t) { return ParseScenario(t.Text(), kSource); }

// The message of the refusal of a file, or "" when it is accepted.
std::string Refusal(const Toml& t) {
  try {
    Parse(t);
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

std::vector<std::string> SplitList(const std::string& list) {
  std::vector<std::string> out;
  std::size_t p = 0;
  while (p <= list.size()) {
    auto q = list.find(", ", p);
    if (q == std::string::npos) q = list.size();
    const std::string item = Trim(list.substr(p, q - p));
    if (!item.empty()) out.push_back(item);
    p = q + 2;
  }
  return out;
}

// The keys a table of the reader accepts, from its refusal of an unknown key.
std::set<std::string> AcceptedKeys(const std::string& table) {
  Toml t;
  if (table == "sweep") t.Set("sweep", "x1", "[0.5]");
  t.Set(table, "zz_undocumented_key", "1");
  const std::string message = Refusal(t);
  std::string list;
  if (table == "sweep") {
    const std::string from = "not one of ", to = ", a state";
    const auto a = message.find(from), b = message.find(to);
    if (a != std::string::npos && b != std::string::npos && b > a) list = message.substr(a + from.size(), b - a - from.size());
  } else {
    const std::string from = "the known keys are ";
    const auto a = message.find(from);
    if (a != std::string::npos) list = message.substr(a + from.size());
  }
  EXPECT_FALSE(list.empty()) << "[" << table << "]: the reader's refusal of an unknown key no longer lists the known "
                             << "keys; update AcceptedKeys(). Message: " << message;
  const std::vector<std::string> keys = SplitList(list);
  return {keys.begin(), keys.end()};
}

// ---------------------------------------------------------------------------------------------
// What a documented default is compared with.

std::string Number(double v) {
  std::ostringstream os;
  os.precision(17);
  os << v;
  return os.str();
}
std::string Bool(bool b) { return b ? "true" : "false"; }

template <typename Spec>
const Spec& First(const Scenario& s) {
  for (const ControllerSpec& c : s.controllers)
    if (const Spec* p = std::get_if<Spec>(&c)) return *p;
  ADD_FAILURE() << "the scenario has no " << Spec::kName << " controller";
  static const Spec none{};
  return none;
}

const SdreSpec& Sdre(const Scenario& s) { return First<SdreSpec>(s); }
const IrlSdreSpec& Irl(const Scenario& s) { return First<IrlSdreSpec>(s); }

struct DefaultCheck {
  std::function<void(Toml&)> context;  // what the key needs around it (a mode, a learner)
  std::function<std::string(const Scenario&)> value;
};

void Nothing(Toml&) {}
void Sampled(Toml& t) {
  t.Set("simulation", "control", "\"sampled\"");
  t.Set("simulation", "control_period", "0.1");
}
void Triggered(Toml& t) {
  t.Set("simulation", "control", "\"triggered\"");
  t.Set("simulation", "triggers", "{periodic = 0.1}");
}
std::function<void(Toml&)> Learner(const std::string& learner) {
  return [learner](Toml& t) {
    t.Remove("", "controllers");
    t.Table("controllers.irl_sdre");
    if (!learner.empty()) t.Set("controllers.irl_sdre", "learner", "\"" + learner + "\"");
  };
}
void Sweep(Toml& t) { t.Set("sweep", "x1", "[0.5]"); }

// The check of each documented default, by "section key" (the section as TableRows names it).
// For the irl_sdre learner tables, `*` stands for each learner the section names.
std::map<std::string, DefaultCheck> Checks() {
  std::map<std::string, DefaultCheck> c;
  // Top level
  c["Top level name"] = {Nothing, [](const Scenario& s) { return s.name == "docs_probe" ? "automatic" : s.name; }};
  c["Top level constants"] = {Nothing, [](const Scenario& s) { return s.constants.empty() ? "none" : "some"; }};
  c["Top level sweep"] = {Nothing, [](const Scenario& s) { return s.sweep ? "some" : "none"; }};
  // [model]
  c["[model] f"] = {Nothing, [](const Scenario& s) { return s.model.f ? "some" : "none"; }};
  c["[model] g"] = {Nothing, [](const Scenario& s) { return s.model.g ? "some" : "none"; }};
  // time_varying absent: t is allowed in f and g, refused in A (its value is how files are read).
  c["[model] time_varying"] = {Nothing, [](const Scenario&) {
    Toml plant, sdc;
    plant.Set("model", "f", "[\"(1 + t) * x1\"]");
    sdc.Set("model", "A", "[[\"1 + t\"]]");
    const bool in_plant = Refusal(plant).empty(), in_sdc = Refusal(sdc).empty();
    return in_plant && !in_sdc ? "none" : std::string("t in f: ") + Bool(in_plant) + ", t in A: " + Bool(in_sdc);
  }};
  c["[model] u_min"] = {Nothing, [](const Scenario& s) { return s.model.u_min.size() == 0 ? "none" : "some"; }};
  c["[model] u_max"] = {Nothing, [](const Scenario& s) { return s.model.u_max.size() == 0 ? "none" : "some"; }};
  c["[model] state_labels"] = {Nothing, [](const Scenario& s) {
                                 return s.model.StateLabels() == s.model.StateNames() ? "names" : "other";
                               }};
  c["[model] input_labels"] = {Nothing, [](const Scenario& s) {
                                 return s.model.InputLabels() == s.model.InputNames() ? "names" : "other";
                               }};
  // [simulation]
  const auto sim = [&](const std::string& key, std::function<std::string(const SimOptions&)> f,
                       std::function<void(Toml&)> context = Nothing) {
    c["[simulation] " + key] = {std::move(context), [f](const Scenario& s) { return f(s.sim); }};
  };
  sim("t0", [](const SimOptions& o) { return Number(o.t0); });
  sim("integrator", [](const SimOptions& o) { return std::string(NameOf(o.integrator)); });
  sim("rel_tol", [](const SimOptions& o) { return Number(o.ode45.rel_tol); });
  sim("abs_tol", [](const SimOptions& o) { return o.ode45.abs_tol.size() == 1 ? Number(o.ode45.abs_tol(0)) : "a vector"; });
  sim("refine", [](const SimOptions& o) { return Number(o.ode45.refine); });
  sim("max_step", [](const SimOptions& o) { return Number(o.ode45.max_step); });
  sim("initial_step", [](const SimOptions& o) { return Number(o.ode45.initial_step); });
  sim("output_times", [](const SimOptions& o) { return o.output_times.empty() ? "none" : "some"; });
  sim("regulation_tolerance", [](const SimOptions& o) { return Number(o.regulation_tolerance); });
  sim("regulation_scale_max", [](const SimOptions& o) { return Number(o.regulation_scale_max); });
  sim("regulation_trend_multiple", [](const SimOptions& o) { return Number(o.regulation_trend_multiple); });
  sim("regulation_trend_decay", [](const SimOptions& o) { return Number(o.regulation_trend_decay); });
  sim("divergence_ratio", [](const SimOptions& o) { return Number(o.divergence_ratio); });
  sim("true_cost", [](const SimOptions& o) { return Bool(o.true_cost); });
  sim("max_rhs_evaluations", [](const SimOptions& o) { return Number(static_cast<double>(o.max_rhs_evaluations)); });
  sim("tolerance_check", [](const SimOptions& o) { return Bool(o.tolerance_check); });
  sim("max_time", [](const SimOptions& o) { return Number(o.max_time); });
  sim("control", [](const SimOptions& o) { return std::string(NameOf(o.control.mode)); });
  sim("hold", [](const SimOptions& o) { return std::string(NameOf(o.control.hold)); }, Sampled);
  sim("min_update_gap", [](const SimOptions& o) { return Number(o.control.min_update_gap); }, Triggered);
  sim("control_period", [](const SimOptions& o) { return o.control.mode == ControlMode::kContinuous ? "none" : "?"; });
  sim("triggers", [](const SimOptions& o) { return o.control.triggers.any() ? "some" : "none"; });
  // Required with a fixed-step integrator only: the check is its refusal there.
  sim("step", [](const SimOptions&) { return "required"; }, [](Toml& t) { t.Set("simulation", "integrator", "\"rk4\""); });
  // max_states is a limit of the reader, not an option: its value is in its refusal.
  c["[simulation] max_states"] = {Nothing, [](const Scenario&) {
    Toml t;
    const int n = 101;
    std::string states = "[", a = "[", x0 = "[", q = "[";
    for (int i = 0; i < n; ++i) {
      states += (i ? ", " : "") + std::string("\"s") + std::to_string(i) + "\"";
      x0 += i ? ", 0.0" : "1.0";
      std::string row = "[", qrow = "[";
      for (int j = 0; j < n; ++j) {
        row += j ? ", 0.0" : "0.0";
        qrow += std::string(j ? ", " : "") + (i == j ? "1.0" : "0.0");
      }
      a += (i ? ", " : "") + row + "]";
      q += (i ? ", " : "") + qrow + "]";
    }
    std::string b = "[";
    for (int i = 0; i < n; ++i) b += i ? ", [0.0]" : "[1.0]";
    t.Set("model", "states", states + "]");
    t.Set("model", "A", a + "]");
    t.Set("model", "B", b + "]");
    t.Set("cost", "Q", q + "]");
    t.Set("simulation", "x0", x0 + "]");
    const std::string message = Refusal(t);
    const std::string from = "at most ";
    const auto p = message.find(from);
    if (message.find("max_states") == std::string::npos || p == std::string::npos) return "no limit: " + message;
    return Number(std::strtod(message.c_str() + p + from.size(), nullptr));
  }};
  // [controllers.sdre]
  c["[controllers.sdre] residual_tolerance"] = {Nothing, [](const Scenario& s) { return Number(Sdre(s).care.residual_tolerance); }};
  c["[controllers.sdre] care_method"] = {Nothing, [](const Scenario& s) { return std::string(NameOf(Sdre(s).care.method)); }};
  c["[controllers.sdre] warm_start"] = {Nothing, [](const Scenario& s) {
    return Bool(Sdre(s).warm_start == CareWarmStart::kPreviousSolution);
  }};
  // [controllers.irl_sdre], every learner: checked with no learner key (the default learner)
  c["[controllers.irl_sdre] learner"] = {Learner(""), [](const Scenario& s) { return std::string(NameOf(Irl(s).learner)); }};
  c["[controllers.irl_sdre] initial_poles"] = {Learner(""), [](const Scenario& s) {
    return Irl(s).initial_poles.empty() ? "automatic" : "given";
  }};
  c["[controllers.irl_sdre] seed"] = {Learner(""), [](const Scenario& s) { return Number(static_cast<double>(Irl(s).seed)); }};
  // learner paper
  const auto paper = [&](const std::string& key, std::function<std::string(const IrlSdreSpec&)> f) {
    c["[controllers.irl_sdre] paper " + key] = {Learner("paper"), [f](const Scenario& s) { return f(Irl(s)); }};
  };
  paper("variant", [](const IrlSdreSpec& s) {
    const IrlSdreSpec rk4 = IrlSdreSpec::Rk4Variant();
    if (s.source == rk4.source && s.irl.quadrature == rk4.irl.quadrature) return "rk4";
    return s.source == IrlDataSourceKind::kEulerLocalModel && s.irl.quadrature == IrlQuadrature::kPaperTrapz ? "paper" : "?";
  });
  paper("max_iterations", [](const IrlSdreSpec& s) { return Number(s.irl.max_iterations); });
  paper("rollouts", [](const IrlSdreSpec& s) { return s.irl.rollouts == 0 ? "automatic" : Number(s.irl.rollouts); });
  paper("sample_time", [](const IrlSdreSpec& s) { return Number(s.irl.sample_time); });
  paper("window", [](const IrlSdreSpec& s) { return Number(s.irl.window); });
  paper("noise", [](const IrlSdreSpec& s) { return Number(s.irl.noise); });
  paper("tolerance", [](const IrlSdreSpec& s) { return Number(s.irl.tolerance); });
  paper("max_rollout_samples", [](const IrlSdreSpec& s) { return Number(s.max_rollout_samples); });
  // learners known_b and model_free: `*` is each learner the section names
  const auto rt = [&](const std::string& key, std::function<std::string(const RealTimeIrlOptions&, const IrlSdreSpec&)> f) {
    c["[controllers.irl_sdre] * " + key] = {Nothing, [f](const Scenario& s) { return f(Irl(s).rt, Irl(s)); }};
  };
  rt("iterations", [](const RealTimeIrlOptions& o, const IrlSdreSpec&) { return Number(o.iterations); });
  rt("tolerance", [](const RealTimeIrlOptions& o, const IrlSdreSpec&) { return Number(o.tolerance); });
  rt("max_iterations", [](const RealTimeIrlOptions& o, const IrlSdreSpec&) { return Number(o.max_iterations); });
  rt("rollouts", [](const RealTimeIrlOptions& o, const IrlSdreSpec&) { return o.rollouts == 0 ? "automatic" : Number(o.rollouts); });
  rt("window", [](const RealTimeIrlOptions& o, const IrlSdreSpec&) { return o.window == 0.0 ? "automatic" : Number(o.window); });
  rt("steps", [](const RealTimeIrlOptions& o, const IrlSdreSpec&) { return o.steps == 0 ? "automatic" : Number(o.steps); });
  rt("exploration", [](const RealTimeIrlOptions& o, const IrlSdreSpec&) { return Number(o.exploration); });
  rt("initial_gain", [](const RealTimeIrlOptions&, const IrlSdreSpec& s) { return s.initial_gain.size() == 0 ? "none" : "some"; });
  // [sweep]
  const auto sweep = [&](const std::string& key, std::function<std::string(const SweepPlan&)> f) {
    c["[sweep] " + key] = {Sweep, [f](const Scenario& s) { return s.sweep ? f(*s.sweep) : "no [sweep]"; }};
  };
  sweep("seeds", [](const SweepPlan& p) {
    for (const SweepAxis& a : p.axes)
      if (a.kind == SweepAxis::Kind::kSeed) return "some";
    return "none";
  });
  sweep("samples", [](const SweepPlan& p) { return p.samples == 0 ? "none" : Number(static_cast<double>(p.samples)); });
  sweep("sample_seed", [](const SweepPlan& p) { return Number(static_cast<double>(p.sample_seed)); });
  sweep("controllers", [](const SweepPlan& p) { return p.controllers.empty() ? "automatic" : "given"; });
  sweep("max_points", [](const SweepPlan& p) { return Number(static_cast<double>(p.max_points)); });
  return c;
}

// The documented default's leading token: the text of its first backticks when it starts with
// one, else its first word ("required", "none", "automatic", "names").
std::string LeadingToken(const std::string& cell) {
  if (!cell.empty() && cell[0] == '`') {
    const auto e = cell.find('`', 1);
    std::string v = cell.substr(1, e == std::string::npos ? std::string::npos : e - 1);
    if (v.size() >= 2 && v.front() == '"' && v.back() == '"') v = v.substr(1, v.size() - 2);
    return v;
  }
  const auto e = cell.find_first_of(" :,;(");
  return cell.substr(0, e);
}

bool SameValue(const std::string& documented, const std::string& code) {
  char* end_d = nullptr;
  char* end_c = nullptr;
  const double d = std::strtod(documented.c_str(), &end_d);
  const double c = std::strtod(code.c_str(), &end_c);
  if (!documented.empty() && !code.empty() && *end_d == '\0' && *end_c == '\0')
    return std::abs(d - c) <= 1e-14 * std::max(1.0, std::abs(d));
  return documented == code;
}

// The table of the reader a section documents: "model", "controllers.irl_sdre", "" (top level).
std::string ReaderTable(const std::string& section) {
  if (section == "Top level") return "";
  if (section.rfind("[", 0) != 0) return "?";
  return section.substr(1, section.find(']') - 1);
}

// The keys that are documented before the reader accepts them (the lead adds them in the same
// issue). Remove an entry when its key is in the reader: a pending key that is accepted fails,
// so this list cannot go stale.
const std::set<std::string> kPendingKeys = {};

// "[model].A", or "name" for a key of the top level.
std::string KeyName(const std::string& table, const std::string& key) {
  return table.empty() ? key : "[" + table + "]." + key;
}

// Every documented key, by the reader table it belongs to, from scenarios/README.md.
std::map<std::string, std::vector<Row>> DocumentedKeys(const std::vector<Row>& rows) {
  std::map<std::string, std::vector<Row>> out;
  for (const Row& row : rows) {
    const std::string table = ReaderTable(row.section);
    if (table == "?" || row.cells.size() != 3) continue;
    const std::vector<std::string> key = Backticked(row.cells[0]);
    if (key.size() != 1 || row.cells[0] != "`" + key[0] + "`") continue;
    out[table].push_back(row);
  }
  return out;
}

class DocsScenarioReadme : public ::testing::Test {
 protected:
  void SetUp() override {
    rows_ = TableRows(ReadText("scenarios/README.md"));
    keys_ = DocumentedKeys(rows_);
  }
  std::vector<Row> rows_;
  std::map<std::string, std::vector<Row>> keys_;
};

TEST_F(DocsScenarioReadme, TheTablesAreThere) {
  // A change of format that this test no longer reads would make the other tests vacuous.
  for (const char* table : {"", "model", "cost", "simulation", "controllers.sdre", "controllers.irl_sdre", "sweep"})
    EXPECT_GE(keys_[table].size(), 2u) << "scenarios/README.md: no table of keys for [" << table << "]";
  EXPECT_GE(keys_["simulation"].size(), 20u);
}

TEST_F(DocsScenarioReadme, EveryKeyTheReaderAcceptsIsDocumented) {
  std::map<std::string, std::set<std::string>> accepted;
  for (const char* table : {"", "model", "cost", "simulation", "sweep"}) accepted[table] = AcceptedKeys(table);
  for (const ControllerEntry& entry : Controllers())
    accepted["controllers." + entry.name] = {entry.keys.begin(), entry.keys.end()};
  // Each controller of the registry has its own section, also one without keys.
  for (const ControllerEntry& entry : Controllers()) {
    const std::string section = "[controllers." + entry.name + "]";
    EXPECT_TRUE(std::any_of(rows_.begin(), rows_.end(), [&](const Row& r) { return r.section == section; }) ||
                ReadText("scenarios/README.md").find("### `" + section + "`") != std::string::npos)
        << "scenarios/README.md has no section " << section;
  }
  for (const auto& [table, keys] : accepted) {
    std::set<std::string> documented;
    for (const Row& r : keys_[table]) documented.insert(Backticked(r.cells[0])[0]);
    for (const std::string& k : keys)
      EXPECT_TRUE(documented.count(k)) << KeyName(table, k) << " is accepted by the reader but not documented in scenarios/README.md";
    for (const std::string& k : documented) {
      const std::string name = KeyName(table, k);
      if (kPendingKeys.count(name)) {
        EXPECT_FALSE(keys.count(k)) << name << " is in the reader now: remove it from kPendingKeys";
        continue;
      }
      EXPECT_TRUE(keys.count(k)) << name << " is documented in scenarios/README.md but the reader refuses it";
    }
  }
}

TEST_F(DocsScenarioReadme, EveryDocumentedDefaultIsTheCodes) {
  const std::map<std::string, DefaultCheck> checks = Checks();
  std::set<std::string> used;
  int compared = 0;
  for (const auto& [table, rows] : keys_) {
    for (const Row& row : rows) {
      const std::string key = Backticked(row.cells[0])[0];
      const std::string documented = LeadingToken(row.cells[1]);
      const std::string where = "scenarios/README.md:" + std::to_string(row.line) + ": " + KeyName(table, key);
      if (kPendingKeys.count(KeyName(table, key))) {  // its check, if any, waits for the reader too
        used.insert(row.section + " " + key);
        continue;
      }
      // The learner tables name their learners after the table's name: check each of them.
      std::vector<std::pair<std::string, std::function<void(Toml&)>>> variants = {{row.section + " " + key, nullptr}};
      const std::vector<std::string> words = Backticked(row.heading);
      if (table == "controllers.irl_sdre" && words.size() >= 2 && words[1] != "paper") {
        variants.clear();
        for (std::size_t i = 1; i < words.size(); ++i)
          variants.push_back({"[controllers.irl_sdre] * " + key, Learner(words[i])});
      }
      for (const auto& [id, learner] : variants) {
        Toml t;
        const auto check = checks.find(id);
        if (check != checks.end()) check->second.context(t);
        if (learner) learner(t);
        if (table.empty())
          t.Remove("", key);
        else
          t.Remove(table, key);
        if (documented == "required") {
          if (check != checks.end()) used.insert(id);
          // The refusal names the key itself: "missing key 'x0'", or "[model]: missing section".
          const std::string message = Refusal(t);
          const bool named = message.find("'" + key + "'") != std::string::npos ||
                             (table.empty() && message.find("[" + key + "]: missing") != std::string::npos);
          EXPECT_TRUE(named)
              << where << ": documented as required, but a file without it is "
              << (message.empty() ? "accepted" : "refused for another reason: " + message);
          continue;
        }
        if (documented == "none") {  // absent is allowed (and when there is a check, it shows nothing set)
          const std::string message = Refusal(t);
          EXPECT_EQ(message, "") << where << ": documented as optional, but a file without it is refused";
          if (check == checks.end() || !message.empty()) continue;
        }
        if (check == checks.end()) {
          ADD_FAILURE() << where << ": the default '" << documented << "' has no check here (add one to Checks())";
          continue;
        }
        used.insert(id);
        Scenario s;
        try {
          s = Parse(t);
        } catch (const std::exception& e) {
          ADD_FAILURE() << where << ": the probe scenario is refused: " << e.what() << "\n" << t.Text();
          continue;
        }
        const std::string code = check->second.value(s);
        ++compared;
        EXPECT_TRUE(SameValue(documented, code)) << where << ": documented default '" << documented
                                                 << "', the code gives '" << code << "'";
      }
    }
  }
  EXPECT_GE(compared, 40);
  // A check whose key lost its line in the README: a default that is no longer documented.
  for (const auto& [id, check] : checks)
    EXPECT_TRUE(used.count(id)) << id << ": the code has this default but scenarios/README.md no longer documents it";
}

// The automatic evaluation budget, the number of the issue: the README's "automatic, 50,000,
// plus 7 per sample instant" against SimOptions::EvaluationBudget().
TEST_F(DocsScenarioReadme, TheAutomaticEvaluationBudgetIsTheCodes) {
  std::string meaning;
  for (const Row& r : keys_["simulation"])
    if (r.cells[0] == "`max_rhs_evaluations`") meaning = r.cells[2];
  ASSERT_FALSE(meaning.empty());
  const auto number_after = [&](const std::string& text, const std::string& prefix) {
    const auto p = text.find(prefix);
    if (p == std::string::npos) return -1.0;
    std::string digits;
    for (std::size_t i = p + prefix.size(); i < text.size() && (std::isdigit(static_cast<unsigned char>(text[i])) || text[i] == ','); ++i)
      if (text[i] != ',') digits += text[i];
    return digits.empty() ? -1.0 : std::stod(digits);
  };
  const double base = number_after(meaning, "automatic, ");
  const double per_sample = number_after(meaning, "plus ");
  ASSERT_GT(base, 0.0) << meaning;
  ASSERT_GT(per_sample, 0.0) << meaning;
  SimOptions o;
  o.t0 = 0.0;
  o.t_final = 10.0;
  EXPECT_EQ(static_cast<double>(o.EvaluationBudget()), base);
  o.control.mode = ControlMode::kSampled;
  o.control.period = 0.01;  // 1000 sample instants
  EXPECT_EQ(static_cast<double>(o.EvaluationBudget()), base + 1000.0 * per_sample);
  o.max_rhs_evaluations = 1234;  // an explicit value is the budget
  EXPECT_EQ(o.EvaluationBudget(), 1234);
}

// The paper learner's automatic rollouts, "15 for n <= 3, n(n+1) beyond".
TEST_F(DocsScenarioReadme, ThePaperLearnersAutomaticRolloutsAreTheCodes) {
  bool found = false;
  for (const Row& r : keys_["controllers.irl_sdre"])
    if (r.cells[0] == "`rollouts`" && r.cells[2].find("15 for n <= 3, n(n+1) beyond") != std::string::npos) found = true;
  ASSERT_TRUE(found) << "the rule below is no longer the README's: change both";
  const IrlSdreSpec spec;
  for (int n = 1; n <= 8; ++n) EXPECT_EQ(spec.PaperOptions(n).rollouts, n <= 3 ? 15 : n * (n + 1)) << "n = " << n;
}

// ---------------------------------------------------------------------------------------------
// Statuses: README.md's "Statuses and exit codes".

class DocsStatuses : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string readme = ReadText("README.md");
    const auto a = readme.find("\n## Statuses and exit codes");
    ASSERT_NE(a, std::string::npos) << "README.md has no section 'Statuses and exit codes'";
    const auto b = readme.find("\n## ", a + 1);
    section_ = readme.substr(a, b == std::string::npos ? std::string::npos : b - a);
    rows_ = TableRows(section_);
  }

  // The status names documented under the heading that names `type` (e.g. `RunStatus`), each
  // with a meaning.
  template <typename E>
  void ExpectDocumented(const std::string& type) {
    std::map<std::string, std::string> documented;
    bool heading = false;
    for (const Row& r : rows_) {
      const std::vector<std::string> words = Backticked(r.heading);
      if (std::find(words.begin(), words.end(), type) == words.end()) continue;
      heading = true;
      ASSERT_EQ(r.cells.size(), 2u) << "README.md:" << r.line;
      const std::vector<std::string> name = Backticked(r.cells[0]);
      ASSERT_EQ(name.size(), 1u) << "README.md:" << r.line;
      documented[name[0]] = r.cells[1];
    }
    ASSERT_TRUE(heading) << "README.md, 'Statuses and exit codes': no table under a heading naming `" << type << "`";
    std::set<std::string> names;
    for (const auto& entry : EnumNames<E>::kNames) {
      const std::string name(entry.second);
      names.insert(name);
      const auto it = documented.find(name);
      EXPECT_TRUE(it != documented.end()) << type << " '" << name << "' is not in README.md's status section";
      if (it != documented.end())
        EXPECT_GE(it->second.size(), 10u) << type << " '" << name << "': the meaning is missing";
    }
    for (const auto& [name, meaning] : documented)
      EXPECT_TRUE(names.count(name)) << "README.md documents " << type << " '" << name << "', which the code does not have";
  }

  std::string section_;
  std::vector<Row> rows_;
};

TEST_F(DocsStatuses, RunStatus) { ExpectDocumented<RunStatus>("RunStatus"); }
TEST_F(DocsStatuses, CostStatus) { ExpectDocumented<CostStatus>("CostStatus"); }
TEST_F(DocsStatuses, IntegrationStatus) { ExpectDocumented<IntegrationStatus>("IntegrationStatus"); }
TEST_F(DocsStatuses, ModelFault) { ExpectDocumented<ModelFault>("ModelFault"); }
TEST_F(DocsStatuses, CareStatus) { ExpectDocumented<CareStatus>("CareStatus"); }
TEST_F(DocsStatuses, PlaceStatus) { ExpectDocumented<PlaceStatus>("PlaceStatus"); }
TEST_F(DocsStatuses, IrlStatus) { ExpectDocumented<IrlStatus>("IrlStatus"); }
TEST_F(DocsStatuses, LearnStatus) { ExpectDocumented<LearnStatus>("LearnStatus"); }

TEST_F(DocsStatuses, TheRuleForRegulatedIsOneMarkedSentence) {
  // The lead replaces this sentence when the rule changes: it must stay one, and findable.
  const auto p = section_.find("**The rule for `regulated`:**");
  ASSERT_NE(p, std::string::npos);
  EXPECT_EQ(section_.find("**The rule for `regulated`:**", p + 1), std::string::npos);
}

TEST_F(DocsStatuses, EveryExitCodeHasAMeaning) {
  std::set<std::string> codes;
  for (const Row& r : rows_)
    if (r.section == "Exit codes" && r.cells.size() == 2 && r.cells[1].size() >= 10) codes.insert(r.cells[0]);
  // main.cpp and the subcommands return these (apps/sdre/main.cpp, apps/sdre/commands.hpp).
  for (const char* code : {"0", "1", "2", "3", "4", "70"}) EXPECT_TRUE(codes.count(code)) << "exit code " << code;
}

}  // namespace
}  // namespace sdre
