// Scenario files in TOML: the format is documented, key by key, in scenarios/README.md and by
// example in scenarios/paper.toml. Every table checks its keys, so a typo is an error naming the
// key, and every value is checked where it is read, so a message points at the line and column
// of the offending value ("paper.toml:12:8: [model].A[1][0]: unknown variable 'y' ...").

#include <sdre/io/scenario.hpp>
#include <sdre/io/expression_model.hpp>
#include <sdre/io/input_file.hpp>
#include <sdre/io/output_times.hpp>
#include <sdre/sim/sim_options.hpp>
#include <sdre/util/did_you_mean.hpp>

#include <toml++/toml.h>

#include "detail/checks.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <climits>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <sstream>
#include <utility>

static_assert(TOML_EXCEPTIONS, "scenario_file.cpp reports toml::parse_error, which needs toml++ with exceptions");

namespace sdre {
namespace {

std::string Join(const std::vector<std::string>& names) {
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i) out += (i ? ", " : "") + names[i];
  return out;
}

std::string Quote(const std::string& s) { return "\"" + s + "\""; }

// "[i]". Built by appending: GCC 12 warns falsely (-Wrestrict, PR 105329) on "[" + to_string(i).
std::string Index(std::size_t i) {
  std::string s(1, '[');
  s += std::to_string(i);
  s += ']';
  return s;
}

std::string ShowNumber(double v) {
  char buf[64];
  const auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, v);
  return ec == std::errc() ? std::string(buf, ptr) : std::to_string(v);
}

// "a string (\"3, 1\")", "an integer (4)", "a table", ...: what a value is, for "got ..." messages.
std::string Describe(const toml::node& n) {
  if (const auto* s = n.as_string()) return "a string (" + Quote(s->get()) + ")";
  if (const auto* i = n.as_integer()) return "an integer (" + std::to_string(i->get()) + ")";
  if (const auto* f = n.as_floating_point()) return "a float (" + ShowNumber(f->get()) + ")";
  if (const auto* b = n.as_boolean()) return std::string("a boolean (") + (b->get() ? "true" : "false") + ")";
  if (n.is_array()) return "an array";
  if (n.is_table()) return "a table";
  if (n.is_date()) return "a date";
  if (n.is_time()) return "a time";
  if (n.is_date_time()) return "a date-time";
  return "a value of unknown type";
}

std::vector<std::string> ControllerNames() {
  std::vector<std::string> out;
  for (const ControllerEntry& entry : Controllers()) out.push_back(entry.name);
  return out;
}

// A table of the file with the name it is shown by: "" for the root, "simulation",
// "controllers.irl_sdre", ...
struct Table {
  const toml::table* t = nullptr;
  std::string name;

  std::string Path(std::string_view key) const {
    return name.empty() ? std::string(key) : "[" + name + "]." + std::string(key);
  }
  std::string Shown() const { return name.empty() ? "the top level" : "[" + name + "]"; }
  const toml::node* Get(std::string_view key) const { return t->get(key); }
};

