// sdre.simulate and sdre.Run (trajectories as NumPy views of the run's own storage).
#include <sdre/control/registry.hpp>
#include <sdre/control/settings.hpp>
#include <sdre/io/scenario.hpp>
#include <sdre/model/model.hpp>
#include <sdre/sim/simulate.hpp>
#include <sdre/sim/sim_options.hpp>
#include <sdre/io/output_times.hpp>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <utility>

#include "bind.hpp"
#include "detail/checks.hpp"

namespace sdre::python {

// A keyword as an option table types it: the same keys, ranges and messages as the scenario
// file's tables (sdre.simulate's [simulation] keys, sdre.care's CareOptions).
OptionValue KeywordValue(OptionType type, long long min, long long max, py::handle v, const std::string& what) {
  const auto number = [&] {
    if (py::isinstance<py::bool_>(v) || !(py::isinstance<py::float_>(v) || py::isinstance<py::int_>(v)))
      throw py::value_error(what + " must be a number, got " + std::string(py::repr(v)));
    return py::cast<double>(v);
  };
  switch (type) {
    case OptionType::kNumber: return number();
    case OptionType::kInteger: {
      if (py::isinstance<py::bool_>(v) || !py::isinstance<py::int_>(v))
        throw py::value_error(what + " must be an integer, got " + std::string(py::repr(v)));
      const long long x = py::cast<long long>(v);
      if (x < min || x > max)
        throw py::value_error(what + " must be in [" + std::to_string(min) + ", " + std::to_string(max) +
                              "], got " + std::to_string(x));
      return x;
    }
    case OptionType::kBool:
      if (!py::isinstance<py::bool_>(v)) throw py::value_error(what + " must be True or False");
      return py::cast<bool>(v);
    case OptionType::kEnum: return std::string(py::str(v));
    case OptionType::kTimes:
      if (py::isinstance<py::str>(v)) {  // a grid "from:step:to", as in a scenario file
        try {
          return ParseOutputTimes(py::cast<std::string>(v));
        } catch (const std::invalid_argument& e) {
          throw py::value_error(what + ": " + e.what());
        }
      }
      [[fallthrough]];
    case OptionType::kNumbers:
    case OptionType::kTolerance: {
      const Eigen::VectorXd x = Vector(v, what);
      return std::vector<double>(x.data(), x.data() + x.size());
    }
    case OptionType::kTriggers: {
      if (!py::isinstance<py::dict>(v)) throw py::value_error(what + " must be a dict, e.g. {\"sdc\": 0.1}");
      std::vector<std::pair<std::string, double>> out;
      for (const auto& [tk, tv] : py::reinterpret_borrow<py::dict>(v))
        out.emplace_back(py::str(tk), py::cast<double>(tv));
      return out;
    }
    case OptionType::kRows: break;  // read by its struct's own reader
  }
  throw py::value_error(what + ": a key of unknown type");
}

namespace {


using namespace pybind11::literals;

// A controller's settings from a Python dict, read by the controller's own reader (registry.hpp),
// so the keys, ranges and messages are those of the scenario file's [controllers.NAME] table.
class DictSettings final : public SettingsTable {
 public:
  DictSettings(py::dict d, std::string where) : d_(std::move(d)), where_(std::move(where)) {}
  bool Has(std::string_view key) const override { return d_.contains(py::str(std::string(key))); }
  double Number(std::string_view key) const override {
    const py::handle v = At(key);
    if (py::isinstance<py::bool_>(v) || !(py::isinstance<py::float_>(v) || py::isinstance<py::int_>(v)))
      Fail(key, "must be a number, got " + std::string(py::repr(v)));
    return py::cast<double>(v);
  }
  long long Integer(std::string_view key, long long min, long long max) const override {
    const py::handle v = At(key);
    if (py::isinstance<py::bool_>(v) || !py::isinstance<py::int_>(v))
      Fail(key, "must be an integer, got " + std::string(py::repr(v)));
    const long long x = py::cast<long long>(v);
    if (x < min || x > max)
      Fail(key, "must be in [" + std::to_string(min) + ", " + std::to_string(max) + "], got " + std::to_string(x));
    return x;
  }
  bool Bool(std::string_view key) const override {
    const py::handle v = At(key);
    if (!py::isinstance<py::bool_>(v)) Fail(key, "must be true or false, got " + std::string(py::repr(v)));
    return py::cast<bool>(v);
  }
  std::string String(std::string_view key) const override {
    const py::handle v = At(key);
    if (!py::isinstance<py::str>(v)) Fail(key, "must be a string, got " + std::string(py::repr(v)));
    return py::cast<std::string>(v);
  }
  std::vector<double> Numbers(std::string_view key) const override {
    const Eigen::VectorXd v = Vector(At(key), Where(key));
    return {v.data(), v.data() + v.size()};
  }
  std::vector<std::vector<double>> Rows(std::string_view key) const override {
    const Eigen::MatrixXd m = Matrix(At(key), Where(key));
    std::vector<std::vector<double>> rows(static_cast<std::size_t>(m.rows()));
    for (Eigen::Index i = 0; i < m.rows(); ++i) rows[static_cast<std::size_t>(i)].assign(m.row(i).begin(), m.row(i).end());
    return rows;
  }
  [[noreturn]] void Fail(std::string_view key, const std::string& message) const override {
    throw py::value_error(Where(key) + " " + message);
  }
  [[noreturn]] void FailAt(std::string_view key, std::size_t index, const std::string& message) const override {
    throw py::value_error(Where(key) + "[" + std::to_string(index) + "] " + message);
  }

