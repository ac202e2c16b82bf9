#pragma once
/// @file
/// The state-dependent coefficient (SDC) model of a nonlinear input-affine system
///
///     x' = f(x, t) + g(x, t) u,   f(x) = A(x) x,   g(x) = B(x),
///     J = integral of x'Q(x)x + u'R(x)u dt,
///
/// (paper, Section II-B). A model is a plain value: its functions are immutable and reentrant,
/// so copies are independent and one model may be simulated from several threads at once.
/// Evaluation goes through a ModelEvaluator, which owns the storage the matrices are written into
/// (no allocation per evaluation) and whatever per-thread state a function needs (the parsers of
/// an expression model).

#include <Eigen/Dense>
#include <functional>
#include <memory>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace sdre {

namespace detail {

/// A model function bound for one evaluator (one thread): it may keep mutable state.
template <typename Value>
class BoundFunction {
 public:
  virtual ~BoundFunction() = default;
  /// Writes the value at (t, x) into out: rows x cols entries, column major (the size Bind() was
  /// given).
  virtual void Evaluate(double t, const Eigen::Ref<const Eigen::VectorXd>& x, double* out) = 0;
};

/// The immutable part of a model function, shared by copies.
/// Throws std::invalid_argument: "model: NAME must be R x C, got r x c at x = [...]".
[[noreturn]] void ThrowSize(const std::string& name, Eigen::Index rows, Eigen::Index cols, Eigen::Index got_rows,
                            Eigen::Index got_cols, const Eigen::VectorXd& x);

template <typename Value>
class FunctionSource {
 public:
  virtual ~FunctionSource() = default;
  /// A fresh binding (per evaluator, so per thread) for a use where the value is rows x cols and
  /// the function is called `name` in messages.
  virtual std::unique_ptr<BoundFunction<Value>> Bind(const std::string& name, Eigen::Index rows,
                                                     Eigen::Index cols) const = 0;
};

/// The size of a function's value where it is used (rows x cols), for the typed sources below.
struct Shape {
  Eigen::Index rows = 0, cols = 0;
};

/// A callable `void(double t, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Value> out)`
/// stored by its own type, so an evaluation is one virtual call into which the callable inlines
/// (no std::function between them).
template <typename Value, typename F>
class IntoSource final : public FunctionSource<Value> {
 public:
  explicit IntoSource(F f) : f_(std::move(f)) {}
  std::unique_ptr<BoundFunction<Value>> Bind(const std::string&, Eigen::Index rows, Eigen::Index cols) const override {
    return std::make_unique<Bound>(f_, Shape{rows, cols});
  }

 private:
  struct Bound final : BoundFunction<Value> {
    Bound(const F& f, Shape shape) : f(f), shape(shape) {}
    void Evaluate(double t, const Eigen::Ref<const Eigen::VectorXd>& x, double* out) override {
      Eigen::Map<Value> value(out, shape.rows, Value::ColsAtCompileTime == 1 ? 1 : shape.cols);
      f(t, x, Eigen::Ref<Value>(value));
    }
    F f;  // a copy: a binding may outlive the model it came from
    Shape shape;
  };
  F f_;
};

/// A callable `Value(const Eigen::VectorXd& x)` stored by its own type; the size of what it
/// returns is checked at every call.
template <typename Value, typename F>
class ReturningSource final : public FunctionSource<Value> {
 public:
  explicit ReturningSource(F f) : f_(std::move(f)) {}
  std::unique_ptr<BoundFunction<Value>> Bind(const std::string& name, Eigen::Index rows,
                                             Eigen::Index cols) const override {
    return std::make_unique<Bound>(f_, name, Shape{rows, cols});
  }

 private:
  struct Bound final : BoundFunction<Value> {
    Bound(const F& f, std::string name, Shape shape) : f(f), name(std::move(name)), shape(shape) {}
    void Evaluate(double, const Eigen::Ref<const Eigen::VectorXd>& x, double* out) override {
      arg = x;
      const Value v = f(arg);
      if (v.rows() != shape.rows || v.cols() != shape.cols) ThrowSize(name, shape.rows, shape.cols, v.rows(), v.cols(), arg);
      Eigen::Map<Value>(out, v.rows(), v.cols()) = v;
    }
    F f;
    std::string name;
    Shape shape;
    Eigen::VectorXd arg;
  };
  F f_;
};

}  // namespace detail

