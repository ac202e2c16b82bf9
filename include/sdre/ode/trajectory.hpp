#pragma once
/// @file
/// Sampled solutions of ODEs, stored point after point, and the integration outcome shared by
/// every integrator.

#include <sdre/util/enum_names.hpp>

#include <Eigen/Dense>
#include <cstddef>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace sdre {

/// Right-hand side of x' = F(t, x) for the convenience integrators (Ode45(), IntegrateFixedStep()):
/// it returns dx/dt (same size as x). A right-hand side that cannot be evaluated at (t, x)
/// returns a vector containing a NaN; the integrator then stops with
/// IntegrationStatus::kNonFiniteDerivative at the last good point. The allocation-free form is
/// OdeSystem (stepper.hpp).
using OdeRhs = std::function<Eigen::VectorXd(double t, const Eigen::VectorXd& x)>;

/// A sequence of equally sized vectors (Value = Eigen::VectorXd) or matrices (Eigen::MatrixXd),
/// stored one after another in one buffer: point k occupies data()[k * rows * cols, ...), column
/// major. Appending does not allocate once the capacity suffices, and the whole series is one
/// array (NumPy sees a (size, rows) or (size, rows, cols) array without copying).
template <typename Value>
class Series {
 public:
  using Map = Eigen::Map<Value>;
  using ConstMap = Eigen::Map<const Value>;

  Series() = default;
  /// A series of rows x cols values (cols must be 1 for vectors).
  explicit Series(Eigen::Index rows, Eigen::Index cols = 1) : rows_(rows), cols_(cols) {
    if (rows < 0 || cols < 0 || (Value::ColsAtCompileTime == 1 && cols != 1))
      throw std::invalid_argument("Series: bad shape " + std::to_string(rows) + " x " + std::to_string(cols));
  }

  Eigen::Index rows() const { return rows_; }
  Eigen::Index cols() const { return cols_; }
  /// Entries per point.
  Eigen::Index stride() const { return rows_ * cols_; }
  std::size_t size() const { return count_; }
  bool empty() const { return size() == 0; }
  void reserve(std::size_t points) { data_.reserve(points * static_cast<std::size_t>(stride())); }
  void clear() {
    data_.clear();
    count_ = 0;
  }

  /// Appends a copy of value (rows x cols). A default-constructed, empty series takes the shape
  /// of its first value.
  template <typename Derived>
  void push_back(const Eigen::DenseBase<Derived>& value) {
    if (count_ == 0 && rows_ == 0) {
      if (Value::ColsAtCompileTime == 1 && value.cols() != 1)
        throw std::invalid_argument("Series: a vector series takes column vectors, got " +
                                    std::to_string(value.rows()) + " x " + std::to_string(value.cols()));
      rows_ = value.rows();
      cols_ = value.cols();
    }
    if (value.rows() != rows_ || value.cols() != cols_)
      throw std::invalid_argument("Series: appending a " + std::to_string(value.rows()) + " x " +
                                  std::to_string(value.cols()) + " value to a series of " + std::to_string(rows_) +
                                  " x " + std::to_string(cols_));
    Map slot = Append();
    slot = value;
  }
  /// Replaces the contents by `count` copies of value.
  template <typename Derived>
  void assign(std::size_t count, const Eigen::DenseBase<Derived>& value) {
    clear();
    rows_ = 0;
    for (std::size_t k = 0; k < count; ++k) push_back(value);
  }
  /// Appends the point stored at `values` (rows * cols entries, column major): the fast way, no
  /// temporary and no zero fill.
  void push_back(const double* values) {
    const Eigen::Index k = stride();
    for (Eigen::Index i = 0; i < k; ++i) data_.push_back(values[i]);
    ++count_;
  }
  /// Appends a zero point and returns it, to be written in place.
  Map Append() {
    data_.resize(data_.size() + static_cast<std::size_t>(stride()));
    ++count_;
    return (*this)[size() - 1];
  }
  /// Removes the last point.
  void pop_back() {
    data_.resize(data_.size() - static_cast<std::size_t>(stride()));
    --count_;
  }

