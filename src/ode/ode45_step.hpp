#pragma once
// ode45's step as a template on the right-hand side, so that the closed loop's systems are called
// directly (and inlined) at every stage instead of through the OdeSystem interface; Ode45Stepper::
// Step() instantiates it for that interface. Internal to the library.

#include <sdre/ode/ode45.hpp>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <charconv>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>

namespace sdre {
namespace detail {
namespace ode45 {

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
inline double Eps(double t) {
  // The spacing of doubles at |t|: 2^(e - 52) for a normal |t| with exponent e (what
  // nextafter(|t|, inf) - |t| gives, without the call).
  const double a = std::abs(t);
  const std::uint64_t bits = std::bit_cast<std::uint64_t>(a);
  const int e = static_cast<int>(bits >> 52);  // biased exponent; a >= 0
  if (e >= 53 && e < 2047) return std::bit_cast<double>(static_cast<std::uint64_t>(e - 52) << 52);
  return std::nextafter(a, std::numeric_limits<double>::infinity()) - a;  // tiny, subnormal, inf or NaN
}

inline std::string Format(double value) {
  char buffer[64];
  const auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, value);
  return ec == std::errc() ? std::string(buffer, end) : std::string("?");
}

inline std::string FormatShort(double value, int precision) {
  char buffer[64];
  const auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, value, std::chars_format::general, precision);
  return ec == std::errc() ? std::string(buffer, end) : std::string("?");
}


}  // namespace ode45

/// A right-hand side as the step template calls it: bool f(t, y, dy) on raw storage.
struct SystemStages {
  OdeSystem& system;
  Eigen::Index n;
  bool operator()(double t, const double* y, double* dy) const {
    return system.Evaluate(t, Eigen::Map<const Eigen::VectorXd>(y, n), Eigen::Map<Eigen::VectorXd>(dy, n));
  }
};

/// One stage: f(t, y) into dy, counted; false when it cannot be evaluated or is not finite.
template <typename F>
inline bool EvaluateStage(F& f, double t, const double* y, double* dy, Eigen::Index n, long& evaluations) {
  ++evaluations;
  if (!f(t, y, dy)) return false;
  for (Eigen::Index i = 0; i < n; ++i)
    if (!std::isfinite(dy[i])) return false;
  return true;
}

namespace ode45 {

// The pieces of one Dormand-Prince attempt (Ode45Stepper::StepN), on raw storage: F holds the
// stages' slopes, column j at F + j n; N is the state's size when the compiler knows it (0: n).

/// Stages 2..6 of a step of size h from (t, y): their arguments into ys and their slopes into F's
/// columns 1..5. False, with the failing stage's time in *t_bad, when a slope is not finite.
template <int N, typename Rhs>
inline bool Stages(Rhs& f, double t, double h, const double* yp, double* ys, double* F, Eigen::Index n_any,
                   long& evaluations, double* t_bad) {
  const Eigen::Index n = N > 0 ? N : n_any;
  for (int stage = 1; stage < 6; ++stage) {
    double w[6];
    for (int j = 0; j < stage; ++j) w[j] = h * kA[stage][j];
    for (Eigen::Index i = 0; i < n; ++i) {
      double increment = 0.0;
      for (int j = 0; j < stage; ++j) increment += F[i + j * n] * w[j];
      ys[i] = yp[i] + increment;
    }
    if (!detail::EvaluateStage(f, t + h * kC[stage], ys, F + stage * n, n, evaluations)) {
      *t_bad = t + h * kC[stage];
      return false;
    }
  }
  return true;
}

/// The fifth-order solution of the step: yn = yp + sum_j (h kA[6][j]) F_j.
template <int N>
inline void Solution(double h, const double* yp, const double* F, double* yn, Eigen::Index n_any) {
  const Eigen::Index n = N > 0 ? N : n_any;
  double w[6];
  for (int j = 0; j < 6; ++j) w[j] = h * kA[6][j];
  for (Eigen::Index i = 0; i < n; ++i) {
    double increment = 0.0;
    for (int j = 0; j < 6; ++j) increment += F[i + j * n] * w[j];
    yn[i] = yp[i] + increment;
  }
}

/// MATLAB's error norm of the step over the first n_error components (the cost quadrature's
/// component is outside the step control), before the factor |h|.
template <int N>
inline double ErrorNorm(const double* F, const double* yp, const double* yn, const double* thr, Eigen::Index n_any,
                        Eigen::Index n_error) {
  const Eigen::Index n = N > 0 ? N : n_any;
  double norm = 0.0;
  for (Eigen::Index i = 0; i < n_error; ++i) {
    double fe = 0.0;
    for (int j = 0; j < 7; ++j) fe += F[i + j * n] * kE[j];
    const double scale = std::max(std::max(std::abs(yp[i]), std::abs(yn[i])), thr[i]);
    norm = std::max(norm, std::abs(fe) / scale);
  }
  return norm;
}

/// The continuous extension's coefficients of an accepted step: q_c = sum_j (h kBi[j][c]) F_j.
template <int N>
inline void InterpolationCoefficients(double h, const double* F, double* q, Eigen::Index n_any) {
  const Eigen::Index n = N > 0 ? N : n_any;
  for (int c = 0; c < 4; ++c) {
    double w[7];
    for (int j = 0; j < 7; ++j) w[j] = h * kBi[j][c];
    for (Eigen::Index i = 0; i < n; ++i) {
      double sum = 0.0;
      for (int j = 0; j < 7; ++j) sum += F[i + j * n] * w[j];
      q[i + c * n] = sum;
    }
  }
}

/// MATLAB's step size after a rejected attempt: shrunk by the error at the first failure of a
/// step, halved at the later ones.
inline double RejectedStepSize(double absh, double hmin, double rtol, double err, bool& no_failed) {
  if (no_failed) {
    no_failed = false;
    return std::max(hmin, absh * std::max(0.1, 0.8 * std::pow(rtol / err, kPow)));
  }
  return std::max(hmin, 0.5 * absh);
}

inline std::string NonFiniteMessage(double t_bad, double t_good) {
  return "ode45: the right-hand side returned a non-finite value at t = " + FormatShort(t_bad, 6) +
         " (last good point t = " + FormatShort(t_good, 6) + ")";
}

}  // namespace ode45

