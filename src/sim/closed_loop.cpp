#include "sim/closed_loop.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <sstream>

#include "detail/small_kernels.hpp"
#include "ode/ode45_step.hpp"
#include "sim/loop_observers.hpp"

namespace sdre::detail {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// The first point without a gain, into the output.
void NoteFailure(LoopOutput& out, double t, const Eigen::Ref<const Eigen::VectorXd>& x, const GainOutput& g) {
  if (out.controller_failed) return;
  out.controller_failed = true;
  out.fail_t = t;
  out.fail_x = x;
  out.fail_cause = g.cause;
  out.fail_message = g.message;
}

// What the right-hand sides and the driver share: the model, the controller, the actuator.
struct Plant {
  Plant(const Model& model, Controller& controller)
      : ctrl(controller),
        eval(model),
        n(model.num_states),
        m(model.num_inputs),
        kernels(KernelsFor(n, m)),
        limits(model.HasInputLimits()),
        constant_gain(controller.ConstantGain()) {
    if (!limits) return;
    lo = model.u_min.size() != 0 ? Eigen::VectorXd(model.u_min) : Eigen::VectorXd::Constant(m, -kInf);
    hi = model.u_max.size() != 0 ? Eigen::VectorXd(model.u_max) : Eigen::VectorXd::Constant(m, kInf);
  }
  // u clamped entry-wise to [u_min, u_max] (NaN stays NaN, so the integrator sees it).
  void Clamp(double* u) const {
    for (int i = 0; i < m; ++i) u[i] = std::min(std::max(u[i], lo(i)), hi(i));
  }
  // x'Qx + u'Ru and u = -K x with the kernels of this (n, m).
  double Cost(const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R, const double* x, const double* u) const {
    return kernels.running_cost(Q.data(), R.data(), x, u, n, m);
  }
  void Feedback(const Eigen::MatrixXd& K, const double* x, double* u) const { kernels.feedback(K.data(), x, u, n, m); }

  // The continuous law at an output point: the gain computed there (not committed; a constant
  // gain is taken as it is) into g, the controller's u into v, the applied one into ua; false
  // (and the failure noted in out) when the controller has no gain there.
  template <int N, int M>
  bool LawAt(double t, const double* x, GainOutput& g, double* v, double* ua, LoopPoint& p, LoopOutput& out) {
    const Eigen::Map<const Eigen::VectorXd> xm(x, n);
    const double* q = nullptr;
    const double* r = nullptr;
    if (constant_gain && g.ok()) {  // only the cost's weights are needed there
      const ModelEvaluator::Weights w = eval.WeightsAt(t, xm);
      q = w.Q.data();
      r = w.R.data();
    } else {
      const SdcMatrices& s = eval.Sdc(t, xm);
      ctrl.Compute(t, xm, s, g);
      if (!g.ok()) {
        NoteFailure(out, t, xm, g);
        return false;
      }
      q = s.Q.data();
      r = s.R.data();
    }
    if constexpr (N > 0) FeedbackFixed<N, M>(g.K.data(), x, v);
    else Feedback(g.K, x, v);
    std::copy(v, v + m, ua);
    if (limits) Clamp(ua);
    if constexpr (N > 0) p.running = RunningCostFixed<N, M>(q, r, x, ua);
    else p.running = kernels.running_cost(q, r, x, ua, n, m);
    p = {t, x, v, ua, &g.K, p.running, false};
    return true;
  }