class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}

  /// "FILE:LINE:COLUMN: PATH: message", or "FILE: PATH: message" when there is no position.
  [[noreturn]] void Fail(const toml::source_region* where, const std::string& path, const std::string& message) const {
    std::string out = source_;
    if (where != nullptr && where->begin.line > 0)
      out += ":" + std::to_string(where->begin.line) + ":" + std::to_string(where->begin.column);
    out += ": ";
    if (!path.empty()) out += path + ": ";
    throw ScenarioError(out + message);
  }
  [[noreturn]] void Fail(const toml::node& at, const std::string& path, const std::string& message) const {
    Fail(&at.source(), path, message);
  }
  [[noreturn]] void Fail(const Table& table, const std::string& message) const {
    Fail(&table.t->source(), table.name.empty() ? "" : "[" + table.name + "]", message);
  }

  // Every key of the table must be one of `known`.
  void CheckKeys(const Table& table, const std::vector<std::string>& known) const {
    for (const auto& [key, node] : *table.t) {
      const std::string k(key.str());
      if (std::find(known.begin(), known.end(), k) != known.end()) continue;
      const std::string hint = DidYouMean(k, known);
      Fail(&key.source(), table.Path(k),
           "unknown key in " + table.Shown() + "; " +
               (known.empty() ? "this table takes no keys" : hint + "the known keys are " + Join(known)));
    }
  }

  const toml::node& Require(const Table& table, std::string_view key, const std::string& what) const {
    const toml::node* n = table.Get(key);
    if (n == nullptr) Fail(table, "missing key '" + std::string(key) + "' (" + what + ")");
    return *n;
  }

  std::optional<Table> Section(const toml::table& root, const std::string& name, bool required) const {
    const toml::node* n = root.get(name);
    if (n == nullptr) {
      if (required)
        Fail(nullptr, "[" + name + "]",
             "missing section; a scenario has the tables [model], [cost], [simulation] and [controllers.*]");
      return std::nullopt;
    }
    if (!n->is_table()) Fail(*n, name, "must be a table ([" + name + "]), got " + Describe(*n));
    return Table{n->as_table(), name};
  }

  double Number(const toml::node& n, const std::string& path) const {
    double v = 0.0;
    if (const auto* i = n.as_integer()) {
      v = static_cast<double>(i->get());
    } else if (const auto* f = n.as_floating_point()) {
      v = f->get();
    } else {
      Fail(n, path, "expected a number, got " + Describe(n));
    }
    if (!std::isfinite(v)) Fail(n, path, "expected a finite number, got " + ShowNumber(v));
    return v;
  }

  long long Integer(const toml::node& n, const std::string& path, long long min, long long max) const {
    const auto* i = n.as_integer();
    if (i == nullptr) Fail(n, path, "expected an integer, got " + Describe(n));
    if (i->get() < min || i->get() > max)
      Fail(n, path, "must be in [" + std::to_string(min) + ", " + std::to_string(max) + "], got " +
                        std::to_string(i->get()));
    return i->get();
  }

  std::string String(const toml::node& n, const std::string& path) const {
    const auto* s = n.as_string();
    if (s == nullptr) Fail(n, path, "expected a string, got " + Describe(n));
    return s->get();
  }

  bool Bool(const toml::node& n, const std::string& path) const {
    const auto* b = n.as_boolean();
    if (b == nullptr) Fail(n, path, "expected true or false, got " + Describe(n));
    return b->get();
  }

  const toml::array& Array(const toml::node& n, const std::string& path, const std::string& of) const {
    const auto* a = n.as_array();
    if (a == nullptr) Fail(n, path, "expected an array of " + of + ", got " + Describe(n));
    return *a;
  }

  std::vector<double> Numbers(const toml::node& n, const std::string& path) const {
    std::vector<double> out;
    const toml::array& a = Array(n, path, "numbers");
    for (std::size_t i = 0; i < a.size(); ++i) out.push_back(Number(a[i], path + Index(i)));
    return out;
  }

  std::vector<std::string> Names(const toml::node& n, const std::string& path) const {
    std::vector<std::string> out;
    const toml::array& a = Array(n, path, "names (strings)");
    for (std::size_t i = 0; i < a.size(); ++i) out.push_back(String(a[i], path + Index(i)));
    return out;
  }

  // Where each entry of the expression model came from, keyed by the entry names of
  // ExpressionError ("A[1][0]", "f[1]", "constants.k", "states[2]").
  struct Origin {
    std::string path;
    const toml::node* node = nullptr;
  };
  std::map<std::string, Origin> origins;

  void Remember(const std::string& entry, const std::string& path, const toml::node& n) { origins[entry] = {path, &n}; }

  // An entry of a matrix or vector: a number (kept exactly) or an expression string.
  std::string Entry(const toml::node& n, const std::string& entry, const std::string& path) {
    Remember(entry, path, n);
    if (const auto* s = n.as_string()) return s->get();
    if (n.is_integer()) return std::to_string(n.as_integer()->get());
    if (n.is_floating_point()) return ShowNumber(Number(n, path));
    Fail(n, path, "expected a number or an expression string, got " + Describe(n));
  }

  std::vector<std::string> ExpressionVector(const Table& table, const std::string& key) {
    const toml::node& n = *table.Get(key);
    const std::string path = table.Path(key);
    Remember(key, path, n);
    const toml::array& a = Array(n, path, "numbers or expression strings");
    std::vector<std::string> out;
    for (std::size_t i = 0; i < a.size(); ++i) {
      const std::string index = Index(i);
      out.push_back(Entry(a[i], key + index, path + index));
    }
    return out;
  }

  ExpressionMatrix Matrix(const Table& table, const std::string& key) {
    const toml::node& n = *table.Get(key);
    const std::string path = table.Path(key);
    Remember(key, path, n);
    const std::string of = "rows (an array of arrays of numbers or expression strings)";
    const toml::array& rows = Array(n, path, of);
    ExpressionMatrix out;
    for (std::size_t i = 0; i < rows.size(); ++i) {
      const std::string ri = Index(i);
      Remember(key + ri, path + ri, rows[i]);
      const auto* row = rows[i].as_array();
      if (row == nullptr)
        Fail(rows[i], path + ri, "expected a row (an array of numbers or expression strings), got " + Describe(rows[i]) +
                                      "; write a matrix as rows, e.g. " + key + " = [[\"1\", \"0\"], [\"0\", \"1\"]]");
      out.emplace_back();
      for (std::size_t j = 0; j < row->size(); ++j) {
        const std::string rj = ri + Index(j);
        out.back().push_back(Entry((*row)[j], key + rj, path + rj));
      }
    }
    return out;
  }

  [[noreturn]] void Fail(const ExpressionError& e, const Table& fallback) const {
    std::string why = e.what();
    const std::string prefix = e.entry() + ": ";
    if (why.compare(0, prefix.size(), prefix) == 0) why.erase(0, prefix.size());
    const auto it = origins.find(e.entry());
    if (it == origins.end()) Fail(fallback, e.entry() + ": " + why);
    Fail(*it->second.node, it->second.path, why);
  }

 private:
  std::string source_;
};

