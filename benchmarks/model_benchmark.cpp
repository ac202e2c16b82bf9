// The SDRE row of the paper on the compiled C++ model against the same model read from
// scenarios/paper.toml (expressions evaluated by muParser). Issue: the expression model within
// 3x of the compiled one.
//
//   build/benchmarks/model_benchmark --benchmark_repetitions=10 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <sdre/io/scenario.hpp>
#include <sdre/sim/simulate.hpp>

namespace {

void RunSdre(benchmark::State& state, const sdre::Scenario& sc) {
  sdre::SimOptions sim = sc.sim;
  sim.tolerance_check = false;
  for (auto _ : state) {
    sdre::Run run = sdre::Simulate(sc.model, sdre::SdreSpec{}, sim);
    benchmark::DoNotOptimize(run.cost_trapz);
  }
}

void BM_SdreRowCompiledModel(benchmark::State& state) { RunSdre(state, sdre::PaperScenario()); }
void BM_SdreRowExpressionModel(benchmark::State& state) { RunSdre(state, sdre::BuiltinPaperScenario()); }
void BM_EvaluateCompiledModel(benchmark::State& state) {
  const sdre::Model m = sdre::PaperModel();
  const Eigen::Vector2d x(0.7, -0.3);
  for (auto _ : state) benchmark::DoNotOptimize(m.Evaluate(x).A.data());
}
void BM_EvaluateExpressionModel(benchmark::State& state) {
  const sdre::Model m = sdre::BuiltinPaperScenario().model;
  const Eigen::Vector2d x(0.7, -0.3);
  for (auto _ : state) benchmark::DoNotOptimize(m.Evaluate(x).A.data());
}
BENCHMARK(BM_SdreRowCompiledModel)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_SdreRowExpressionModel)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_EvaluateCompiledModel);
BENCHMARK(BM_EvaluateExpressionModel);

}  // namespace

BENCHMARK_MAIN();
