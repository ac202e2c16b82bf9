// Speed of the paper's experiment: one CARE solve on the paper's 2 x 2 problem (through SolveCare
// and through the allocation-free CareSolver the SDRE controller uses), and each row of
// `sdre paper` (the whole simulation: set-up, integration, the outputs and the trapz cost; the
// tolerance check is off, as the paper timed one run).
//
//   build/benchmarks/paper_benchmark --benchmark_repetitions=10 --benchmark_report_aggregates_only=true
//
// The machines are shared and noisy, so BM_Baseline (baseline.hpp) times a fixed piece of plain
// arithmetic in the same run: quote each row as its ratio to the baseline (scripts/bench.sh does).
// The counter `allocs` is the number of heap allocations per iteration (this program interposes
// glibc's malloc family, which both operator new and Eigen's allocator use); `allocs_per_step`
// for the SDRE row is what a longer run adds per accepted step (the hot path's allocations: the
// goal is 0; tests/allocations/ asserts it).
#include <benchmark/benchmark.h>

#include <sdre/io/scenario.hpp>
#include <sdre/linalg/care.hpp>
#include <sdre/sim/simulate.hpp>

#include <atomic>
#include <cstddef>

#include "baseline.hpp"

namespace {

std::atomic<long> g_allocations{0};

}  // namespace

// glibc's own entry points, under the names it exports for interposers.
extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t count, std::size_t size);
void* __libc_realloc(void* p, std::size_t size);
void* __libc_memalign(std::size_t alignment, std::size_t size);

void* malloc(std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(size);
}
void* calloc(std::size_t count, std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_calloc(count, size);
}
void* realloc(void* p, std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_realloc(p, size);
}
void* aligned_alloc(std::size_t alignment, std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_memalign(alignment, size);
}
}

namespace {

// Allocations made by f().
template <typename F>
long AllocationsOf(F&& f) {
  const long before = g_allocations.load();
  f();
  return g_allocations.load() - before;
}

void BM_CarePaper2x2(benchmark::State& state) {
  const sdre::Model model = sdre::PaperModel();
  const sdre::SdcMatrices s = model.Evaluate(Eigen::Vector2d(3.0, 1.0));
  for (auto _ : state) {
    sdre::CareResult r = sdre::SolveCare(s.A, s.B, s.Q, s.R);
    benchmark::DoNotOptimize(r.P.data());
  }
  state.counters["allocs"] = static_cast<double>(AllocationsOf([&] {
    sdre::CareResult r = sdre::SolveCare(s.A, s.B, s.Q, s.R);
    benchmark::DoNotOptimize(r.P.data());
  }));
}
BENCHMARK(BM_CarePaper2x2);

void BM_CareSolverPaper2x2(benchmark::State& state) {
  const sdre::Model model = sdre::PaperModel();
  const sdre::SdcMatrices s = model.Evaluate(Eigen::Vector2d(3.0, 1.0));
  sdre::CareSolver solver(2, 1);
  for (auto _ : state) {
    const sdre::CareResult& r = solver.Solve(s.A, s.B, s.Q, s.R);
    benchmark::DoNotOptimize(r.K.data());
  }
  state.counters["allocs"] = static_cast<double>(AllocationsOf([&] {
    const sdre::CareResult& r = solver.Solve(s.A, s.B, s.Q, s.R);
    benchmark::DoNotOptimize(r.K.data());
  }));
}
BENCHMARK(BM_CareSolverPaper2x2);

void RunRow(benchmark::State& state, const sdre::ControllerSpec& spec) {
  sdre::Scenario sc = sdre::PaperScenario(1);
  sc.sim.tolerance_check = false;
  for (auto _ : state) {
    sdre::Run run = sdre::Simulate(sc.model, spec, sc.sim);
    benchmark::DoNotOptimize(run.cost_trapz);
  }
  auto once = [&](const sdre::SimOptions& o) {
    sdre::Run run = sdre::Simulate(sc.model, spec, o);
    benchmark::DoNotOptimize(run.cost_trapz);
    return run.stats.accepted_steps;
  };
  const long allocs = AllocationsOf([&] { once(sc.sim); });
  state.counters["allocs"] = static_cast<double>(allocs);
  if (std::holds_alternative<sdre::SdreSpec>(spec)) {
    // A run twice as long (to t = 20, the state at rest): what the extra accepted steps allocate.
    sdre::SimOptions longer = sc.sim;
    longer.t_final = 20.0;
    const long extra_steps = once(longer) - once(sc.sim);
    const long extra = AllocationsOf([&] { once(longer); }) - allocs;
    state.counters["allocs_per_step"] = extra_steps > 0 ? static_cast<double>(extra) / extra_steps : 0.0;
  }
}

void BM_PaperRowSdre(benchmark::State& state) { RunRow(state, sdre::SdreSpec{}); }
void BM_PaperRowIrlSdre(benchmark::State& state) { RunRow(state, sdre::IrlSdreSpec{}); }
void BM_PaperRowUncontrolled(benchmark::State& state) { RunRow(state, sdre::UncontrolledSpec{}); }
// IRL-SDRE with the real-time learners (3 iterations per request, warm started).
sdre::IrlSdreSpec Learner(sdre::IrlLearner learner) {
  sdre::IrlSdreSpec s;
  s.learner = learner;
  return s;
}
void BM_PaperRowIrlKnownB(benchmark::State& state) { RunRow(state, Learner(sdre::IrlLearner::kKnownB)); }
void BM_PaperRowIrlModelFree(benchmark::State& state) { RunRow(state, Learner(sdre::IrlLearner::kModelFree)); }
// The 4-state cart-pole of scenarios/cart_pole.toml (an expression model): SDRE and known_b.
void CartPoleRow(benchmark::State& state, bool learned) {
  sdre::Scenario sc = sdre::LoadScenario(SDRE_SCENARIO_DIR "/cart_pole.toml");
  sc.sim.tolerance_check = false;
  sdre::ControllerSpec spec = sdre::SdreSpec{};
  if (learned) spec = Learner(sdre::IrlLearner::kKnownB);
  for (auto _ : state) {
    sdre::Run run = sdre::Simulate(sc.model, spec, sc.sim);
    benchmark::DoNotOptimize(run.cost_trapz);
  }
}
void BM_CartPoleRowSdre(benchmark::State& state) { CartPoleRow(state, false); }
void BM_CartPoleRowIrlKnownB(benchmark::State& state) { CartPoleRow(state, true); }
BENCHMARK(BM_CartPoleRowSdre)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_CartPoleRowIrlKnownB)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PaperRowSdre)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PaperRowIrlSdre)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PaperRowIrlKnownB)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PaperRowIrlModelFree)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PaperRowUncontrolled)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