  ConstMap operator[](std::size_t k) const { return ConstMap(data_.data() + k * static_cast<std::size_t>(stride()), rows_, cols_); }
  Map operator[](std::size_t k) { return Map(data_.data() + k * static_cast<std::size_t>(stride()), rows_, cols_); }
  ConstMap front() const { return (*this)[0]; }
  ConstMap back() const { return (*this)[size() - 1]; }

  /// The whole buffer: size() * rows() * cols() entries.
  const double* data() const { return data_.data(); }
  double* data() { return data_.data(); }

  /// Iteration over the points (each a ConstMap).
  class const_iterator {
   public:
    const_iterator(const Series* s, std::size_t k) : s_(s), k_(k) {}
    ConstMap operator*() const { return (*s_)[k_]; }
    const_iterator& operator++() {
      ++k_;
      return *this;
    }
    bool operator!=(const const_iterator& o) const { return k_ != o.k_; }
    bool operator==(const const_iterator& o) const { return k_ == o.k_; }

   private:
    const Series* s_;
    std::size_t k_;
  };
  const_iterator begin() const { return {this, 0}; }
  const_iterator end() const { return {this, size()}; }

 private:
  Eigen::Index rows_ = 0, cols_ = 1;
  std::vector<double> data_;
  std::size_t count_ = 0;
};

using VectorSeries = Series<Eigen::VectorXd>;
using MatrixSeries = Series<Eigen::MatrixXd>;

/// Output of an integrator: the times and the states at the output points.
struct Trajectory {
  std::vector<double> t;  ///< output times, non-decreasing
  VectorSeries x;         ///< x[k] is the state at t[k]
  std::size_t size() const { return t.size(); }
};

/// How an integration ended.
enum class IntegrationStatus {
  kNotRun,               ///< the integration has not run (a result nobody filled in)
  kSuccess,              ///< reached t_final
  kToleranceNotMet,      ///< the step size fell to hmin (MATLAB: "unable to meet integration tolerances")
  kNonFiniteDerivative,  ///< the right-hand side returned NaN or Inf, or could not be evaluated
  kNonFiniteState,       ///< the state became NaN or Inf (fixed-step integrators)
  kMaxStepsReached,      ///< more attempted steps than the options allow
  kMaxEvaluations,       ///< the next step would exceed the right-hand-side evaluation budget
  kStopped,              ///< stopped early by an observer or a terminal event (not a failure)
  kMaxTime,              ///< the wall-clock budget ran out (SimOptions::max_time)
};

template <>
struct EnumNames<IntegrationStatus> {
  static constexpr std::pair<IntegrationStatus, std::string_view> kNames[] = {
      {IntegrationStatus::kNotRun, "not_run"},
      {IntegrationStatus::kSuccess, "success"},
      {IntegrationStatus::kToleranceNotMet, "tolerance_not_met"},
      {IntegrationStatus::kNonFiniteDerivative, "non_finite_derivative"},
      {IntegrationStatus::kNonFiniteState, "non_finite_state"},
      {IntegrationStatus::kMaxStepsReached, "max_steps_reached"},
      {IntegrationStatus::kMaxEvaluations, "max_evaluations"},
      {IntegrationStatus::kStopped, "stopped"},
      {IntegrationStatus::kMaxTime, "max_time"},
  };
};

/// Short snake_case name of a status ("success", "tolerance_not_met", ...).
inline const char* ToString(IntegrationStatus status) { return NameOf(status).data(); }

/// An event located by an integrator (OdeHooks::events).
struct LocatedEvent {
  std::size_t index = 0;  ///< which event function
  double t = 0.0;         ///< where it crossed zero
  Eigen::VectorXd x;      ///< the state there (dense output)
};

/// Result of one integration, as Ceres' Summary: the data, the outcome and the counts.
struct IntegrationResult {
  Trajectory trajectory;
  IntegrationStatus status = IntegrationStatus::kNotRun;
  double t_reached = 0.0;        ///< last time with a valid state (== t_final on success)
  long rhs_evaluations = 0;      ///< number of calls of the right-hand side
  long accepted_steps = 0;
  long rejected_steps = 0;
  std::vector<LocatedEvent> events;  ///< events located, in time order
  std::string message;           ///< one line, empty on success
};

}  // namespace sdre
