// The closed-loop driver and its observers (src/sim/loop_observer.hpp): an observer written here,
// in the test, sees every accepted step and every gain update the run's own statistics count,
// without any change to the driver; the figures' running cost is the one the loop kept (Run::running).
#include <sdre/control/registry.hpp>
#include <sdre/io/plot.hpp>
#include <sdre/model/model.hpp>
#include <sdre/sim/simulate.hpp>

#include <gtest/gtest.h>

#include <cmath>

#include "sim/closed_loop.hpp"
#include "sim/loop_observer.hpp"

namespace sdre {
namespace {

// Counts what the driver hands out, and checks the order it promises: points in time order,
// never before the step that holds them.
class Counter final : public detail::LoopObserver {
 public:
  void Accepted(const detail::LoopView& view) override {
    ++accepted;
    step_from = view.stepper().t_previous();
    step_to = view.stepper().t();
  }
  void Point(const detail::LoopPoint& p) override {
    ++points;
    if (p.t < last_t) ++out_of_order;
    if (accepted > 0 && (p.t < step_from || p.t > step_to)) ++outside_step;
    last_t = p.t;
  }
  void Committed(double) override { ++committed; }
  void Finish(const detail::LoopView&, detail::LoopOutput&) override { ++finished; }

  long accepted = 0, points = 0, committed = 0, finished = 0, out_of_order = 0, outside_step = 0;
  double last_t = -INFINITY, step_from = 0.0, step_to = 0.0;
};

SimOptions PaperOptions() {
  SimOptions o;
  o.x0 = Eigen::Vector2d(1.0, -1.0);
  o.t_final = 10.0;
  o.tolerance_check = false;
  return o;
}

detail::LoopOutput RunWith(const Model& model, const SimOptions& o, detail::LoopObserver& extra) {
  std::unique_ptr<Controller> controller = MakeController(SdreSpec{}, model);
  return detail::RunClosedLoop(model, *controller, o, {&extra});
}

TEST(LoopObservers, AnObserverAddedOutsideTheDriverSeesEveryStepAndUpdate) {
  const Model model = PaperModel();
  SimOptions o = PaperOptions();
  const sdre::Run run = Simulate(model, SdreSpec{}, o);
  Counter counter;
  const detail::LoopOutput lo = RunWith(model, o, counter);
  EXPECT_EQ(counter.accepted, run.stats.accepted_steps);
  // The continuous mode commits the law at t0 and at every step's end.
  EXPECT_EQ(counter.committed, run.stats.accepted_steps + 1);
  // Without output_times every point with the law is a row.
  EXPECT_EQ(counter.points, run.stats.output_points);
  EXPECT_EQ(counter.finished, 1);
  EXPECT_EQ(counter.out_of_order, 0);
  EXPECT_EQ(counter.outside_step, 0);
  EXPECT_EQ(lo.accepted, run.stats.accepted_steps);  // the run with the observer is the same run

  // Sampled: a commit per gain update, every one of them (t0's included).
  o.control.mode = ControlMode::kSampled;
  o.control.period = 0.05;
  const sdre::Run sampled = Simulate(model, SdreSpec{}, o);
  Counter held;
  RunWith(model, o, held);
  EXPECT_EQ(held.accepted, sampled.stats.accepted_steps);
  EXPECT_EQ(held.committed, sampled.stats.gain_updates);
  EXPECT_EQ(held.committed, static_cast<long>(sampled.update_times.size()));
  EXPECT_EQ(held.out_of_order, 0);

  // Triggered: the same, with steps cut at the located crossings.
  o.control.mode = ControlMode::kTriggered;
  o.control.period = 0.0;
  o.control.triggers.state = 0.1;
  const sdre::Run triggered = Simulate(model, SdreSpec{}, o);
  Counter events;
  RunWith(model, o, events);
  EXPECT_GT(triggered.stats.gain_updates, 1);
  EXPECT_EQ(events.accepted, triggered.stats.accepted_steps);
  EXPECT_EQ(events.committed, triggered.stats.gain_updates);
  EXPECT_EQ(events.out_of_order, 0);
}

TEST(LoopObservers, FiguresAccumulateTheRunningCostTheLoopKept) {
  const Model model = PaperModel();
  sdre::Run run = Simulate(model, SdreSpec{}, PaperOptions());
  ASSERT_EQ(run.running.size(), run.t.size());
  // The kept series is x'Qx + u'Ru at each row (Q = I, R = 1 for the paper's model).
  for (std::size_t k = 0; k < run.t.size(); k += 7) {
    const double rate = run.x[k].squaredNorm() + run.u[k].squaredNorm();
    EXPECT_NEAR(run.running[k], rate, 1e-14 * (1.0 + rate)) << k;
  }
  // The figures read it rather than evaluating the model again: a doubled series doubles them.
  const std::vector<double> once = AccumulatedCost(model, run);
  EXPECT_NEAR(once.back(), run.cost_trapz, 1e-12 * run.cost_trapz);
  for (double& r : run.running) r *= 2.0;
  const std::vector<double> twice = AccumulatedCost(model, run);
  for (std::size_t k = 0; k < once.size(); ++k) EXPECT_EQ(twice[k], 2.0 * once[k]) << k;
}

TEST(LoopObservers, TheToleranceCheckAsksTheRegistryForTheSameControllerTighter) {
  // irl_sdre: its learning budget bounded by three times the checked run's samples, plus 1e5.
  IrlSdreSpec irl = IrlSdreSpec::ScenarioDefaults();
  irl.max_rollout_samples = 1e9;
  const ControllerEntry* entry = FindController(IrlSdreSpec::kName);
  ASSERT_NE(entry, nullptr);
  ASSERT_NE(entry->tighter, nullptr);
  const std::vector<Diagnostic> report = {{"irl_rollout_samples", 2000.0}};
  const ControllerSpec checked = entry->tighter(irl, report);
  EXPECT_EQ(std::get<IrlSdreSpec>(checked).max_rollout_samples, 3.0 * 2000.0 + 1e5);
  // A budget already below that stays; a run that reported no samples leaves it as it is.
  irl.max_rollout_samples = 5000.0;
  EXPECT_EQ(std::get<IrlSdreSpec>(entry->tighter(irl, report)).max_rollout_samples, 5000.0);
  irl.max_rollout_samples = 1e9;
  EXPECT_EQ(std::get<IrlSdreSpec>(entry->tighter(irl, {})).max_rollout_samples, 1e9);
  // Every controller has the hook; the others are themselves.
  for (const ControllerEntry& e : Controllers()) EXPECT_NE(e.tighter, nullptr) << e.name;
  const ControllerSpec sdre = FindController(SdreSpec::kName)->tighter(SdreSpec{}, report);
  EXPECT_TRUE(std::holds_alternative<SdreSpec>(sdre));
}

}  // namespace
}  // namespace sdre