// ---- sections -----------------------------------------------------------------------------

const std::vector<std::string> kTopKeys = {"name",       "constants",   "expressions", "model",
                                           "cost",       "simulation",  "controllers", "sweep"};
const std::vector<std::string> kModelKeys = {"states", "inputs", "A", "B", "f", "g", "time_varying",
                                             "u_min", "u_max", "state_labels", "input_labels"};
const std::vector<std::string> kCostKeys = {"Q", "R"};
const std::vector<std::string> kOde45Keys = {"rel_tol", "abs_tol", "refine", "max_step", "initial_step"};
const std::vector<std::string> kFixedStepKeys = {"step"};

// [simulation]'s keys: SimOptions' table (sim_options.hpp) and max_states, which bounds the
// controllers rather than the run (CheckStateLimit).
std::vector<std::string> SimulationKeys() {
  std::vector<std::string> keys;
  for (const OptionKey<SimOptions>& k : SimOptionKeys()) keys.emplace_back(k.name);
  keys.emplace_back("max_states");
  return keys;
}

// A table of the file as the SettingsTable a controller's reader asks (registry.hpp): values come
// with their location, and errors are ScenarioErrors that point at them.
class TomlSettings final : public SettingsTable {
 public:
  TomlSettings(const Reader& r, const Table& t) : r_(r), t_(t) {}
  bool Has(std::string_view key) const override { return t_.Get(key) != nullptr; }
  double Number(std::string_view key) const override { return r_.Number(At(key), t_.Path(key)); }
  long long Integer(std::string_view key, long long min, long long max) const override {
    return r_.Integer(At(key), t_.Path(key), min, max);
  }
  bool Bool(std::string_view key) const override { return r_.Bool(At(key), t_.Path(key)); }
  std::string String(std::string_view key) const override { return r_.String(At(key), t_.Path(key)); }
  std::vector<double> Numbers(std::string_view key) const override { return r_.Numbers(At(key), t_.Path(key)); }
  std::vector<std::vector<double>> Rows(std::string_view key) const override {
    const toml::array* a = At(key).as_array();
    if (a == nullptr || a->empty()) Fail(key, "must be a non-empty array of rows, e.g. [[1.0, 2.0]]");
    std::vector<std::vector<double>> out;
    for (std::size_t i = 0; i < a->size(); ++i) {
      out.push_back(r_.Numbers((*a)[i], t_.Path(key) + Index(i)));
      if (out.back().size() != out.front().size())
        FailAt(key, i, "row " + std::to_string(i) + " has " + std::to_string(out.back().size()) + " entries, row 0 " +
                           std::to_string(out.front().size()));
    }
    return out;
  }
  [[noreturn]] void Fail(std::string_view key, const std::string& message) const override {
    if (key.empty() || t_.Get(key) == nullptr) r_.Fail(t_, message);
    r_.Fail(At(key), t_.Path(key), message);
  }
  [[noreturn]] void FailAt(std::string_view key, std::size_t index, const std::string& message) const override {
    const toml::array* a = At(key).as_array();
    if (a == nullptr || index >= a->size()) Fail(key, message);
    r_.Fail((*a)[index], t_.Path(key) + Index(index), message);
  }

 private:
  const toml::node& At(std::string_view key) const {
    const toml::node* n = t_.Get(key);
    if (n == nullptr) r_.Fail(t_, "missing key '" + std::string(key) + "'");
    return *n;
  }
  const Reader& r_;
  const Table& t_;
};

// The entries of a table in the order of the file (toml++ keeps a table sorted by key), for
// tables whose entries may refer to earlier ones.
std::vector<std::pair<std::string, const toml::node*>> InFileOrder(const toml::table& t) {
  std::vector<std::pair<std::string, const toml::node*>> out;
  for (const auto& [key, node] : t) out.emplace_back(std::string(key.str()), &node);
  std::stable_sort(out.begin(), out.end(), [](const auto& a, const auto& b) {
    const auto& x = a.second->source().begin;
    const auto& y = b.second->source().begin;
    return x.line != y.line ? x.line < y.line : x.column < y.column;
  });
  return out;
}

// A number that may be -inf or +inf (an actuator limit), never NaN.
double NumberOrInfinity(const Reader& r, const toml::node& n, const std::string& path) {
  if (const auto* f = n.as_floating_point())
    if (std::isinf(f->get())) return f->get();
  return r.Number(n, path);
}