  Controller& ctrl;
  ModelEvaluator eval;
  int n, m;
  SmallKernels kernels;
  bool limits;  // the model has actuator limits
  bool constant_gain;  // the controller's gain does not depend on the point (asked once, not at every point)
  Eigen::VectorXd lo, hi;
};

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

// The right-hand side with the controller at every evaluation; N, M > 0: the sizes, known to the
// compiler so that the kernels inline (0: any size, through the plant's kernels).
template <int N, int M>
struct ContinuousSystem final : OdeSystem {
  ContinuousSystem(Plant& p, LoopOutput& o)
      : plant(p),
        out(o),
        gain(MakeGainOutput(p.m, p.n)),
        u(Eigen::VectorXd::Zero(p.m)),
        last(p.n),
        constant(p.constant_gain),
        sdc_plant(p.eval.sdc_plant()) {}
  bool Evaluate(double t, const Eigen::Ref<const Eigen::VectorXd>& z, Eigen::Ref<Eigen::VectorXd> dz) override {
    return (*this)(t, z.data(), dz.data());
  }
  // The same on raw storage, as the ode45 step calls it (inlined there). Flattened: the model's
  // Sdc (and the Ref it takes) is inlined here at every evaluation, which the compiler stopped
  // doing on its own once the driver was split from its observers.
  [[gnu::flatten]] bool operator()(double t, const double* z, double* dz) {
    const Eigen::Index n = N > 0 ? N : plant.n;
    const Eigen::Map<const Eigen::VectorXd> x(z, n);
    const SdcMatrices& s = plant.eval.Sdc(t, x);
    if (!constant || !gain.ok()) {  // a constant gain is computed once
      plant.ctrl.Compute(t, x, s, gain);
      ++out.gain_updates;
      out.last_update_t = t;
      if (!gain.ok()) {
        NoteFailure(out, t, x, gain);
        return false;
      }
    }
    if constexpr (N > 0) {
      FeedbackFixed<N, M>(gain.K.data(), z, u.data());
      if (plant.limits) plant.Clamp(u.data());
      if (sdc_plant) LinearRhsFixed<N, M>(s.A.data(), s.B.data(), z, u.data(), dz);
      else plant.eval.PlantRhs(t, z, s, u.data(), dz);
      running = RunningCostFixed<N, M>(s.Q.data(), s.R.data(), z, u.data());
    } else {
      plant.Feedback(gain.K, z, u.data());
      if (plant.limits) plant.Clamp(u.data());
      plant.eval.PlantRhs(t, z, s, u.data(), dz);
      running = plant.Cost(s.Q, s.R, z, u.data());
    }
    dz[n] = running;
    last.Note(t, z);
    return true;
  }
  // Whether the last evaluation was at (t, x).
  bool At(double t, const double* x) const { return last.At(t, x); }

  Plant& plant;
  LoopOutput& out;
  GainOutput gain;  // of the last evaluation
  Eigen::VectorXd u;
  double running = 0.0;
  LastPoint last;
  bool constant;   // the controller's gain does not depend on the point
  bool sdc_plant;  // the plant is A(x) x + B(x) u
};

// The gain of the last update (sampled, triggered) with its input at the update state.
struct HeldGain {
  HeldGain(int m, int n) : gain(MakeGainOutput(m, n)), u(Eigen::VectorXd::Zero(m)), v(Eigen::VectorXd::Zero(m)) {}
  GainOutput gain;
  Eigen::VectorXd u;  // clamped (applied)
  Eigen::VectorXd v;  // unclamped (the controller's)
};

// The right-hand side with the held input (or gain) of the last update.
struct HeldSystem final : OdeSystem {
  HeldSystem(Plant& p, const HeldGain& h, bool hold_input)
      : plant(p), held(h), hold_input(hold_input), u(Eigen::VectorXd::Zero(p.m)), v(Eigen::VectorXd::Zero(p.m)), last(p.n) {}
  bool Evaluate(double t, const Eigen::Ref<const Eigen::VectorXd>& z, Eigen::Ref<Eigen::VectorXd> dz) override {
    return (*this)(t, z.data(), dz.data());
  }
  bool operator()(double t, const double* z, double* dz) {
    const Eigen::Index n = plant.n;
    const SdcMatrices& s = plant.eval.Sdc(t, Eigen::Map<const Eigen::VectorXd>(z, n));
    Input(z, u.data());
    plant.eval.PlantRhs(t, z, s, u.data(), dz);
    running = plant.Cost(s.Q, s.R, z, u.data());
    dz[n] = running;
    last.Note(t, z);
    return true;
  }
  // The applied input at x (held.u is clamped already).
  void Input(const double* x, double* into) const {
    if (hold_input) {
      std::copy(held.u.data(), held.u.data() + plant.m, into);
    } else {
      plant.Feedback(held.gain.K, x, into);
      if (plant.limits) plant.Clamp(into);
    }
  }
  // The controller's (unclamped) input at x.
  const double* Unclamped(const double* x) {
    if (hold_input) return held.v.data();
    plant.Feedback(held.gain.K, x, v.data());
    return v.data();
  }
  // The held law at (t, x): the applied u into `into`, the running cost returned (the values of
  // the last evaluation when it was there).
  double Law(double t, const double* x, double* into) {
    if (last.At(t, x)) {
      std::copy(u.data(), u.data() + plant.m, into);
      return running;
    }
    Input(x, into);
    const SdcMatrices& s = plant.eval.Sdc(t, Eigen::Map<const Eigen::VectorXd>(x, plant.n));
    return plant.Cost(s.Q, s.R, x, into);
  }