 private:
  std::string Where(std::string_view key) const { return where_ + (key.empty() ? "" : "[\"" + std::string(key) + "\"]"); }
  py::handle At(std::string_view key) const {
    const py::str k{std::string(key)};
    if (!d_.contains(k)) Fail(key, "is missing");
    return d_[k];
  }
  py::dict d_;
  std::string where_;
};

ControllerSpec Controller(py::handle controller, const Scenario* scenario, int n) {
  std::string name;
  py::dict settings;
  if (py::isinstance<py::str>(controller)) {
    name = py::cast<std::string>(controller);
  } else if (py::isinstance<py::dict>(controller)) {
    settings = py::reinterpret_borrow<py::dict>(controller);
    if (!settings.contains("name"))
      throw py::value_error("sdre.simulate: controller dict needs a \"name\" (" + ControllerNameList() + ")");
    name = py::cast<std::string>(py::str(settings["name"]));
  } else {
    throw py::type_error("sdre.simulate: controller must be a name (" + ControllerNameList() +
                         ") or a dict {\"name\": ..., settings}, got " + std::string(py::repr(controller)));
  }
  const ControllerEntry* entry = FindController(name);
  if (entry == nullptr)
    throw py::value_error("sdre.simulate: unknown controller \"" + name + "\"; known: " + ControllerNameList());
  if (settings.size() > 1) {
    py::dict rest;
    for (const auto& [k, v] : settings) {
      const std::string key = py::str(k);
      if (key == "name") continue;
      if (std::find(entry->keys.begin(), entry->keys.end(), key) == entry->keys.end()) {
        std::string known;
        for (const std::string& s : entry->keys) known += (known.empty() ? "" : ", ") + s;
        throw py::value_error("sdre.simulate: controller " + name + " has no setting \"" + key + "\"; known: " + known);
      }
      rest[k] = v;
    }
    return entry->read(DictSettings(rest, "sdre.simulate: controller " + name), n);
  }
  if (scenario != nullptr)
    for (const ControllerSpec& c : scenario->controllers)
      if (ControllerName(c) == name) return c;  // the scenario's own settings
  return entry->defaults;
}

// The keywords over the options: each through SimOptions' table.
void SetKeywords(SimOptions& options, const py::kwargs& kw) {
  for (const auto& [name, v] : kw) {
    const std::string k = py::str(name);
    const OptionKey<SimOptions>* key = FindSimOption(k);
    if (key == nullptr) {
      std::string known;
      for (const OptionKey<SimOptions>& o : SimOptionKeys()) known += (known.empty() ? "" : ", ") + std::string(o.name);
      throw py::type_error("sdre.simulate() got an unknown option '" + k + "'; known: " + known);
    }
    if (const std::optional<OptionError> e = key->set(options, KeywordValue(*key, v, "sdre.simulate: " + k)))
      throw py::value_error("sdre.simulate: " + e->Message());
  }
}

py::array View(py::object self, const double* data, std::vector<py::ssize_t> shape, std::vector<py::ssize_t> strides) {
  py::array a(py::dtype::of<double>(), std::move(shape), std::move(strides), data, self);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

constexpr const char* kSimulateDoc = R"(Simulate the closed loop x' = f(x) + g(x) u, u = -K(x) x.

system: a Model (then x0 is needed) or a Scenario (its model, [simulation] settings and controller
settings are the defaults). controller: a name ("sdre", "irl_sdre", "uncontrolled") or a dict
{"name": ..., key: value, ...} with the keys of the scenario file's [controllers.NAME] table.
The keyword options are the keys of the scenario file's [simulation] table (scenarios/README.md;
one table, SimOptionKeys, declares them for the file, the command line and here): x0, t0, t_final,
integrator ("ode45", "rk4", "euler"), rel_tol, abs_tol, refine, max_step, initial_step, step
(rk4, euler), regulation_*, divergence_ratio, max_rhs_evaluations, max_time, true_cost,
tolerance_check, control ("continuous", "sampled", "triggered"), control_period, hold ("input",
"gain"), triggers ({"sdc": 0.1, "lyapunov": 0.5, ...}), min_update_gap, output_times (rows at
these times only, an array or a grid "from:step:to" within [t0, t_final]; the integration is
unchanged).

Returns a Run: status (sdre.RunStatus), cause, message; t (N,), x (N, n), u (N, m), K (N, m, n) as
read-only NumPy views of the run's storage; cost (the stage-wise cost), cost_trapz (the paper's
trapz), cost_status, stats and diagnostics as dicts, warnings. The GIL is released while the
compiled model runs; a Python-callable model takes it for each evaluation. A Model is checked at
x0 as a scenario file is (finite, Q and R symmetric, R positive definite: ValueError); a callable
that fails during the run is a run status, with its failure at the end of the message (sdre.Model).)";

