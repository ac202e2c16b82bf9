#include <sdre/ode/ode45.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

namespace sdre {
namespace {

// Dormand-Prince 5(4). The coefficients are written as the same double quotients MATLAB
// evaluates, so the step sequence matches MATLAB's to rounding.
constexpr double kC[7] = {0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0};

// kA[i][j]: weight of stage j in the argument of stage i + 1 (row 6 gives the solution).
constexpr double kA[7][6] = {
    {0.0, 0.0, 0.0, 0.0, 0.0, 0.0},
    {1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0},
    {3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0},
    {44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0},
    {19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0, 0.0, 0.0},
    {9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0, 49.0 / 176.0, -5103.0 / 18656.0, 0.0},
    {35.0 / 384.0, 0.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0},
};

constexpr double kE[7] = {71.0 / 57600.0,     0.0,           -71.0 / 16695.0, 71.0 / 1920.0,
                          -17253.0 / 339200.0, 22.0 / 525.0, -1.0 / 40.0};

constexpr double kBi[7][4] = {
    {1.0, -183.0 / 64.0, 37.0 / 12.0, -145.0 / 128.0},
    {0.0, 0.0, 0.0, 0.0},
    {0.0, 1500.0 / 371.0, -1000.0 / 159.0, 1000.0 / 371.0},
    {0.0, -125.0 / 32.0, 125.0 / 12.0, -375.0 / 64.0},
    {0.0, 9477.0 / 3392.0, -729.0 / 106.0, 25515.0 / 6784.0},
    {0.0, -11.0 / 7.0, 11.0 / 3.0, -55.0 / 28.0},
    {0.0, 3.0 / 2.0, -4.0, 5.0 / 2.0},
};

constexpr double kPow = 1.0 / 5.0;

// MATLAB's eps(t): the gap to the next larger double in magnitude.
double Eps(double t) {
  const double a = std::abs(t);
  return std::nextafter(a, std::numeric_limits<double>::infinity()) - a;
}

// Shortest round-trip text, so that an error message shows exactly the value the caller passed.
std::string Format(double value) {
  char buffer[64];
  const auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, value);
  return ec == std::errc() ? std::string(buffer, end) : std::string("?");
}

std::string FormatShort(double value, int precision) {
  std::ostringstream out;
  out.precision(precision);
  out << value;
  return out.str();
}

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
  if (refine < 1) return fail("refine = " + std::to_string(refine) + " must be >= 1");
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
  dx_.resize(n);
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
  if (!started_) throw std::logic_error("Ode45Stepper::Step: Start() must come first (after a cut, too)");
  if (!(t_stop > t_)) throw std::logic_error("Ode45Stepper::Step: t_stop must lie ahead of t()");
  message_.clear();
  const double t = t_;
  const Eigen::VectorXd& y = x_;
  double hmin = 16.0 * Eps(t);
  absh_ = std::min(hmax_, std::max(hmin, absh_));
  double h = absh_;
  bool last = false;  // this step lands on t_stop
  if (1.1 * absh_ >= std::abs(t_stop - t)) {
    h = t_stop - t;
    absh_ = std::abs(h);
    last = true;
  }

