// sdre.simulate and sdre.Run (trajectories as NumPy views of the run's own storage).
#include <sdre/control/registry.hpp>
#include <sdre/control/settings.hpp>
#include <sdre/io/scenario.hpp>
#include <sdre/model/model.hpp>
#include <sdre/sim/simulate.hpp>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <utility>

#include "bind.hpp"
#include "detail/checks.hpp"

namespace sdre::python {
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

template <typename E>
E EnumArg(py::handle v, const char* what) {
  const std::string s = py::str(v);
  if (const auto e = EnumFromName<E>(s)) return *e;
  throw py::value_error(std::string("sdre.simulate: unknown ") + what + " \"" + s + "\"; known: " + EnumNameList<E>());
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
The keyword options are those of the [simulation] table: x0, t0, t_final, integrator ("ode45",
"rk4", "euler"), rel_tol, abs_tol, step (rk4, euler), control ("continuous", "sampled",
"triggered"), control_period, hold ("input", "gain"), triggers ({"sdc": 0.1, "lyapunov": 0.5, ...}),
min_update_gap, tolerance_check, true_cost, max_time, regulation_tolerance, output_times (rows at
these times only, strictly increasing within [t0, t_final]; the integration is unchanged).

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
  bool have_x0 = p.scenario != nullptr;
  for (const auto& [key, v] : kw) {
    const std::string k = py::str(key);
    const std::string what = "sdre.simulate: " + k;
    auto number = [&] {
      if (py::isinstance<py::bool_>(v) || !(py::isinstance<py::float_>(v) || py::isinstance<py::int_>(v)))
        throw py::value_error(what + " must be a number, got " + std::string(py::repr(v)));
      return py::cast<double>(v);
    };
    auto boolean = [&] {
      if (!py::isinstance<py::bool_>(v)) throw py::value_error(what + " must be True or False");
      return py::cast<bool>(v);
    };
    if (k == "x0") {
      p.options.x0 = Vector(v, what);
      have_x0 = true;
    } else if (k == "t0") p.options.t0 = number();
    else if (k == "t_final") p.options.t_final = number();
    else if (k == "integrator") p.options.integrator = EnumArg<IntegratorKind>(v, "integrator");
    else if (k == "rel_tol") p.options.ode45.rel_tol = number();
    else if (k == "abs_tol") p.options.ode45.abs_tol = Vector(v, what);
    else if (k == "step") p.options.fixed_step = number();
    else if (k == "control") p.options.control.mode = EnumArg<ControlMode>(v, "control mode");
    else if (k == "control_period") p.options.control.period = number();
    else if (k == "hold") p.options.control.hold = EnumArg<Hold>(v, "hold");
    else if (k == "min_update_gap") p.options.control.min_update_gap = number();
    else if (k == "tolerance_check") p.options.tolerance_check = boolean();
    else if (k == "true_cost") p.options.true_cost = boolean();
    else if (k == "max_time") p.options.max_time = number();
    else if (k == "regulation_tolerance") p.options.regulation_tolerance = number();
    else if (k == "output_times") {
      const Eigen::VectorXd times = Vector(v, what);
      p.options.output_times.assign(times.data(), times.data() + times.size());
    } else if (k == "triggers") {
      if (!py::isinstance<py::dict>(v)) throw py::value_error(what + " must be a dict, e.g. {\"sdc\": 0.1}");
      p.options.control.triggers = Triggers{};
      for (const auto& [tk, tv] : py::reinterpret_borrow<py::dict>(v)) {
        const std::string name = py::str(tk);
        const auto kind = EnumFromName<TriggerKind>(name);
        if (!kind) throw py::value_error(what + ": unknown trigger \"" + name + "\"; known: " + EnumNameList<TriggerKind>());
        p.options.control.triggers.Set(*kind, py::cast<double>(tv));
      }
    } else {
      throw py::type_error("sdre.simulate() got an unknown option '" + k +
                           "'; known: x0, t0, t_final, integrator, rel_tol, abs_tol, step, control, "
                           "control_period, hold, triggers, min_update_gap, tolerance_check, true_cost, "
                           "max_time, regulation_tolerance, output_times");
    }
  }
  if (!have_x0) throw py::value_error("sdre.simulate: x0 is needed (the initial state, " + std::to_string(n) + " entries)");
  std::string why;
  if (!p.options.IsValid(n, &why)) throw py::value_error("sdre.simulate: " + why);
  if (p.scenario == nullptr) CheckAtInitialState(*p.model, p.options.x0, p.options.t0);  // the reader checked a file's
  p.spec = Controller(controller, p.scenario, n);
  if (!IsValid(p.spec, n, &why)) throw py::value_error("sdre.simulate: controller " + ControllerName(p.spec) + ": " + why);
  return p;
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

}  // namespace

void BindSimulation(py::module_& m) {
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

  m.def("run_scenario", [](const Scenario& s) {
        py::gil_scoped_release release;
        return RunScenario(s);
      }, "scenario"_a, "Every controller of the scenario, in order, as `sdre run` runs them: a list of Run.");
}

}  // namespace sdre::python