// What the scenario reader checks at x0 before a file's run (src/io/scenario_file.cpp,
// CheckAtInitialState), in its words, for a Model given to sdre.simulate: the SDC matrices
// finite, Q(x0) and R(x0) symmetric, R(x0) positive definite. A callable that fails here raises
// (its own exception), as the reader refuses the file: x0 is input, not a point of the run.
void CheckAtInitialState(const Model& model, const Eigen::VectorXd& x0, double t0) {
  ModelEvaluator e(model);
  const SdcMatrices& s = e.Sdc(t0, x0);
  const std::string at = " at x0 = " + detail::ShowVector(x0);
  const std::pair<const char*, const Eigen::MatrixXd*> all[] = {{"A", &s.A}, {"B", &s.B}, {"Q", &s.Q}, {"R", &s.R}};
  for (const auto& [name, M] : all)
    if (!M->allFinite())
      throw py::value_error("sdre.simulate: " + std::string(name) + "(x0) is not finite: " + detail::Show(*M) + at);
  try {
    detail::CheckSymmetric("Q(x0)", s.Q);
    detail::CheckSymmetric("R(x0)", s.R);
  } catch (const std::invalid_argument& error) {
    throw py::value_error("sdre.simulate: " + std::string(error.what()) + at);
  }
  if (s.R.llt().info() != Eigen::Success)
    throw py::value_error("sdre.simulate: R(x0) must be positive definite, got " + detail::Show(s.R) + at);
}

// What sdre.simulate runs: the model, the controller and the options, checked.
struct Prepared {
  const Scenario* scenario = nullptr;
  const Model* model = nullptr;
  SimOptions options;
  ControllerSpec spec;
};

Prepared Prepare(py::object system, py::handle controller, const py::kwargs& kw) {
  Prepared p;
  if (py::isinstance<Scenario>(system)) {
    p.scenario = &system.cast<const Scenario&>();
    p.model = &p.scenario->model;
    p.options = p.scenario->sim;
  } else if (py::isinstance<Model>(system)) {
    p.model = &system.cast<const Model&>();
  } else {
    throw py::type_error("sdre.simulate: system must be an sdre.Model or an sdre.Scenario, got " +
                         std::string(py::repr(system)).substr(0, 80));
  }
  const int n = p.model->num_states;
  const bool have_x0 = p.scenario != nullptr || kw.contains("x0");
  SetKeywords(p.options, kw);
  if (!have_x0) throw py::value_error("sdre.simulate: x0 is needed (the initial state, " + std::to_string(n) + " entries)");
  if (const std::optional<OptionError> e = CheckSimOptions(p.options, n))
    throw py::value_error("sdre.simulate: " + e->Message());
  std::string why;
  if (p.scenario == nullptr) CheckAtInitialState(*p.model, p.options.x0, p.options.t0);  // the reader checked a file's
  p.spec = Controller(controller, p.scenario, n);
  if (!IsValid(p.spec, n, &why)) throw py::value_error("sdre.simulate: controller " + ControllerName(p.spec) + ": " + why);
  return p;
}

