// Speed of the paper's experiment: one CARE solve on the paper's 2 x 2 problem, and each row of
// `sdre paper` (integration plus trapz post-processing, the work the paper timed; the true-cost
// pass is left out as in the paper's timing).
//
//   build/benchmarks/paper_benchmark --benchmark_repetitions=10 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <sdre/io/scenario.hpp>
#include <sdre/linalg/care.hpp>
#include <sdre/sim/simulate.hpp>

namespace {

void BM_CarePaper2x2(benchmark::State& state) {
  const sdre::Model model = sdre::PaperModel();
  const sdre::SdcMatrices s = model.Evaluate(Eigen::Vector2d(3.0, 1.0));
  for (auto _ : state) {
    sdre::CareResult r = sdre::SolveCare(s.A, s.B, s.Q, s.R);
    benchmark::DoNotOptimize(r.P.data());
  }
}
BENCHMARK(BM_CarePaper2x2);

void RunRow(benchmark::State& state, const sdre::ControllerSpec& spec) {
  sdre::Scenario sc = sdre::PaperScenario(1);
  sc.sim.tolerance_check = false;
  for (auto _ : state) {
    sdre::Run run = sdre::Simulate(sc.model, spec, sc.sim);
    benchmark::DoNotOptimize(run.cost_trapz);
  }
}

void BM_PaperRowSdre(benchmark::State& state) { RunRow(state, sdre::SdreSpec{}); }
void BM_PaperRowIrlSdre(benchmark::State& state) { RunRow(state, sdre::IrlSdreSpec{}); }
void BM_PaperRowUncontrolled(benchmark::State& state) { RunRow(state, sdre::UncontrolledSpec{}); }
BENCHMARK(BM_PaperRowSdre)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PaperRowIrlSdre)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PaperRowUncontrolled)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
