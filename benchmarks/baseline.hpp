#pragma once
// BM_Baseline: a fixed piece of plain arithmetic, independent of the library (20,000 RK4 steps of
// the linear 2 x 2 system x' = M x, written out), registered in every benchmark program that
// includes this header. The machines are shared and noisy, so every benchmark is quoted as its
// ratio to BM_Baseline of the same process run (scripts/bench.sh; benchmarks/expected.json).
#include <benchmark/benchmark.h>

namespace sdre::bench {

inline void BM_Baseline(benchmark::State& state) {
  for (auto _ : state) {
    double x1 = 1.0, x2 = 0.0;
    const double h = 1e-3, a = -0.5, b = 1.0, c = -1.0, d = -0.3;
    for (int k = 0; k < 20000; ++k) {
      const double k1a = a * x1 + b * x2, k1b = c * x1 + d * x2;
      const double y1 = x1 + 0.5 * h * k1a, y2 = x2 + 0.5 * h * k1b;
      const double k2a = a * y1 + b * y2, k2b = c * y1 + d * y2;
      const double z1 = x1 + 0.5 * h * k2a, z2 = x2 + 0.5 * h * k2b;
      const double k3a = a * z1 + b * z2, k3b = c * z1 + d * z2;
      const double w1 = x1 + h * k3a, w2 = x2 + h * k3b;
      const double k4a = a * w1 + b * w2, k4b = c * w1 + d * w2;
      x1 += h / 6.0 * (k1a + 2.0 * k2a + 2.0 * k3a + k4a);
      x2 += h / 6.0 * (k1b + 2.0 * k2b + 2.0 * k3b + k4b);
    }
    benchmark::DoNotOptimize(x1);
    benchmark::DoNotOptimize(x2);
  }
}
BENCHMARK(BM_Baseline)->Unit(benchmark::kMicrosecond);

}  // namespace sdre::bench
