#pragma once
// Shared pieces of the Python module sdre._sdre: NumPy <-> Eigen with checks that name the
// argument, the status enums, the exceptions.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <sdre/util/option_table.hpp>

#include <Eigen/Dense>
#include <complex>
#include <string>
#include <string_view>
#include <vector>

namespace sdre::python {

namespace py = pybind11;

/// A real matrix from an array-like (a NumPy array, nested lists, a scalar for 1 x 1): float or
/// integer dtype, 0-D or 2-D, every entry finite. Otherwise sdre.DTypeError (a TypeError and a
/// ValueError) for the dtype, ValueError for the shape or a non-finite entry, each naming `what`
/// ("sdre.care: A") and the shape or the value.
Eigen::MatrixXd Matrix(py::handle obj, const std::string& what);
/// A real vector from an array-like: 1-D (or a column or row matrix, or a scalar), finite.
Eigen::VectorXd Vector(py::handle obj, const std::string& what);
/// As Matrix() for a callable's return value, which must be rows x cols (a vector: rows entries).
void Into(py::handle obj, Eigen::Index rows, Eigen::Index cols, const std::string& what, double* out);

/// While one is alive on a thread (sdre.simulate makes one around Simulate), a Model's Python
/// callable that fails there (raises, returns the wrong shape or dtype, or a NaN or infinite
/// entry) writes NaN into its result and the failure is recorded here, instead of raising
/// through the C++ loop: the run then ends with the status the tool gives an expression model
/// whose value is not finite, and keeps its trajectory. Outside one (Model.evaluate) a failure
/// raises. Thread-local, not global: runs on other threads keep their own.
class CallableFailures {
 public:
  CallableFailures();
  ~CallableFailures();
  CallableFailures(const CallableFailures&) = delete;
  CallableFailures& operator=(const CallableFailures&) = delete;
  /// The scope of this thread, or nullptr.
  static CallableFailures* Current();
  void Record(std::string what);
  /// The first failure's text ("sdre.Model: A(x) raised ZeroDivisionError: ... at x = [...]").
  const std::string& first() const { return first_; }
  long count() const { return count_; }

 private:
  CallableFailures* outer_;
  std::string first_;
  long count_ = 0;
};

/// Copies into a new NumPy array.
py::array Array(const Eigen::MatrixXd& m);
py::array Array(const Eigen::VectorXd& v);
py::array ComplexArray(const std::vector<std::complex<double>>& v);

/// The member `value` of the module's enum class `cls` (a StrEnum: str(member) == value).
py::object Enum(const char* cls, std::string_view value);

/// A keyword's value as an option table types it (util/option_table.hpp): numbers, integers in
/// [min, max], booleans, spellings, arrays; `what` ("sdre.care: min_rcond") starts each error.
OptionValue KeywordValue(OptionType type, long long min, long long max, py::handle v, const std::string& what);
template <typename S>
OptionValue KeywordValue(const OptionKey<S>& key, py::handle v, const std::string& what) {
  return KeywordValue(key.type, key.min, key.max, v, what);
}

/// Raises sdre.DTypeError(message).
[[noreturn]] void ThrowDType(const std::string& message);

void BindLinalg(py::module_& m);
void BindModels(py::module_& m);
void BindSimulation(py::module_& m);
void BindSweep(py::module_& m);
void BindLearn(py::module_& m);

}  // namespace sdre::python
