#include "sim/loop_observers.hpp"

#include <sdre/sim/regulation.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>

#include "ode/ode45_step.hpp"
#include "sim/closed_loop.hpp"

namespace sdre::detail {
namespace {

/// The output rows: the integrator's points, or (SimOptions::output_times) one row per requested
/// time from the continuous extension, with the law there.
class RowRecorder final : public LoopObserver {
 public:
  // Without output_times every row is a point: Committed and Settled have nothing to do.
  unsigned Hooks() const override { return selected_ ? kPoint | kCommitted | kSettled : kPoint; }
  RowRecorder(int n, int m, const SimOptions& o) : o_(o), n_(n), m_(m), selected_(!o.output_times.empty()) {
    rows_.x = VectorSeries(n);
    rows_.u = VectorSeries(m);
    rows_.K = MatrixSeries(m, n);
    const std::size_t reserve = 1024;
    rows_.t.reserve(reserve);
    rows_.x.reserve(reserve);
    rows_.u.reserve(reserve);
    rows_.K.reserve(reserve);
    rows_.running.reserve(reserve);
    if (selected_) {
      reached_x_ = Eigen::VectorXd::Zero(n);
      reached_u_ = Eigen::VectorXd::Zero(m);
      reached_K_ = Eigen::MatrixXd::Zero(m, n);
    }
  }

  bool WantsLaw() const override { return !selected_; }

  void Point(const LoopPoint& p) override {
    if (!p.has_law()) return;
    if (!selected_) {
      Record(p.t, p.x, p.u, *p.K, p.running);
    } else if (p.reached) {  // the last point reached with its law (the last row of a run that stops early)
      reached_ = true;
      reached_t_ = p.t;
      std::copy(p.x, p.x + n_, reached_x_.data());
      std::copy(p.u, p.u + m_, reached_u_.data());
      reached_K_ = *p.K;
      reached_running_ = p.running;
    }
  }

  // A requested time at a commit instant gets the law committed there.
  void Committed(double t) override {
    if (selected_ && next_ < o_.output_times.size() && o_.output_times[next_] == t) RecordReached();
  }

  // The requested times before t_hi, with the law there. One at the step's end waits for the
  // commit there (Committed) or, in the held modes without an update, for the next step.
  bool Settled(LoopView& view, double t_hi) override {
    if (!selected_) return true;
    for (; next_ < o_.output_times.size() && o_.output_times[next_] < t_hi; ++next_) {
      const double tau = o_.output_times[next_];
      const Eigen::VectorXd& x = view.StateAt(tau);
      LoopPoint law;
      if (!view.LawAt(tau, x.data(), law)) return false;
      Record(tau, x.data(), law.u, *law.K, law.running);
    }
    return true;
  }

  void Finish(const LoopView&, LoopOutput& out) override {
    const bool success = out.status == IntegrationStatus::kSuccess;
    if (selected_ && reached_) {
      // The requested times not reached yet: t_final itself (pending until the end in the held
      // modes). A run that stopped early shows its last good point as the last row.
      if (success) {
        if (next_ < o_.output_times.size() && o_.output_times[next_] <= reached_t_) RecordReached();
      } else if (rows_.t.empty() || reached_t_ > rows_.t.back()) {
        RecordReached();
      }
    }
    if (selected_ && success) {
      out.t_end = reached_t_;
      out.x_end = reached_x_;
    } else if (!rows_.t.empty()) {
      out.t_end = rows_.t.back();
      out.x_end = rows_.x.back();
    } else {
      out.t_end = o_.t0;
      out.x_end = o_.x0;
    }
    out.t = std::move(rows_.t);
    out.x = std::move(rows_.x);
    out.u = std::move(rows_.u);
    out.K = std::move(rows_.K);
    out.running = std::move(rows_.running);
  }

 private:
  void Record(double t, const double* x, const double* u, const Eigen::MatrixXd& K, double running) {
    rows_.t.push_back(t);
    rows_.x.push_back(x);
    rows_.u.push_back(u);
    rows_.K.push_back(K.data());
    rows_.running.push_back(running);
  }

  // The reached point as a row, consuming a requested time there.
  void RecordReached() {
    Record(reached_t_, reached_x_.data(), reached_u_.data(), reached_K_, reached_running_);
    if (next_ < o_.output_times.size() && o_.output_times[next_] == reached_t_) ++next_;
  }

