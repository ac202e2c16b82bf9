// The SDRE row of the paper on the compiled C++ model against the same model read from
// scenarios/paper.toml (expressions evaluated by muParser), and the two parts of an expression
// model's cost: making an evaluator (binding: every evaluator, so every simulation, needs one) and
// one evaluation of A, B, Q, R through it. Quote each as its ratio to BM_Baseline of the same run
// (baseline.hpp); the expression row should stay within 1.15x of the compiled row.
//
//   build/benchmarks/model_benchmark --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
//       --benchmark_enable_random_interleaving=true
#include <benchmark/benchmark.h>

#include <sdre/io/scenario.hpp>
#include <sdre/sim/simulate.hpp>

#include "baseline.hpp"  // BM_Baseline, the same as the other benchmark programs'

namespace {

void RunSdre(benchmark::State& state, const sdre::Scenario& sc) {
  sdre::SimOptions sim = sc.sim;
  sim.tolerance_check = false;
  for (auto _ : state) {
    sdre::Run run = sdre::Simulate(sc.model, sdre::SdreSpec{}, sim);
    benchmark::DoNotOptimize(run.cost_trapz);
  }
}

// A, B, Q, R at one state through an evaluator made once: the cost per right-hand side.
void Sdc(benchmark::State& state, const sdre::Model& m) {
  sdre::ModelEvaluator ev(m);
  Eigen::Vector2d x(0.7, -0.3);
  for (auto _ : state) {
    benchmark::DoNotOptimize(ev.Sdc(0.0, x).A.data());
    benchmark::ClobberMemory();
  }
}

// A fresh evaluator for the model: what every simulation pays once.
void Bind(benchmark::State& state, const sdre::Model& m) {
  for (auto _ : state) {
    sdre::ModelEvaluator ev(m);
    benchmark::DoNotOptimize(&ev);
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
void BM_SdcCompiledModel(benchmark::State& state) { Sdc(state, sdre::PaperModel()); }
void BM_SdcExpressionModel(benchmark::State& state) { Sdc(state, sdre::BuiltinPaperScenario().model); }
void BM_BindCompiledModel(benchmark::State& state) { Bind(state, sdre::PaperModel()); }
void BM_BindExpressionModel(benchmark::State& state) { Bind(state, sdre::BuiltinPaperScenario().model); }
BENCHMARK(BM_SdreRowCompiledModel)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_SdreRowExpressionModel)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_EvaluateCompiledModel);
BENCHMARK(BM_EvaluateExpressionModel);
BENCHMARK(BM_SdcCompiledModel);
BENCHMARK(BM_SdcExpressionModel);
BENCHMARK(BM_BindCompiledModel);
BENCHMARK(BM_BindExpressionModel);

}  // namespace

BENCHMARK_MAIN();
