#include <sdre/ode/fixed_step.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace sdre {
namespace {

// Shortest round-trip text, so that an error message shows exactly the value the caller passed.
std::string Format(double value) {
  char buffer[64];
  const auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, value);
  return ec == std::errc() ? std::string(buffer, end) : std::string("?");
}

std::string FormatShort(double value) {
  std::ostringstream out;
  out.precision(6);
  out << value;
  return out.str();
}

const char* MethodName(FixedStepMethod method) { return method == FixedStepMethod::kEuler ? "euler" : "rk4"; }

}  // namespace

FixedStepper::FixedStepper(const FixedStepOptions& options, Eigen::Index n, Eigen::Index error_components)
    : Stepper(n, error_components, options.max_evaluations), method_(options.method), step_(options.step) {
  if (!std::isfinite(step_) || !(step_ > 0.0))
    throw std::invalid_argument("IntegrateFixedStep: options.step = " + Format(step_) + " must be finite and > 0");
  k1_.resize(n);
  k2_.resize(n);
  k3_.resize(n);
  k4_.resize(n);
  x_stage_.resize(n);
  x_new_.resize(n);
}

bool FixedStepper::Evaluate(OdeSystem& f, double t, const Eigen::VectorXd& x, Eigen::VectorXd& dx) {
  ++evaluations_;
  if (!f.Evaluate(t, x, dx)) return false;
  return dx.allFinite();
}

IntegrationStatus FixedStepper::Start(OdeSystem&, double t, const Eigen::Ref<const Eigen::VectorXd>& x) {
  if (x.size() != n_)
    throw std::invalid_argument("IntegrateFixedStep: the state has " + std::to_string(x.size()) + " entries, expected " +
                                std::to_string(n_));
  // The first stage is evaluated by Step(), where a fixed-step method needs it.
  t_ = t_prev_ = t_start_ = t;
  x_ = x_prev_ = x;
  steps_since_start_ = 0;
  started_ = true;
  message_.clear();
  return IntegrationStatus::kSuccess;
}

IntegrationStatus FixedStepper::Step(OdeSystem& f, double t_stop) {
  if (!started_) throw std::logic_error("FixedStepper::Step: Start() must come first (after a cut, too)");
  if (!(t_stop > t_)) throw std::logic_error("FixedStepper::Step: t_stop must lie ahead of t()");
  message_.clear();
  const int stages = method_ == FixedStepMethod::kEuler ? 1 : 4;
  if (max_evaluations_ > 0 && evaluations_ + stages > max_evaluations_) {
    message_ = std::string(MethodName(method_)) + ": the next step would exceed the evaluation budget max_evaluations = " +
               std::to_string(max_evaluations_) + " at t = " + FormatShort(t_);
    return IntegrationStatus::kMaxEvaluations;
  }
  // The step that comes within 1e-12 step of t_stop lands on it: a span that is a whole number of
  // steps up to rounding gains no spurious sliver of a last step. Times are computed from the grid
  // origin, not by accumulation, so rounding does not drift.
  const double ratio = (t_stop - t_start_) / step_;
  if (!(ratio < 9.0e15))
    throw std::invalid_argument("IntegrateFixedStep: options.step = " + Format(step_) + " is too small for the span [" +
                                Format(t_start_) + ", " + Format(t_stop) + "]");
  const long to_stop = std::max(1L, static_cast<long>(std::ceil(ratio - 1e-12)));
  const long k = steps_since_start_ + 1;
  const double t = t_;
  const double t_new = k >= to_stop ? t_stop : t_start_ + static_cast<double>(k) * step_;
  const double h = t_new - t;
  double t_bad = t;
  bool finite = Evaluate(f, t, x_, k1_);
  if (method_ == FixedStepMethod::kEuler) {
    if (finite) x_new_ = x_ + h * k1_;
  } else {
    const double half = 0.5 * h;
    if (finite) {
      x_stage_ = x_ + half * k1_;
      t_bad = t + half;
      finite = Evaluate(f, t_bad, x_stage_, k2_);
    }
    if (finite) {
      x_stage_ = x_ + half * k2_;
      finite = Evaluate(f, t_bad, x_stage_, k3_);
    }
    if (finite) {
      x_stage_ = x_ + h * k3_;
      t_bad = t_new;
      finite = Evaluate(f, t_bad, x_stage_, k4_);
    }
    if (finite) x_new_ = x_ + (h / 6.0) * (k1_ + 2.0 * k2_ + 2.0 * k3_ + k4_);
  }
  if (!finite) {
    message_ = std::string(MethodName(method_)) + ": the right-hand side returned a non-finite value at t = " +
               FormatShort(t_bad) + " (last good point t = " + FormatShort(t) + ")";
    return IntegrationStatus::kNonFiniteDerivative;
  }
  if (!x_new_.allFinite()) {
    message_ = std::string(MethodName(method_)) + ": the state became non-finite at t = " + FormatShort(t_new) +
               " (last good point t = " + FormatShort(t) + ")";
    return IntegrationStatus::kNonFiniteState;
  }
  ++accepted_;
  steps_since_start_ = k;
  h_ = h;
  t_prev_ = t;
  x_prev_ = x_;
  t_ = t_new;
  x_ = x_new_;
  return IntegrationStatus::kSuccess;
}