  struct Rows {
    std::vector<double> t;
    VectorSeries x, u;
    MatrixSeries K;
    std::vector<double> running;
  };
  const SimOptions& o_;
  int n_, m_;
  bool selected_;  // output_times
  Rows rows_;
  std::size_t next_ = 0;  // the next requested time
  bool reached_ = false;
  double reached_t_ = 0.0, reached_running_ = 0.0;
  Eigen::VectorXd reached_x_, reached_u_;
  Eigen::MatrixXd reached_K_;
};

/// The running cost's quadrature, step by step (docs/architecture.md, "The cost").
///
/// ode45 advances the cost as a component of the state outside its step-size control, with the
/// Dormand-Prince weights, one of which is negative (b5 = -2187/6784). Where the stage values of
/// x'Qx + u'Ru jump (an input crossing its limit inside a step, or stage states of a fast
/// transient far from the trajectory, which a quadratic running cost magnifies) that increment
/// can be negative or plainly wrong, though the state's own step was accepted. So each step's
/// increment d is kept when it is >= 0 and the embedded 4th-order increment (the same stages,
/// no evaluation) agrees with it to rel_tol of the cost so far, the acceptance rule ode45 would
/// apply to the component. Otherwise the step takes the trapezoidal rule over its output points
/// on the trajectory (the step's ends and Refine points, with the running cost the loop
/// evaluates there anyway), whose weights are positive, unless d >= 0 and its estimate is no
/// worse than the trapezoid's: each step takes the rule with the smaller error estimate. The
/// error bound adds, per step, the estimate of the rule taken: |d - d4|, or the trapezoid's
/// discrepancy with the end-point trapezoid (with d when the step has no interior points).
/// So the cost is >= 0 whenever x'Qx + u'Ru is, and the paper's steps, whose increments pass,
/// give the Dormand-Prince cost to the bit. No controller is called and no step is changed.
/// A fixed step's cost (RK4, Euler) has positive weights already and no embedded estimate: it is
/// the stepper's component as it is, and the tolerance check is its only test.
class CostQuadrature final : public LoopObserver {
 public:
  unsigned Hooks() const override { return kBeforeStep | kAccepted | kPoint; }
  CostQuadrature(int n, double rel_tol) : n_(n), rel_tol_(rel_tol) { points_.reserve(16); }

  bool BeforeStep(const LoopView& view, LoopOutput&) override {
    const Stepper& s = view.stepper();
    Close(s.x()(n_));  // the previous step's points are all in
    if (view.ode45() != nullptr) {
      l0_ = Ode45Access::Stage(*view.ode45(), n_, 0);
      c0_ = s.x()(n_);
    }
    return true;
  }

  // The cost's 5th minus 4th order increment from the step's stages (column 0 is stage 7 now).
  void Accepted(const LoopView& view) override {
    const Ode45Stepper* ode45 = view.ode45();
    if (ode45 == nullptr) return;
    double e = ode45::kE[0] * l0_;
    for (int j = 1; j < 7; ++j) e += ode45::kE[j] * Ode45Access::Stage(*ode45, n_, j);
    const Stepper& s = view.stepper();
    const double t1 = s.t(), t0 = s.t_previous();
    open_ = true;
    t1_ = t1;
    e_ = std::abs((t1 - t0) * e);
    // A step that is not cut closes at this end, with this increment: when it passes the check
    // already (the paper's steps all do), its points are never read, so they are not kept.
    const double d = s.x()(n_) - c0_;
    collect_ = view.cuts_steps() || !Passes(d);
    points_.clear();
    if (collect_) points_.push_back({t0, l0_});
  }

  // A point of the open step's trajectory with its running cost, in time order; a second point
  // at the same time (a gain update after the step) belongs to the next step.
  void Point(const LoopPoint& p) override {
    if (collect_ && p.has_law() && open_ && p.t > points_.back().t && p.t <= t1_) points_.push_back({p.t, p.running});
  }

