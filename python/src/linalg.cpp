// sdre.care, sdre.lqr, sdre.place.
#include <sdre/linalg/care.hpp>
#include <sdre/linalg/care_option_keys.hpp>
#include <sdre/linalg/place.hpp>

#include <algorithm>
#include <sstream>

#include "bind.hpp"

namespace sdre::python {
namespace {

using namespace pybind11::literals;

// A CARE result with the closed-loop eigenvalues; unpacks like python-control's care (X, L, G)
// or, as LqrResult, its lqr (K, S, E).
// method_requested and note are those of `sdre care`'s JSON: a method that cannot serve the problem
// falls back, and the result says so rather than passing another method's P off as the one asked for.
struct PyCareResult {
  CareResult r;
  std::vector<std::complex<double>> eigenvalues;
  CareMethod requested = CareMethod::kAuto;
  std::string note;  ///< CareMethodNote(): why the result is from another method; "" when it is not
};
struct PyLqrResult : PyCareResult {};

// The keywords of sdre.care / sdre.lqr: every key of CareOptions' table but `method` (its own
// parameter), typed and checked as the table says; an error names the keyword and its value.
CareOptions Options(const std::string& method, const py::kwargs& kw, const char* fn) {
  CareOptions o;
  const auto m = EnumFromName<CareMethod>(method);
  if (!m) throw py::value_error(std::string(fn) + ": unknown method \"" + method + "\"; known: " + EnumNameList<CareMethod>());
  o.method = *m;
  for (const auto& item : kw) {
    const std::string k = py::str(item.first);
    const OptionKey<CareOptions>* key = FindCareOption(k);
    if (key == nullptr || key->name == "method") {
      std::string known;
      for (const OptionKey<CareOptions>& c : CareOptionKeys())
        if (c.name != "method") known += (known.empty() ? "" : ", ") + std::string(c.name);
      throw py::type_error(std::string(fn) + "() got an unknown option '" + k + "'; known: " + known);
    }
    if (const std::optional<OptionError> e = key->set(o, KeywordValue(*key, item.second, std::string(fn) + ": " + k)))
      throw py::value_error(std::string(fn) + ": " + e->Message());
  }
  if (const std::optional<OptionError> e = CheckCareOptions(o)) throw py::value_error(std::string(fn) + ": " + e->Message());
  return o;
}

// `sdre care --method M` (apps/sdre/care.cpp): Newton-Kleinman from the Schur solution of the
// problem with Q doubled (stabilizing and nearby; zero when that fails), every other method by
// SolveCare. SolveCare itself has no warm start to give Newton and would answer from Schur, so
// "newton" here and in the tool would be two different computations under one name.
CareResult SolveAsTheToolDoes(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                              const Eigen::MatrixXd& R, const CareOptions& options) {
  if (options.method != CareMethod::kNewton) return SolveCare(A, B, Q, R, options);
  CareOptions schur = options;
  schur.method = CareMethod::kSchur;
  const CareResult w = SolveCare(A, B, 2.0 * Q, R, schur);
  const Eigen::MatrixXd warm = w.ok() ? w.P : Eigen::MatrixXd::Zero(A.rows(), A.cols());
  return SolveCareNewton(A, B, Q, R, warm, options);
}

template <typename Result>
Result Solve(py::object A, py::object B, py::object Q, py::object R, const std::string& method, const py::kwargs& kw,
             const char* fn) {
  const std::string f(fn);
  const Eigen::MatrixXd a = Matrix(A, f + ": A"), b = Matrix(B, f + ": B"), q = Matrix(Q, f + ": Q"),
                        r = Matrix(R, f + ": R");
  const CareOptions options = Options(method, kw, fn);
  Result out;
  out.requested = options.method;
  {
    py::gil_scoped_release release;
    try {
      out.r = SolveAsTheToolDoes(a, b, q, r, options);
    } catch (const std::invalid_argument& e) {  // the message `sdre care` prints after the file name
      throw py::value_error(f + ": " + e.what());
    }
    if (out.r.K.size() > 0) {
      const Eigen::VectorXcd e = (a - b * out.r.K).eigenvalues();
      out.eigenvalues.assign(e.data(), e.data() + e.size());
      std::sort(out.eigenvalues.begin(), out.eigenvalues.end(), [](auto x, auto y) {
        return x.real() != y.real() ? x.real() < y.real() : x.imag() < y.imag();
      });
    }
  }
  out.note = CareMethodNote(out.requested, out.r, b.rows(), b.cols());
  return out;
}

py::object MatrixOrNone(const Eigen::MatrixXd& m) { return m.size() ? py::object(Array(m)) : py::object(py::none()); }

void RequireSolved(const PyCareResult& r) {
  if (!r.r.ok()) {
    const py::object error = py::module_::import("sdre._sdre").attr("CareError");
    PyErr_SetString(error.ptr(), (std::string(ToString(r.r.status)) + ": " + r.r.message).c_str());
    throw py::error_already_set();
  }
}

std::string Repr(const char* cls, const PyCareResult& r) {
  std::ostringstream s;
  s << cls << "(status=" << ToString(r.r.status) << ", method=" << ToString(r.r.method) << ", residual=" << r.r.residual;
  if (!r.note.empty()) s << ", note=\"" << r.note << "\"";
  if (!r.r.ok()) s << ", message=\"" << r.r.message << "\"";
  if (!r.r.warning.empty()) s << ", warning=\"" << r.r.warning << "\"";
  s << ")";
  return s.str();
}

constexpr const char* kCareDoc = R"(Solve the continuous-time algebraic Riccati equation

