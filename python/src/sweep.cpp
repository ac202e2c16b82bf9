// sdre.sweep: many runs of a scenario over initial states, constants and seeds (as `sdre sweep`).
#include <sdre/io/input_file.hpp>
#include <sdre/io/scenario.hpp>
#include <sdre/io/sweep.hpp>

#include <fstream>
#include <sstream>

#include "bind.hpp"

namespace sdre::python {
namespace {

using namespace pybind11::literals;

SweepAxis AxisFrom(const std::string& name, py::handle spec) {
  const std::string what = "sdre.sweep: axes[\"" + name + "\"]";
  if (name == "seed") throw py::value_error(what + ": give the seeds with seeds=(A, B)");
  if (py::isinstance<py::str>(spec)) return ParseAxisRange(name, py::cast<std::string>(spec), what);
  const py::tuple t = py::cast<py::tuple>(spec);
  if (t.size() != 3) throw py::value_error(what + " must be (FROM, TO, POINTS) or \"FROM:TO:POINTS\"");
  return GridAxis(name, py::cast<double>(t[0]), py::cast<double>(t[1]), py::cast<long long>(t[2]), what);
}

template <typename T, typename F>
py::array Column(const std::vector<SweepRow>& rows, F f) {
  py::array_t<T> a(static_cast<py::ssize_t>(rows.size()));
  T* p = a.mutable_data();
  for (const SweepRow& r : rows) *p++ = f(r);
  return std::move(a);
}

constexpr const char* kSweepDoc = R"(Runs a scenario over a grid or random samples of initial states and
constants, and over seeds, on all cores: `sdre sweep` without the files.

scenario: the path of a scenario file (needed for axes over [constants], whose points re-read
it), or a Scenario (state and seed axes only). axes: {name: (FROM, TO, POINTS) or "FROM:TO:POINTS"}
over state names and [constants]; without axes and seeds, the file's [sweep] table. seeds:
(A, B) for irl_sdre's seeds A..B. samples: that many uniform random points in the axes' box
instead of the grid (sample_seed). controllers: names (default: the scenario's or [sweep]'s).
threads: 0 for all cores. max_time: a wall-clock budget in seconds (points not started are
"not_run"). max_points (10^6) and force as `sdre sweep`.

Returns a SweepResult: axis_names, controllers, points (P x axes), rows (a dict of NumPy columns,
point-major with the controllers in order: point, controller, status, outcome, cost_trapz, cost,
t_end, x_end_norm, rhs_evaluations, ...), csv() (sweep.csv's text) and summary() (summary.json's).
The outcome of a row: its run status, or "converging" for a run still shrinking at t_final.)";

// SweepResult.rows: one NumPy column per field of SweepRow.
py::dict RowsDict(const SweepResult& r) {
  const auto& rows = r.rows;
  py::dict d;
  d["point"] = Column<long long>(rows, [](const SweepRow& x) { return static_cast<long long>(x.point); });
  py::list controller, status, outcome, cause, message, cost_status;
  for (const SweepRow& x : rows) {
    cost_status.append(x.cost_status);
    controller.append(x.controller);
    status.append(x.status);
    outcome.append(x.outcome);
    cause.append(x.cause);
    message.append(x.message);
  }
  const py::object np = py::module_::import("numpy");
  d["controller"] = np.attr("array")(controller);
  d["status"] = np.attr("array")(status);
  d["outcome"] = np.attr("array")(outcome);
  d["cause"] = np.attr("array")(cause);
  d["cost_trapz"] = Column<double>(rows, [](const SweepRow& x) { return x.cost_trapz; });
  d["cost"] = Column<double>(rows, [](const SweepRow& x) { return x.cost; });
  d["cost_status"] = np.attr("array")(cost_status);
  d["t_end"] = Column<double>(rows, [](const SweepRow& x) { return x.t_end; });
  d["x_end_norm"] = Column<double>(rows, [](const SweepRow& x) { return x.x_end_norm; });
  d["rhs_evaluations"] = Column<long long>(rows, [](const SweepRow& x) { return static_cast<long long>(x.rhs_evaluations); });
  d["accepted_steps"] = Column<long long>(rows, [](const SweepRow& x) { return static_cast<long long>(x.accepted_steps); });
  d["rejected_steps"] = Column<long long>(rows, [](const SweepRow& x) { return static_cast<long long>(x.rejected_steps); });
  d["gain_updates"] = Column<long long>(rows, [](const SweepRow& x) { return static_cast<long long>(x.gain_updates); });
  d["time_s"] = Column<double>(rows, [](const SweepRow& x) { return x.time_s; });
  d["message"] = message;
  return d;
}

// The plan: the file's [sweep] when neither axes nor seeds are given, else theirs.
SweepPlan PlanFrom(const Scenario& base, const std::string& source, py::object axes, py::object seeds,
                   py::object samples, std::uint64_t sample_seed, py::object controllers, py::object max_points,
                   bool force) {
  const bool table = base.sweep.has_value() && axes.is_none() && seeds.is_none();
  SweepPlan plan = table ? *base.sweep : SweepPlan{};
  if (!axes.is_none()) {
    plan.axes.clear();
    for (const auto& [k, v] : py::cast<py::dict>(axes)) plan.axes.push_back(AxisFrom(py::cast<std::string>(k), v));
  }
  if (!seeds.is_none()) {
    const py::tuple t = py::cast<py::tuple>(seeds);
    if (t.size() != 2) throw py::value_error("sdre.sweep: seeds must be (A, B)");
    plan.axes.push_back(SeedAxis(py::cast<long long>(t[0]), py::cast<long long>(t[1]), "sdre.sweep: seeds"));
  }
  if (!samples.is_none()) {
    const long long n = py::cast<long long>(samples);
    if (n < 1) throw py::value_error("sdre.sweep: samples must be >= 1");
    plan.samples = static_cast<std::size_t>(n);
    plan.sample_seed = sample_seed;
  }
  if (!controllers.is_none()) plan.controllers = py::cast<std::vector<std::string>>(controllers);
  if (!max_points.is_none()) plan.max_points = py::cast<std::size_t>(max_points);
  plan.force = force;
  if (plan.axes.empty()) throw py::value_error("sdre.sweep: no axes (give axes=, seeds=, or a file with [sweep])");
  ResolveSweep(plan, base, table ? source + ": [sweep]" : "sdre.sweep");
  return plan;
}

SweepResult Sweep(py::object scenario, py::object axes, py::object seeds, py::object samples, std::uint64_t sample_seed,
                  py::object controllers, int threads, double max_time, py::object max_points, bool force) {
  std::string text, source;
  Scenario base;
  const bool from_file = !py::isinstance<Scenario>(scenario);
  if (from_file) {
    source = py::cast<std::string>(py::str(scenario));
    try {  // the size limit and the refusal of devices and directories (input_file.hpp)
      text = ReadInputFile(source, "scenario file");
    } catch (const std::invalid_argument& e) {
      throw py::value_error(std::string("sdre.sweep: ") + e.what());
    }
    base = ParseScenario(text, source);
  } else {
    base = scenario.cast<const Scenario&>();
    source = "sdre.sweep";
  }
  const SweepPlan plan = PlanFrom(base, source, axes, seeds, samples, sample_seed, controllers, max_points, force);
  SweepOptions options;
  options.threads = threads;
  options.max_time = max_time;
  py::gil_scoped_release release;
  return RunSweep(base, plan,
                  [&](const std::vector<std::pair<std::string, double>>& constants) {
                    if (!from_file)
                      throw std::invalid_argument("sdre.sweep: an axis over a constant needs the scenario's path");
                    return ParseScenario(text, source, constants);
                  },
                  options);
}

}  // namespace

