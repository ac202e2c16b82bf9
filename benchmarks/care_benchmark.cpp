// Per-solve time of SolveCare against SLICOT's SB02MD (Schur method, SCAL = 'G') on random
// stabilizable problems (fixed seed), and the fast paths for n = 1 and n = 2. The extended-pencil
// method (CareMethod::kPencil) against SLICOT's SB02OD on the same problems.
//
//   build/benchmarks/care_benchmark --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
//
// SB02MD is given G = B R^-1 B' formed once outside the timing loop (it takes G); ours takes
// B and R and forms G itself, inside the loop.
//
// CAREX example 20 (n = 421, m = 211; tests/data/carex20.txt) both ways:
//   build/benchmarks/care_benchmark --benchmark_filter=Carex20 --benchmark_repetitions=5 \
//     --benchmark_report_aggregates_only=true
// SB02MD fails on it (INFO = 3: the real Schur form of the Hamiltonian could not be ordered), so
// its time is that of its Schur form and the attempt to order it, without the solve that would
// follow; the counter `stabilizing` says whether a solver returned a stabilizing X.
//
// BM_Baseline (baseline.hpp) is registered here too: a ratio is taken to the baseline of the same
// process run (scripts/bench.sh).
#include <benchmark/benchmark.h>

#include <sdre/linalg/care.hpp>

#include <random>
#include <string>

#include "baseline.hpp"
#include "peer/slicot.hpp"
#include "support/carex20_data.hpp"

namespace {

struct Problem {
  Eigen::MatrixXd A, B, Q, R, G;
};

// A random, B random with m = max(1, n/4) inputs, Q = I, R = I: stabilizable with probability 1.
Problem RandomProblem(int n) {
  std::mt19937_64 gen(20261212 + n);
  std::normal_distribution<double> nd;
  const int m = std::max(1, n / 4);
  Problem p{Eigen::MatrixXd(n, n), Eigen::MatrixXd(n, m), Eigen::MatrixXd::Identity(n, n),
            Eigen::MatrixXd::Identity(m, m), {}};
  for (Eigen::Index i = 0; i < p.A.size(); ++i) p.A.data()[i] = nd(gen) / std::sqrt(double(n));
  for (Eigen::Index i = 0; i < p.B.size(); ++i) p.B.data()[i] = nd(gen);
  p.G = p.B * p.B.transpose();
  return p;
}

void BM_SolveCareSchur(benchmark::State& state) {
  const Problem p = RandomProblem(static_cast<int>(state.range(0)));
  sdre::CareOptions o;
  o.method = sdre::CareMethod::kSchur;
  for (auto _ : state) {
    sdre::CareResult r = sdre::SolveCare(p.A, p.B, p.Q, p.R, o);
    if (!r.ok()) state.SkipWithError(r.message.c_str());
    benchmark::DoNotOptimize(r.P.data());
  }
}

void BM_Sb02md(benchmark::State& state) {
  const Problem p = RandomProblem(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    sdre::peer::PeerResult r = sdre::peer::SolveWithSb02md(p.A, p.G, p.Q);
    if (!r.stabilizing) state.SkipWithError(r.message.c_str());
    benchmark::DoNotOptimize(r.X.data());
  }
}

void BM_SolveCarePencil(benchmark::State& state) {
  const Problem p = RandomProblem(static_cast<int>(state.range(0)));
  sdre::CareOptions o;
  o.method = sdre::CareMethod::kPencil;
  for (auto _ : state) {
    sdre::CareResult r = sdre::SolveCare(p.A, p.B, p.Q, p.R, o);
    if (!r.ok()) state.SkipWithError(r.message.c_str());
    benchmark::DoNotOptimize(r.P.data());
  }
}

void BM_Sb02od(benchmark::State& state) {
  const Problem p = RandomProblem(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    sdre::peer::PeerResult r = sdre::peer::SolveWithSb02od(p.A, p.B, p.Q, p.R);
    if (!r.stabilizing) state.SkipWithError(r.message.c_str());
    benchmark::DoNotOptimize(r.X.data());
  }
}

const sdre::testdata::Carex20& Carex20() {
  static const sdre::testdata::Carex20 c = sdre::testdata::ReadCarex20(std::string(SDRE_TEST_DATA_DIR) + "/carex20.txt");
  return c;
}

void BM_Carex20Sdre(benchmark::State& state) {
  const auto& c = Carex20();
  double ok = 0.0;
  for (auto _ : state) {
    sdre::CareResult r = sdre::SolveCare(c.A, c.B, c.Q, c.R);
    ok = r.ok() ? 1.0 : 0.0;
    benchmark::DoNotOptimize(r.P.data());
  }
  state.counters["stabilizing"] = ok;
}

void BM_Carex20Sb02md(benchmark::State& state) {
  const auto& c = Carex20();
  const Eigen::MatrixXd G = c.B * c.R.llt().solve(c.B.transpose());
  double ok = 0.0;
  for (auto _ : state) {
    sdre::peer::PeerResult r = sdre::peer::SolveWithSb02md(c.A, G, c.Q);
    ok = r.stabilizing ? 1.0 : 0.0;
    benchmark::DoNotOptimize(r.X.data());
  }
  state.counters["stabilizing"] = ok;
}

void BM_SolveCareFastPath(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const Problem p = RandomProblem(n);
  for (auto _ : state) {
    sdre::CareResult r = sdre::SolveCare(p.A, p.B, p.Q, p.R);
    if (r.method != sdre::CareMethod::kClosedForm) state.SkipWithError("the closed form was not used");
    benchmark::DoNotOptimize(r.P.data());
  }
}

BENCHMARK(BM_SolveCareSchur)->Arg(2)->Arg(4)->Arg(10)->Arg(50)->Arg(100)->Arg(200)->Arg(400)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Sb02md)->Arg(2)->Arg(4)->Arg(10)->Arg(50)->Arg(100)->Arg(200)->Arg(400)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_SolveCarePencil)->Arg(2)->Arg(4)->Arg(10)->Arg(50)->Arg(100)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Sb02od)->Arg(2)->Arg(4)->Arg(10)->Arg(50)->Arg(100)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Carex20Sdre)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_Carex20Sb02md)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_SolveCareFastPath)->Arg(1)->Arg(2);

}  // namespace

BENCHMARK_MAIN();