// [model] u_min, u_max: arrays of m numbers, +-inf for no limit, u_min < u_max entry-wise.
void ReadInputLimits(const Reader& r, const Table& model, Model& out) {
  const int m = out.num_inputs;
  Eigen::VectorXd limits[2];
  const char* keys[2] = {"u_min", "u_max"};
  for (int k = 0; k < 2; ++k) {
    const toml::node* v = model.Get(keys[k]);
    if (v == nullptr) continue;
    const std::string path = model.Path(keys[k]);
    const toml::array& a = r.Array(*v, path, "numbers (one per input; inf for no limit)");
    if (static_cast<int>(a.size()) != m)
      r.Fail(*v, path, "must have " + std::to_string(m) + (m == 1 ? " entry" : " entries") + " (one per input), got " +
                           std::to_string(a.size()));
    limits[k].resize(m);
    for (int i = 0; i < m; ++i) limits[k](i) = NumberOrInfinity(r, a[static_cast<std::size_t>(i)], path + Index(static_cast<std::size_t>(i)));
  }
  for (int i = 0; i < m; ++i) {
    const double lo = limits[0].size() ? limits[0](i) : -std::numeric_limits<double>::infinity();
    const double hi = limits[1].size() ? limits[1](i) : std::numeric_limits<double>::infinity();
    if (!(lo < hi) || lo == std::numeric_limits<double>::infinity() || hi == -std::numeric_limits<double>::infinity()) {
      const int k = limits[1].size() ? 1 : 0;
      const toml::node& at = (*model.Get(keys[k])->as_array())[static_cast<std::size_t>(i)];
      r.Fail(at, model.Path(keys[k]) + Index(static_cast<std::size_t>(i)),
             "u_min must be below u_max for input " + std::to_string(i) + ", got u_min = " + ShowNumber(lo) +
                 " and u_max = " + ShowNumber(hi));
    }
  }
  out.u_min = limits[0];
  out.u_max = limits[1];
}

// [model] state_labels, input_labels: display names, one per state / input, none empty.
std::vector<std::string> ReadLabels(const Reader& r, const Table& model, const char* key, std::size_t count,
                                    const char* of) {
  const toml::node* v = model.Get(key);
  if (v == nullptr) return {};
  const std::string path = model.Path(key);
  std::vector<std::string> labels = r.Names(*v, path);
  if (labels.size() != count)
    r.Fail(*v, path, "must have " + std::to_string(count) + " labels (one per " + of + "), got " + std::to_string(labels.size()));
  for (std::size_t i = 0; i < labels.size(); ++i)
    if (labels[i].find_first_not_of(" \t") == std::string::npos || labels[i].find_first_of("\n\r") != std::string::npos)
      r.Fail((*v->as_array())[i], path + Index(i), "a label must be one line of text, not empty");
  return labels;
}

Model ReadModel(Reader& r, const std::string& name, const std::optional<Table>& constants,
                const std::optional<Table>& expressions, const Table& model, const Table& cost,
                const std::vector<std::pair<std::string, double>>& overrides, std::map<std::string, double>& values) {
  ExpressionModelSpec spec;
  spec.name = name;
  std::vector<NamedExpression> constant_texts;
  if (constants) {
    for (const auto& [k, node] : InFileOrder(*constants->t)) {
      const std::string path = constants->Path(k);
      r.Remember("constants." + k, path, *node);
      if (const auto* text = node->as_string()) constant_texts.push_back({k, text->get()});
      else if (node->is_number()) constant_texts.push_back({k, ShowNumber(r.Number(*node, path))});
      else r.Fail(*node, path, "expected a number or an expression of earlier constants (a string), got " + Describe(*node));
    }
  }
  std::map<std::string, double> set;
  for (const auto& [name, v] : overrides) {
    const std::string k = name;  // (a structured binding cannot be captured in C++17)
    if (std::none_of(constant_texts.begin(), constant_texts.end(), [&](const NamedExpression& c) { return c.name == k; }))
      r.Fail(nullptr, "[constants]", "has no constant '" + k + "' to set (a sweep axis names one)");
    if (!std::isfinite(v)) r.Fail(nullptr, "[constants]." + k, "the value set is not finite");
    set[k] = v;
  }
  try {
    spec.constants = EvaluateConstants(constant_texts, set);
  } catch (const ExpressionError& e) {
    r.Fail(e, *constants);
  }
  if (expressions) {
    for (const auto& [k, node] : InFileOrder(*expressions->t)) {
      const std::string path = expressions->Path(k);
      r.Remember("expressions." + k, path, *node);
      if (const auto* text = node->as_string()) spec.expressions.push_back({k, text->get()});
      else if (node->is_number()) spec.expressions.push_back({k, ShowNumber(r.Number(*node, path))});
      else r.Fail(*node, path, "expected an expression (a string), got " + Describe(*node));
    }
  }
  if (const toml::node* v = model.Get("time_varying"))
    spec.time = r.Bool(*v, model.Path("time_varying")) ? TimeUse::kEverywhere : TimeUse::kNowhere;
  values = spec.constants;
  r.CheckKeys(model, kModelKeys);
  r.CheckKeys(cost, kCostKeys);
  const std::string n_of = "an array of state names, e.g. [\"x1\", \"x2\"]";
  spec.states = r.Names(r.Require(model, "states", n_of), model.Path("states"));
  spec.inputs = r.Names(r.Require(model, "inputs", "an array of input names, e.g. [\"u\"]"), model.Path("inputs"));
  for (std::size_t i = 0; i < spec.states.size(); ++i)
    r.Remember("states" + Index(i), model.Path("states") + Index(i),
               (*model.Get("states")->as_array())[i]);
  for (std::size_t i = 0; i < spec.inputs.size(); ++i)
    r.Remember("inputs" + Index(i), model.Path("inputs") + Index(i),
               (*model.Get("inputs")->as_array())[i]);
  r.Remember("states", model.Path("states"), *model.Get("states"));
  r.Remember("inputs", model.Path("inputs"), *model.Get("inputs"));
  const std::string n = std::to_string(spec.states.size()), m = std::to_string(spec.inputs.size());
  r.Require(model, "A", "the SDC matrix A(x), " + n + " x " + n + ", as rows");
  r.Require(model, "B", "the input matrix B(x), " + n + " x " + m + ", as rows");
  r.Require(cost, "Q", "the state weight Q(x), " + n + " x " + n + ", as rows");
  r.Require(cost, "R", "the input weight R(x), " + m + " x " + m + ", as rows");
  spec.A = r.Matrix(model, "A");
  spec.B = r.Matrix(model, "B");
  spec.Q = r.Matrix(cost, "Q");
  spec.R = r.Matrix(cost, "R");
  if (model.Get("f") != nullptr) spec.f = r.ExpressionVector(model, "f");
  if (model.Get("g") != nullptr) {
    spec.g = r.Matrix(model, "g");
    if (spec.g.empty()) r.Fail(*model.Get("g"), model.Path("g"), "must be " + n + " x " + m + ", got an empty array");
  }
  if (model.Get("f") != nullptr && spec.f.empty())
    r.Fail(*model.Get("f"), model.Path("f"), "must have " + n + " entries, got an empty array");
  Model out;
  try {
    out = MakeExpressionModel(spec);
  } catch (const ExpressionError& e) {
    r.Fail(e, model);
  }
  ReadInputLimits(r, model, out);
  out.state_labels = ReadLabels(r, model, "state_labels", spec.states.size(), "state");
  out.input_labels = ReadLabels(r, model, "input_labels", spec.inputs.size(), "input");
  return out;
}