void FixedStepper::Interpolate(double t, Eigen::Ref<Eigen::VectorXd> x) const {
  if (t == t_ && t_ == t_prev_ + h_) {
    x = x_;
    return;
  }
  const double s = (t - t_prev_) / h_;
  if (method_ == FixedStepMethod::kEuler) {
    x = x_prev_ + (s * h_) * k1_;
    return;
  }
  // RK4's continuous extension: b1 = s - 3s^2/2 + 2s^3/3, b2 = b3 = s^2 - 2s^3/3,
  // b4 = -s^2/2 + 2s^3/3 (they sum to s and give the weights 1/6, 1/3, 1/3, 1/6 at s = 1).
  const double s2 = s * s, s3 = s2 * s;
  const double b1 = s - 1.5 * s2 + (2.0 / 3.0) * s3;
  const double b23 = s2 - (2.0 / 3.0) * s3;
  const double b4 = -0.5 * s2 + (2.0 / 3.0) * s3;
  x = x_prev_ + h_ * (b1 * k1_ + b23 * (k2_ + k3_) + b4 * k4_);
}

IntegrationResult IntegrateFixedStep(const OdeRhs& rhs, double t0, double t_final, const Eigen::VectorXd& x0,
                                     const FixedStepOptions& options, const OdeHooks& hooks) {
  if (x0.size() == 0) throw std::invalid_argument("IntegrateFixedStep: x0 is empty");
  for (Eigen::Index i = 0; i < x0.size(); ++i)
    if (!std::isfinite(x0(i)))
      throw std::invalid_argument("IntegrateFixedStep: x0(" + std::to_string(i) + ") = " + Format(x0(i)) +
                                  " is not finite");
  if (!std::isfinite(t0) || !std::isfinite(t_final) || !(t_final > t0))
    throw std::invalid_argument("IntegrateFixedStep: t_final = " + Format(t_final) +
                                " must be finite and greater than t0 = " + Format(t0));
  if (!rhs) throw std::invalid_argument("IntegrateFixedStep: rhs is empty");
  FixedStepper stepper(options, x0.size(), x0.size());
  if (!((t_final - t0) / options.step < 9.0e15))
    throw std::invalid_argument("IntegrateFixedStep: options.step = " + Format(options.step) +
                                " is too small for the span [" + Format(t0) + ", " + Format(t_final) + "]");
  return detail::IntegrateWith(stepper, rhs, t0, t_final, x0, hooks, "IntegrateFixedStep");
}

}  // namespace sdre
