#include <sdre/model/model.hpp>

#include <cmath>
#include <limits>

#include <sstream>
#include <stdexcept>

#include "detail/checks.hpp"
#include "detail/small_kernels.hpp"

namespace sdre {
namespace {

template <typename Value>
class ConstantSource final : public detail::FunctionSource<Value> {
 public:
  explicit ConstantSource(Value v) : value_(std::move(v)) {}
  std::unique_ptr<detail::BoundFunction<Value>> Bind(const std::string& name, Eigen::Index rows,
                                                     Eigen::Index cols) const override {
    if (value_.rows() != rows || value_.cols() != cols) {
      std::ostringstream os;
      os << "model: " << name << " must be " << rows << " x " << cols << ", got the constant " << value_.rows()
         << " x " << value_.cols();
      throw std::invalid_argument(os.str());
    }
    struct Bound final : detail::BoundFunction<Value> {
      explicit Bound(const Value& v) : value(v) {}
      void Evaluate(double, const Eigen::Ref<const Eigen::VectorXd>&, double* out) override {
        for (Eigen::Index k = 0; k < value.size(); ++k) out[k] = value.data()[k];
      }
      Value value;  // a copy: a binding may outlive the model it came from
    };
    return std::make_unique<Bound>(value_);
  }

 private:
  Value value_;
};

}  // namespace

template <typename Value>
ModelFunction<Value> ModelFunction<Value>::Constant(Value value) {
  ModelFunction out;
  out.constant_ = true;
  out.value_ = value;
  out.source_ = std::make_shared<ConstantSource<Value>>(std::move(value));
  return out;
}

template <typename Value>
ModelFunction<Value> ModelFunction<Value>::FromInto(Into f) {
  ModelFunction out;
  if (f) out.source_ = std::make_shared<detail::IntoSource<Value, Into>>(std::move(f));
  return out;
}

template <typename Value>
ModelFunction<Value> ModelFunction<Value>::FromReturning(Returning f) {
  ModelFunction out;
  if (f) out.source_ = std::make_shared<detail::ReturningSource<Value, Returning>>(std::move(f));
  return out;
}

template <typename Value>
ModelFunction<Value> ModelFunction<Value>::FromSource(std::shared_ptr<const detail::FunctionSource<Value>> source,
                                                      bool constant, Value constant_value) {
  ModelFunction out;
  out.source_ = std::move(source);
  out.constant_ = constant;
  out.value_ = std::move(constant_value);
  return out;
}

void detail::ThrowSize(const std::string& name, Eigen::Index rows, Eigen::Index cols, Eigen::Index got_rows,
                       Eigen::Index got_cols, const Eigen::VectorXd& x) {
  std::ostringstream os;
  os << "model: " << name << " must be " << rows << " x " << cols << ", got " << got_rows << " x " << got_cols
     << " at x = " << detail::ShowVector(x);
  throw std::invalid_argument(os.str());
}

template class ModelFunction<Eigen::MatrixXd>;
template class ModelFunction<Eigen::VectorXd>;

void Model::Validate() const {
  const std::string who = "model '" + name + "': ";
  if (num_states < 1) throw std::invalid_argument(who + "num_states must be >= 1, got " + std::to_string(num_states));
  if (num_inputs < 1) throw std::invalid_argument(who + "num_inputs must be >= 1, got " + std::to_string(num_inputs));
  if (!A) throw std::invalid_argument(who + "A(x) is missing");
  if (!B) throw std::invalid_argument(who + "B(x) is missing");
  if (!Q) throw std::invalid_argument(who + "Q(x) is missing");
  if (!R) throw std::invalid_argument(who + "R(x) is missing");
  if (!state_names.empty() && static_cast<int>(state_names.size()) != num_states)
    throw std::invalid_argument(who + "state_names has " + std::to_string(state_names.size()) +
                                " names for " + std::to_string(num_states) + " states");
  if (!input_names.empty() && static_cast<int>(input_names.size()) != num_inputs)
    throw std::invalid_argument(who + "input_names has " + std::to_string(input_names.size()) +
                                " names for " + std::to_string(num_inputs) + " inputs");
  if (!state_labels.empty() && static_cast<int>(state_labels.size()) != num_states)
    throw std::invalid_argument(who + "state_labels has " + std::to_string(state_labels.size()) + " labels for " +
                                std::to_string(num_states) + " states");
  if (!input_labels.empty() && static_cast<int>(input_labels.size()) != num_inputs)
    throw std::invalid_argument(who + "input_labels has " + std::to_string(input_labels.size()) + " labels for " +
                                std::to_string(num_inputs) + " inputs");
  for (const auto& [what, v] : {std::pair{"u_min", &u_min}, std::pair{"u_max", &u_max}})
    if (v->size() != 0 && v->size() != num_inputs)
      throw std::invalid_argument(who + what + " has " + std::to_string(v->size()) + " entries for " +
                                  std::to_string(num_inputs) + " inputs (or give none for no limit)");
  for (Eigen::Index i = 0; i < num_inputs; ++i) {
    const double lo = u_min.size() ? u_min(i) : -std::numeric_limits<double>::infinity();
    const double hi = u_max.size() ? u_max(i) : std::numeric_limits<double>::infinity();
    if (std::isnan(lo) || std::isnan(hi) || !(lo < hi) || lo == std::numeric_limits<double>::infinity() ||
        hi == -std::numeric_limits<double>::infinity())
      throw std::invalid_argument(who + "input " + std::to_string(i) + ": u_min = " + std::to_string(lo) +
                                  " must be below u_max = " + std::to_string(hi));
  }
}

bool Model::HasInputLimits() const {
  return (u_min.size() != 0 && u_min.array().isFinite().any()) || (u_max.size() != 0 && u_max.array().isFinite().any());
}

std::vector<std::string> Model::StateLabels() const {
  return state_labels.empty() ? StateNames() : state_labels;
}

std::vector<std::string> Model::InputLabels() const {
  return input_labels.empty() ? InputNames() : input_labels;
}

SdcMatrices Model::Evaluate(const Eigen::VectorXd& x, double t) const {
  if (x.size() != num_states)
    throw std::invalid_argument("model: the state x must have " + std::to_string(num_states) + " entries, got " +
                                std::to_string(x.size()));
  ModelEvaluator ev(*this);
  return ev.Sdc(t, x);
}

Eigen::VectorXd Model::PlantRhs(const Eigen::VectorXd& x, const Eigen::VectorXd& u, double t) const {
  if (x.size() != num_states)
    throw std::invalid_argument("model: the state x must have " + std::to_string(num_states) + " entries, got " +
                                std::to_string(x.size()));
  if (u.size() != num_inputs)
    throw std::invalid_argument("model: the input u must have " + std::to_string(num_inputs) + " entries, got " +
                                std::to_string(u.size()));
  // The plant is driven by the input clamped to the actuator limits (NaN stays NaN).
  Eigen::VectorXd applied = u;
  if (u_min.size() != 0) applied = applied.cwiseMax(u_min).eval();
  if (u_max.size() != 0) applied = applied.cwiseMin(u_max).eval();
  for (Eigen::Index i = 0; i < u.size(); ++i)
    if (std::isnan(u(i))) applied(i) = u(i);
  ModelEvaluator ev(*this);
  Eigen::VectorXd dx(num_states);
  ev.PlantRhs(t, x, ev.Sdc(t, x), applied, dx);
  return dx;
}

std::vector<std::string> Model::StateNames() const {
  if (!state_names.empty()) return state_names;
  std::vector<std::string> out;
  // Built by appending: GCC 12 warns falsely (-Wrestrict, PR 105329) on "x" + to_string(i).
  for (int i = 1; i <= num_states; ++i) out.push_back(std::string(1, 'x').append(std::to_string(i)));
  return out;
}

std::vector<std::string> Model::InputNames() const {
  if (!input_names.empty()) return input_names;
  if (num_inputs == 1) return {"u"};
  std::vector<std::string> out;
  for (int i = 1; i <= num_inputs; ++i) out.push_back(std::string(1, 'u').append(std::to_string(i)));
  return out;
}

ModelEvaluator::ModelEvaluator(const Model& model) : n_(model.num_states), m_(model.num_inputs) {
  model.Validate();
  const Eigen::Index n = n_, m = m_;
  const detail::SmallKernels kernels = detail::KernelsFor(n, m);
  linear_rhs_ = kernels.linear_rhs;
  add_input_ = kernels.add_input;
  sdc_.A = Eigen::MatrixXd::Zero(n, n);
  sdc_.B = Eigen::MatrixXd::Zero(n, m);
  sdc_.Q = Eigen::MatrixXd::Zero(n, n);
  sdc_.R = Eigen::MatrixXd::Zero(m, m);
  // A constant is copied once and needs no binding; a function is bound for this evaluator.
  auto take = [](const MatrixFunction& f, const char* name, Eigen::MatrixXd& into, bool& constant,
                 std::unique_ptr<detail::BoundFunction<Eigen::MatrixXd>>& bound) {
    constant = f.is_constant();
    if (!constant) {
      bound = f.Bind(name, into.rows(), into.cols());
      return;
    }
    const Eigen::MatrixXd& v = f.constant_value();
    if (v.rows() != into.rows() || v.cols() != into.cols()) {
      std::ostringstream os;
      os << "model: " << name << " must be " << into.rows() << " x " << into.cols() << ", got the constant "
         << v.rows() << " x " << v.cols();
      throw std::invalid_argument(os.str());
    }
    into = v;
  };
  take(model.A, "A(x)", sdc_.A, a_const_, A_);
  take(model.B, "B(x)", sdc_.B, b_const_, B_);
  take(model.Q, "Q(x)", sdc_.Q, q_const_, Q_);
  take(model.R, "R(x)", sdc_.R, r_const_, R_);
  if (model.f) {
    f_ = model.f.Bind("f(x)", n, 1);
    f_value_ = Eigen::VectorXd::Zero(n);
  }
  if (model.g) {
    g_ = model.g.Bind("g(x)", n, m);
    g_value_ = Eigen::MatrixXd::Zero(n, m);
  }
}

ModelEvaluator::ModelEvaluator(ModelEvaluator&&) noexcept = default;
ModelEvaluator& ModelEvaluator::operator=(ModelEvaluator&&) noexcept = default;
ModelEvaluator::~ModelEvaluator() = default;

ModelEvaluator::Weights ModelEvaluator::WeightsAt(double t, const Eigen::Ref<const Eigen::VectorXd>& x) {
  if (!q_const_) Q_->Evaluate(t, x, sdc_.Q.data());
  if (!r_const_) R_->Evaluate(t, x, sdc_.R.data());
  return {sdc_.Q, sdc_.R};
}

void ModelEvaluator::PlantRhs(double t, const Eigen::Ref<const Eigen::VectorXd>& x, const SdcMatrices& sdc,
                              const Eigen::Ref<const Eigen::VectorXd>& u, Eigen::Ref<Eigen::VectorXd> dx) {
  if (x.size() != n_ || u.size() != m_ || dx.size() != n_)
    throw std::invalid_argument("ModelEvaluator::PlantRhs: x, u and dx must have " + std::to_string(n_) + ", " +
                                std::to_string(m_) + " and " + std::to_string(n_) + " entries");
  const Eigen::VectorXd xc = x, uc = u;
  Eigen::VectorXd out(n_);
  PlantRhs(t, xc.data(), sdc, uc.data(), out.data());
  dx = out;
}

void ModelEvaluator::PlantRhs(double t, const double* x, const SdcMatrices& sdc, const double* u, double* dx) {
  const Eigen::Index n = n_, m = m_;
  if (!f_ && !g_) {  // the SDC form, A(x) x + B(x) u: the common case, one kernel
    linear_rhs_(sdc.A.data(), sdc.B.data(), x, u, dx, n, m);
    return;
  }
  const double* G = sdc.B.data();
  if (g_) {
    g_->Evaluate(t, Eigen::Map<const Eigen::VectorXd>(x, n), g_value_.data());
    G = g_value_.data();
  }
  if (f_) {
    f_->Evaluate(t, Eigen::Map<const Eigen::VectorXd>(x, n), f_value_.data());
    for (Eigen::Index i = 0; i < n; ++i) dx[i] = f_value_(i);
    add_input_(G, u, dx, n, m);
  } else {
    linear_rhs_(sdc.A.data(), G, x, u, dx, n, m);
  }
}

Model PaperModel() {
  Model m;
  m.name = "paper";
  m.num_states = 2;
  m.num_inputs = 1;
  m.state_names = {"x1", "x2"};
  m.input_names = {"u"};
  m.A = [](double, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::MatrixXd> a) {
    a(0, 0) = 1.0 - x(0) * x(0);
    a(0, 1) = 1.0;
    a(1, 0) = 1.0 + x(0) * x(1);
    a(1, 1) = -1.0;
  };
  m.B = MatrixFunction::Constant(Eigen::MatrixXd::Ones(2, 1));
  m.Q = MatrixFunction::Constant(Eigen::MatrixXd::Identity(2, 2));
  m.R = MatrixFunction::Constant(Eigen::MatrixXd::Identity(1, 1));
  // No explicit f: the plant is A(x) x + B u, exactly what the reference code integrates.
  return m;
}

}  // namespace sdre
