#include <sdre/sim/regulation.hpp>

#include <sdre/sim/simulate.hpp>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "detail/checks.hpp"

namespace sdre {

RegulationTrend::RegulationTrend(double t0, double t_final)
    : t_final_(t_final), from_(0.0), width_((t_final - t0) / 12.0) {
  from_ = t_final - 6.0 * width_;
  max2_.fill(-std::numeric_limits<double>::infinity());
}

void RegulationTrend::Add(double t, const double* x, int n) {
  if (t < from_) return;
  double x2 = 0.0;
  for (int i = 0; i < n; ++i) x2 += x[i] * x[i];
  // The windows that can hold t are the one its offset points at and its neighbours (a point on a
  // shared end belongs to both); each is then tested with the same bounds as a scan of all six.
  // A span of zero width (or a NaN) scans all six.
  const double at = (t - from_) / width_;
  const int k0 = at < 6.0 ? static_cast<int>(at) : 5;
  const bool direct = width_ > 0.0 && at >= 0.0;
  for (int k = direct ? std::max(0, k0 - 1) : 0; k <= (direct ? std::min(5, k0 + 1) : 5); ++k) {
    const double a = from_ + k * width_, b = k == 5 ? t_final_ : from_ + (k + 1) * width_;
    if (t >= a && t <= b) max2_[k] = std::max(max2_[k], x2);
  }
}

std::array<double, 6> RegulationTrend::maxima() const {
  std::array<double, 6> m;
  for (int k = 0; k < 6; ++k) m[k] = max2_[k] >= 0.0 ? std::sqrt(max2_[k]) : max2_[k];
  return m;
}

double RegulationTrend::GridPoint(int k) const {
  return k == kGridPoints ? t_final_ : from_ + (t_final_ - from_) * k / kGridPoints;
}

namespace {

std::string G(double v) { return detail::FormatG(v, 3); }

// How SimOptions::RegulationTolerance() is formed, for the messages.
constexpr const char* kToleranceRule = "regulation_tolerance x min(max(1, ||x0||), regulation_scale_max)";

// The maxima of the trend's windows as "a, b, c, d, e, f".
std::string ShowMaxima(const std::array<double, 6>& e) {
  std::string s;
  for (int k = 0; k < 6; ++k) s += (k ? ", " : "") + G(e[k]);
  return s;
}

// Regulated by its trend: the message with the numbers, and the warning.
void ByTrend(RegulationVerdict& v, const std::array<double, 6>& e, double end, double tol, const SimOptions& o) {
  v.regulated = true;
  v.by_trend = true;
  const double rate = std::log(e[3] / e[5]) / (2.0 * (o.t_final - o.t0) / 12.0);
  std::ostringstream os;
  os << "converging: ||x(T)|| = " << G(end) << " is " << G(end / tol) << "x the tolerance " << G(tol)
     << ", and ||x|| is decaying: " << ShowMaxima(e) << " (never rising, falling at about " << G(rate)
     << " /s over the last quarter), so the run counts as regulated by its trend";
  v.message = os.str();
  std::ostringstream w;
  w << "regulated by its trend, not by its final state: ||x(T)|| = " << G(end) << " is " << G(end / tol)
    << "x the tolerance, decaying at about " << G(rate) << " /s (the message has the numbers)";
  v.warning = w.str();
}

}  // namespace

RegulationVerdict JudgeRegulation(const std::array<double, 6>& e, double t_end, const Eigen::VectorXd& x_end,
                                  const SimOptions& o) {
  RegulationVerdict v;
  const double tol = o.RegulationTolerance();
  const double end = x_end.norm();
  if (end <= tol) {
    v.regulated = true;
    return v;
  }
  const double d = o.regulation_trend_decay, F = o.regulation_trend_multiple;
  bool reached = true;
  for (double m : e) reached = reached && std::isfinite(m);
  int rise = -1;
  for (int k = 1; k < 6 && rise < 0; ++k)
    if (e[k] > e[k - 1]) rise = k;
  const bool decays = e[3] <= d * e[0] && e[5] <= d * e[3];
  const bool near = e[5] <= F * tol;
  if (reached && near && rise < 0 && decays) {
    ByTrend(v, e, end, tol, o);
    return v;
  }
  v.converging = reached && !near && rise < 0 && decays;
  std::ostringstream why;
  why.precision(3);
  why << "the state is not near the origin at the end: t = " << detail::FormatG(t_end, 8)
      << ", x = " << detail::ShowVector(x_end) << ": ||x(T)|| = " << G(end) << " is " << G(end / tol)
      << "x the tolerance " << G(tol) << " (" << kToleranceRule << ")";
  const std::string maxima = "the maxima of ||x|| over six equal windows of the last half of the run are " + ShowMaxima(e);
  if (!reached) {
    why << "; the trend was not sampled";
  } else if (!near) {
    why << ", and ||x|| is " << G(e[5] / tol) << "x it over the last twelfth of the run (max " << G(e[5])
        << "): more than regulation_trend_multiple = " << G(F) << "x, so no trend counts";
  } else if (rise >= 0) {
    why << ", and ||x|| is not decaying steadily: " << maxima << " (window " << rise + 1
        << " rises): an oscillation that does not die out, a limit cycle or a drift";
  } else {
    why << ", and ||x|| is not decaying clearly: " << maxima << " (the fourth is " << G(e[3] / e[0])
        << "x the first, the sixth " << G(e[5] / e[3]) << "x the fourth; a trend needs both <= regulation_trend_decay = "
        << G(d) << "): a steady offset or a slow drift";
  }
  v.message = why.str();
  return v;
}

}  // namespace sdre
