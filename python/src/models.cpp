// sdre.Model (from arrays and Python callables), sdre.expression_model, sdre.paper_model,
// sdre.Scenario, sdre.load_scenario, sdre.paper_scenario.
#include <sdre/io/expression_model.hpp>
#include <sdre/io/scenario.hpp>
#include <sdre/model/model.hpp>

#include <algorithm>
#include <cstdio>
#include <limits>
#include <memory>

#include "bind.hpp"
#include "detail/checks.hpp"

namespace sdre::python {
namespace {

using namespace pybind11::literals;

// A Python object that may be copied and destroyed without the GIL (the model's functions are
// copied by value into the C++ model and bound per evaluator): only the last owner touches
// Python, under the GIL.
using Held = std::shared_ptr<py::object>;
Held Hold(py::object o) {
  return Held(new py::object(std::move(o)), [](py::object* p) {
    py::gil_scoped_acquire gil;
    delete p;
  });
}

py::array XArray(const Eigen::Ref<const Eigen::VectorXd>& x) {
  py::array_t<double> a(x.size());
  std::copy(x.data(), x.data() + x.size(), a.mutable_data());
  return std::move(a);
}

namespace {
thread_local CallableFailures* current_failures = nullptr;
}  // namespace

// call(x) into out (rows x cols, column-major). A failure inside a CallableFailures scope is
// recorded and leaves NaN (a non-finite value, as an expression model's NaN would be), so the
// library decides the run's status; outside one it raises.
void CallInto(const Held& f, const std::string& call, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Index rows,
              Eigen::Index cols, double* out) {
  py::gil_scoped_acquire gil;
  CallableFailures* scope = CallableFailures::Current();
  if (scope == nullptr) {
    Into((*f)(XArray(x)), rows, cols, call, out);
    return;
  }
  std::string failure;
  try {
    Into((*f)(XArray(x)), rows, cols, call, out);
    return;
  } catch (py::error_already_set& e) {  // the callable raised (its traceback is not one line)
    // Ctrl-C and sys.exit() are the user's, not the model's: they stop the simulation as before.
    if (e.matches(PyExc_KeyboardInterrupt) || e.matches(PyExc_SystemExit)) throw;
    failure = call + " raised " + std::string(py::str(e.type().attr("__name__"))) + ": " + std::string(py::str(e.value()));
  } catch (const std::exception& e) {  // Into: a wrong shape, or a non-finite entry
    failure = e.what();
  }
  scope->Record(failure + " at x = " + detail::ShowVector(x));
  std::fill(out, out + rows * cols, std::numeric_limits<double>::quiet_NaN());
}

// A matrix function from a constant array-like or a callable A(x) -> array.
MatrixFunction MatrixFrom(py::object obj, const std::string& name, Eigen::Index rows, Eigen::Index cols) {
  const std::string what = "sdre.Model: " + name;
  if (PyCallable_Check(obj.ptr())) {
    Held f = Hold(std::move(obj));
    const std::string call = what + "(x)";
    return MatrixFunction::FromInto([f, call](double, const Eigen::Ref<const Eigen::VectorXd>& x,
                                              Eigen::Ref<Eigen::MatrixXd> out) {
      if (out.outerStride() == out.rows()) {
        CallInto(f, call, x, out.rows(), out.cols(), out.data());
      } else {
        Eigen::MatrixXd tmp(out.rows(), out.cols());
        CallInto(f, call, x, out.rows(), out.cols(), tmp.data());
        out = tmp;
      }
    });
  }
  Eigen::MatrixXd m = Matrix(obj, what);
  if (m.rows() != rows || m.cols() != cols)
    throw py::value_error(what + " must be " + std::to_string(rows) + " x " + std::to_string(cols) + ", got " +
                          std::to_string(m.rows()) + " x " + std::to_string(m.cols()));
  return MatrixFunction::Constant(std::move(m));
}

VectorFunction VectorFrom(py::object obj, const std::string& name, Eigen::Index rows) {
  const std::string what = "sdre.Model: " + name;
  if (!PyCallable_Check(obj.ptr())) throw py::type_error(what + " must be a callable f(x) returning n values");
  Held f = Hold(std::move(obj));
  const std::string call = what + "(x)";
  (void)rows;
  return VectorFunction::FromInto([f, call](double, const Eigen::Ref<const Eigen::VectorXd>& x,
                                            Eigen::Ref<Eigen::VectorXd> out) {
    Eigen::VectorXd tmp(out.size());
    CallInto(f, call, x, out.size(), 1, tmp.data());
    out = tmp;
  });
}

// The scenario reader's checks of Q and R (src/io/scenario_file.cpp, CheckAtInitialState), in its
// words, for the constants given to sdre.Model; a callable's are checked at x0 by sdre.simulate
// (CheckAtInitialState below), where the reader checks a file's.
void CheckConstantWeights(const Model& model) {
  try {
    if (model.Q.is_constant()) detail::CheckSymmetric("Q", model.Q.constant_value());
    if (model.R.is_constant()) {
      const Eigen::MatrixXd& R = model.R.constant_value();
      detail::CheckSymmetric("R", R);
      if (R.llt().info() != Eigen::Success) throw std::invalid_argument("R must be positive definite, got " + detail::Show(R));
    }
  } catch (const std::invalid_argument& e) {
    throw py::value_error(std::string("sdre.Model: ") + e.what());
  }
}

// n from an int or a list of names.
int Count(py::handle obj, std::vector<std::string>& names, const char* what) {
  if (py::isinstance<py::int_>(obj)) {
    const long n = py::cast<long>(obj);
    if (n < 1 || n > 100000) throw py::value_error(std::string("sdre.Model: ") + what + " must be at least 1, got " + std::to_string(n));
    return static_cast<int>(n);
  }
  if (py::isinstance<py::str>(obj))
    throw py::type_error(std::string("sdre.Model: ") + what + " must be a count or a list of names, got a string");
  names = py::cast<std::vector<std::string>>(obj);
  if (names.empty()) throw py::value_error(std::string("sdre.Model: ") + what + " must name at least one");
  return static_cast<int>(names.size());
}

ExpressionMatrix Expressions(py::handle obj, const std::string& what) {
  ExpressionMatrix out;
  if (py::isinstance<py::str>(obj)) throw py::type_error(what + " must be a list of rows of expressions, got a string");
  for (py::handle row : obj) {
    if (py::isinstance<py::str>(row)) throw py::type_error(what + " must be a list of rows (lists), got a row that is a string");
    out.emplace_back();
    for (py::handle e : row) {
      if (py::isinstance<py::str>(e)) {
        out.back().push_back(py::cast<std::string>(e));
      } else if (py::isinstance<py::int_>(e) || py::isinstance<py::float_>(e)) {
        char buf[40];
        std::snprintf(buf, sizeof buf, "%.17g", py::cast<double>(e));
        out.back().emplace_back(buf);
      } else {
        throw py::type_error(what + " entries must be expression strings or numbers, got " + std::string(py::repr(e)));
      }
    }
  }
  return out;
}

// u_min, u_max (m numbers each, inf for no limit, or None), state_labels, input_labels (or None).
void SetExtras(Model& model, py::object u_min, py::object u_max, py::object state_labels, py::object input_labels,
               const std::string& who) {
  const auto limits = [&](py::object v, const char* name) {
    Eigen::VectorXd out;
    if (v.is_none()) return out;
    if (py::isinstance<py::str>(v)) throw py::type_error(who + ": " + name + " must be a list of numbers, got a string");
    const auto values = py::cast<std::vector<double>>(v);
    out = Eigen::Map<const Eigen::VectorXd>(values.data(), static_cast<Eigen::Index>(values.size()));
    return out;
  };
  model.u_min = limits(u_min, "u_min");
  model.u_max = limits(u_max, "u_max");
  if (!state_labels.is_none()) model.state_labels = py::cast<std::vector<std::string>>(state_labels);
  if (!input_labels.is_none()) model.input_labels = py::cast<std::vector<std::string>>(input_labels);
  try {
    model.Validate();
  } catch (const std::invalid_argument& e) {
    throw py::value_error(who + ": " + e.what());
  }
}

py::object Limits(const Eigen::VectorXd& v) {
  if (v.size() == 0) return py::none();
  return Array(v);
}

constexpr const char* kModelDoc = R"(A nonlinear input-affine system in state-dependent coefficient form