  Plant& plant;
  const HeldGain& held;
  bool hold_input;
  Eigen::VectorXd u, v;
  double running = 0.0;
  LastPoint last;
};

// The triggers of the triggered mode (Triggers): the sdc, state and Lyapunov functions g(t, x),
// evaluated together at each point of a step, one scan for the three, and the first crossing
// located on the step's continuous extension. The periodic trigger and min_update_gap are times,
// not functions: the driver stops its steps at them.
class TriggerScan {
 public:
  TriggerScan(Plant& plant, const HeldGain& held, const Triggers& triggers, const Eigen::VectorXd& x0)
      : plant_(plant),
        held_(held),
        tr_(triggers),
        x_j_(x0),
        A_j_(Eigen::MatrixXd::Zero(plant.n, plant.n)),
        u_(Eigen::VectorXd::Zero(plant.m)),
        dx_(Eigen::VectorXd::Zero(plant.n)),
        xs_(Eigen::VectorXd::Zero(plant.n + 1)) {}

  // A gain update at x with A(x): the functions' reference point.
  void Reset(const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::MatrixXd& A) {
    x_j_ = x;
    A_j_ = A;
  }

  // g of the sdc, state and Lyapunov triggers at (t, x); -1 for the ones that are off, so that
  // they never cross.
  void Values(double t, const Eigen::Ref<const Eigen::VectorXd>& x, double g[3]) {
    const Eigen::Index n = plant_.n;
    g[0] = g[1] = g[2] = -1.0;
    if (tr_.state) {
      double d2 = 0.0, x2 = 0.0;
      for (Eigen::Index i = 0; i < n; ++i) {
        d2 += (x(i) - x_j_(i)) * (x(i) - x_j_(i));
        x2 += x(i) * x(i);
      }
      g[1] = std::sqrt(d2) - *tr_.state * std::sqrt(x2);
    }
    if (!tr_.sdc && !tr_.lyapunov) return;
    const SdcMatrices& s = plant_.eval.Sdc(t, x);
    if (tr_.sdc) g[0] = (s.A - A_j_).norm() - *tr_.sdc;
    if (tr_.lyapunov) {
      // V_j = x'P_j x decreases at least at the rate sigma x'Qx while g < 0.
      const GainOutput& h = held_.gain;
      plant_.Feedback(h.K, x.data(), u_.data());
      if (plant_.limits) plant_.Clamp(u_.data());
      plant_.eval.PlantRhs(t, x.data(), s, u_.data(), dx_.data());
      double pxdot = 0.0, xqx = 0.0;
      for (Eigen::Index i = 0; i < n; ++i)
        for (Eigen::Index k = 0; k < n; ++k) {
          pxdot += x(i) * h.P(i, k) * dx_(k);
          xqx += x(i) * s.Q(i, k) * x(k);
        }
      g[2] = 2.0 * pxdot + *tr_.lyapunov * xqx;
    }
  }

  // The values at the start of a segment (after an update): the reference for the next crossing.
  void Arm(double t, const Eigen::Ref<const Eigen::VectorXd>& x) { Values(t, x, before_); }
  void Keep(const double g[3]) { std::copy(g, g + 3, before_); }

  // The earliest crossing in (t_prev, tk] of the functions whose values at tk are g, located on
  // the last step's extension: its trigger into *fired and its time returned (fired < 0: none).
  double Crossing(const Stepper& stepper, double t_prev, double tk, const double g[3], int* fired) {
    double te = 0.0;
    *fired = -1;
    for (int i = 0; i < 3; ++i) {
      if (!(before_[i] < 0.0 && g[i] >= 0.0)) continue;
      auto g_of_t = [&](double s) {
        stepper.Interpolate(s, xs_);
        double gs[3];
        Values(s, xs_.head(plant_.n), gs);
        return gs[i];
      };
      const double h = stepper.t() - stepper.t_previous();
      const double root = LocateCrossing(g_of_t, t_prev, before_[i], tk, g[i], 1e-12 * std::max(std::abs(tk), h));
      if (*fired < 0 || root < te) {
        te = root;
        *fired = i;
      }
    }
    return te;
  }