/// A matrix-valued (Value = Eigen::MatrixXd) or vector-valued (Eigen::VectorXd) function of the
/// state and time, as the model uses it: absent, a constant, or a callable. Two forms of callable
/// are accepted:
///  - `void(double t, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Value> out)`: writes
///    into storage the caller owns, already of the function's size (the allocation-free form);
///  - `Value(const Eigen::VectorXd& x)`: returns the value (convenient; allocates per call, and the
///    size is checked at every call).
/// Callables must be reentrant (no mutable captured state): copies of a model share them.
template <typename Value>
class ModelFunction {
 public:
  using Into = std::function<void(double t, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Value> out)>;
  using Returning = std::function<Value(const Eigen::VectorXd& x)>;

  ModelFunction() = default;
  ModelFunction(std::nullptr_t) {}  // NOLINT: `m.f = nullptr` empties it
  template <typename F,
            typename = std::enable_if_t<!std::is_same_v<std::decay_t<F>, ModelFunction> &&
                                        !std::is_same_v<std::decay_t<F>, std::nullptr_t> &&
                                        (std::is_invocable_v<F&, double, const Eigen::Ref<const Eigen::VectorXd>&,
                                                             Eigen::Ref<Value>> ||
                                         std::is_invocable_v<F&, const Eigen::VectorXd&>)>>
  ModelFunction(F f) {  // NOLINT: implicit, so that `m.A = [](...) {...}` reads naturally
    if constexpr (std::is_invocable_v<F&, double, const Eigen::Ref<const Eigen::VectorXd>&, Eigen::Ref<Value>>)
      source_ = std::make_shared<detail::IntoSource<Value, F>>(std::move(f));
    else
      source_ = std::make_shared<detail::ReturningSource<Value, F>>(std::move(f));
  }
  /// A constant: evaluated once per evaluator.
  static ModelFunction Constant(Value value);
  static ModelFunction FromInto(Into f);
  static ModelFunction FromReturning(Returning f);
  /// A function with its own binding (per-thread state), such as an expression model's matrices.
  static ModelFunction FromSource(std::shared_ptr<const detail::FunctionSource<Value>> source, bool constant = false,
                                  Value constant_value = Value());

  explicit operator bool() const { return source_ != nullptr; }
  bool is_constant() const { return constant_; }
  /// The value of a constant function (empty otherwise).
  const Value& constant_value() const { return value_; }

  /// A binding for one evaluator (one thread). `name` and rows x cols are what the model expects:
  /// a returning callable that gives another size throws std::invalid_argument naming the
  /// function, the sizes and the state.
  std::unique_ptr<detail::BoundFunction<Value>> Bind(const std::string& name, Eigen::Index rows,
                                                     Eigen::Index cols) const {
    return source_->Bind(name, rows, cols);
  }

 private:
  std::shared_ptr<const detail::FunctionSource<Value>> source_;
  bool constant_ = false;
  Value value_;
};

using MatrixFunction = ModelFunction<Eigen::MatrixXd>;
using VectorFunction = ModelFunction<Eigen::VectorXd>;

/// The SDC matrices evaluated at one state.
struct SdcMatrices {
  Eigen::MatrixXd A;  ///< n x n
  Eigen::MatrixXd B;  ///< n x m
  Eigen::MatrixXd Q;  ///< n x n, symmetric positive semi-definite (indefinite allowed by the CARE)
  Eigen::MatrixXd R;  ///< m x m, symmetric positive definite
  bool AllFinite() const { return A.allFinite() && B.allFinite() && Q.allFinite() && R.allFinite(); }
};

/// An SDC model with n states and m inputs.
struct Model {
  std::string name;
  int num_states = 0;                    ///< n >= 1
  int num_inputs = 0;                    ///< m >= 1
  std::vector<std::string> state_names;  ///< n names; empty means x1 .. xn
  std::vector<std::string> input_names;  ///< m names; empty means u1 .. um (u for m = 1)
  MatrixFunction A, B, Q, R;             ///< required: n x n, n x m, n x n, m x m
  VectorFunction f;                      ///< optional plant drift (n); empty means A(x) x
  MatrixFunction g;                      ///< optional plant input matrix (n x m); empty means B(x)
  /// Display names for figures and reports ("θ [rad]", "F [N]"): n and m of them, or empty for the
  /// names above.
  std::vector<std::string> state_labels;
  std::vector<std::string> input_labels;
  /// Actuator limits: the plant is driven by u clamped entry-wise to [u_min, u_max]. Each empty
  /// (no limits) or m entries with u_min < u_max; an entry may be -inf / +inf (no limit there).
  Eigen::VectorXd u_min, u_max;
  /// True when any limit is finite.
  bool HasInputLimits() const;