    x' = f(x) + g(x) u,  f(x) = A(x) x,  g(x) = B(x),  cost = integral of x'Q(x)x + u'R(x)u dt.

states, inputs: counts or lists of names. A (n x n), B (n x m), Q (n x n), R (m x m): each a
constant array-like or a callable taking x (a float64 array of n entries) and returning an array of
that shape. f (n values) and g (n x m): the plant, when it is not A(x) x + B(x) u (for a model
mismatch). Q and R are checked as a scenario file's: a constant that is not symmetric (or an R
not positive definite) raises ValueError here, a callable's is checked at x0 by sdre.simulate.
A callable that fails at x0 (raises, returns the wrong shape or a non-finite value) raises there,
as the scenario reader refuses such a file; one that fails later in the run leaves NaN, and the
run ends with the status `sdre run` gives a non-finite expression (controller_failed with cause
model.non_finite for A, B, Q, R; integration_failed for f, g), its message ending with the
callable's failure ("sdre.Model: A(x) raised ValueError: ... at x = [...]").)";

}  // namespace

CallableFailures::CallableFailures() : outer_(current_failures) { current_failures = this; }
CallableFailures::~CallableFailures() { current_failures = outer_; }
CallableFailures* CallableFailures::Current() { return current_failures; }
void CallableFailures::Record(std::string what) {
  if (count_++ == 0) first_ = std::move(what);
}