// An OptionError at the value it is about: an entry of a table (a trigger; `at_name`: the entry's
// name, for a name the key does not know), an entry of an array, the key's value, or the table
// when the file leaves the key out.
[[noreturn]] void FailOption(const Reader& r, const Table& sim, const OptionError& e, bool at_name = false) {
  const toml::node* v = e.key.empty() ? nullptr : sim.Get(e.key);
  if (v == nullptr) r.Fail(sim, e.Message());
  const std::string path = sim.Path(e.key);
  if (const toml::table* t = v->as_table(); t != nullptr && !e.entry.empty())
    for (const auto& [key, node] : *t)
      if (key.str() == e.entry) {
        if (at_name) r.Fail(&key.source(), path + "." + e.entry, e.reason);
        r.Fail(node, path + "." + e.entry, e.reason);
      }
  if (const toml::array* a = v->as_array(); a != nullptr && e.index && *e.index < a->size())
    r.Fail((*a)[*e.index], path + Index(*e.index), e.Message());
  r.Fail(*v, path, e.Message());
}

// output_times: a grid text or an array; what the file can get wrong in its own terms.
std::vector<double> ReadOutputTimes(const Reader& r, const toml::node& v, const std::string& path) {
  if (const auto* text = v.as_string()) {
    try {
      return ParseOutputTimes(text->get());
    } catch (const std::invalid_argument& e) {
      r.Fail(v, path, e.what());
    }
  }
  if (!v.is_array()) r.Fail(v, path, "expected a grid \"from:step:to\" or an array of times, got " + Describe(v));
  const std::vector<double> times = r.Numbers(v, path);
  if (times.empty()) r.Fail(v, path, "an empty list of output times");
  for (std::size_t i = 1; i < times.size(); ++i)
    if (!(times[i] > times[i - 1]))
      r.Fail((*v.as_array())[i], path + Index(i), "the output times must be strictly increasing, but " +
                                                      ShowNumber(times[i]) + " follows " + ShowNumber(times[i - 1]));
  return times;
}

// triggers = {sdc = 0.1, ...}: names to numbers (the names are the table's to check).
std::vector<std::pair<std::string, double>> ReadTriggers(const Reader& r, const toml::node& v, const std::string& path) {
  const toml::table* t = v.as_table();
  if (t == nullptr)
    r.Fail(v, path, "expected a table of triggers, e.g. triggers = {sdc = 0.1, lyapunov = 0.5}, got " + Describe(v));
  std::vector<std::pair<std::string, double>> out;
  for (const auto& [key, node] : *t) out.emplace_back(std::string(key.str()), r.Number(node, path + "." + std::string(key.str())));
  return out;
}

