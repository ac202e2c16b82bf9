#include <sdre/ode/ode45.hpp>

#include "ode/ode45_step.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

namespace sdre {
namespace {

}  // namespace

bool Ode45Options::IsValid(int n, std::string* why) const {
  auto fail = [why](const std::string& message) {
    if (why != nullptr) *why = message;
    return false;
  };
  if (n < 1) return fail("state size n = " + std::to_string(n) + " must be >= 1");
  if (!std::isfinite(rel_tol) || rel_tol <= 0.0) {
    return fail("rel_tol = " + Format(rel_tol) + " must be finite and > 0");
  }
  // A relative error bound of 1 or more lets every step be as wrong as the solution is large: the
  // run would look done with numbers that mean nothing (--rel-tol=1e300, tests/reproducers).
  if (rel_tol >= 1.0) return fail("rel_tol = " + Format(rel_tol) + " must be < 1 (MATLAB's default is 1e-3)");
  if (abs_tol.size() != 1 && abs_tol.size() != n) {
    return fail("abs_tol has size " + std::to_string(abs_tol.size()) + "; it must have size 1 or n = " +
                std::to_string(n));
  }
  for (Eigen::Index i = 0; i < abs_tol.size(); ++i) {
    if (!std::isfinite(abs_tol(i)) || abs_tol(i) <= 0.0) {
      return fail("abs_tol(" + std::to_string(i) + ") = " + Format(abs_tol(i)) +
                  " must be finite and > 0");
    }
  }
  if (refine < 1 || refine > 100)
    return fail("refine = " + std::to_string(refine) + " must be in [1, 100] (output points per step; MATLAB's 4)");
  if (!std::isfinite(max_step) || max_step < 0.0) {
    return fail("max_step = " + Format(max_step) + " must be finite and >= 0 (0 means automatic)");
  }
  if (!std::isfinite(initial_step) || initial_step < 0.0) {
    return fail("initial_step = " + Format(initial_step) +
                " must be finite and >= 0 (0 means automatic)");
  }
  if (max_steps < 1) return fail("max_steps = " + std::to_string(max_steps) + " must be >= 1");
  if (max_evaluations < 0)
    return fail("max_evaluations = " + std::to_string(max_evaluations) + " must be >= 0 (0 means no limit)");
  return true;
}

Ode45Stepper::Ode45Stepper(const Ode45Options& options, Eigen::Index n, Eigen::Index error_components, double t0,
                           double t_final)
    : Stepper(n, error_components, options.max_evaluations) {
  std::string why;
  if (!options.IsValid(static_cast<int>(error_components), &why)) throw std::invalid_argument("Ode45: options." + why);
  if (!std::isfinite(t0) || !std::isfinite(t_final) || !(t_final > t0))
    throw std::invalid_argument("Ode45: t_final = " + Format(t_final) + " must be finite and greater than t0 = " +
                                Format(t0));
  // MATLAB raises a tiny RelTol (with a warning) because below 100 eps the error estimate is
  // dominated by rounding; the threshold is formed from the raised value, as MATLAB does.
  rtol_ = std::max(options.rel_tol, 100.0 * std::numeric_limits<double>::epsilon());
  threshold_.resize(error_components);
  for (Eigen::Index i = 0; i < error_components; ++i)
    threshold_(i) = (options.abs_tol.size() == 1 ? options.abs_tol(0) : options.abs_tol(i)) / rtol_;
  span_ = t_final - t0;
  hmax_ = std::min(span_, options.max_step > 0.0 ? options.max_step : 0.1 * span_);
  initial_step_ = options.initial_step;
  refine_ = options.refine;
  max_steps_ = options.max_steps;
  f_ = Eigen::MatrixXd::Zero(n, 7);
  q_ = Eigen::MatrixXd::Zero(n, 4);
  y_stage_.resize(n);
  y_new_.resize(n);
}

// Evaluates the right-hand side into column `col` of the stage matrix; false when it could not
// be evaluated or the result is not finite.
bool Ode45Stepper::Stage(OdeSystem& f, double t, const Eigen::VectorXd& y, int col) {
  ++evaluations_;
  auto column = f_.col(col);
  if (!f.Evaluate(t, y, column)) return false;
  return column.allFinite();
}

IntegrationStatus Ode45Stepper::Start(OdeSystem& f, double t, const Eigen::Ref<const Eigen::VectorXd>& x) {
  if (x.size() != n_)
    throw std::invalid_argument("Ode45: the state has " + std::to_string(x.size()) + " entries, expected " +
                                std::to_string(n_));
  t_ = t;
  t_prev_ = t;
  x_ = x;
  x_prev_ = x;
  started_ = false;
  message_.clear();
  if (max_evaluations_ > 0 && evaluations_ + 1 > max_evaluations_) {
    message_ = "ode45: the evaluation budget max_evaluations = " + std::to_string(max_evaluations_) +
               " is used up at t = " + FormatShort(t, 6);
    return IntegrationStatus::kMaxEvaluations;
  }
  if (!Stage(f, t_, x_, 0)) {
    message_ = "ode45: the right-hand side returned a non-finite value at t = " + FormatShort(t, 6) +
               " (last good point t = " + FormatShort(t, 6) + ")";
    return IntegrationStatus::kNonFiniteDerivative;
  }
  if (!have_absh_) {
    const double hmin = 16.0 * Eps(t_);
    absh_ = std::min(hmax_, span_);
    if (initial_step_ == 0.0) {
      double rh = 0.0;
      for (Eigen::Index i = 0; i < n_error_; ++i)
        rh = std::max(rh, std::abs(f_(i, 0)) / std::max(std::abs(x_(i)), threshold_(i)));
      rh /= 0.8 * std::pow(rtol_, kPow);
      if (absh_ * rh > 1.0) absh_ = 1.0 / rh;
      absh_ = std::max(absh_, hmin);
    } else {
      absh_ = std::min(hmax_, std::max(hmin, initial_step_));
    }
    have_absh_ = true;
  }
  started_ = true;
  return IntegrationStatus::kSuccess;
}

IntegrationStatus Ode45Stepper::Step(OdeSystem& f, double t_stop) {
  detail::SystemStages stages{f, n_};
  return StepDispatch(stages, t_stop);
}

namespace {

// y + q s + q s^2 + q s^3 + q s^4 (the continuous extension), with n known to the compiler for
// small states.
template <int N>
void Extend(const double* y, const double* q, Eigen::Index n_dynamic, double s, double* out) {
  const Eigen::Index n = N > 0 ? N : n_dynamic;
  const double s2 = s * s;
  const double s3 = s2 * s;
  const double s4 = s3 * s;
  for (Eigen::Index i = 0; i < n; ++i)
    out[i] = y[i] + (q[i] * s + q[i + n] * s2 + q[i + 2 * n] * s3 + q[i + 3 * n] * s4);
}

void ExtendAny(const double* y, const double* q, Eigen::Index n, double s, double* out) {
  switch (n) {
    case 2: return Extend<2>(y, q, n, s, out);
    case 3: return Extend<3>(y, q, n, s, out);
    case 4: return Extend<4>(y, q, n, s, out);
    case 5: return Extend<5>(y, q, n, s, out);
    default: return Extend<0>(y, q, n, s, out);
  }
}

}  // namespace

double Ode45Stepper::InteriorPoint(int k, Eigen::Ref<Eigen::VectorXd> x) const {
  const double t_interp = t_prev_ + h_ * (static_cast<double>(k + 1) / refine_);
  const double s = (t_interp - t_prev_) / h_;
  ExtendAny(x_prev_.data(), q_.data(), n_, s, x.data());
  return t_interp;
}

void Ode45Stepper::Interpolate(double t, Eigen::Ref<Eigen::VectorXd> x) const {
  if (t == t_ && t_ == t_prev_ + h_) {
    x = x_;
    return;
  }
  ExtendAny(x_prev_.data(), q_.data(), n_, (t - t_prev_) / h_, x.data());
}

IntegrationResult Ode45(const OdeRhs& rhs, double t0, double t_final, const Eigen::VectorXd& x0,
                        const Ode45Options& options, const OdeHooks& hooks) {
  if (x0.size() == 0) throw std::invalid_argument("Ode45: x0 is empty");
  for (Eigen::Index i = 0; i < x0.size(); ++i)
    if (!std::isfinite(x0(i)))
      throw std::invalid_argument("Ode45: x0(" + std::to_string(i) + ") = " + Format(x0(i)) + " is not finite");
  if (!std::isfinite(t0) || !std::isfinite(t_final) || !(t_final > t0))
    throw std::invalid_argument("Ode45: t_final = " + Format(t_final) + " must be finite and greater than t0 = " +
                                Format(t0));
  if (!rhs) throw std::invalid_argument("Ode45: rhs is empty");
  Ode45Stepper stepper(options, x0.size(), x0.size(), t0, t_final);
  return detail::IntegrateWith(stepper, rhs, t0, t_final, x0, hooks, "Ode45");
}

}  // namespace sdre