 private:
  Plant& plant_;
  const HeldGain& held_;
  const Triggers& tr_;
  Eigen::VectorXd x_j_;  // the state at the last update
  Eigen::MatrixXd A_j_;  // A there
  Eigen::VectorXd u_, dx_, xs_;
  double before_[3] = {-1.0, -1.0, -1.0};
};

// The driver: steps the integrator, asks the controller at the points the mode defines, and
// hands every accepted step, point and gain update to the observers.
class Loop final : public LoopView {
 public:
  Loop(const Model& model, Controller& controller, const SimOptions& options, const std::vector<LoopObserver*>& extra)
      : o_(options), plant_(model, controller), n_(plant_.n), m_(plant_.m), held_(0, 0), owned_(StandardObservers(model, options)) {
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
    view_stepper_ = stepper_.get();
    view_ode45_ = ode45_;
    view_n_ = n_;
    view_cuts_steps_ = o_.control.mode == ControlMode::kTriggered;
    observers_.reserve(owned_.size() + extra.size());
    for (const auto& o : owned_) observers_.push_back(o.get());
    observers_.insert(observers_.end(), extra.begin(), extra.end());
    for (const LoopObserver* o : observers_) wants_law_ = wants_law_ || o->WantsLaw();
    // One table, a row per call: the observers that implement it, in order (LoopObserver::Hooks).
    table_.reserve(observers_.size() * kHooks);
    const unsigned bits[kHooks] = {LoopObserver::kBeforeStep, LoopObserver::kAccepted, LoopObserver::kPoint,
                                   LoopObserver::kCommitted,  LoopObserver::kSettled,  LoopObserver::kStepDone};
    std::size_t from[kHooks];
    for (int h = 0; h < kHooks; ++h) {
      from[h] = table_.size();
      for (LoopObserver* o : observers_)
        if (o->Hooks() & bits[h]) table_.push_back(o);
    }
    for (int h = 0; h < kHooks; ++h) {
      const std::size_t to = h + 1 < kHooks ? from[h + 1] : table_.size();
      hooked_[h] = {table_.data() + from[h], table_.data() + to};
    }
    z_ = Eigen::VectorXd::Zero(n_ + 1);
    z_.head(n_) = o_.x0;
    point_ = Eigen::VectorXd::Zero(n_ + 1);
    v_ = Eigen::VectorXd::Zero(m_);
    ua_ = Eigen::VectorXd::Zero(m_);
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
    for (LoopObserver* o : observers_) o->Finish(*this, out_);
    return std::move(out_);
  }

  // ---- what observers see -----------------------------------------------------------------

  const Eigen::VectorXd& StateAt(double t) override {
    // point_ is free here: the step's own points are all handed out before Settled.
    if (t == stepper_->t_previous()) point_ = stepper_->x_previous();
    else stepper_->Interpolate(t, point_);
    return point_;
  }
  bool LawAt(double t, const double* x, LoopPoint& p) override { return (this->*law_)(t, x, p); }

 private:
  // ---- the three modes --------------------------------------------------------------------

  // The gain at every right-hand-side evaluation.
  template <int N, int M>
  void RunContinuous() {
    ContinuousSystem<N, M> sys(plant_, out_);
    GainOutput point = MakeGainOutput(m_, n_);
    continuous_ = &sys;
    scratch_ = &point;
    law_ = &Loop::ContinuousLaw<N, M>;
    if (!Started(sys, o_.t0)) return;
    StepEnd(sys, o_.t0, z_.data());
    while (stepper_->t() < o_.t_final) {
      if (!Stepped(sys, o_.t_final)) break;
      // The FSAL evaluation of ode45 was at the step's end: its gain is the one applied there.
      // The points inside the step get the law evaluated at their state, against the committed
      // state of the step's start.
      const int interior = stepper_->InteriorPoints();  // (a virtual call: once per step)
      for (int k = 0; k < interior; ++k) {
        const double tk = ode45_ != nullptr ? Ode45Access::InteriorPoint<N == 0 ? 0 : N + 1>(*ode45_, k, point_.data())
                                            : stepper_->InteriorPoint(k, point_);
        LoopPoint p{tk, point_.data()};
        if (wants_law_ && !ContinuousLaw<N, M>(tk, point_.data(), p)) return Finish(IntegrationStatus::kNonFiniteDerivative);
        Notify(p);
      }
      const double t = stepper_->t();
      if (!Settled(t)) return Finish(IntegrationStatus::kNonFiniteDerivative);
      if (sys.At(t, stepper_->x().data())) {
        StepEnd(sys, t, stepper_->x().data());
      } else {  // a fixed-step method: no evaluation at the step's end
        const double* x = stepper_->x().data();
        LoopPoint p{t, x};
        if (!plant_.LawAt<N, M>(t, x, point, v_.data(), ua_.data(), p, out_)) return Finish(IntegrationStatus::kNonFiniteDerivative);
        p.reached = true;
        Notify(p);
        plant_.ctrl.Commit(point);
        for (LoopObserver* o : hooked_[kCommittedRow]) o->Committed(t);
      }
      for (LoopObserver* o : hooked_[kStepDoneRow]) o->StepDone(*this);
    }
    if (out_.status == IntegrationStatus::kNotRun) out_.status = IntegrationStatus::kSuccess;
  }