/// The library's loops call Ode45Stepper's step with their own right-hand side type.
struct Ode45Access {
  /// Ode45Stepper::InteriorPoint() inlined, with the state's size N known (0: any).
  template <int N>
  static double InteriorPoint(const Ode45Stepper& s, int k, double* out) {
    const double t_interp = s.t_prev_ + s.h_ * (static_cast<double>(k + 1) / s.refine_);
    const double u = (t_interp - s.t_prev_) / s.h_;
    const double u2 = u * u, u3 = u2 * u, u4 = u3 * u;
    const Eigen::Index n = N > 0 ? N : s.n_;
    const double* y = s.x_prev_.data();
    const double* q = s.q_.data();
    for (Eigen::Index i = 0; i < n; ++i)
      out[i] = y[i] + (q[i] * u + q[i + n] * u2 + q[i + 2 * n] * u3 + q[i + 3 * n] * u4);
    return t_interp;
  }
  /// Component i of stage j (0-based) of the last step: after an accepted step column 0 holds
  /// the first-same-as-last stage (the next step's first), columns 1..6 the step's stages 2..7.
  static double Stage(const Ode45Stepper& s, Eigen::Index i, int j) { return s.f_(i, j); }
  template <typename F>
  static IntegrationStatus Step(Ode45Stepper& s, F& f, double t_stop) {
    if (!s.started_) throw std::logic_error("Ode45Stepper::Step: Start() must come first (after a cut, too)");
    if (!(t_stop > s.t_)) throw std::logic_error("Ode45Stepper::Step: t_stop must lie ahead of t()");
    return s.StepDispatch(f, t_stop);
  }
};

}  // namespace detail

using namespace detail::ode45;  // NOLINT: the tables, in this internal header only

template <typename Rhs>
IntegrationStatus Ode45Stepper::StepDispatch(Rhs& f, double t_stop) {
  if (!started_) throw std::logic_error("Ode45Stepper::Step: Start() must come first (after a cut, too)");
  if (!(t_stop > t_)) throw std::logic_error("Ode45Stepper::Step: t_stop must lie ahead of t()");
  message_.clear();
  // The stage arithmetic with the state's size known to the compiler for the sizes SDRE lives on
  // (a few states and the cost quadrature): the loops unroll, and the sums are the same in the
  // same order, so the results do not depend on the instantiation.
  switch (n_) {
    case 2: return StepN<2>(f, t_stop);
    case 3: return StepN<3>(f, t_stop);
    case 4: return StepN<4>(f, t_stop);
    case 5: return StepN<5>(f, t_stop);
    case 6: return StepN<6>(f, t_stop);
    default: return StepN<0>(f, t_stop);
  }
}

template <int N, typename Rhs>
IntegrationStatus Ode45Stepper::StepN(Rhs& f, double t_stop) {
  const double t = t_;
  const Eigen::Index n = N > 0 ? N : n_;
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
    // Locals for the arrays: the compiler cannot know that writing a stage does not move them.
    double* F = f_.data();  // column j at F + j n
    const double* yp = x_.data();
    double t_bad = t;
    if (!Stages<N>(f, t, h, yp, y_stage_.data(), F, n_, evaluations_, &t_bad)) {
      message_ = NonFiniteMessage(t_bad, t);
      return IntegrationStatus::kNonFiniteDerivative;
    }
    t_new = t + h * kC[6];
    // Landing exactly on t_stop matters: callers compare the last time with it.
    if (last) t_new = t_stop;
    h = t_new - t;
    double* yn = y_new_.data();
    Solution<N>(h, yp, F, yn, n_);
    if (!detail::EvaluateStage(f, t_new, yn, F + 6 * n, n, evaluations_)) {
      message_ = NonFiniteMessage(t_new, t);
      return IntegrationStatus::kNonFiniteDerivative;
    }
    const Eigen::Index n_error = N > 0 && n_error_ == N - 1 ? N - 1 : n_error_;
    err = absh_ * ErrorNorm<N>(F, yp, yn, threshold_.data(), n_, n_error);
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
    absh_ = RejectedStepSize(absh_, hmin, rtol_, err, no_failed);
    h = absh_;
    last = false;
  }
  ++accepted_;
  InterpolationCoefficients<N>(h, f_.data(), q_.data(), n_);
  // After a failure MATLAB does not enlarge the step: the failed size is a measured bound.
  if (no_failed) {
    const double temp = 1.25 * std::pow(err / rtol_, kPow);
    absh_ = temp > 0.2 ? absh_ / temp : 5.0 * absh_;
  }
  h_ = h;
  t_prev_ = t;
  t_ = t_new;
  x_prev_.swap(x_);  // x_ becomes y_new_ below; no copies of whole vectors
  x_.swap(y_new_);
  double* F = f_.data();  // the first-same-as-last stage becomes the next step's first
  for (Eigen::Index i = 0; i < n_; ++i) F[i] = F[i + 6 * n_];
  return IntegrationStatus::kSuccess;
}


}  // namespace sdre