// A key's value as its table entry's type says (sim_options.hpp, OptionType).
OptionValue ReadOption(const Reader& r, const Table& sim, const OptionKey<SimOptions>& key, int n) {
  const toml::node& v = *sim.Get(key.name);
  const std::string path = sim.Path(key.name);
  switch (key.type) {
    case OptionType::kNumber: return r.Number(v, path);
    case OptionType::kInteger: return r.Integer(v, path, key.min, key.max);
    case OptionType::kBool: return r.Bool(v, path);
    case OptionType::kEnum: return r.String(v, path);
    case OptionType::kNumbers: return r.Numbers(v, path);
    case OptionType::kTolerance:
      if (v.is_array()) return r.Numbers(v, path);
      if (!v.is_number())
        r.Fail(v, path, "expected a number or an array of " + std::to_string(n) + " numbers, got " + Describe(v));
      return std::vector<double>{r.Number(v, path)};
    case OptionType::kTimes: return ReadOutputTimes(r, v, path);
    case OptionType::kTriggers: return ReadTriggers(r, v, path);
    case OptionType::kRows: break;  // no [simulation] key is a matrix
  }
  r.Fail(v, path, "a key of unknown type");
}

// Keys of the other integrator are errors rather than silently unused settings; a fixed step
// must be given.
void CheckIntegratorKeys(const Reader& r, const Table& sim, const SimOptions& o) {
  const bool ode45 = o.integrator == IntegratorKind::kOde45;
  const std::string integrator = Quote(std::string(NameOf(o.integrator)));
  for (const std::string& key : ode45 ? kFixedStepKeys : kOde45Keys)
    if (const toml::node* v = sim.Get(key))
      r.Fail(*v, sim.Path(key),
             ode45 ? "step is an option of the fixed-step integrators (rk4, euler); ode45 chooses its own steps "
                     "(its options are rel_tol, abs_tol, refine, max_step, initial_step)"
                   : key + " is an option of ode45; integrator = " + integrator + " takes a fixed step = ...");
  if (!ode45) r.Require(sim, "step", "integrator = " + integrator + " needs a fixed step size");
}

// What the file must say about the span and the control mode before the options are checked as
// a whole: the output times within it, a sampled mode's period.
void CheckSpanAndMode(const Reader& r, const Table& sim, const SimOptions& o) {
  if (const toml::node* v = sim.Get("output_times"))
    if (o.output_times.front() < o.t0 || o.output_times.back() > o.t_final)
      r.Fail(*v, sim.Path("output_times"), "the output times must lie within [t0, t_final] = [" + ShowNumber(o.t0) +
                                               ", " + ShowNumber(o.t_final) + "], got " +
                                               ShowNumber(o.output_times.front()) + " to " +
                                               ShowNumber(o.output_times.back()));
  if (o.control.mode == ControlMode::kSampled && sim.Get("control_period") == nullptr)
    r.Fail(*sim.Get("control"), sim.Path("control_period"),
           "missing: control = \"sampled\" needs control_period, the time between samples (a number > 0)");
}

// [simulation], key by key from SimOptions' table; then the options as a whole.
SimOptions ReadSimulation(Reader& r, const Table& sim, int n) {
  r.CheckKeys(sim, SimulationKeys());
  r.Require(sim, "x0", "the initial state, an array of " + std::to_string(n) + " numbers");
  r.Require(sim, "t_final", "the final time, a number");
  SimOptions o;
  const OptionKey<SimOptions>& integrator = *FindSimOption("integrator");
  if (sim.Get(integrator.name) != nullptr)  // first: it decides which keys the file may have
    if (const auto e = integrator.set(o, ReadOption(r, sim, integrator, n))) FailOption(r, sim, *e);
  CheckIntegratorKeys(r, sim, o);
  for (const OptionKey<SimOptions>& key : SimOptionKeys())
    if (&key != &integrator && sim.Get(key.name) != nullptr)
      if (const auto e = key.set(o, ReadOption(r, sim, key, n))) FailOption(r, sim, *e, true);
  CheckSpanAndMode(r, sim, o);
  if (const auto e = CheckSimOptions(o, n)) FailOption(r, sim, *e);
  return o;
}

std::vector<ControllerSpec> ReadControllers(Reader& r, const Table& controllers, int n, int m);

// Bounded work: sdre and irl_sdre solve a CARE (or a least-squares problem in n(n+1)/2 unknowns)
// of the model's size at every gain request, O(n^3) each and thousands of requests per run: a
// 500-state scenario ran for hours (scenario-hang-09). The default limit, 100 states, keeps a run
// to minutes; [simulation] max_states raises it.
constexpr long long kDefaultMaxStates = 100;
void CheckStateLimit(const Reader& r, const Scenario& s, const Table& model, const Table& sim) {
  long long limit = kDefaultMaxStates;
  if (const toml::node* v = sim.Get("max_states")) limit = r.Integer(*v, sim.Path("max_states"), 1, 100000);
  if (s.model.num_states <= limit) return;
  for (const ControllerSpec& spec : s.controllers) {
    if (!ControllerEntryOf(spec).solves_per_request) continue;
    const std::string name = ControllerName(spec);
    const toml::node* states = model.Get("states");
    const std::string msg = std::to_string(s.model.num_states) + " states, but [controllers." + name +
                            "] takes at most " + std::to_string(limit) + (sim.Get("max_states") ? "" : " by default") +
                            ": every gain request solves a problem of the model's size (O(n^3) work, thousands of "
                            "requests per run); raise the limit with [simulation] max_states = N";
    if (states != nullptr) r.Fail(*states, model.Path("states"), msg);
    r.Fail(model, msg);
  }
}