  // t0 or a step's end where the system's last evaluation was: its law, committed.
  template <typename System>
  void StepEnd(System& sys, double t, const double* x) {
    const double* v = plant_.limits ? Unclamped(sys.gain.K, x) : sys.u.data();
    Notify({t, x, v, sys.u.data(), &sys.gain.K, sys.running, true});
    plant_.ctrl.Commit(sys.gain);
    for (LoopObserver* o : hooked_[kCommittedRow]) o->Committed(t);
  }

  // The gain at t_j = t0 + j h_c from x(t_j); the input or the gain held in between.
  void RunSampled() {
    const double h = o_.control.period;
    held_ = HeldGain(m_, n_);
    HeldSystem sys(plant_, held_, o_.control.hold == Hold::kInput);
    held_sys_ = &sys;
    law_ = &Loop::HeldLaw;
    for (long j = 0;; ++j) {
      const double t_j = j == 0 ? o_.t0 : stepper_->t();
      if (!Update(t_j, z_.head(n_))) return;
      // The next sample instant; a sliver shorter than 1e-12 h_c before t_final is dropped.
      double t_next = o_.t0 + static_cast<double>(j + 1) * h;
      if (t_next > o_.t_final - 1e-12 * h) t_next = o_.t_final;
      if (!Started(sys, t_j)) return;
      while (stepper_->t() < t_next) {
        if (!Stepped(sys, t_next)) return;
        HeldStep(stepper_->InteriorPoints());
        Settled(stepper_->t());
        for (LoopObserver* o : hooked_[kStepDoneRow]) o->StepDone(*this);
      }
      z_ = stepper_->x();
      if (t_next >= o_.t_final) break;
    }
    out_.status = IntegrationStatus::kSuccess;
  }

  // The gain held until a trigger fires; events located on the continuous extension.
  void RunTriggered() {
    const Triggers& tr = o_.control.triggers;
    held_ = HeldGain(m_, n_);
    HeldSystem sys(plant_, held_, false);
    TriggerScan scan(plant_, held_, tr, o_.x0);
    held_sys_ = &sys;
    scan_ = &scan;
    law_ = &Loop::HeldLaw;
    if (!Update(o_.t0, z_.head(n_))) return;
    const double gap = o_.control.min_update_gap;
    armed_ = !(gap > 0.0);
    scan.Arm(o_.t0, z_.head(n_));
    if (!Started(sys, o_.t0)) return;
    while (stepper_->t() < o_.t_final) {
      double t_stop = o_.t_final;
      // A periodic update within 1e-9 h of t_final (update times add up rounding) would be a
      // sliver: the run ends instead.
      if (tr.periodic && t_j_ + *tr.periodic < o_.t_final - 1e-9 * *tr.periodic)
        t_stop = std::min(t_stop, t_j_ + *tr.periodic);
      if (!armed_) t_stop = std::min(t_stop, t_j_ + gap);
      if (!Stepped(sys, t_stop)) return;
      int fired = -1;
      const double te = ScanStep(&fired);
      if (fired >= 0) {  // the step ends at the crossing
        stepper_->CutAt(te);
        RecordHeld(te, stepper_->x().head(n_));
        Settled(te);
        for (LoopObserver* o : hooked_[kStepDoneRow]) o->StepDone(*this);
        if (!UpdateAndRestart(sys, fired)) return;
        continue;
      }
      Settled(stepper_->t());
      for (LoopObserver* o : hooked_[kStepDoneRow]) o->StepDone(*this);
      if (stepper_->t() >= o_.t_final) break;
      if (!AtTimedUpdate(sys)) return;
    }
    if (out_.deferred_updates > 0) {
      std::ostringstream os;
      os << "triggered: " << out_.deferred_updates << " update(s) fired sooner than min_update_gap = " << gap
         << " after the previous one and waited for the gap";
      out_.warnings.push_back(os.str());
    }
    out_.status = IntegrationStatus::kSuccess;
  }