  /// Throws std::invalid_argument naming the missing or inconsistent member.
  void Validate() const;
  /// A, B, Q, R at x (convenience: binds the functions for this one call).
  /// @throws std::invalid_argument if x has the wrong size or a function returns a matrix of the
  /// wrong size (the message names the function and shows the state).
  SdcMatrices Evaluate(const Eigen::VectorXd& x, double t = 0.0) const;
  /// The plant's right-hand side f(x) + g(x) sat(u), sat clamping u entry-wise to [u_min, u_max]
  /// (f, g default to the SDC form); convenience as Evaluate.
  Eigen::VectorXd PlantRhs(const Eigen::VectorXd& x, const Eigen::VectorXd& u, double t = 0.0) const;
  /// Names with the defaults filled in.
  std::vector<std::string> StateNames() const;
  std::vector<std::string> InputNames() const;
  /// Display labels with the fallback to the names filled in.
  std::vector<std::string> StateLabels() const;
  std::vector<std::string> InputLabels() const;
};

/// Evaluates one model's functions, for one thread at a time, into storage it owns: a
/// simulation makes one and evaluates through it at every right-hand side without allocating.
/// Constant matrices are written once, at construction.
class ModelEvaluator {
 public:
  /// @throws std::invalid_argument if the model fails Model::Validate().
  explicit ModelEvaluator(const Model& model);
  ModelEvaluator(const ModelEvaluator&) = delete;
  ModelEvaluator& operator=(const ModelEvaluator&) = delete;
  ModelEvaluator(ModelEvaluator&&) noexcept;
  ModelEvaluator& operator=(ModelEvaluator&&) noexcept;
  ~ModelEvaluator();

  int num_states() const { return n_; }
  int num_inputs() const { return m_; }

  /// A, B, Q, R at (t, x), in storage owned by the evaluator (valid until the next call).
  const SdcMatrices& Sdc(double t, const Eigen::Ref<const Eigen::VectorXd>& x) {
    if (!a_const_) A_->Evaluate(t, x, sdc_.A.data());
    if (!b_const_) B_->Evaluate(t, x, sdc_.B.data());
    if (!q_const_) Q_->Evaluate(t, x, sdc_.Q.data());
    if (!r_const_) R_->Evaluate(t, x, sdc_.R.data());
    return sdc_;
  }
  /// Q and R only at (t, x) (the running cost's weights, where no gain is computed): no evaluation
  /// at all when both are constant. Valid until the next call.
  struct Weights {
    const Eigen::MatrixXd& Q;
    const Eigen::MatrixXd& R;
  };
  Weights WeightsAt(double t, const Eigen::Ref<const Eigen::VectorXd>& x);
  /// The plant's f(x, t) + g(x, t) u into dx, u being the applied input (the caller clamps it to
  /// the actuator limits; the closed loop does). `sdc` must be Sdc(t, x) of the same point: the SDC
  /// defaults f = A(x) x and g = B(x) reuse it instead of evaluating A and B again.
  void PlantRhs(double t, const Eigen::Ref<const Eigen::VectorXd>& x, const SdcMatrices& sdc,
                const Eigen::Ref<const Eigen::VectorXd>& u, Eigen::Ref<Eigen::VectorXd> dx);
  /// The same on raw storage (n, m and n entries), for the hot loop.
  void PlantRhs(double t, const double* x, const SdcMatrices& sdc, const double* u, double* dx);
  /// True when the plant is the SDC form A(x) x + B(x) u (no f, no g).
  bool sdc_plant() const { return !f_ && !g_; }
  /// Which SDC matrices do not depend on the state: checks of them need to be made only once.
  bool A_constant() const { return a_const_; }
  bool B_constant() const { return b_const_; }
  bool Q_constant() const { return q_const_; }
  bool R_constant() const { return r_const_; }

 private:
  int n_ = 0, m_ = 0;
  // The plant's arithmetic for this (n, m): fixed trip counts for small sizes (small_kernels.hpp).
  void (*linear_rhs_)(const double*, const double*, const double*, const double*, double*, long, long) = nullptr;
  void (*add_input_)(const double*, const double*, double*, long, long) = nullptr;
  std::unique_ptr<detail::BoundFunction<Eigen::MatrixXd>> A_, B_, Q_, R_, g_;
  std::unique_ptr<detail::BoundFunction<Eigen::VectorXd>> f_;
  bool a_const_ = false, b_const_ = false, q_const_ = false, r_const_ = false;
  SdcMatrices sdc_;
  Eigen::MatrixXd g_value_;
  Eigen::VectorXd f_value_;
};

/// The paper's system (Section V, adapted from Cloutier et al. 1996):
/// x1' = x1 - x1^3 + x2 + u, x2' = x1 + x1^2 x2 - x2 + u,
/// A(x) = [[1 - x1^2, 1], [1 + x1 x2, -1]], B = [1; 1], Q = I2, R = 1.
Model PaperModel();

}  // namespace sdre