std::vector<ControllerSpec> ReadControllers(Reader& r, const Table& controllers, int n, int m) {
  for (const auto& [key, node] : *controllers.t) {
    const std::string k(key.str());
    if (FindController(k) == nullptr)
      r.Fail(&key.source(), controllers.Path(k),
             "unknown controller '" + k + "'; " + DidYouMean(k, ControllerNames()) + "known: " + ControllerNameList());
    if (!node.is_table())
      r.Fail(node, controllers.Path(k), "expected a table ([controllers." + k + "], empty for the defaults), got " +
                                            Describe(node));
  }
  // A fixed order whatever the file's: the registry's, which is the order of the paper's Table I.
  std::vector<ControllerSpec> out;
  for (const ControllerEntry& entry : Controllers()) {
    const toml::node* node = controllers.Get(entry.name);
    if (node == nullptr) continue;
    const Table t{node->as_table(), "controllers." + entry.name};
    r.CheckKeys(t, entry.keys);
    out.push_back(entry.read(TomlSettings(r, t), n));
    if (entry.check_inputs != nullptr) entry.check_inputs(TomlSettings(r, t), out.back(), m);
  }
  if (out.empty()) {
    std::string tables;
    for (const ControllerEntry& entry : Controllers()) tables += (tables.empty() ? "" : ", ") + ("[controllers." + entry.name + "]");
    r.Fail(controllers, "no controller; add at least one of the tables " + tables);
  }
  return out;
}

// What SolveCare() would reject at every state is better reported now, at the matrix in the file,
// than as a failed run: the SDC matrices must be finite, Q and R symmetric and R positive
// definite. Checked at x0, the one state known before the simulation.
void CheckAtInitialState(const Reader& r, const Model& model, const Eigen::VectorXd& x0, const Table& model_table,
                         const Table& cost) {
  const SdcMatrices s = model.Evaluate(x0);
  const std::string at = " at x0 = " + detail::ShowVector(x0);
  const std::pair<const char*, const Eigen::MatrixXd*> all[] = {{"A", &s.A}, {"B", &s.B}, {"Q", &s.Q}, {"R", &s.R}};
  for (const auto& [name, M] : all) {
    const Table& t = (name[0] == 'A' || name[0] == 'B') ? model_table : cost;
    if (!M->allFinite())
      r.Fail(*t.Get(name), t.Path(name), std::string(name) + "(x0) is not finite: " + detail::Show(*M) + at);
  }
  for (const auto& [name, M] : {std::pair{"Q", &s.Q}, std::pair{"R", &s.R}}) {
    try {
      detail::CheckSymmetric(std::string(name) + "(x0)", *M);
    } catch (const std::invalid_argument& e) {
      r.Fail(*cost.Get(name), cost.Path(name), e.what() + at);
    }
  }
  if (s.R.llt().info() != Eigen::Success)
    r.Fail(*cost.Get("R"), cost.Path("R"), "R(x0) must be positive definite, got " + detail::Show(s.R) + at);
}

}  // namespace