py::object ToPython(const OptionValue& value) {
  return std::visit(
      [](const auto& v) -> py::object {
        using T = std::decay_t<decltype(v)>;
        if constexpr (std::is_same_v<T, std::vector<std::pair<std::string, double>>>) {
          py::dict d;
          for (const auto& [name, x] : v) d[py::str(name)] = x;
          return d;
        } else {
          return py::cast(v);
        }
      },
      value);
}

// sdre.simulation_options: every key with the value sdre.simulate would use (the system's
// [simulation] settings, then the keywords), as a dict; checked as sdre.simulate checks them.
py::dict SimulationOptions(py::object system, const py::kwargs& kw) {
  SimOptions options;
  int n = -1;
  if (py::isinstance<Scenario>(system)) {
    options = system.cast<const Scenario&>().sim;
    n = system.cast<const Scenario&>().model.num_states;
  } else if (py::isinstance<Model>(system)) {
    n = system.cast<const Model&>().num_states;
  } else if (!system.is_none()) {
    throw py::type_error("sdre.simulation_options: system must be an sdre.Model, an sdre.Scenario or None");
  }
  SetKeywords(options, kw);
  if (n >= 0)
    if (const std::optional<OptionError> e = CheckSimOptions(options, n))
      throw py::value_error("sdre.simulate: " + e->Message());
  py::dict out;
  for (const OptionKey<SimOptions>& key : SimOptionKeys()) out[py::str(std::string(key.name))] = ToPython(key.get(options));
  return out;
}

// sdre.simulation_option_keys: the table itself (name, flag, default, range, doc), for tools and
// the tests that check every key through every front end.
py::list SimulationOptionKeys() {
  py::list out;
  for (const OptionKey<SimOptions>& key : SimOptionKeys()) {
    py::dict d;
    d["name"] = std::string(key.name);
    d["flag"] = key.flag.empty() ? py::object(py::none()) : py::object(py::str(std::string(key.flag)));
    d["default"] = std::string(key.default_text);
    d["range"] = std::string(key.range);
    d["doc"] = std::string(key.doc);
    out.append(d);
  }
  return out;
}

// A failing callable left NaN where the run needed a value; the run's status is what the library
// made of that (as for an expression model's NaN), and the callable's own words go with it: in
// the message when the run failed, else (a trial point the integrator stepped back from, or the
// tolerance check's second run) as a warning.
void SayCallableFailures(const CallableFailures& failures, Run& run) {
  if (failures.count() == 0) return;
  const std::string text = failures.first() + (failures.count() > 1 ? " (" + std::to_string(failures.count()) +
                                                                           " failed calls in all)" : "");
  const bool failed = run.status != RunStatus::kRegulated && run.status != RunStatus::kNotRegulated;
  if (failed) run.message += (run.message.empty() ? "" : "; ") + text;
  else run.warnings.push_back("a model callable failed at a point the run did not keep: " + text);
}

