#include "sim/closed_loop.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <sstream>

namespace sdre::detail {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// x'Qx + u'Ru without temporaries (this runs at every right-hand side).
double RunningCost(const SdcMatrices& s, const Eigen::Ref<const Eigen::VectorXd>& x,
                   const Eigen::Ref<const Eigen::VectorXd>& u) {
  double c = 0.0;
  const Eigen::Index n = x.size(), m = u.size();
  for (Eigen::Index j = 0; j < n; ++j) {
    double col = 0.0;
    for (Eigen::Index i = 0; i < n; ++i) col += s.Q(i, j) * x(i);
    c += col * x(j);
  }
  for (Eigen::Index j = 0; j < m; ++j) {
    double col = 0.0;
    for (Eigen::Index i = 0; i < m; ++i) col += s.R(i, j) * u(i);
    c += col * u(j);
  }
  return c;
}

// u = -K x without temporaries.
void Feedback(const Eigen::MatrixXd& K, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> u) {
  const Eigen::Index m = K.rows(), n = K.cols();
  for (Eigen::Index i = 0; i < m; ++i) {
    double acc = 0.0;
    for (Eigen::Index j = 0; j < n; ++j) acc -= K(i, j) * x(j);
    u(i) = acc;
  }
}

// The loop's shared state: the model evaluator, the controller, the stepper and the output.
class Loop {
 public:
  Loop(const Model& model, Controller& controller, const SimOptions& options)
      : o_(options), ctrl_(controller), eval_(model), n_(model.num_states), m_(model.num_inputs) {
    if (o_.integrator == IntegratorKind::kOde45) {
      Ode45Options ode = o_.ode45;
      ode.max_evaluations = o_.EvaluationBudget();
      stepper_ = std::make_unique<Ode45Stepper>(ode, n_ + 1, n_, o_.t0, o_.t_final);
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
    const std::size_t reserve = 256;
    out_.t.reserve(reserve);
    out_.x.reserve(reserve);
    out_.u.reserve(reserve);
    out_.K.reserve(reserve);
    out_.running.reserve(reserve);
    z_ = Eigen::VectorXd::Zero(n_ + 1);
    z_.head(n_) = o_.x0;
    point_ = Eigen::VectorXd::Zero(n_ + 1);
    u_ = Eigen::VectorXd::Zero(m_);
    dx_ = Eigen::VectorXd::Zero(n_);
    held_ = MakeGainOutput(m_, n_);
    held_u_ = Eigen::VectorXd::Zero(m_);
    locate_ = Eigen::VectorXd::Zero(n_ + 1);
    x_j_ = o_.x0;
    A_j_ = Eigen::MatrixXd::Zero(n_, n_);
  }

  LoopOutput Run() {
    switch (o_.control.mode) {
      case ControlMode::kContinuous: RunContinuous(); break;
      case ControlMode::kSampled: RunSampled(); break;
      case ControlMode::kTriggered: RunTriggered(); break;
    }
    out_.evaluations = stepper_->evaluations();
    out_.accepted = stepper_->accepted_steps();
    out_.rejected = stepper_->rejected_steps();
    if (out_.status == IntegrationStatus::kSuccess) out_.cost = stepper_->x()(n_);
    return std::move(out_);
  }

  // ---- the three modes --------------------------------------------------------------------

  // The gain at every right-hand-side evaluation.
  void RunContinuous() {
    ContinuousSystem sys(*this);
    if (!Started(sys, o_.t0)) return;
    Record(o_.t0, z_.head(n_), sys.u, sys.gain.K, sys.running);
    ctrl_.Commit(sys.gain);
    GainOutput point = MakeGainOutput(m_, n_);
    while (stepper_->t() < o_.t_final) {
      if (!Stepped(sys, o_.t_final)) break;
      // The FSAL evaluation of ode45 was at the step's end: its gain is the one applied there.
      // The output points inside the step get the law evaluated at their state, against the
      // committed state of the step's start.
      for (int k = 0; k < stepper_->InteriorPoints(); ++k) {
        const double tk = stepper_->InteriorPoint(k, point_);
        if (!GainAt(tk, point_.head(n_), point)) return Finish(IntegrationStatus::kNonFiniteDerivative);
        Feedback(point.K, point_.head(n_), u_);
        Record(tk, point_.head(n_), u_, point.K, RunningCost(eval_.Sdc(tk, point_.head(n_)), point_.head(n_), u_));
      }
      const double t = stepper_->t();
      const auto x = stepper_->x().head(n_);
      if (sys.At(t, x)) {
        Record(t, x, sys.u, sys.gain.K, sys.running);
        ctrl_.Commit(sys.gain);
      } else {  // a fixed-step method: no evaluation at the step's end
        if (!GainAt(t, x, point)) return Finish(IntegrationStatus::kNonFiniteDerivative);
        Feedback(point.K, x, u_);
        Record(t, x, u_, point.K, RunningCost(eval_.Sdc(t, x), x, u_));
        ctrl_.Commit(point);
      }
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
        if (!UpdateAndRestart(sys, fired)) return;
        TriggerValues(stepper_->t(), stepper_->x().head(n_), g_before);
        armed = !(gap > 0.0);
        continue;
      }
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
  // The right-hand side with the controller at every evaluation.
  struct ContinuousSystem final : OdeSystem {
    explicit ContinuousSystem(Loop& l)
        : loop(l), gain(MakeGainOutput(l.m_, l.n_)), u(Eigen::VectorXd::Zero(l.m_)), last_x(Eigen::VectorXd::Zero(l.n_)) {}
    bool Evaluate(double t, const Eigen::Ref<const Eigen::VectorXd>& z, Eigen::Ref<Eigen::VectorXd> dz) override {
      const auto x = z.head(loop.n_);
      const SdcMatrices& s = loop.eval_.Sdc(t, x);
      loop.ctrl_.Compute(t, x, s, gain);
      ++loop.out_.gain_updates;
      loop.out_.last_update_t = t;
      if (!gain.ok()) {
        loop.NoteFailure(t, x, gain);
        return false;
      }
      Feedback(gain.K, x, u);
      loop.eval_.PlantRhs(t, x, s, u, dz.head(loop.n_));
      running = RunningCost(s, x, u);
      dz(loop.n_) = running;
      last_t = t;
      last_x = x;
      return true;
    }
    // Whether the last evaluation was at (t, x).
    bool At(double t, const Eigen::Ref<const Eigen::VectorXd>& x) const { return t == last_t && x == last_x; }

    Loop& loop;
    GainOutput gain;  // of the last evaluation
    Eigen::VectorXd u;
    double running = 0.0;
    double last_t = kNaN;
    Eigen::VectorXd last_x;
  };

  // The right-hand side with the held input (or gain) of the last update.
  struct HeldSystem final : OdeSystem {
    HeldSystem(Loop& l, bool hold_input)
        : loop(l), hold_input(hold_input), u(Eigen::VectorXd::Zero(l.m_)), last_x(Eigen::VectorXd::Zero(l.n_)) {}
    bool Evaluate(double t, const Eigen::Ref<const Eigen::VectorXd>& z, Eigen::Ref<Eigen::VectorXd> dz) override {
      const auto x = z.head(loop.n_);
      const SdcMatrices& s = loop.eval_.Sdc(t, x);
      Input(x, u);
      loop.eval_.PlantRhs(t, x, s, u, dz.head(loop.n_));
      running = RunningCost(s, x, u);
      dz(loop.n_) = running;
      last_t = t;
      last_x = x;
      return true;
    }
    void Input(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> into) const {
      if (hold_input)
        into = loop.held_u_;
      else
        Feedback(loop.held_.K, x, into);
    }
    bool At(double t, const Eigen::Ref<const Eigen::VectorXd>& x) const { return t == last_t && x == last_x; }

    Loop& loop;
    bool hold_input;
    Eigen::VectorXd u;
    double running = 0.0;
    double last_t = kNaN;
    Eigen::VectorXd last_x;
  };

  void Record(double t, const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& u,
              const Eigen::MatrixXd& K, double running) {
    out_.t.push_back(t);
    out_.x.Append() = x;
    out_.u.Append() = u;
    out_.K.Append() = K;
    out_.running.push_back(running);
  }

  // An output point of a held segment, with the held law's u there.
  void RecordHeld(HeldSystem& sys, double t, const Eigen::Ref<const Eigen::VectorXd>& x) {
    if (sys.At(t, x)) {
      Record(t, x, sys.u, held_.K, sys.running);
      return;
    }
    sys.Input(x, u_);
    Record(t, x, u_, held_.K, RunningCost(eval_.Sdc(t, x), x, u_));
  }

  void RecordHeldStep(HeldSystem& sys) {
    for (int k = 0; k < stepper_->InteriorPoints(); ++k) {
      const double tk = stepper_->InteriorPoint(k, point_);
      RecordHeld(sys, tk, point_.head(n_));
    }
    RecordHeld(sys, stepper_->t(), stepper_->x().head(n_));
  }

  bool Started(OdeSystem& sys, double t) {
    const IntegrationStatus st = stepper_->Start(sys, t, z_);
    if (st == IntegrationStatus::kSuccess) return true;
    Finish(st);
    return false;
  }

  bool Stepped(OdeSystem& sys, double t_stop) {
    const IntegrationStatus st = stepper_->Step(sys, t_stop);
    if (st == IntegrationStatus::kSuccess) return true;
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

  // The controller's gain at an output point (not committed).
  bool GainAt(double t, const Eigen::Ref<const Eigen::VectorXd>& x, GainOutput& g) {
    ctrl_.Compute(t, x, eval_.Sdc(t, x), g);
    if (g.ok()) return true;
    NoteFailure(t, x, g);
    return false;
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
    out_.last_update_t = t;
    t_j_ = t;
    x_j_ = x;
    A_j_ = s.A;
    Feedback(held_.K, x, held_u_);
    Record(t, x, held_u_, held_.K, RunningCost(s, x, held_u_));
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
      Feedback(held_.K, x, u_);
      eval_.PlantRhs(t, x, s, u_, dx_);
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
  Controller& ctrl_;
  ModelEvaluator eval_;
  int n_, m_;
  std::unique_ptr<Stepper> stepper_;
  LoopOutput out_;
  Eigen::VectorXd z_;      // the state with the cost quadrature at the current point
  Eigen::VectorXd point_;  // an output point (state and quadrature)
  Eigen::VectorXd u_, dx_, locate_;
  GainOutput held_;        // the gain of the last update (sampled, triggered)
  Eigen::VectorXd held_u_; // its input at the update state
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