  // The last step's points in order, each handed to the observers unless a trigger crossed
  // before it: then the crossing's time is returned, its trigger in *fired.
  double ScanStep(int* fired) {
    double t_prev = stepper_->t_previous();
    const int interior = stepper_->InteriorPoints();
    for (int k = 0; k <= interior; ++k) {
      double tk;
      if (k < interior) {
        tk = stepper_->InteriorPoint(k, point_);
      } else {
        tk = stepper_->t();
        point_ = stepper_->x();
      }
      if (armed_) {
        double g[3];
        scan_->Values(tk, point_.head(n_), g);
        const double te = scan_->Crossing(*stepper_, t_prev, tk, g, fired);
        if (*fired >= 0) return te;
        scan_->Keep(g);
      }
      RecordHeld(tk, point_.head(n_));
      t_prev = tk;
    }
    return 0.0;
  }

  // At a step's end that is a periodic update or the end of min_update_gap: the update, or the
  // triggers armed again (one already past its threshold fires now, late).
  bool AtTimedUpdate(HeldSystem& sys) {
    const Triggers& tr = o_.control.triggers;
    const double t = stepper_->t(), gap = o_.control.min_update_gap;
    if (tr.periodic && t == t_j_ + *tr.periodic) return UpdateAndRestart(sys, static_cast<int>(TriggerKind::kPeriodic));
    if (armed_ || t != t_j_ + gap) return true;
    double g[3];
    scan_->Values(t, stepper_->x().head(n_), g);
    int late = -1;
    for (int i = 0; i < 3 && late < 0; ++i)
      if (g[i] >= 0.0) late = i;
    if (late < 0) {
      scan_->Keep(g);
      armed_ = true;
      return true;
    }
    ++out_.deferred_updates;
    return UpdateAndRestart(sys, late);
  }

  bool UpdateAndRestart(HeldSystem& sys, int trigger) {
    z_ = stepper_->x();
    if (!Update(stepper_->t(), z_.head(n_))) return false;
    ++out_.trigger_fired[trigger];
    scan_->Arm(stepper_->t(), stepper_->x().head(n_));
    armed_ = !(o_.control.min_update_gap > 0.0);
    return Started(sys, t_j_);
  }

  // ---- the controller at the points the mode defines --------------------------------------

  // A gain update at (t, x): the new held gain, committed, and the point after the update.
  bool Update(double t, const Eigen::Ref<const Eigen::VectorXd>& x) {
    GainOutput& g = held_.gain;
    const SdcMatrices& s = plant_.eval.Sdc(t, x);
    plant_.ctrl.Compute(t, x, s, g);
    if (!g.ok()) {
      NoteFailure(out_, t, x, g);
      Finish(IntegrationStatus::kNonFiniteDerivative);
      return false;
    }
    plant_.ctrl.Commit(g);
    if (out_.gain_updates > 0) {
      const double gap = t - t_j_;
      out_.min_update_gap = std::isnan(out_.min_update_gap) ? gap : std::min(out_.min_update_gap, gap);
    }
    ++out_.gain_updates;
    out_.update_times.push_back(t);
    out_.last_update_t = t;
    t_j_ = t;
    if (scan_ != nullptr) scan_->Reset(x, s.A);
    plant_.Feedback(g.K, x.data(), held_.v.data());
    held_.u = held_.v;
    if (plant_.limits) plant_.Clamp(held_.u.data());
    const double running = plant_.Cost(s.Q, s.R, x.data(), held_.u.data());
    Notify({t, x.data(), held_.v.data(), held_.u.data(), &g.K, running, true});
    for (LoopObserver* o : hooked_[kCommittedRow]) o->Committed(t);
    return true;
  }