namespace {

// sdre.Model(states, inputs, A, B, Q, R, ...): constant matrices or callables, checked by name.
Model ModelFromArrays(py::object states, py::object inputs, py::object A, py::object B, py::object Q, py::object R,
                      py::object f, py::object g, const std::string& name, py::object u_min, py::object u_max,
                      py::object state_labels, py::object input_labels) {
  Model model;
  model.name = name;
  model.num_states = Count(states, model.state_names, "states");
  model.num_inputs = Count(inputs, model.input_names, "inputs");
  const Eigen::Index n = model.num_states, k = model.num_inputs;
  model.A = MatrixFrom(A, "A", n, n);
  model.B = MatrixFrom(B, "B", n, k);
  model.Q = MatrixFrom(Q, "Q", n, n);
  model.R = MatrixFrom(R, "R", k, k);
  if (!f.is_none()) model.f = VectorFrom(f, "f", n);
  if (!g.is_none()) model.g = MatrixFrom(g, "g", n, k);
  SetExtras(model, u_min, u_max, state_labels, input_labels, "sdre.Model");
  CheckConstantWeights(model);
  return model;
}

// sdre.expression_model: the [model] and [cost] tables of a scenario file, as keywords.
Model ExpressionModelFrom(const std::vector<std::string>& states, const std::vector<std::string>& inputs, py::object A,
                          py::object B, py::object Q, py::object R, py::object constants, py::object f, py::object g,
                          const std::string& name, py::object expressions, py::object time_varying, py::object u_min,
                          py::object u_max, py::object state_labels, py::object input_labels) {
  ExpressionModelSpec spec;
  spec.name = name;
  spec.states = states;
  spec.inputs = inputs;
  if (!constants.is_none()) spec.constants = py::cast<std::map<std::string, double>>(constants);
  spec.A = Expressions(A, "sdre.expression_model: A");
  spec.B = Expressions(B, "sdre.expression_model: B");
  spec.Q = Expressions(Q, "sdre.expression_model: Q");
  spec.R = Expressions(R, "sdre.expression_model: R");
  if (!f.is_none()) {
    if (py::isinstance<py::str>(f)) throw py::type_error("sdre.expression_model: f must be a list of n expressions");
    for (py::handle e : f) spec.f.push_back(py::cast<std::string>(py::str(e)));
  }
  if (!g.is_none()) spec.g = Expressions(g, "sdre.expression_model: g");
  if (!expressions.is_none()) {
    if (!py::isinstance<py::dict>(expressions))
      throw py::type_error("sdre.expression_model: expressions must be a dict {name: expression}, in order");
    for (const auto& [k, v] : py::cast<py::dict>(expressions))
      spec.expressions.push_back({py::cast<std::string>(k), py::cast<std::string>(py::str(v))});
  }
  if (!time_varying.is_none())
    spec.time = py::cast<bool>(time_varying) ? TimeUse::kEverywhere : TimeUse::kNowhere;
  Model model = MakeExpressionModel(spec);
  SetExtras(model, u_min, u_max, state_labels, input_labels, "sdre.expression_model");
  return model;
}

void BindScenario(py::module_& m);

}  // namespace

