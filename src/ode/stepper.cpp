#include <sdre/ode/stepper.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <stdexcept>

namespace sdre {

Stepper::Stepper(Eigen::Index n, Eigen::Index n_error, long max_evaluations)
    : n_(n), n_error_(n_error), max_evaluations_(max_evaluations), x_(n), x_prev_(n) {
  if (n < 1 || n_error < 1 || n_error > n)
    throw std::invalid_argument("Stepper: the state has " + std::to_string(n) + " components, " +
                                std::to_string(n_error) + " of them under error control (need 1 <= that <= n)");
  if (max_evaluations < 0)
    throw std::invalid_argument("Stepper: max_evaluations must be >= 0 (0: no limit), got " +
                                std::to_string(max_evaluations));
  x_.setZero();
  x_prev_.setZero();
}

double Stepper::InteriorPoint(int k, Eigen::Ref<Eigen::VectorXd>) const {
  throw std::logic_error("Stepper::InteriorPoint(" + std::to_string(k) + "): this stepper has no interior points");
}

void Stepper::CutAt(double t_cut) {
  if (!(t_cut > t_prev_ && t_cut <= t_))
    throw std::logic_error("Stepper::CutAt: t_cut must lie in the last step");
  if (t_cut < t_) {
    Interpolate(t_cut, x_);
    t_ = t_cut;
  }
  started_ = false;
}

namespace {

// An OdeRhs (returning a vector) as an OdeSystem; a result of the wrong size is the caller's
// programming error and throws.
class RhsAdapter final : public OdeSystem {
 public:
  RhsAdapter(const OdeRhs& rhs, const char* who) : rhs_(rhs), who_(who) {}
  bool Evaluate(double t, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> dx) override {
    arg_ = x;
    const Eigen::VectorXd v = rhs_(t, arg_);
    if (v.size() != dx.size()) {
      char buffer[64];
      const auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, t);
      throw std::invalid_argument(std::string(who_) + ": rhs returned a vector of size " + std::to_string(v.size()) +
                                  " at t = " + std::string(buffer, ec == std::errc() ? end : buffer) +
                                  "; expected the state size " + std::to_string(dx.size()));
    }
    dx = v;
    return true;
  }

 private:
  const OdeRhs& rhs_;
  const char* who_;
  Eigen::VectorXd arg_;
};

bool Crossed(EventDirection d, double before, double after) {
  switch (d) {
    case EventDirection::kRising: return before < 0.0 && after >= 0.0;
    case EventDirection::kFalling: return before > 0.0 && after <= 0.0;
    case EventDirection::kEither: return (before < 0.0 && after >= 0.0) || (before > 0.0 && after <= 0.0);
  }
  return false;
}

}  // namespace