  template <int N, int M>
  bool ContinuousLaw(double t, const double* x, LoopPoint& p) {
    auto& sys = *static_cast<ContinuousSystem<N, M>*>(continuous_);
    return plant_.LawAt<N, M>(t, x, sys.constant ? sys.gain : *scratch_, v_.data(), ua_.data(), p, out_);
  }

  // The held law at (t, x).
  bool HeldLaw(double t, const double* x, LoopPoint& p) {
    p.running = held_sys_->Law(t, x, ua_.data());
    p.t = t;
    p.x = x;
    p.u = ua_.data();
    p.v = plant_.limits ? held_sys_->Unclamped(x) : p.u;
    p.K = &held_.gain.K;
    return true;
  }

  // A point of a held segment, with the held law there.
  void RecordHeld(double t, const Eigen::Ref<const Eigen::VectorXd>& x) {
    LoopPoint p;
    HeldLaw(t, x.data(), p);
    p.reached = true;
    Notify(p);
  }

  void HeldStep(int interior) {
    for (int k = 0; k < interior; ++k) {
      const double tk = stepper_->InteriorPoint(k, point_);
      RecordHeld(tk, point_.head(n_));
    }
    RecordHeld(stepper_->t(), stepper_->x().head(n_));
  }

  // ---- the integrator and the observers ---------------------------------------------------

  void Notify(const LoopPoint& p) {
    for (LoopObserver* o : hooked_[kPointRow]) o->Point(p);
  }

  bool Settled(double t_hi) {
    for (LoopObserver* o : hooked_[kSettledRow])
      if (!o->Settled(*this, t_hi)) return false;
    return true;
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
    for (LoopObserver* o : hooked_[kBeforeStepRow])
      if (!o->BeforeStep(*this, out_)) return false;
    const IntegrationStatus st = ode45_ != nullptr ? Ode45Access::Step(*ode45_, sys, t_stop) : stepper_->Step(sys, t_stop);
    if (st != IntegrationStatus::kSuccess) {
      Finish(st);
      return false;
    }
    for (LoopObserver* o : hooked_[kAcceptedRow]) o->Accepted(*this);
    return true;
  }

  void Finish(IntegrationStatus status) {
    out_.status = status;
    out_.message = stepper_->message();
  }

  // -K x into v_.
  const double* Unclamped(const Eigen::MatrixXd& K, const double* x) {
    plant_.Feedback(K, x, v_.data());
    return v_.data();
  }

  const SimOptions& o_;
  Plant plant_;
  int n_, m_;
  std::unique_ptr<Stepper> stepper_;
  Ode45Stepper* ode45_ = nullptr;  // stepper_ when it is ode45
  HeldGain held_;                  // sampled, triggered: the gain of the last update
  double t_j_ = 0.0;               // and its time
  std::vector<std::unique_ptr<LoopObserver>> owned_;
  std::vector<LoopObserver*> observers_;  // owned_, then the caller's
  // Those that implement each call (LoopObserver::Hooks), in the same order: rows of table_.
  struct Row {
    LoopObserver** first = nullptr;
    LoopObserver** last = nullptr;
    LoopObserver** begin() const { return first; }
    LoopObserver** end() const { return last; }
  };
  enum { kBeforeStepRow, kAcceptedRow, kPointRow, kCommittedRow, kSettledRow, kStepDoneRow, kHooks };
  std::vector<LoopObserver*> table_;
  Row hooked_[kHooks];
  bool wants_law_ = false;                // some observer needs the law at a continuous step's interior points
  LoopOutput out_;
  Eigen::VectorXd z_;      // the state with the cost quadrature at the current point
  Eigen::VectorXd point_;  // an output point (state and quadrature)
  Eigen::VectorXd v_, ua_; // the law at a point: the controller's u, the applied one
  // The mode's law at an output point (LawAt) and what it needs.
  bool (Loop::*law_)(double, const double*, LoopPoint&) = nullptr;
  void* continuous_ = nullptr;     // the ContinuousSystem<N, M>
  GainOutput* scratch_ = nullptr;  // the gain of the continuous law at an output point
  HeldSystem* held_sys_ = nullptr;
  TriggerScan* scan_ = nullptr;    // triggered
  bool armed_ = false;             // triggered: min_update_gap is over
};

}  // namespace

LoopOutput RunClosedLoop(const Model& model, Controller& controller, const SimOptions& options,
                         const std::vector<LoopObserver*>& extra) {
  Loop loop(model, controller, options, extra);
  return loop.Run();
}

}  // namespace sdre::detail
