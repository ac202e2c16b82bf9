#include "sim/closed_loop.hpp"

#include "detail/small_kernels.hpp"
#include "ode/ode45_step.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <sstream>

namespace sdre::detail {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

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
class CostQuadrature {
 public:
  explicit CostQuadrature(double rel_tol) : rel_tol_(rel_tol) { points_.reserve(16); }

  /// An accepted step from (t0, L0) to t1: the stepper's cost component c0 at its start and
  /// the 5th minus 4th order increment e of the cost (h sum_j E_j L_j).
  void Open(double t0, double L0, double c0, double t1, double e) {
    open_ = true;
    c0_ = c0;
    t1_ = t1;
    e_ = std::abs(e);
    points_.clear();
    points_.push_back({t0, L0});
  }

  /// A point of the open step's trajectory with its running cost, in time order; a second
  /// point at the same time (a gain update after the step) belongs to the next step.
  void Point(double t, double L) {
    if (open_ && t > points_.back().t && t <= t1_) points_.push_back({t, L});
  }

  /// Closes the open step, which ended where the stepper's cost component is c (at t1, or at
  /// an event that cut it).
  void Close(double c) {
    if (!open_) return;
    open_ = false;
    ++steps_;
    const double d = c - c0_;
    if (d >= 0.0 && e_ <= rel_tol_ * (cost_ + d)) {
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

  double cost() const { return cost_; }
  double bound() const { return bound_; }
  /// How far the replacements moved the cost from the Dormand-Prince one (sum of |trapz - d|).
  double moved() const { return moved_; }
  long steps() const { return steps_; }
  long replaced() const { return replaced_; }
  long negative() const { return negative_; }

 private:
  struct Sample {
    double t, L;
  };
  double rel_tol_;
  bool open_ = false;
  double c0_ = 0.0, t1_ = 0.0, e_ = 0.0;
  std::vector<Sample> points_;
  double cost_ = 0.0, bound_ = 0.0, moved_ = 0.0;
  long steps_ = 0, replaced_ = 0, negative_ = 0;
};

// The loop's shared state: the model evaluator, the controller, the stepper and the output.
class Loop {
 public:
  Loop(const Model& model, Controller& controller, const SimOptions& options)
      : o_(options),
        ctrl_(controller),
        eval_(model),
        n_(model.num_states),
        m_(model.num_inputs),
        kernels_(KernelsFor(n_, m_)),
        quad_(options.ode45.rel_tol) {
    if (o_.max_time > 0.0) {
      has_deadline_ = true;
      deadline_ = std::chrono::steady_clock::now() +
                  std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(o_.max_time));
    }
    if (o_.integrator == IntegratorKind::kOde45) {
      Ode45Options ode = o_.ode45;
      ode.max_evaluations = o_.EvaluationBudget();
      auto ode45 = std::make_unique<Ode45Stepper>(ode, n_ + 1, n_, o_.t0, o_.t_final);
      ode45_ = ode45.get();
      stepper_ = std::move(ode45);
    } else {
      FixedStepOptions fixed;
      fixed.method = o_.integrator == IntegratorKind::kRk4 ? FixedStepMethod::kRk4 : FixedStepMethod::kEuler;
      fixed.step = o_.fixed_step;
      fixed.max_evaluations = o_.EvaluationBudget();
      stepper_ = std::make_unique<FixedStepper>(fixed, n_ + 1, n_);
    }
    out_.x = VectorSeries(n_);
    out_.u = VectorSeries(m_);
    out_.K = MatrixSeries(m_, n_);
    const std::size_t reserve = 1024;
    out_.t.reserve(reserve);
    out_.x.reserve(reserve);
    out_.u.reserve(reserve);
    out_.K.reserve(reserve);
    out_.running.reserve(reserve);
    z_ = Eigen::VectorXd::Zero(n_ + 1);
    z_.head(n_) = o_.x0;
    point_ = Eigen::VectorXd::Zero(n_ + 1);
    u_ = Eigen::VectorXd::Zero(m_);
    if (o_.control.mode != ControlMode::kContinuous) {  // what the held modes need
      dx_ = Eigen::VectorXd::Zero(n_);
      held_ = MakeGainOutput(m_, n_);
      held_u_ = Eigen::VectorXd::Zero(m_);
      locate_ = Eigen::VectorXd::Zero(n_ + 1);
      x_j_ = o_.x0;
      A_j_ = Eigen::MatrixXd::Zero(n_, n_);
      held_v_ = Eigen::VectorXd::Zero(m_);
    }
    v_ = Eigen::VectorXd::Zero(m_);
    ua_ = Eigen::VectorXd::Zero(m_);
    limits_ = model.HasInputLimits();
    if (limits_) {
      lo_ = Eigen::VectorXd::Constant(m_, -kInf);
      hi_ = Eigen::VectorXd::Constant(m_, kInf);
      if (model.u_min.size() != 0) lo_ = model.u_min;
      if (model.u_max.size() != 0) hi_ = model.u_max;
      sat_v_ = Eigen::VectorXd::Zero(m_);
      out_.input_saturation_time.assign(static_cast<std::size_t>(m_), 0.0);
    }
    selected_ = !o_.output_times.empty();
    if (selected_) {
      reached_x_ = Eigen::VectorXd::Zero(n_);
      reached_u_ = Eigen::VectorXd::Zero(m_);
      reached_K_ = Eigen::MatrixXd::Zero(m_, n_);
    }
    trend_w_ = (o_.t_final - o_.t0) / 12.0;
    trend_from_ = o_.t_final - 6.0 * trend_w_;
    trend_x_ = Eigen::VectorXd::Zero(n_ + 1);
    emit_x_ = Eigen::VectorXd::Zero(n_ + 1);
  }

  LoopOutput Run() {
    switch (o_.control.mode) {
      case ControlMode::kContinuous:
        // The paper's sizes with the per-evaluation arithmetic inlined (small_kernels.hpp).
        if (n_ == 2 && m_ == 1) RunContinuous<2, 1>();
        else if (n_ == 3 && m_ == 1) RunContinuous<3, 1>();
        else RunContinuous<0, 0>();
        break;
      case ControlMode::kSampled: RunSampled(); break;
      case ControlMode::kTriggered: RunTriggered(); break;
    }
    out_.evaluations = stepper_->evaluations();
    out_.accepted = stepper_->accepted_steps();
    out_.rejected = stepper_->rejected_steps();
    const bool success = out_.status == IntegrationStatus::kSuccess;
    quad_.Close(stepper_->x()(n_));
    if (success) {
      // ode45's cost is the checked quadrature; a fixed step's (RK4, Euler) has positive weights
      // already and no embedded estimate: the tolerance check is its only test.
      out_.cost = ode45_ != nullptr ? quad_.cost() : stepper_->x()(n_);
      if (ode45_ != nullptr) out_.cost_error = quad_.bound();
    }
    out_.cost_moved = quad_.moved();
    out_.cost_steps = quad_.steps();
    out_.cost_replaced_steps = quad_.replaced();
    out_.cost_negative_steps = quad_.negative();
    if (selected_ && reached_) {
      // The requested times not reached yet: t_final itself (pending until the end in the held
      // modes). A run that stopped early shows its last good point as the last row.
      if (success) {
        if (next_ < o_.output_times.size() && o_.output_times[next_] <= reached_t_) RecordReached();
      } else if (out_.t.empty() || reached_t_ > out_.t.back()) {
        RecordReached();
      }
    }
    if (selected_ && success) {
      out_.t_end = reached_t_;
      out_.x_end = reached_x_;
    } else if (!out_.t.empty()) {
      out_.t_end = out_.t.back();
      out_.x_end = out_.x.back();
    } else {
      out_.t_end = o_.t0;
      out_.x_end = o_.x0;
    }
    if (limits_) out_.saturation_time = sat_any_;
    return std::move(out_);
  }

  // ---- the three modes --------------------------------------------------------------------

  // The gain at every right-hand-side evaluation.
  template <int N, int M>
  void RunContinuous() {
    ContinuousSystem<N, M> sys(*this);
    if (!Started(sys, o_.t0)) return;
    {
      const double* v = limits_ ? Unclamped(sys.gain.K, z_.data()) : sys.u.data();
      Visit(o_.t0, z_.data(), v, sys.u.data(), sys.gain.K, sys.running);
      NoteReached(o_.t0, z_.data(), sys.u.data(), sys.gain.K, sys.running);
      if (selected_ && o_.output_times[next_] == o_.t0) RecordReached();
    }
    ctrl_.Commit(sys.gain);
    GainOutput point = MakeGainOutput(m_, n_);
    // With output_times and no limits the law is not needed at the interior points (only their
    // state, for the trend); with limits it is, for the saturation times.
    const bool interior_law = !selected_ || limits_;
    while (stepper_->t() < o_.t_final) {
      if (!Stepped(sys, o_.t_final)) break;
      // The FSAL evaluation of ode45 was at the step's end: its gain is the one applied there.
      // The output points inside the step get the law evaluated at their state, against the
      // committed state of the step's start.
      for (int k = 0; k < stepper_->InteriorPoints(); ++k) {
        const double tk = ode45_ != nullptr ? detail::Ode45Access::InteriorPoint<N == 0 ? 0 : N + 1>(*ode45_, k, point_.data())
                                            : stepper_->InteriorPoint(k, point_);
        if (!interior_law) {
          TrendAt(tk, point_.data());
          continue;
        }
        GainOutput& g = sys.constant ? sys.gain : point;
        if (!LawAt<N, M>(tk, point_.data(), g)) return Finish(IntegrationStatus::kNonFiniteDerivative);
        Visit(tk, point_.data(), v_.data(), ua_.data(), g.K, law_running_);
      }
      const double t = stepper_->t();
      const auto x = stepper_->x().head(n_);
      // The requested times inside the step, with the law there against the step's committed state.
      if (selected_) {
        for (; next_ < o_.output_times.size() && o_.output_times[next_] < t; ++next_) {
          const double tau = o_.output_times[next_];
          stepper_->Interpolate(tau, emit_x_);
          GainOutput& g = sys.constant ? sys.gain : point;
          if (!LawAt<N, M>(tau, emit_x_.data(), g)) return Finish(IntegrationStatus::kNonFiniteDerivative);
          Record(tau, emit_x_.data(), ua_.data(), g.K, law_running_);
        }
      }
      if (sys.At(t, x.data())) {
        const double* v = limits_ ? Unclamped(sys.gain.K, x.data()) : sys.u.data();
        Visit(t, x.data(), v, sys.u.data(), sys.gain.K, sys.running);
        NoteReached(t, x.data(), sys.u.data(), sys.gain.K, sys.running);
        ctrl_.Commit(sys.gain);
      } else {  // a fixed-step method: no evaluation at the step's end
        if (!LawAt<N, M>(t, x.data(), point)) return Finish(IntegrationStatus::kNonFiniteDerivative);
        Visit(t, x.data(), v_.data(), ua_.data(), point.K, law_running_);
        NoteReached(t, x.data(), ua_.data(), point.K, law_running_);
        ctrl_.Commit(point);
      }
      if (selected_ && next_ < o_.output_times.size() && o_.output_times[next_] == t) RecordReached();
      TrendGrid();
    }
    if (out_.status == IntegrationStatus::kNotRun) out_.status = IntegrationStatus::kSuccess;
  }

  // The gain at t_j = t0 + j h_c from x(t_j); the input or the gain held in between.
  void RunSampled() {
    const double h = o_.control.period;
    const bool hold_input = o_.control.hold == Hold::kInput;
    HeldSystem sys(*this, hold_input);
    for (long j = 0;; ++j) {
      const double t_j = j == 0 ? o_.t0 : stepper_->t();
      const auto x_j = z_.head(n_);
      if (!Update(t_j, x_j)) return;
      // The next sample instant; a sliver shorter than 1e-12 h_c before t_final is dropped.
      double t_next = o_.t0 + static_cast<double>(j + 1) * h;
      if (t_next > o_.t_final - 1e-12 * h) t_next = o_.t_final;
      if (!Started(sys, t_j)) return;
      while (stepper_->t() < t_next) {
        if (!Stepped(sys, t_next)) return;
        RecordHeldStep(sys);
        EmitHeld(sys, stepper_->t());
        TrendGrid();
      }
      z_ = stepper_->x();
      if (t_next >= o_.t_final) break;
    }
    out_.status = IntegrationStatus::kSuccess;
  }

  // The gain held until a trigger fires; events located on the continuous extension.
  void RunTriggered() {
    const Triggers& tr = o_.control.triggers;
    HeldSystem sys(*this, false);
    if (!Update(o_.t0, z_.head(n_))) return;
    const double gap = o_.control.min_update_gap;
    bool armed = !(gap > 0.0);
    double g_before[3];
    TriggerValues(o_.t0, z_.head(n_), g_before);
    if (!Started(sys, o_.t0)) return;
    while (stepper_->t() < o_.t_final) {
      double t_stop = o_.t_final;
      // A periodic update within 1e-9 h of t_final (update times add up rounding) would be a
      // sliver: the run ends instead.
      if (tr.periodic && t_j_ + *tr.periodic < o_.t_final - 1e-9 * *tr.periodic)
        t_stop = std::min(t_stop, t_j_ + *tr.periodic);
      if (!armed) t_stop = std::min(t_stop, t_j_ + gap);
      if (!Stepped(sys, t_stop)) return;

      // The step's output points in order; a crossing between two of them is located and cuts
      // the step there.
      double t_prev = stepper_->t_previous();
      const int interior = stepper_->InteriorPoints();
      double te = 0.0;
      int fired = -1;
      for (int k = 0; k <= interior; ++k) {
        double tk;
        if (k < interior) {
          tk = stepper_->InteriorPoint(k, point_);
        } else {
          tk = stepper_->t();
          point_ = stepper_->x();
        }
        if (armed) {
          double g[3];
          TriggerValues(tk, point_.head(n_), g);
          for (int i = 0; i < 3; ++i) {
            if (!(g_before[i] < 0.0 && g[i] >= 0.0)) continue;
            const double root = Locate(i, t_prev, g_before[i], tk, g[i]);
            if (fired < 0 || root < te) {
              te = root;
              fired = i;
            }
          }
          if (fired >= 0) break;
          std::copy(g, g + 3, g_before);
        }
        RecordHeld(sys, tk, point_.head(n_));
        t_prev = tk;
      }
      if (fired >= 0) {
        stepper_->CutAt(te);
        RecordHeld(sys, te, stepper_->x().head(n_));
        EmitHeld(sys, te);
        TrendGrid();
        if (!UpdateAndRestart(sys, fired)) return;
        TriggerValues(stepper_->t(), stepper_->x().head(n_), g_before);
        armed = !(gap > 0.0);
        continue;
      }
      EmitHeld(sys, stepper_->t());
      TrendGrid();
      const double t = stepper_->t();
      if (t >= o_.t_final) break;
      if (tr.periodic && t == t_j_ + *tr.periodic) {
        if (!UpdateAndRestart(sys, static_cast<int>(TriggerKind::kPeriodic))) return;
        TriggerValues(stepper_->t(), stepper_->x().head(n_), g_before);
        armed = !(gap > 0.0);
      } else if (!armed && t == t_j_ + gap) {
        // The gap is over: a trigger that is already past its threshold fires now, late.
        double g[3];
        TriggerValues(t, stepper_->x().head(n_), g);
        int late = -1;
        for (int i = 0; i < 3 && late < 0; ++i)
          if (g[i] >= 0.0) late = i;
        if (late >= 0) {
          ++out_.deferred_updates;
          if (!UpdateAndRestart(sys, late)) return;
          TriggerValues(stepper_->t(), stepper_->x().head(n_), g_before);
        } else {
          std::copy(g, g + 3, g_before);
          armed = true;
        }
      }
    }
    if (out_.deferred_updates > 0) {
      std::ostringstream os;
      os << "triggered: " << out_.deferred_updates << " update(s) fired sooner than min_update_gap = " << gap
         << " after the previous one and waited for the gap";
      out_.warnings.push_back(os.str());
    }
    out_.status = IntegrationStatus::kSuccess;
  }

 private:
  // The point of a system's last evaluation, so that an output point reuses its values when the
  // stepper evaluated exactly there.
  struct LastPoint {
    explicit LastPoint(Eigen::Index n) : x(Eigen::VectorXd::Zero(n)) {}
    void Note(double at, const double* z) {
      t = at;
      std::copy(z, z + x.size(), x.data());
    }
    bool At(double at, const double* z) const { return at == t && std::equal(z, z + x.size(), x.data()); }
    double t = kNaN;
    Eigen::VectorXd x;
  };

  // The right-hand side with the controller at every evaluation; N, M > 0: the sizes, known to
  // the compiler so that the kernels inline (0: any size, through kernels_).
  template <int N, int M>
  struct ContinuousSystem final : OdeSystem {
    explicit ContinuousSystem(Loop& l)
        : loop(l),
          gain(MakeGainOutput(l.m_, l.n_)),
          u(Eigen::VectorXd::Zero(l.m_)),
          last(l.n_),
          constant(l.ctrl_.ConstantGain()),
          sdc_plant(l.eval_.sdc_plant()) {}
    bool Evaluate(double t, const Eigen::Ref<const Eigen::VectorXd>& z, Eigen::Ref<Eigen::VectorXd> dz) override {
      return (*this)(t, z.data(), dz.data());
    }
    // The same on raw storage, as the ode45 step calls it (inlined there).
    bool operator()(double t, const double* z, double* dz) {
      const Eigen::Index n = N > 0 ? N : loop.n_;
      const Eigen::Map<const Eigen::VectorXd> x(z, n);
      const SdcMatrices& s = loop.eval_.Sdc(t, x);
      if (!constant || !gain.ok()) {  // a constant gain is computed once
        loop.ctrl_.Compute(t, x, s, gain);
        ++loop.out_.gain_updates;
        loop.out_.last_update_t = t;
        if (!gain.ok()) {
          loop.NoteFailure(t, x, gain);
          return false;
        }
      }
      if constexpr (N > 0) {
        FeedbackFixed<N, M>(gain.K.data(), z, u.data());
        if (loop.limits_) loop.Clamp(u.data());
        if (sdc_plant) LinearRhsFixed<N, M>(s.A.data(), s.B.data(), z, u.data(), dz);
        else loop.eval_.PlantRhs(t, z, s, u.data(), dz);
        running = RunningCostFixed<N, M>(s.Q.data(), s.R.data(), z, u.data());
      } else {
        loop.Feedback(gain.K, z, u.data());
        if (loop.limits_) loop.Clamp(u.data());
        loop.eval_.PlantRhs(t, z, s, u.data(), dz);
        running = loop.Cost(s, z, u.data());
      }
      dz[n] = running;
      last.Note(t, z);
      return true;
    }
    // Whether the last evaluation was at (t, x).
    bool At(double t, const double* x) const { return last.At(t, x); }

    Loop& loop;
    GainOutput gain;  // of the last evaluation
    Eigen::VectorXd u;
    double running = 0.0;
    LastPoint last;
    bool constant;   // the controller's gain does not depend on the point
    bool sdc_plant;  // the plant is A(x) x + B(x) u
  };

  // The right-hand side with the held input (or gain) of the last update.
  struct HeldSystem final : OdeSystem {
    HeldSystem(Loop& l, bool hold_input)
        : loop(l), hold_input(hold_input), u(Eigen::VectorXd::Zero(l.m_)), last(l.n_) {}
    bool Evaluate(double t, const Eigen::Ref<const Eigen::VectorXd>& z, Eigen::Ref<Eigen::VectorXd> dz) override {
      return (*this)(t, z.data(), dz.data());
    }
    bool operator()(double t, const double* z, double* dz) {
      const Eigen::Index n = loop.n_;
      const SdcMatrices& s = loop.eval_.Sdc(t, Eigen::Map<const Eigen::VectorXd>(z, n));
      Input(z, u.data());
      loop.eval_.PlantRhs(t, z, s, u.data(), dz);
      running = loop.Cost(s, z, u.data());
      dz[n] = running;
      last.Note(t, z);
      return true;
    }
    // The applied input at x (held_u_ is clamped already).
    void Input(const double* x, double* into) const {
      if (hold_input) {
        std::copy(loop.held_u_.data(), loop.held_u_.data() + loop.m_, into);
      } else {
        loop.Feedback(loop.held_.K, x, into);
        if (loop.limits_) loop.Clamp(into);
      }
    }
    // The controller's (unclamped) input at x.
    const double* Unclamped(const double* x) const {
      if (hold_input) return loop.held_v_.data();
      return loop.Unclamped(loop.held_.K, x);
    }
    bool At(double t, const double* x) const { return last.At(t, x); }

    Loop& loop;
    bool hold_input;
    Eigen::VectorXd u;
    double running = 0.0;
    LastPoint last;
  };

  // x'Qx + u'Ru and u = -K x with the kernels of this (n, m).
  double Cost(const SdcMatrices& s, const double* x, const double* u) const {
    return kernels_.running_cost(s.Q.data(), s.R.data(), x, u, n_, m_);
  }
  double Cost(const ModelEvaluator::Weights& w, const double* x, const double* u) const {
    return kernels_.running_cost(w.Q.data(), w.R.data(), x, u, n_, m_);
  }
  void Feedback(const Eigen::MatrixXd& K, const double* x, double* u) const { kernels_.feedback(K.data(), x, u, n_, m_); }

  void Record(double t, const double* x, const double* u, const Eigen::MatrixXd& K, double running) {
    out_.t.push_back(t);
    out_.x.push_back(x);
    out_.u.push_back(u);
    out_.K.push_back(K.data());
    out_.running.push_back(running);
  }

  // The held law at (t, x): the applied u into u_, the running cost returned (the values of the
  // system's last evaluation when it was there).
  double HeldLaw(HeldSystem& sys, double t, const Eigen::Ref<const Eigen::VectorXd>& x) {
    if (sys.At(t, x.data())) {
      std::copy(sys.u.data(), sys.u.data() + m_, u_.data());
      return sys.running;
    }
    sys.Input(x.data(), u_.data());
    return Cost(eval_.Sdc(t, x), x.data(), u_.data());
  }

  // An integrator point of a held segment, with the held law's u there.
  void RecordHeld(HeldSystem& sys, double t, const Eigen::Ref<const Eigen::VectorXd>& x) {
    const double running = HeldLaw(sys, t, x);
    Visit(t, x.data(), limits_ ? sys.Unclamped(x.data()) : u_.data(), u_.data(), held_.K, running);
    NoteReached(t, x.data(), u_.data(), held_.K, running);
  }

  void RecordHeldStep(HeldSystem& sys) {
    for (int k = 0; k < stepper_->InteriorPoints(); ++k) {
      const double tk = stepper_->InteriorPoint(k, point_);
      RecordHeld(sys, tk, point_.head(n_));
    }
    RecordHeld(sys, stepper_->t(), stepper_->x().head(n_));
  }

  // The requested output times before t_hi in the last step, with the held law. A requested time
  // at the step's end waits: an update there gives it the new law (Update), otherwise the next
  // step or the end of the run gives it the held one.
  void EmitHeld(HeldSystem& sys, double t_hi) {
    if (!selected_) return;
    for (; next_ < o_.output_times.size() && o_.output_times[next_] < t_hi; ++next_) {
      const double tau = o_.output_times[next_];
      if (tau == stepper_->t_previous()) emit_x_ = stepper_->x_previous();
      else stepper_->Interpolate(tau, emit_x_);
      const auto x = emit_x_.head(n_);
      const double running = HeldLaw(sys, tau, x);
      Record(tau, x.data(), u_.data(), held_.K, running);
    }
  }

  // ---- what every integrator point feeds: saturation, trend, and the rows by default ---------

  // An integrator point with the law there: v the controller's u, u the applied one.
  void Visit(double t, const double* x, const double* v, const double* u, const Eigen::MatrixXd& K, double running) {
    quad_.Point(t, running);
    if (limits_) Saturation(t, v);
    TrendAt(t, x);
    if (!selected_) Record(t, x, u, K, running);
  }

  // The last integrator point with its law (the last row of a run that stops early).
  void NoteReached(double t, const double* x, const double* u, const Eigen::MatrixXd& K, double running) {
    if (!selected_) return;
    reached_ = true;
    reached_t_ = t;
    std::copy(x, x + n_, reached_x_.data());
    std::copy(u, u + m_, reached_u_.data());
    reached_K_ = K;
    reached_running_ = running;
  }

  // The reached point as a row, consuming a requested time there.
  void RecordReached() {
    Record(reached_t_, reached_x_.data(), reached_u_.data(), reached_K_, reached_running_);
    if (next_ < o_.output_times.size() && o_.output_times[next_] == reached_t_) ++next_;
  }

  // u clamped entry-wise to [u_min, u_max] (NaN stays NaN, so the integrator sees it).
  void Clamp(double* u) const {
    for (int i = 0; i < m_; ++i) u[i] = std::min(std::max(u[i], lo_(i)), hi_(i));
  }

  // -K x into v_.
  const double* Unclamped(const Eigen::MatrixXd& K, const double* x) {
    Feedback(K, x, v_.data());
    return v_.data();
  }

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

  // Adds the time at a limit on [sat_t_, t], the controller's u taken as linear in between; a
  // point at the same t (a gain update) replaces the previous one.
  void Saturation(double t, const double* v) {
    if (sat_started_ && t > sat_t_) {
      const double len = t - sat_t_;
      double all_a = 0.0, all_b = 1.0;  // where every input is inside: the intersection
      for (int i = 0; i < m_; ++i) {
        double a, b;
        Inside(sat_v_(i), v[i], lo_(i), hi_(i), a, b);
        out_.input_saturation_time[static_cast<std::size_t>(i)] += len * (1.0 - std::max(0.0, b - a));
        all_a = std::max(all_a, a);
        all_b = std::min(all_b, b);
      }
      sat_any_ += len * (1.0 - std::max(0.0, all_b - all_a));
    }
    sat_started_ = true;
    sat_t_ = t;
    std::copy(v, v + m_, sat_v_.data());
  }

  // ||x|| at t into the maxima of the trend's windows (SimOptions::regulation_tolerance).
  void TrendAt(double t, const double* x) {
    if (t < trend_from_) return;
    double x2 = 0.0;
    for (int i = 0; i < n_; ++i) x2 += x[i] * x[i];
    const double norm = std::sqrt(x2);
    for (int k = 0; k < 6; ++k) {
      const double a = trend_from_ + k * trend_w_, b = k == 5 ? o_.t_final : trend_from_ + (k + 1) * trend_w_;
      if (t >= a && t <= b) out_.trend_max[k] = std::max(out_.trend_max[k], norm);
    }
  }

  // The trend's grid points (12 per window) in the last step, from its continuous extension.
  void TrendGrid() {
    constexpr int kGrid = 72;
    const double t = stepper_->t();
    if (t < trend_from_) return;
    for (; trend_next_ <= kGrid; ++trend_next_) {
      const double g = trend_next_ == kGrid ? o_.t_final : trend_from_ + (o_.t_final - trend_from_) * trend_next_ / kGrid;
      if (g > t) break;
      if (g < stepper_->t_previous()) continue;
      if (g == t) {
        TrendAt(g, stepper_->x().data());
      } else {
        stepper_->Interpolate(g, trend_x_);
        TrendAt(g, trend_x_.data());
      }
    }
  }

  bool Started(OdeSystem& sys, double t) {
    const IntegrationStatus st = stepper_->Start(sys, t, z_);
    if (st == IntegrationStatus::kSuccess) return true;
    Finish(st);
    return false;
  }

  // One step; ode45 calls the system directly (inlined at every stage), a fixed-step method
  // through the OdeSystem interface.
  template <typename System>
  bool Stepped(System& sys, double t_stop) {
    if (has_deadline_ && std::chrono::steady_clock::now() >= deadline_) {
      std::ostringstream os;
      os.precision(6);
      os << "stopped at the wall-clock budget of " << o_.max_time << " s (max_time) at t = " << stepper_->t();
      out_.status = IntegrationStatus::kMaxTime;
      out_.message = os.str();
      return false;
    }
    quad_.Close(stepper_->x()(n_));  // the previous step's points are all in
    if (ode45_ == nullptr) {
      const IntegrationStatus st = stepper_->Step(sys, t_stop);
      if (st == IntegrationStatus::kSuccess) return true;
      Finish(st);
      return false;
    }
    const double l0 = Ode45Access::Stage(*ode45_, n_, 0), c0 = stepper_->x()(n_);
    const IntegrationStatus st = Ode45Access::Step(*ode45_, sys, t_stop);
    if (st == IntegrationStatus::kSuccess) {
      // The cost's 5th minus 4th order increment from the step's stages (column 0 is stage 7 now).
      double e = ode45::kE[0] * l0;
      for (int j = 1; j < 7; ++j) e += ode45::kE[j] * Ode45Access::Stage(*ode45_, n_, j);
      const double t1 = stepper_->t(), t0 = stepper_->t_previous();
      quad_.Open(t0, l0, c0, t1, (t1 - t0) * e);
      return true;
    }
    Finish(st);
    return false;
  }

  void Finish(IntegrationStatus status) {
    out_.status = status;
    out_.message = stepper_->message();
  }

  void NoteFailure(double t, const Eigen::Ref<const Eigen::VectorXd>& x, const GainOutput& g) {
    if (out_.controller_failed) return;
    out_.controller_failed = true;
    out_.fail_t = t;
    out_.fail_x = x;
    out_.fail_cause = g.cause;
    out_.fail_message = g.message;
  }

  // The controller's gain at an output point (not committed; a constant gain is taken as it
  // is) and the law there: the controller's u into v_, the applied one into ua_, the running
  // cost into law_running_.
  template <int N, int M>
  bool LawAt(double t, const double* x, GainOutput& g) {
    const Eigen::Map<const Eigen::VectorXd> xm(x, n_);
    const double* q = nullptr;
    const double* r = nullptr;
    if (ctrl_.ConstantGain() && g.ok()) {  // only the cost's weights are needed there
      const ModelEvaluator::Weights w = eval_.WeightsAt(t, xm);
      q = w.Q.data();
      r = w.R.data();
    } else {
      const SdcMatrices& s = eval_.Sdc(t, xm);
      ctrl_.Compute(t, xm, s, g);
      if (!g.ok()) {
        NoteFailure(t, xm, g);
        return false;
      }
      q = s.Q.data();
      r = s.R.data();
    }
    if constexpr (N > 0) FeedbackFixed<N, M>(g.K.data(), x, v_.data());
    else Feedback(g.K, x, v_.data());
    std::copy(v_.data(), v_.data() + m_, ua_.data());
    if (limits_) Clamp(ua_.data());
    if constexpr (N > 0) law_running_ = RunningCostFixed<N, M>(q, r, x, ua_.data());
    else law_running_ = kernels_.running_cost(q, r, x, ua_.data(), n_, m_);
    return true;
  }

  // A gain update at (t, x): the new held gain, committed, and the row after the update.
  bool Update(double t, const Eigen::Ref<const Eigen::VectorXd>& x) {
    const SdcMatrices& s = eval_.Sdc(t, x);
    ctrl_.Compute(t, x, s, held_);
    if (!held_.ok()) {
      NoteFailure(t, x, held_);
      Finish(IntegrationStatus::kNonFiniteDerivative);
      return false;
    }
    ctrl_.Commit(held_);
    if (out_.gain_updates > 0) {
      const double g = t - t_j_;
      out_.min_update_gap = std::isnan(out_.min_update_gap) ? g : std::min(out_.min_update_gap, g);
    }
    ++out_.gain_updates;
    out_.update_times.push_back(t);
    out_.last_update_t = t;
    t_j_ = t;
    x_j_ = x;
    A_j_ = s.A;
    Feedback(held_.K, x.data(), held_v_.data());
    held_u_ = held_v_;
    if (limits_) Clamp(held_u_.data());
    const double running = Cost(s, x.data(), held_u_.data());
    Visit(t, x.data(), held_v_.data(), held_u_.data(), held_.K, running);
    NoteReached(t, x.data(), held_u_.data(), held_.K, running);
    // A requested time at the update gets the law from here on.
    if (selected_ && next_ < o_.output_times.size() && o_.output_times[next_] == t) RecordReached();
    return true;
  }

  bool UpdateAndRestart(HeldSystem& sys, int trigger) {
    z_ = stepper_->x();
    if (!Update(stepper_->t(), z_.head(n_))) return false;
    ++out_.trigger_fired[trigger];
    return Started(sys, t_j_);
  }

  // g of the sdc, state and Lyapunov triggers at (t, x); -1 for the ones that are off, so that
  // they never cross.
  void TriggerValues(double t, const Eigen::Ref<const Eigen::VectorXd>& x, double g[3]) {
    const Triggers& tr = o_.control.triggers;
    g[0] = g[1] = g[2] = -1.0;
    if (tr.state) {
      double d2 = 0.0, x2 = 0.0;
      for (Eigen::Index i = 0; i < n_; ++i) {
        d2 += (x(i) - x_j_(i)) * (x(i) - x_j_(i));
        x2 += x(i) * x(i);
      }
      g[1] = std::sqrt(d2) - *tr.state * std::sqrt(x2);
    }
    if (!tr.sdc && !tr.lyapunov) return;
    const SdcMatrices& s = eval_.Sdc(t, x);
    if (tr.sdc) g[0] = (s.A - A_j_).norm() - *tr.sdc;
    if (tr.lyapunov) {
      // V_j = x'P_j x decreases at least at the rate sigma x'Qx while g < 0.
      Feedback(held_.K, x.data(), u_.data());
      if (limits_) Clamp(u_.data());
      eval_.PlantRhs(t, x.data(), s, u_.data(), dx_.data());
      double pxdot = 0.0, xqx = 0.0;
      for (Eigen::Index i = 0; i < n_; ++i)
        for (Eigen::Index k = 0; k < n_; ++k) {
          pxdot += x(i) * held_.P(i, k) * dx_(k);
          xqx += x(i) * s.Q(i, k) * x(k);
        }
      g[2] = 2.0 * pxdot + *tr.lyapunov * xqx;
    }
  }

  // The crossing of trigger i in (a, b] on the last step's continuous extension.
  double Locate(int i, double a, double ga, double b, double gb) {
    Eigen::VectorXd& xs = locate_;
    auto g_of_t = [&](double s) {
      stepper_->Interpolate(s, xs);
      double g[3];
      TriggerValues(s, xs.head(n_), g);
      return g[i];
    };
    const double h = stepper_->t() - stepper_->t_previous();
    return LocateCrossing(g_of_t, a, ga, b, gb, 1e-12 * std::max(std::abs(b), h));
  }

  const SimOptions& o_;
  bool has_deadline_ = false;  // max_time > 0
  std::chrono::steady_clock::time_point deadline_;
  Controller& ctrl_;
  ModelEvaluator eval_;
  int n_, m_;
  SmallKernels kernels_;
  std::unique_ptr<Stepper> stepper_;
  Ode45Stepper* ode45_ = nullptr;  // stepper_ when it is ode45
  CostQuadrature quad_;            // the checked cost of ode45's steps
  LoopOutput out_;
  Eigen::VectorXd z_;      // the state with the cost quadrature at the current point
  Eigen::VectorXd point_;  // an output point (state and quadrature)
  Eigen::VectorXd u_, dx_, locate_;
  GainOutput held_;        // the gain of the last update (sampled, triggered)
  Eigen::VectorXd held_u_; // its input at the update state, clamped (applied)
  Eigen::VectorXd held_v_; // the same unclamped (the controller's)
  Eigen::VectorXd v_, ua_; // the law at a point: the controller's u, the applied one
  double law_running_ = 0.0;
  // Actuator limits and the saturation times (RunStats).
  bool limits_ = false;
  Eigen::VectorXd lo_, hi_, sat_v_;
  bool sat_started_ = false;
  double sat_t_ = 0.0, sat_any_ = 0.0;
  // output_times: the next requested time, and the last integrator point reached with its law.
  bool selected_ = false;
  std::size_t next_ = 0;
  Eigen::VectorXd emit_x_;
  bool reached_ = false;
  double reached_t_ = 0.0, reached_running_ = 0.0;
  Eigen::VectorXd reached_x_, reached_u_;
  Eigen::MatrixXd reached_K_;
  // The trend's windows: [trend_from_ + k w, trend_from_ + (k + 1) w], k = 0 .. 5, and its grid.
  double trend_from_ = 0.0, trend_w_ = 0.0;
  int trend_next_ = 0;
  Eigen::VectorXd trend_x_;
  double t_j_ = 0.0;       // the last update
  Eigen::VectorXd x_j_;
  Eigen::MatrixXd A_j_;
};

}  // namespace

LoopOutput RunClosedLoop(const Model& model, Controller& controller, const SimOptions& options) {
  Loop loop(model, controller, options);
  return loop.Run();
}

}  // namespace sdre::detail