namespace detail {

double LocateCrossing(const std::function<double(double)>& g, double a, double ga, double b, double gb, double tol) {
  // Illinois: regula falsi that halves the retained end's value when the same end is kept twice,
  // which restores superlinear convergence at a simple root (Dowell & Jarratt 1971). A bisection
  // step whenever three steps have not halved the bracket bounds the work at a flat or multiple
  // root to a few times bisection's.
  int side = 0;
  double width_before = b - a;
  for (int it = 1; it <= 400 && b - a > tol; ++it) {
    double c = b - gb * (b - a) / (gb - ga);
    const bool bisect = it % 3 == 0 && b - a > 0.5 * width_before;
    if (it % 3 == 0) width_before = b - a;
    // Keep c strictly inside so that the bracket shrinks even when the secant stalls at an end.
    const double guard = 0.25 * tol;
    if (bisect || !(c > a + guard && c < b - guard)) c = 0.5 * (a + b);
    const double gc = g(c);
    if ((gc >= 0.0) == (gb >= 0.0)) {  // c on b's side of the crossing
      b = c;
      gb = gc;
      if (side == -1) ga *= 0.5;
      side = -1;
    } else {
      a = c;
      ga = gc;
      if (side == 1) gb *= 0.5;
      side = 1;
    }
  }
  return b;
}

// The crossings of the event functions between the output points (t_before, g_prev) and
// (tk, x_k), each located on the last step's extension and appended to `events`; g_prev becomes
// the values at tk. True when one of them is terminal, with the earliest terminal one in t_stop.
static bool ScanEvents(const Stepper& stepper, const OdeHooks& hooks, double t_before, double tk, const Eigen::VectorXd& x_k,
                       std::vector<double>& g_prev, std::vector<LocatedEvent>& events, double& t_stop) {
  bool stop = false;
  for (std::size_t e = 0; e < hooks.events.size(); ++e) {
    const EventFunction& ev = hooks.events[e];
    const double gk = ev.g(tk, x_k);
    if (Crossed(ev.direction, g_prev[e], gk)) {
      Eigen::VectorXd xs(x_k.size());
      auto g_of_t = [&](double s) {
        stepper.Interpolate(s, xs);
        return ev.g(s, xs);
      };
      const double tol = hooks.event_tolerance * std::max(std::abs(tk), stepper.t() - stepper.t_previous());
      const double te = LocateCrossing(g_of_t, t_before, g_prev[e], tk, gk, tol);
      stepper.Interpolate(te, xs);
      events.push_back({e, te, xs});
      if (ev.terminal && (!stop || te < t_stop)) {
        stop = true;
        t_stop = te;
      }
    }
    g_prev[e] = gk;
  }
  return stop;
}

IntegrationResult IntegrateWith(Stepper& stepper, const OdeRhs& rhs, double t0, double t_final,
                                const Eigen::VectorXd& x0, const OdeHooks& hooks, const char* who) {
  if (!(hooks.event_tolerance > 0.0) || !std::isfinite(hooks.event_tolerance))
    throw std::invalid_argument(std::string(who) + ": hooks.event_tolerance must be finite and > 0");
  for (std::size_t e = 0; e < hooks.events.size(); ++e)
    if (!hooks.events[e].g) throw std::invalid_argument(std::string(who) + ": hooks.events[" + std::to_string(e) + "] has no function");
  RhsAdapter system(rhs, who);
  IntegrationResult result;
  result.t_reached = t0;
  Trajectory& out = result.trajectory;
  out.x = VectorSeries(x0.size());
  out.t.push_back(t0);
  out.x.push_back(x0);
  auto finish = [&](IntegrationStatus status) {
    result.status = status;
    result.message = status == IntegrationStatus::kSuccess || status == IntegrationStatus::kStopped ? "" : stepper.message();
    result.t_reached = stepper.t();
    result.rhs_evaluations = stepper.evaluations();
    result.accepted_steps = stepper.accepted_steps();
    result.rejected_steps = stepper.rejected_steps();
    return result;
  };

  const IntegrationStatus started = stepper.Start(system, t0, x0);
  if (started != IntegrationStatus::kSuccess) return finish(started);

  std::vector<double> g_prev(hooks.events.size());
  for (std::size_t e = 0; e < hooks.events.size(); ++e) g_prev[e] = hooks.events[e].g(t0, x0);
  Eigen::VectorXd point(x0.size());
  while (stepper.t() < t_final) {
    const IntegrationStatus st = stepper.Step(system, t_final);
    if (st != IntegrationStatus::kSuccess) return finish(st);
    // The step's output points in order; events are checked between consecutive ones.
    const int interior = stepper.InteriorPoints();
    double t_before = out.t.back();
    for (int k = 0; k <= interior; ++k) {
      double tk;
      if (k < interior) {
        tk = stepper.InteriorPoint(k, point);
      } else {
        tk = stepper.t();
        point = stepper.x();
      }
      double t_stop = tk;
      const bool stop = ScanEvents(stepper, hooks, t_before, tk, point, g_prev, result.events, t_stop);
      if (stop) {
        std::stable_sort(result.events.begin(), result.events.end(),
                         [](const LocatedEvent& a, const LocatedEvent& b) { return a.t < b.t; });
        while (!result.events.empty() && result.events.back().t > t_stop) result.events.pop_back();
        stepper.CutAt(t_stop);
        out.t.push_back(t_stop);
        out.x.push_back(stepper.x());
        return finish(IntegrationStatus::kStopped);
      }
      out.t.push_back(tk);
      out.x.push_back(point);
      t_before = tk;
    }
    if (hooks.observer && hooks.observer(stepper) == ObserverAction::kStop) return finish(IntegrationStatus::kStopped);
  }
  return finish(IntegrationStatus::kSuccess);
}

}  // namespace detail

}  // namespace sdre