namespace {

// [sweep]: an axis per state or constant name ({from, to, points} or a list of numbers), seeds
// ({from, to} or a list of whole numbers), samples, sample_seed, controllers, max_points.
SweepPlan ReadSweep(const Reader& r, const Table& t, const Scenario& s) {
  SweepPlan plan;
  const std::vector<std::string> states = s.model.StateNames();
  for (const auto& [key, node] : *t.t) {
    const std::string k(key.str());
    const std::string path = t.Path(k);
    if (k == "samples") {
      plan.samples = static_cast<std::size_t>(r.Integer(node, path, 1, 1000000000000LL));
    } else if (k == "sample_seed") {
      plan.sample_seed = static_cast<std::uint64_t>(r.Integer(node, path, 0, LLONG_MAX));
    } else if (k == "controllers") {
      plan.controllers = r.Names(node, path);
      for (const std::string& c : plan.controllers)
        if (FindController(c) == nullptr)
          r.Fail(node, path, "unknown controller \"" + c + "\"; " + DidYouMean(c, ControllerNames()) + "known: " + ControllerNameList());
    } else if (k == "max_points") {
      plan.max_points = static_cast<std::size_t>(r.Integer(node, path, 1, 1000000000000LL));
    } else if (k == "seeds") {
      if (const auto* tab = node.as_table()) {
        const Table st{tab, t.name + ".seeds"};
        r.CheckKeys(st, {"from", "to"});
        const toml::node* a = st.Get("from");
        const toml::node* b = st.Get("to");
        if (a == nullptr || b == nullptr) r.Fail(node, path, "expected {from = A, to = B}, whole numbers");
        const long long from = r.Integer(*a, st.Path("from"), 0, LLONG_MAX), to = r.Integer(*b, st.Path("to"), 0, LLONG_MAX);
        try {
          plan.axes.push_back(SeedAxis(from, to, path));
        } catch (const SweepError& e) {
          r.Fail(node, "", e.what());
        }
      } else {
        SweepAxis axis;
        axis.name = "seed";
        axis.kind = SweepAxis::Kind::kSeed;
        const toml::array& arr = r.Array(node, path, "whole numbers >= 0");
        if (arr.empty()) r.Fail(node, path, "the list of seeds is empty");
        for (std::size_t i = 0; i < arr.size(); ++i)
          axis.values.push_back(static_cast<double>(r.Integer(arr[i], path + Index(i), 0, 1LL << 53)));
        axis.from = axis.values.front();
        axis.to = axis.values.back();
        plan.axes.push_back(axis);
      }
    } else {
      const bool state = std::find(states.begin(), states.end(), k) != states.end();
      if (!state && s.constants.count(k) == 0) {
        std::string constants;
        for (const auto& [c, v] : s.constants) constants += (constants.empty() ? "" : ", ") + c;
        r.Fail(node, path, "unknown key: not one of samples, sample_seed, seeds, controllers, max_points, a state (" +
                               Join(states) + ") or a constant of [constants] (" +
                               (constants.empty() ? std::string("none") : constants) + ")");
      }
      SweepAxis axis;
      if (const auto* tab = node.as_table()) {
        const Table at{tab, t.name + "." + k};
        r.CheckKeys(at, {"from", "to", "points"});
        const toml::node* a = at.Get("from");
        const toml::node* b = at.Get("to");
        const toml::node* n = at.Get("points");
        if (a == nullptr || b == nullptr || n == nullptr) r.Fail(node, path, "expected {from = A, to = B, points = N}");
        const double from = r.Number(*a, at.Path("from")), to = r.Number(*b, at.Path("to"));
        const long long points = r.Integer(*n, at.Path("points"), 1, 100000000);
        try {
          axis = GridAxis(k, from, to, points, path);
        } catch (const SweepError& e) {
          r.Fail(node, "", e.what());
        }
      } else {
        axis.name = k;
        axis.values = r.Numbers(node, path);
        if (axis.values.empty()) r.Fail(node, path, "the list of values is empty");
        axis.from = *std::min_element(axis.values.begin(), axis.values.end());
        axis.to = *std::max_element(axis.values.begin(), axis.values.end());
      }
      axis.kind = state ? SweepAxis::Kind::kState : SweepAxis::Kind::kConstant;
      if (state) axis.state = static_cast<int>(std::find(states.begin(), states.end(), k) - states.begin());
      plan.axes.push_back(axis);
    }
  }
  return plan;
}

}  // namespace

Scenario ParseScenario(std::string_view toml_text, const std::string& source) {
  return ParseScenario(toml_text, source, {});
}

Scenario ParseScenario(std::string_view toml_text, const std::string& source,
                       const std::vector<std::pair<std::string, double>>& constant_values) {
  Reader r(source);
  toml::table root;
  try {
    root = toml::parse(toml_text, source);
  } catch (const toml::parse_error& e) {
    r.Fail(&e.source(), "", "TOML syntax error: " + std::string(e.description()));
  }
  const Table top{&root, ""};
  r.CheckKeys(top, kTopKeys);

  Scenario s;
  s.source = source;
  s.source_text = std::string(toml_text);
  s.name = std::filesystem::path(source).stem().string();
  if (const toml::node* v = root.get("name")) s.name = r.String(*v, "name");
  if (s.name.empty()) s.name = "scenario";

  const std::optional<Table> constants = r.Section(root, "constants", false);
  const Table model = *r.Section(root, "model", true);
  const Table cost = *r.Section(root, "cost", true);
  const Table sim = *r.Section(root, "simulation", true);
  const Table controllers = *r.Section(root, "controllers", true);

  const std::optional<Table> expressions = r.Section(root, "expressions", false);
  s.model = ReadModel(r, s.name, constants, expressions, model, cost, constant_values, s.constants);
  s.sim = ReadSimulation(r, sim, s.model.num_states);
  CheckAtInitialState(r, s.model, s.sim.x0, model, cost);
  s.controllers = ReadControllers(r, controllers, s.model.num_states, s.model.num_inputs);
  CheckStateLimit(r, s, model, sim);
  if (const std::optional<Table> sweep = r.Section(root, "sweep", false)) s.sweep = ReadSweep(r, *sweep, s);
  return s;
}

Scenario LoadScenario(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw ScenarioError(path.string() + ": no such scenario file");
  std::string text;
  try {  // the size limit and the refusal of devices, FIFOs and directories (input_file.hpp)
    text = ReadInputFile(path, "scenario file");
  } catch (const std::invalid_argument& e) {
    throw ScenarioError(e.what());
  }
  return ParseScenario(text, path.string());
}

}  // namespace sdre