  void Finish(const LoopView& view, LoopOutput& out) override {
    const double c = view.stepper().x()(n_);
    Close(c);
    if (out.status == IntegrationStatus::kSuccess) {
      out.cost = view.ode45() != nullptr ? cost_ : c;
      if (view.ode45() != nullptr) out.cost_error = bound_;
    }
    out.cost_moved = moved_;
    out.cost_steps = steps_;
    out.cost_replaced_steps = replaced_;
    out.cost_negative_steps = negative_;
  }

 private:
  // Closes the open step, which ended where the stepper's cost component is c (at t1, or at an
  // event that cut it).
  void Close(double c) {
    if (!open_) return;
    open_ = false;
    ++steps_;
    const double d = c - c0_;
    if (Passes(d) || !collect_) {  // (a step without its points passed at Accepted)
      cost_ += d;
      bound_ += e_;
      return;
    }
    double trapz = 0.0;
    for (std::size_t k = 1; k < points_.size(); ++k)
      trapz += 0.5 * (points_[k].t - points_[k - 1].t) * (points_[k].L + points_[k - 1].L);
    const double ends = 0.5 * (points_.back().t - points_.front().t) * (points_.back().L + points_.front().L);
    const double trapz_error = points_.size() > 2 ? std::abs(trapz - ends) : std::abs(trapz - d);
    // A nonnegative increment whose estimate is merely above the tolerance stays when the
    // trapezoid's own estimate is no better (a smooth step at tight tolerances).
    if (d >= 0.0 && e_ <= trapz_error) {
      cost_ += d;
      bound_ += e_;
      return;
    }
    cost_ += trapz;
    bound_ += trapz_error;
    moved_ += std::abs(trapz - d);
    ++replaced_;
    if (d < 0.0) ++negative_;
  }

  // The Dormand-Prince increment d of the open step is kept as it is.
  bool Passes(double d) const { return d >= 0.0 && e_ <= rel_tol_ * (cost_ + d); }

  struct Sample {
    double t, L;
  };
  int n_;
  double rel_tol_;
  bool open_ = false;
  bool collect_ = true;  // the open step's points are kept (it may need the trapezoid)
  double l0_ = 0.0, c0_ = 0.0, t1_ = 0.0, e_ = 0.0;
  std::vector<Sample> points_;
  double cost_ = 0.0, bound_ = 0.0, moved_ = 0.0;  // moved: the replacements' sum of |trapz - d|
  long steps_ = 0, replaced_ = 0, negative_ = 0;
};

/// Time at an actuator limit (RunStats::input_saturation_time): between two points with the law
/// the controller's u is taken as linear, and the instants where it crosses a limit located on it.
class SaturationMeter final : public LoopObserver {
 public:
  unsigned Hooks() const override { return kPoint; }
  explicit SaturationMeter(const Model& model)
      : m_(model.num_inputs),
        lo_(Eigen::VectorXd::Constant(m_, -std::numeric_limits<double>::infinity())),
        hi_(Eigen::VectorXd::Constant(m_, std::numeric_limits<double>::infinity())),
        v_(Eigen::VectorXd::Zero(m_)),
        time_(static_cast<std::size_t>(m_), 0.0) {
    if (model.u_min.size() != 0) lo_ = model.u_min;
    if (model.u_max.size() != 0) hi_ = model.u_max;
  }

  bool WantsLaw() const override { return true; }

  // Adds the time at a limit on [t_, t]; a point at the same t (a gain update) replaces the previous one.
  void Point(const LoopPoint& p) override {
    if (!p.has_law()) return;
    if (started_ && p.t > t_) {
      const double len = p.t - t_;
      double all_a = 0.0, all_b = 1.0;  // where every input is inside: the intersection
      for (int i = 0; i < m_; ++i) {
        double a, b;
        Inside(v_(i), p.v[i], lo_(i), hi_(i), a, b);
        time_[static_cast<std::size_t>(i)] += len * (1.0 - std::max(0.0, b - a));
        all_a = std::max(all_a, a);
        all_b = std::min(all_b, b);
      }
      any_ += len * (1.0 - std::max(0.0, all_b - all_a));
    }
    started_ = true;
    t_ = p.t;
    std::copy(p.v, p.v + m_, v_.data());
  }

  void Finish(const LoopView&, LoopOutput& out) override {
    out.input_saturation_time = time_;
    out.saturation_time = any_;
  }