  bool no_failed = true;
  double t_new = t;
  double err = 0.0;
  for (;;) {
    if (accepted_ + rejected_ >= max_steps_) {
      message_ = "ode45: reached max_steps = " + std::to_string(max_steps_) + " attempted steps at t = " +
                 FormatShort(t, 6);
      return IntegrationStatus::kMaxStepsReached;
    }
    if (max_evaluations_ > 0 && evaluations_ + 6 > max_evaluations_) {
      message_ = "ode45: the next step would exceed the evaluation budget max_evaluations = " +
                 std::to_string(max_evaluations_) + " at t = " + FormatShort(t, 6);
      return IntegrationStatus::kMaxEvaluations;
    }
    for (int stage = 1; stage < 6; ++stage) {
      for (Eigen::Index i = 0; i < n_; ++i) {
        double increment = 0.0;
        for (int j = 0; j < stage; ++j) increment += f_(i, j) * (h * kA[stage][j]);
        y_stage_(i) = y(i) + increment;
      }
      if (!Stage(f, t + h * kC[stage], y_stage_, stage)) {
        message_ = "ode45: the right-hand side returned a non-finite value at t = " +
                   FormatShort(t + h * kC[stage], 6) + " (last good point t = " + FormatShort(t, 6) + ")";
        return IntegrationStatus::kNonFiniteDerivative;
      }
    }
    t_new = t + h * kC[6];
    // Landing exactly on t_stop matters: callers compare the last time with it.
    if (last) t_new = t_stop;
    h = t_new - t;
    for (Eigen::Index i = 0; i < n_; ++i) {
      double increment = 0.0;
      for (int j = 0; j < 6; ++j) increment += f_(i, j) * (h * kA[6][j]);
      y_new_(i) = y(i) + increment;
    }
    if (!Stage(f, t_new, y_new_, 6)) {
      message_ = "ode45: the right-hand side returned a non-finite value at t = " + FormatShort(t_new, 6) +
                 " (last good point t = " + FormatShort(t, 6) + ")";
      return IntegrationStatus::kNonFiniteDerivative;
    }

    double norm = 0.0;
    for (Eigen::Index i = 0; i < n_error_; ++i) {
      double fe = 0.0;
      for (int j = 0; j < 7; ++j) fe += f_(i, j) * kE[j];
      const double scale = std::max(std::max(std::abs(y(i)), std::abs(y_new_(i))), threshold_(i));
      norm = std::max(norm, std::abs(fe) / scale);
    }
    err = absh_ * norm;
    // Finite stages can still overflow in the combination; an unusable estimate must reject
    // the step rather than slip through the comparison below as NaN.
    if (!std::isfinite(err)) err = std::numeric_limits<double>::infinity();

    if (err <= rtol_) break;

    ++rejected_;
    if (absh_ <= hmin) {
      message_ = "ode45: unable to meet integration tolerances at t = " + FormatShort(t, 6) + " (step size " +
                 FormatShort(absh_, 2) + " fell to hmin)";
      return IntegrationStatus::kToleranceNotMet;
    }
    if (no_failed) {
      no_failed = false;
      absh_ = std::max(hmin, absh_ * std::max(0.1, 0.8 * std::pow(rtol_ / err, kPow)));
    } else {
      absh_ = std::max(hmin, 0.5 * absh_);
    }
    h = absh_;
    last = false;
  }
  ++accepted_;

  for (int c = 0; c < 4; ++c)
    for (Eigen::Index i = 0; i < n_; ++i) {
      double sum = 0.0;
      for (int j = 0; j < 7; ++j) sum += f_(i, j) * (h * kBi[j][c]);
      q_(i, c) = sum;
    }
  // After a failure MATLAB does not enlarge the step: the failed size is a measured bound.
  if (no_failed) {
    const double temp = 1.25 * std::pow(err / rtol_, kPow);
    absh_ = temp > 0.2 ? absh_ / temp : 5.0 * absh_;
  }
  h_ = h;
  t_prev_ = t;
  x_prev_ = x_;
  t_ = t_new;
  x_ = y_new_;
  f_.col(0) = f_.col(6);
  return IntegrationStatus::kSuccess;
}

double Ode45Stepper::InteriorPoint(int k, Eigen::Ref<Eigen::VectorXd> x) const {
  const double t_interp = t_prev_ + h_ * (static_cast<double>(k + 1) / refine_);
  const double s = (t_interp - t_prev_) / h_;
  const double s2 = s * s;
  const double s3 = s2 * s;
  const double s4 = s3 * s;
  for (Eigen::Index i = 0; i < n_; ++i)
    x(i) = x_prev_(i) + (q_(i, 0) * s + q_(i, 1) * s2 + q_(i, 2) * s3 + q_(i, 3) * s4);
  return t_interp;
}

void Ode45Stepper::Interpolate(double t, Eigen::Ref<Eigen::VectorXd> x) const {
  if (t == t_ && t_ == t_prev_ + h_) {
    x = x_;
    return;
  }
  const double s = (t - t_prev_) / h_;
  const double s2 = s * s;
  const double s3 = s2 * s;
  const double s4 = s3 * s;
  for (Eigen::Index i = 0; i < n_; ++i)
    x(i) = x_prev_(i) + (q_(i, 0) * s + q_(i, 1) * s2 + q_(i, 2) * s3 + q_(i, 3) * s4);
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