void BindSweep(py::module_& m) {
  py::class_<SweepResult>(m, "SweepResult", "The result of sdre.sweep.")
      .def_readonly("axis_names", &SweepResult::axis_names)
      .def_readonly("controllers", &SweepResult::controllers)
      .def_readonly("not_run", &SweepResult::not_run)
      .def_readonly("wall_s", &SweepResult::wall_s)
      .def_readonly("threads", &SweepResult::threads)
      .def_property_readonly("points", [](const SweepResult& r) {
        const py::ssize_t k = static_cast<py::ssize_t>(r.axis_names.size());
        py::array_t<double> a({static_cast<py::ssize_t>(r.points.size()), k});
        auto w = a.mutable_unchecked<2>();
        for (std::size_t p = 0; p < r.points.size(); ++p)
          for (py::ssize_t i = 0; i < k; ++i) w(static_cast<py::ssize_t>(p), i) = r.points[p][static_cast<std::size_t>(i)];
        return a;
      })
      .def_property_readonly("rows", &RowsDict, "The rows as NumPy columns (pandas.DataFrame(result.rows) makes a table).")
      .def("csv", [](const SweepResult& r) { return SweepCsv(r); }, "sweep.csv's text (17 significant digits).")
      .def("__repr__", [](const SweepResult& r) {
        return "SweepResult(points=" + std::to_string(r.points.size()) + ", controllers=" +
               std::to_string(r.controllers.size()) + ", threads=" + std::to_string(r.threads) + ")";
      });

  m.def("sweep", &Sweep,
      "scenario"_a, "axes"_a = py::none(), py::kw_only(), "seeds"_a = py::none(), "samples"_a = py::none(),
      "sample_seed"_a = 1, "controllers"_a = py::none(), "threads"_a = 0, "max_time"_a = 0.0,
      "max_points"_a = py::none(), "force"_a = false, kSweepDoc);
}

}  // namespace sdre::python