// sdre.Run: its trajectories as read-only views of its own storage, its numbers as dicts.
void BindRun(py::module_& m) {
  py::class_<Run>(m, "Run", "One closed-loop simulation (see sdre.simulate).")
      .def_readonly("controller", &Run::controller)
      .def_property_readonly("status", [](const Run& r) { return Enum("RunStatus", ToString(r.status)); })
      .def_property_readonly("cause", [](const Run& r) { return r.cause.Name(); })
      .def_readonly("message", &Run::message)
      .def_property_readonly("control", [](const Run& r) { return Enum("ControlMode", NameOf(r.control.mode)); })
      .def_property_readonly("t", [](py::object self) {
        const Run& r = self.cast<const Run&>();
        return View(self, r.t.data(), {static_cast<py::ssize_t>(r.t.size())}, {sizeof(double)});
      }, "output times (N,)")
      .def_property_readonly("x", [](py::object self) {
        const Run& r = self.cast<const Run&>();
        const py::ssize_t n = r.x.rows(), d = sizeof(double);
        return View(self, r.x.data(), {static_cast<py::ssize_t>(r.x.size()), n}, {n * d, d});
      }, "states (N, n)")
      .def_property_readonly("u", [](py::object self) {
        const Run& r = self.cast<const Run&>();
        const py::ssize_t k = r.u.rows(), d = sizeof(double);
        return View(self, r.u.data(), {static_cast<py::ssize_t>(r.u.size()), k}, {k * d, d});
      }, "inputs applied (N, m)")
      .def_property_readonly("K", [](py::object self) {
        const Run& r = self.cast<const Run&>();
        const py::ssize_t k = r.K.rows(), n = r.K.cols(), d = sizeof(double);
        return View(self, r.K.data(), {static_cast<py::ssize_t>(r.K.size()), k, n}, {k * n * d, d, k * d});
      }, "gains applied (N, m, n)")
      .def_readonly("cost", &Run::cost)
      .def_readonly("cost_trapz", &Run::cost_trapz)
      .def_property_readonly("cost_status", [](const Run& r) { return Enum("CostStatus", NameOf(r.cost_status)); })
      .def_readonly("cost_check", &Run::cost_check)
      .def_readonly("cost_error_estimate", &Run::cost_error_estimate)
      .def_readonly("t_end", &Run::t_end)
      .def_property_readonly("x_end", [](const Run& r) { return Array(r.x_end); })
      .def_readonly("time_s", &Run::time_s)
      .def_readonly("warnings", &Run::warnings)
      .def_property_readonly("stats", [](const Run& r) {
        py::dict d;
        d["rhs_evaluations"] = r.stats.rhs_evaluations;
        d["output_points"] = r.stats.output_points;
        d["accepted_steps"] = r.stats.accepted_steps;
        d["rejected_steps"] = r.stats.rejected_steps;
        d["gain_updates"] = r.stats.gain_updates;
        d["deferred_updates"] = r.stats.deferred_updates;
        d["input_saturation_time"] = r.stats.input_saturation_time;
        d["saturation_time"] = r.stats.saturation_time;
        return d;
      })
      .def_property_readonly("diagnostics", [](const Run& r) {
        py::dict d;
        for (const Diagnostic& x : r.diagnostics) {
          if (x.integer) d[py::str(x.name)] = static_cast<long long>(x.value);
          else d[py::str(x.name)] = x.value;
        }
        return d;
      })
      .def("__repr__", [](const Run& r) {
        return "Run(controller=\"" + r.controller + "\", status=" + ToString(r.status) + ", cost=" +
               std::to_string(r.cost) + ", points=" + std::to_string(r.t.size()) + ")";
      });
}

}  // namespace

void BindSimulation(py::module_& m) {
  BindRun(m);

  m.def("simulate", [](py::object system, py::object controller, const py::kwargs& kw) {
        const Prepared p = Prepare(system, controller, kw);
        Run run;
        CallableFailures failures;
        {
          py::gil_scoped_release release;
          run = Simulate(*p.model, p.spec, p.options);
        }
        SayCallableFailures(failures, run);
        return run;
      },
      "system"_a, "controller"_a = "sdre", kSimulateDoc);


  // benchmarks/python_overhead.py: the same simulation repeated in a C++ loop (no Python between
  // calls), for the overhead of sdre.simulate measured in the same process. Returns
  // [(wall seconds, thread CPU seconds)] per call.
  m.def("_time_simulate", [](py::object system, py::object controller, int repeats, const py::kwargs& kw) {
        const Prepared p = Prepare(system, controller, kw);
        std::vector<std::pair<double, double>> times;
        py::gil_scoped_release release;
        for (int i = 0; i < repeats; ++i) {
          timespec c0{}, c1{};
          clock_gettime(CLOCK_THREAD_CPUTIME_ID, &c0);
          const auto w0 = std::chrono::steady_clock::now();
          const Run run = Simulate(*p.model, p.spec, p.options);
          const auto w1 = std::chrono::steady_clock::now();
          clock_gettime(CLOCK_THREAD_CPUTIME_ID, &c1);
          times.emplace_back(std::chrono::duration<double>(w1 - w0).count(),
                             (c1.tv_sec - c0.tv_sec) + 1e-9 * (c1.tv_nsec - c0.tv_nsec));
        }
        return times;
      }, "system"_a, "controller"_a, "repeats"_a);

  m.def("simulation_options", &SimulationOptions, "system"_a = py::none(),
        "The [simulation] options sdre.simulate would use for system (a Model, a Scenario or None) and the "
        "keywords, as a dict of every key; ValueError as sdre.simulate gives.");
  m.def("simulation_option_keys", &SimulationOptionKeys,
        "The keys of [simulation] as one table declares them: name, flag (of sdre run), default, range, doc.");

  m.def("run_scenario", [](const Scenario& s) {
        py::gil_scoped_release release;
        return RunScenario(s);
      }, "scenario"_a, "Every controller of the scenario, in order, as `sdre run` runs them: a list of Run.");
}

}  // namespace sdre::python