void BindModels(py::module_& m) {
  py::class_<Model>(m, "Model", kModelDoc)
      .def(py::init(&ModelFromArrays),
           "states"_a, "inputs"_a, "A"_a, "B"_a, "Q"_a, "R"_a, py::kw_only(), "f"_a = py::none(), "g"_a = py::none(),
           "name"_a = "model", "u_min"_a = py::none(), "u_max"_a = py::none(), "state_labels"_a = py::none(),
           "input_labels"_a = py::none())
      .def_property_readonly("u_min", [](const Model& m) { return Limits(m.u_min); },
                             "The actuator's lower limits (m entries, -inf for none), or None.")
      .def_property_readonly("u_max", [](const Model& m) { return Limits(m.u_max); },
                             "The actuator's upper limits (m entries, inf for none), or None.")
      .def_property_readonly("state_labels", &Model::StateLabels, "Display names of the states (default: the names).")
      .def_property_readonly("input_labels", &Model::InputLabels, "Display names of the inputs (default: the names).")
      .def_readonly("name", &Model::name)
      .def_readonly("num_states", &Model::num_states)
      .def_readonly("num_inputs", &Model::num_inputs)
      .def_property_readonly("state_names", &Model::StateNames)
      .def_property_readonly("input_names", &Model::InputNames)
      .def("evaluate", [](const Model& model, py::object x, double t) {
             const Eigen::VectorXd v = Vector(x, "sdre.Model.evaluate: x");
             if (v.size() != model.num_states)
               throw py::value_error("sdre.Model.evaluate: x must have " + std::to_string(model.num_states) +
                                     " entries, got " + std::to_string(v.size()));
             ModelEvaluator e(model);
             const SdcMatrices& s = e.Sdc(t, v);
             return py::make_tuple(Array(s.A), Array(s.B), Array(s.Q), Array(s.R));
           }, "x"_a, "t"_a = 0.0, "(A(x), B(x), Q(x), R(x)) at the state x, as arrays.")
      .def("__repr__", [](const Model& model) {
        return "Model(name=\"" + model.name + "\", states=" + std::to_string(model.num_states) +
               ", inputs=" + std::to_string(model.num_inputs) + ")";
      });

  m.def("expression_model", &ExpressionModelFrom,
        "states"_a, "inputs"_a, "A"_a, "B"_a, "Q"_a, "R"_a, py::kw_only(), "constants"_a = py::none(),
        "f"_a = py::none(), "g"_a = py::none(), "name"_a = "model", "expressions"_a = py::none(),
        "time_varying"_a = py::none(), "u_min"_a = py::none(), "u_max"_a = py::none(), "state_labels"_a = py::none(),
        "input_labels"_a = py::none(),
        R"(A Model from expression strings (muParser syntax, as the [model] and [cost] tables of a
scenario file): states and inputs are the variable names, A, B, Q, R lists of rows of
expressions (numbers are taken as they are), constants a dict of names usable in every entry,
expressions a dict of named sub-expressions (evaluated in order; each may use the states, the
constants, t where allowed and the ones before it). t (the time) may appear in f and g; in A, B,
Q, R only with time_varying=True; time_varying=False forbids it everywhere. u_min, u_max: the
actuator limits (m numbers, inf for none); state_labels, input_labels: display names.
Raises ValueError naming the entry (e.g. "A[0][1]") for an expression that does not parse.)");

  m.def("paper_model", &PaperModel, "The paper's 2-state example (Section IV) as a compiled model.");
  BindScenario(m);
}

namespace {

// sdre.Scenario, load_scenario, paper_scenario.
void BindScenario(py::module_& m) {
  py::class_<Scenario>(m, "Scenario", "A scenario file: a model, the simulation settings and the controllers.")
      .def_readonly("name", &Scenario::name)
      .def_readonly("model", &Scenario::model)
      .def_readonly("constants", &Scenario::constants)
      .def_property_readonly("controllers", [](const Scenario& s) {
        std::vector<std::string> names;
        for (const ControllerSpec& c : s.controllers) names.push_back(ControllerName(c));
        return names;
      }, "The controllers' names, in the order they run.")
      .def_property_readonly("x0", [](const Scenario& s) { return Array(Eigen::VectorXd(s.sim.x0)); })
      .def_property_readonly("t_final", [](const Scenario& s) { return s.sim.t_final; })
      .def("__repr__", [](const Scenario& s) { return "Scenario(name=\"" + s.name + "\")"; });

  m.def("load_scenario", [](const std::string& path) { return LoadScenario(path); }, "path"_a,
        "Reads a scenario file (TOML; scenarios/README.md). Raises ValueError with file:line:col for bad input.");
  m.def("paper_scenario", &BuiltinPaperScenario,
        "The paper's scenario, as `sdre paper` runs it (scenarios/paper.toml, compiled in).");
}

}  // namespace

}  // namespace sdre::python