    A'P + P A - P B R^-1 B' P + Q = 0

for the stabilizing P (A - B K Hurwitz, K = R^-1 B' P).

A (n x n), B (n x m), Q (n x n, symmetric), R (m x m, symmetric positive definite): array-likes
of real numbers. method: "auto" (closed form for n = 1 and n = 2, m = 1; the Schur method; the
extended pencil for an ill-conditioned R), "schur", "closed_form", "newton", "pencil". Further
keyword options are those of sdre::CareOptions (residual_tolerance, balance, scale, ...).

Returns a CareResult: status (sdre.CareStatus, "solved" on success), P, K, eigenvalues (of
A - B K, sorted by real part), residual (relative), rcond, method (the one that produced P),
method_requested, note (why they differ: closed_form beyond n = 2, newton without convergence;
"" when they do not), message, warning: the fields of `sdre care`'s JSON. "newton" starts, as
the tool does, from the Schur solution of the problem with Q doubled. A failure is a
status, not an exception; unpacking follows python-control's care: X, L, G = sdre.care(...)
(X = P, L = eigenvalues, G = K), and raises sdre.CareError when there is no solution.
Raises ValueError for bad input (shapes, non-finite entries, Q or R not symmetric, R not
positive definite) and sdre.DTypeError for a non-real dtype.)";

constexpr const char* kLqrDoc = R"(The linear-quadratic regulator u = -K x of x' = A x + B u with cost
integral of x'Qx + u'Ru: sdre.care's solution, unpacked as python-control's lqr,
K, S, E = sdre.lqr(A, B, Q, R) (S = P, E = closed-loop eigenvalues). Same arguments, options,
result attributes and errors as sdre.care.)";

constexpr const char* kPlaceDoc = R"(Pole placement: K such that eig(A - B K) are the given poles.

poles: n numbers, complex ones in conjugate pairs. Returns a PlaceResult: status
(sdre.PlaceStatus, "placed"), K, achieved (the eigenvalues of A - B K), max_pole_error,
controllability_measure, message.)";

}  // namespace