 private:
  // The part of [0, 1] where v0 + s (v1 - v0) lies strictly inside (lo, hi), as [a, b] (b < a: empty).
  static void Inside(double v0, double v1, double lo, double hi, double& a, double& b) {
    if (!std::isfinite(v0) || !std::isfinite(v1)) {  // a failing run: not counted
      a = 0.0;
      b = 1.0;
      return;
    }
    const double dv = v1 - v0;
    if (dv == 0.0) {
      a = lo < v0 && v0 < hi ? 0.0 : 1.0;
      b = lo < v0 && v0 < hi ? 1.0 : 0.0;
      return;
    }
    const double s_lo = (lo - v0) / dv, s_hi = (hi - v0) / dv;
    a = std::max(0.0, std::min(s_lo, s_hi));
    b = std::min(1.0, std::max(s_lo, s_hi));
  }

  int m_;
  Eigen::VectorXd lo_, hi_, v_;  // v_: the controller's u at t_
  std::vector<double> time_;
  bool started_ = false;
  double t_ = 0.0, any_ = 0.0;
};

/// The regulation trend (RegulationTrend): every point, and its grid on each step's continuous
/// extension.
class TrendObserver final : public LoopObserver {
 public:
  unsigned Hooks() const override { return kPoint | kStepDone; }
  TrendObserver(int n, const SimOptions& o) : n_(n), trend_(o.t0, o.t_final), x_(Eigen::VectorXd::Zero(n + 1)) {}

  // (Points before the trend's half are not part of it: no call for them.)
  void Point(const LoopPoint& p) override {
    if (p.t >= trend_.from()) trend_.Add(p.t, p.x, n_);
  }

  // The grid points in the last step. The next one is kept (next_g_), so a step before it costs
  // a comparison.
  void StepDone(LoopView& view) override {
    const Stepper& s = view.stepper();
    const double t = s.t();
    if (next_g_ > t) return;
    for (; next_ <= RegulationTrend::kGridPoints; ++next_) {
      const double g = trend_.GridPoint(next_);
      if (g > t) {
        next_g_ = g;
        return;
      }
      if (g < s.t_previous()) continue;
      if (g == t) {
        trend_.Add(g, s.x().data(), n_);
      } else {
        s.Interpolate(g, x_);
        trend_.Add(g, x_.data(), n_);
      }
    }
    next_g_ = std::numeric_limits<double>::infinity();
  }

  void Finish(const LoopView&, LoopOutput& out) override { out.trend_max = trend_.maxima(); }

 private:
  int n_;
  RegulationTrend trend_;
  int next_ = 0;  // the next grid point
  double next_g_ = -std::numeric_limits<double>::infinity();  // its time, once known
  Eigen::VectorXd x_;
};

/// The wall-clock budget (SimOptions::max_time), checked before each step.
class Deadline final : public LoopObserver {
 public:
  unsigned Hooks() const override { return kBeforeStep; }
  explicit Deadline(double max_time)
      : max_time_(max_time),
        at_(std::chrono::steady_clock::now() +
            std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(max_time))) {}

  bool BeforeStep(const LoopView& view, LoopOutput& out) override {
    if (std::chrono::steady_clock::now() < at_) return true;
    std::ostringstream os;
    os.precision(6);
    os << "stopped at the wall-clock budget of " << max_time_ << " s (max_time) at t = " << view.stepper().t();
    out.status = IntegrationStatus::kMaxTime;
    out.message = os.str();
    return false;
  }

 private:
  double max_time_;
  std::chrono::steady_clock::time_point at_;
};

}  // namespace

std::vector<std::unique_ptr<LoopObserver>> StandardObservers(const Model& model, const SimOptions& o) {
  std::vector<std::unique_ptr<LoopObserver>> all;
  all.reserve(5);
  if (o.max_time > 0.0) all.push_back(std::make_unique<Deadline>(o.max_time));
  all.push_back(std::make_unique<CostQuadrature>(model.num_states, o.ode45.rel_tol));
  all.push_back(std::make_unique<RowRecorder>(model.num_states, model.num_inputs, o));
  if (model.HasInputLimits()) all.push_back(std::make_unique<SaturationMeter>(model));
  all.push_back(std::make_unique<TrendObserver>(model.num_states, o));
  return all;
}

}  // namespace sdre::detail
