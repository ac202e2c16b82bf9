// sdre.learn: the learners of `sdre learn` on arrays (an experiment's samples).
#include <sdre/control/interval_data.hpp>
#include <sdre/control/learning.hpp>

#include <cmath>

#include "bind.hpp"

namespace sdre::python {
namespace {

using namespace pybind11::literals;

// A learner's result with what `sdre learn` says about the log beside it: the sampling check and
// its warning (the samples named by their index in t, as the tool names the file's rows).
struct PyLearnResult : LearnResult {
  SamplingCheck sampling;
  std::vector<std::string> warnings;
};

PyLearnResult WithSampling(LearnResult r, const SamplingCheck& c) {
  PyLearnResult out;
  static_cast<LearnResult&>(out) = std::move(r);
  out.sampling = c;
  std::vector<std::string> labels;
  for (const Eigen::Index k : c.first) labels.push_back(std::to_string(k));
  if (!c.regular()) out.warnings.push_back(c.Warning(c.irregular == 1 ? "t index" : "t indices", labels));
  return out;
}

constexpr const char* kLearnDoc = R"(Data-driven LQR from samples of one experiment: P and K = R^-1 B'P learned by
off-policy policy iteration (Jiang & Jiang 2012), as `sdre learn` does from a CSV log.

t (N,), x (N, n), u (N, m): samples, u[k] held on [t[k], t[k+1]). Q (n x n), R (m x m), K0 (m x n,
stabilizing). B (n x m): given, the learner with B known (unknowns: P); None (default), the
model-free learner (neither A nor B; unknowns: P and B'P). interval: seconds per interval, rounded
to whole samples (mean sample step). quadrature: "trapezoid" or "rectangle". tolerance,
max_iterations: as the tool's flags.

Returns a LearnResult: status (sdre.LearnStatus; usable when converged, completed or stalled), P,
K, iterations, rank, unknowns, condition, message, history [(k, change, condition)], sampling
(the steps of t against their median: median_step, max_relative_deviation, bound,
irregular_steps, first_irregular (indices k of t[k] ending such a step)) and warnings (irregular
sampling: a step off the median by more than 1e-3 of it, as `sdre learn` warns).)";

}  // namespace

void BindLearn(py::module_& m) {
  py::class_<PyLearnResult>(m, "LearnResult", "The result of sdre.learn.")
      .def_property_readonly("status", [](const PyLearnResult& r) { return Enum("LearnStatus", ToString(r.status)); })
      .def_property_readonly("usable", &LearnResult::usable)
      .def_property_readonly("P", [](const PyLearnResult& r) { return r.P.size() ? py::object(Array(r.P)) : py::object(py::none()); })
      .def_property_readonly("K", [](const PyLearnResult& r) { return r.K.size() ? py::object(Array(r.K)) : py::object(py::none()); })
      .def_readonly("iterations", &LearnResult::iterations)
      .def_readonly("rank", &LearnResult::rank)
      .def_readonly("unknowns", &LearnResult::unknowns)
      .def_readonly("condition", &LearnResult::condition)
      .def_readonly("message", &LearnResult::message)
      .def_property_readonly("history", [](const PyLearnResult& r) {
        py::list h;
        for (const LearnIteration& i : r.history) h.append(py::make_tuple(i.k, i.change, i.condition));
        return h;
      })
      .def_readonly("warnings", &PyLearnResult::warnings)
      .def_property_readonly("sampling", [](const PyLearnResult& r) {
        py::dict d;
        d["median_step"] = r.sampling.median_step;
        d["max_relative_deviation"] = r.sampling.max_deviation;
        d["bound"] = r.sampling.bound;
        d["irregular_steps"] = r.sampling.irregular;
        d["first_irregular"] = r.sampling.first;
        return d;
      })
      .def("__repr__", [](const PyLearnResult& r) {
        return std::string("LearnResult(status=") + ToString(r.status) + ", iterations=" + std::to_string(r.iterations) +
               (r.message.empty() ? "" : ", message=\"" + r.message + "\"") +
               (r.warnings.empty() ? "" : ", warnings=" + std::to_string(r.warnings.size())) + ")";
      });

  m.def("learn", [](py::object t, py::object x, py::object u, py::object Q, py::object R, py::object K0, py::object B,
                    double interval, const std::string& quadrature, double tolerance, int max_iterations) {
        const std::string f = "sdre.learn";
        const Eigen::VectorXd tv = Vector(t, f + ": t");
        const Eigen::MatrixXd X = Matrix(x, f + ": x").transpose(), U = Matrix(u, f + ": u").transpose();
        const Eigen::MatrixXd q = Matrix(Q, f + ": Q"), r = Matrix(R, f + ": R"), k0 = Matrix(K0, f + ": K0");
        const Eigen::Index N = tv.size(), n = k0.cols(), mm = k0.rows();
        if (X.cols() != N || X.rows() != n)
          throw py::value_error(f + ": x must be (N, n) = (" + std::to_string(N) + ", " + std::to_string(n) +
                                ") (t has N entries, K0 n columns), got (" + std::to_string(X.cols()) + ", " +
                                std::to_string(X.rows()) + ")");
        if (U.cols() != N || U.rows() != mm)
          throw py::value_error(f + ": u must be (N, m) = (" + std::to_string(N) + ", " + std::to_string(mm) +
                                ") (K0 has m rows), got (" + std::to_string(U.cols()) + ", " + std::to_string(U.rows()) + ")");
        if (N < 2) throw py::value_error(f + ": needs at least 2 samples, got " + std::to_string(N));
        if (!(interval > 0.0) || !std::isfinite(interval))
          throw py::value_error(f + ": interval must be > 0 seconds, got " + std::to_string(interval));
        const auto quad = EnumFromName<SampleQuadrature>(quadrature);
        if (!quad)
          throw py::value_error(f + ": unknown quadrature \"" + quadrature + "\"; known: " + EnumNameList<SampleQuadrature>());
        const double ts = (tv(N - 1) - tv(0)) / static_cast<double>(N - 1);
        const double samples = std::max(1.0, std::round(interval / ts));
        if (samples > static_cast<double>(N - 1))
          throw py::value_error(f + ": the interval is longer than the samples (" + std::to_string(N) + " samples)");
        LearnOptions options;
        options.tolerance = tolerance;
        options.max_iterations = max_iterations;
        std::string why;
        if (!options.IsValid(&why)) throw py::value_error(f + ": " + why);
        const Eigen::MatrixXd b = B.is_none() ? Eigen::MatrixXd() : Matrix(B, f + ": B");
        py::gil_scoped_release release;
        try {
          const IntervalData data = IntervalsFromSamples(tv, X, U, static_cast<Eigen::Index>(samples), *quad);
          const SamplingCheck sampling = CheckSampling(tv);
          return WithSampling(B.is_none() ? LearnModelFree(data, q, r, k0, options) : LearnKnownB(data, b, q, r, k0, options),
                              sampling);
        } catch (const std::invalid_argument& e) {
          py::gil_scoped_acquire gil;
          throw py::value_error(f + ": " + e.what());
        }
      },
      "t"_a, "x"_a, "u"_a, py::kw_only(), "Q"_a, "R"_a, "K0"_a, "B"_a = py::none(), "interval"_a = 0.01,
      "quadrature"_a = "trapezoid", "tolerance"_a = 1e-12, "max_iterations"_a = 50, kLearnDoc);
}

}  // namespace sdre::python
