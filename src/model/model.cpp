#include <sdre/model/model.hpp>

#include <sstream>
#include <stdexcept>

#include "detail/checks.hpp"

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
      void Evaluate(double, const Eigen::Ref<const Eigen::VectorXd>&, Eigen::Ref<Value> out) override { out = value; }
      Value value;  // a copy: a binding may outlive the model it came from
    };
    return std::make_unique<Bound>(value_);
  }

 private:
  Value value_;
};

template <typename Value>
class IntoSource final : public detail::FunctionSource<Value> {
 public:
  explicit IntoSource(typename ModelFunction<Value>::Into f) : f_(std::move(f)) {}
  std::unique_ptr<detail::BoundFunction<Value>> Bind(const std::string&, Eigen::Index, Eigen::Index) const override {
    struct Bound final : detail::BoundFunction<Value> {
      explicit Bound(const typename ModelFunction<Value>::Into& f) : f(f) {}
      void Evaluate(double t, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Value> out) override {
        f(t, x, out);
      }
      typename ModelFunction<Value>::Into f;  // a copy, as for constants
    };
    return std::make_unique<Bound>(f_);
  }

 private:
  typename ModelFunction<Value>::Into f_;
};

template <typename Value>
class ReturningSource final : public detail::FunctionSource<Value> {
 public:
  explicit ReturningSource(typename ModelFunction<Value>::Returning f) : f_(std::move(f)) {}
  std::unique_ptr<detail::BoundFunction<Value>> Bind(const std::string& name, Eigen::Index rows,
                                                     Eigen::Index cols) const override {
    struct Bound final : detail::BoundFunction<Value> {
      Bound(const typename ModelFunction<Value>::Returning& f, std::string name, Eigen::Index rows, Eigen::Index cols)
          : f(f), name(std::move(name)), rows(rows), cols(cols) {}
      void Evaluate(double, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Value> out) override {
        arg = x;
        const Value v = f(arg);
        if (v.rows() != rows || v.cols() != cols) {
          std::ostringstream os;
          os << "model: " << name << " must be " << rows << " x " << cols << ", got " << v.rows() << " x " << v.cols()
             << " at x = " << detail::ShowVector(arg);
          throw std::invalid_argument(os.str());
        }
        out = v;
      }
      typename ModelFunction<Value>::Returning f;
      std::string name;
      Eigen::Index rows, cols;
      Eigen::VectorXd arg;
    };
    return std::make_unique<Bound>(f_, name, rows, cols);
  }

 private:
  typename ModelFunction<Value>::Returning f_;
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
  if (f) out.source_ = std::make_shared<IntoSource<Value>>(std::move(f));
  return out;
}

template <typename Value>
ModelFunction<Value> ModelFunction<Value>::FromReturning(Returning f) {
  ModelFunction out;
  if (f) out.source_ = std::make_shared<ReturningSource<Value>>(std::move(f));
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
  ModelEvaluator ev(*this);
  Eigen::VectorXd dx(num_states);
  ev.PlantRhs(t, x, ev.Sdc(t, x), u, dx);
  return dx;
}

std::vector<std::string> Model::StateNames() const {
  if (!state_names.empty()) return state_names;
  std::vector<std::string> out;
  for (int i = 1; i <= num_states; ++i) out.push_back("x" + std::to_string(i));
  return out;
}

std::vector<std::string> Model::InputNames() const {
  if (!input_names.empty()) return input_names;
  if (num_inputs == 1) return {"u"};
  std::vector<std::string> out;
  for (int i = 1; i <= num_inputs; ++i) out.push_back("u" + std::to_string(i));
  return out;
}

ModelEvaluator::ModelEvaluator(const Model& model) : n_(model.num_states), m_(model.num_inputs) {
  model.Validate();
  const Eigen::Index n = n_, m = m_;
  A_ = model.A.Bind("A(x)", n, n);
  B_ = model.B.Bind("B(x)", n, m);
  Q_ = model.Q.Bind("Q(x)", n, n);
  R_ = model.R.Bind("R(x)", m, m);
  if (model.f) f_ = model.f.Bind("f(x)", n, 1);
  if (model.g) g_ = model.g.Bind("g(x)", n, m);
  a_const_ = model.A.is_constant();
  b_const_ = model.B.is_constant();
  q_const_ = model.Q.is_constant();
  r_const_ = model.R.is_constant();
  sdc_.A = Eigen::MatrixXd::Zero(n, n);
  sdc_.B = Eigen::MatrixXd::Zero(n, m);
  sdc_.Q = Eigen::MatrixXd::Zero(n, n);
  sdc_.R = Eigen::MatrixXd::Zero(m, m);
  const Eigen::VectorXd origin = Eigen::VectorXd::Zero(n);
  if (a_const_) A_->Evaluate(0.0, origin, sdc_.A);
  if (b_const_) B_->Evaluate(0.0, origin, sdc_.B);
  if (q_const_) Q_->Evaluate(0.0, origin, sdc_.Q);
  if (r_const_) R_->Evaluate(0.0, origin, sdc_.R);
  g_value_ = Eigen::MatrixXd::Zero(n, m);
  f_value_ = Eigen::VectorXd::Zero(n);
}

ModelEvaluator::ModelEvaluator(ModelEvaluator&&) noexcept = default;
ModelEvaluator& ModelEvaluator::operator=(ModelEvaluator&&) noexcept = default;
ModelEvaluator::~ModelEvaluator() = default;

const SdcMatrices& ModelEvaluator::Sdc(double t, const Eigen::Ref<const Eigen::VectorXd>& x) {
  if (!a_const_) A_->Evaluate(t, x, sdc_.A);
  if (!b_const_) B_->Evaluate(t, x, sdc_.B);
  if (!q_const_) Q_->Evaluate(t, x, sdc_.Q);
  if (!r_const_) R_->Evaluate(t, x, sdc_.R);
  return sdc_;
}

void ModelEvaluator::PlantRhs(double t, const Eigen::Ref<const Eigen::VectorXd>& x, const SdcMatrices& sdc,
                              const Eigen::Ref<const Eigen::VectorXd>& u, Eigen::Ref<Eigen::VectorXd> dx) {
  // Plain loops: at the sizes SDRE lives on they beat Eigen's dynamic-size products, and this
  // runs at every right-hand side.
  const Eigen::Index n = n_, m = m_;
  const Eigen::MatrixXd* G = &sdc.B;
  if (g_) {
    g_->Evaluate(t, x, g_value_);
    G = &g_value_;
  }
  if (f_) {
    f_->Evaluate(t, x, f_value_);
    for (Eigen::Index i = 0; i < n; ++i) dx(i) = f_value_(i);
  } else {
    for (Eigen::Index i = 0; i < n; ++i) dx(i) = 0.0;
    for (Eigen::Index j = 0; j < n; ++j) {
      const double xj = x(j);
      for (Eigen::Index i = 0; i < n; ++i) dx(i) += sdc.A(i, j) * xj;
    }
  }
  for (Eigen::Index j = 0; j < m; ++j) {
    const double uj = u(j);
    for (Eigen::Index i = 0; i < n; ++i) dx(i) += (*G)(i, j) * uj;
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