void BindLinalg(py::module_& m) {
  py::class_<PyCareResult>(m, "CareResult", "The result of sdre.care (see its docstring).")
      .def_property_readonly("status", [](const PyCareResult& r) { return Enum("CareStatus", ToString(r.r.status)); })
      .def_property_readonly("ok", [](const PyCareResult& r) { return r.r.ok(); })
      .def_property_readonly("P", [](const PyCareResult& r) { return MatrixOrNone(r.r.P); },
                             "n x n stabilizing solution (None when none was formed)")
      .def_property_readonly("K", [](const PyCareResult& r) { return MatrixOrNone(r.r.K); }, "m x n gain R^-1 B' P")
      .def_property_readonly("eigenvalues", [](const PyCareResult& r) { return ComplexArray(r.eigenvalues); },
                             "eig(A - B K), sorted by real part")
      .def_property_readonly("residual", [](const PyCareResult& r) { return r.r.residual; })
      .def_property_readonly("rcond", [](const PyCareResult& r) { return r.r.rcond; })
      .def_property_readonly("closed_loop_abscissa", [](const PyCareResult& r) { return r.r.closed_loop_abscissa; })
      .def_property_readonly("refinement_steps", [](const PyCareResult& r) { return r.r.refinement_steps; })
      .def_property_readonly("method", [](const PyCareResult& r) { return Enum("CareMethod", ToString(r.r.method)); })
      .def_property_readonly("method_requested", [](const PyCareResult& r) { return Enum("CareMethod", ToString(r.requested)); },
                             "the method asked for (method is the one that produced the result)")
      .def_property_readonly("note", [](const PyCareResult& r) { return r.note; },
                             "why the result is from another method than the one asked for; \"\" when it is not")
      .def_property_readonly("message", [](const PyCareResult& r) { return r.r.message; })
      .def_property_readonly("warning", [](const PyCareResult& r) { return r.r.warning; })
      .def("__bool__", [](const PyCareResult& r) { return r.r.ok(); })
      .def("__iter__", [](const PyCareResult& r) {
        RequireSolved(r);
        return py::iter(py::make_tuple(Array(r.r.P), ComplexArray(r.eigenvalues), Array(r.r.K)));
      })
      .def("__repr__", [](const PyCareResult& r) { return Repr("CareResult", r); });
  py::class_<PyLqrResult, PyCareResult>(m, "LqrResult", "The result of sdre.lqr: a CareResult that unpacks as (K, S, E).")
      .def("__iter__", [](const PyLqrResult& r) {
        RequireSolved(r);
        return py::iter(py::make_tuple(Array(r.r.K), Array(r.r.P), ComplexArray(r.eigenvalues)));
      })
      .def("__repr__", [](const PyLqrResult& r) { return Repr("LqrResult", r); });

  m.def("care", [](py::object A, py::object B, py::object Q, py::object R, const std::string& method,
                   const py::kwargs& kw) { return Solve<PyCareResult>(A, B, Q, R, method, kw, "sdre.care"); },
        "A"_a, "B"_a, "Q"_a, "R"_a, py::kw_only(), "method"_a = "auto", kCareDoc);
  m.def("lqr", [](py::object A, py::object B, py::object Q, py::object R, const std::string& method,
                  const py::kwargs& kw) { return Solve<PyLqrResult>(A, B, Q, R, method, kw, "sdre.lqr"); },
        "A"_a, "B"_a, "Q"_a, "R"_a, py::kw_only(), "method"_a = "auto", kLqrDoc);

  py::class_<PlaceResult>(m, "PlaceResult", "The result of sdre.place.")
      .def_property_readonly("status", [](const PlaceResult& r) { return Enum("PlaceStatus", ToString(r.status)); })
      .def_property_readonly("K", [](const PlaceResult& r) { return MatrixOrNone(r.K); })
      .def_property_readonly("achieved", [](const PlaceResult& r) { return ComplexArray(r.achieved); })
      .def_readonly("max_pole_error", &PlaceResult::max_pole_error)
      .def_readonly("controllability_measure", &PlaceResult::controllability_measure)
      .def_readonly("message", &PlaceResult::message)
      .def("__repr__", [](const PlaceResult& r) {
        return std::string("PlaceResult(status=") + ToString(r.status) + ", max_pole_error=" +
               std::to_string(r.max_pole_error) + (r.message.empty() ? "" : ", message=\"" + r.message + "\"") + ")";
      });
  m.def("place", [](py::object A, py::object B, py::object poles) {
        const Eigen::MatrixXd a = Matrix(A, "sdre.place: A"), b = Matrix(B, "sdre.place: B");
        py::array p = py::array::ensure(poles);
        if (!p || p.ndim() != 1) throw py::value_error("sdre.place: poles must be a 1-D sequence of numbers");
        const char kind = p.dtype().kind();
        if (kind != 'f' && kind != 'i' && kind != 'u' && kind != 'c')
          ThrowDType("sdre.place: poles has dtype " + std::string(py::str(p.dtype())) + "; numbers are needed");
        const auto c = py::array_t<std::complex<double>, py::array::forcecast>::ensure(p);
        std::vector<std::complex<double>> v(c.data(), c.data() + c.size());
        py::gil_scoped_release release;
        return Place(a, b, v);
      }, "A"_a, "B"_a, "poles"_a, kPlaceDoc);
}

}  // namespace sdre::python
