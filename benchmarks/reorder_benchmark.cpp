// The ordered Schur and QZ forms under the general CARE, both ways, on the same matrices: the
// Eigen-based ones (Eigen's RealSchur / RealQZ and adjacent-block swaps written by hand, which
// SolveCare used below order 64 until issue 24) against LAPACK's (dgees / dgges with the
// stable-first selection, whose reordering is dtrsen / dtgsen), for Hamiltonians of 1 .. 32
// states (order 2 .. 64) and the extended pencils of the same problems.
//
//   build/benchmarks/reorder_benchmark --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
//
// The machines are shared and noisy: BM_Baseline (the RK4 loop of paper_benchmark.cpp) runs in
// the same process, so quote each row as its ratio to it. The answers are compared once per size
// before the timing (counters of the LAPACK rows): `subspace` is ||P_lapack - P_eigen||_F for the
// orthogonal projectors onto the two stable subspaces, `residual_lapack` and `residual_eigen` the
// relative CARE residual of X = U21 U11^-1 from each basis (no Newton refinement), `selected` 1
// when both selected n eigenvalues.
#include <benchmark/benchmark.h>

#include <Eigen/Dense>

#include <cmath>
#include <random>

#include "linalg/lapack.hpp"
#include "linalg/qz_reorder.hpp"
#include "linalg/schur_reorder.hpp"

namespace {

using Eigen::MatrixXd;

struct Problem {
  MatrixXd A, B, Q, R, G;
  MatrixXd H;       ///< the Hamiltonian [A, -G; -Q, -A'], order 2n
  MatrixXd Ar, Er;  ///< the extended pencil compressed to order 2n (as SolvePencilScaled, s = 1)
};

// A random, B random with m = max(1, n/4) inputs, Q = I, R = I (care_benchmark.cpp's problems).
Problem MakeProblem(int n) {
  std::mt19937_64 gen(20261212 + n);
  std::normal_distribution<double> nd;
  const int m = std::max(1, n / 4);
  Problem p;
  p.A.resize(n, n);
  p.B.resize(n, m);
  for (Eigen::Index i = 0; i < p.A.size(); ++i) p.A.data()[i] = nd(gen) / std::sqrt(double(n));
  for (Eigen::Index i = 0; i < p.B.size(); ++i) p.B.data()[i] = nd(gen);
  p.Q = MatrixXd::Identity(n, n);
  p.R = MatrixXd::Identity(m, m);
  p.G = p.B * p.B.transpose();
  p.H.resize(2 * n, 2 * n);
  p.H << p.A, -p.G, -p.Q, -p.A.transpose();
  const int N = 2 * n + m;
  MatrixXd L = MatrixXd::Zero(N, 2 * n);
  L.topLeftCorner(n, n) = p.A;
  L.block(n, 0, n, n) = -p.Q;
  L.block(n, n, n, n) = -p.A.transpose();
  L.bottomRightCorner(m, n) = p.B.transpose();
  MatrixXd W = MatrixXd::Zero(N, m);
  W.topRows(n) = p.B;
  W.bottomRows(m) = p.R;
  Eigen::HouseholderQR<MatrixXd> qr(W);
  const MatrixXd Qt = qr.householderQ().transpose() * MatrixXd::Identity(N, N);
  p.Ar = Qt.bottomRows(2 * n) * L;
  p.Er = Qt.bottomRows(2 * n).leftCols(2 * n);
  return p;
}

// The relative CARE residual of X = U21 U11^-1 (CareResult::residual's measure).
double Residual(const Problem& p, const MatrixXd& U) {
  const Eigen::Index n = p.A.rows();
  MatrixXd X = U.topLeftCorner(n, n).transpose().partialPivLu().solve(U.bottomLeftCorner(n, n).transpose()).transpose();
  X = 0.5 * (X + X.transpose()).eval();
  const MatrixXd AtX = p.A.transpose() * X, XGX = X * p.G * X;
  return (AtX + AtX.transpose() - XGX + p.Q).norm() / (2 * AtX.norm() + XGX.norm() + p.Q.norm());
}

double ProjectorDistance(const MatrixXd& U1, const MatrixXd& U2, Eigen::Index k) {
  return (U1.leftCols(k) * U1.leftCols(k).transpose() - U2.leftCols(k) * U2.leftCols(k).transpose()).norm();
}

void BM_Baseline(benchmark::State& state) {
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

void BM_SchurEigen(benchmark::State& state) {
  const Problem p = MakeProblem(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    sdre::detail::OrderedSchur s = sdre::detail::EigenStableFirstSchur(p.H);
    benchmark::DoNotOptimize(s.U.data());
  }
}

void BM_SchurLapack(benchmark::State& state) {
  const Problem p = MakeProblem(static_cast<int>(state.range(0)));
  const Eigen::Index n = p.A.rows();
  sdre::detail::OrderedSchur lapack;
  if (!sdre::detail::LapackStableFirstSchur(p.H, lapack)) state.SkipWithError("dgees failed");
  const sdre::detail::OrderedSchur eigen = sdre::detail::EigenStableFirstSchur(p.H);
  state.counters["selected"] = lapack.n_selected == n && eigen.n_selected == n;
  state.counters["subspace"] = ProjectorDistance(lapack.U, eigen.U, n);
  state.counters["residual_lapack"] = Residual(p, lapack.U);
  state.counters["residual_eigen"] = Residual(p, eigen.U);
  for (auto _ : state) {
    sdre::detail::OrderedSchur s;
    benchmark::DoNotOptimize(sdre::detail::LapackStableFirstSchur(p.H, s));
    benchmark::DoNotOptimize(s.U.data());
  }
}

void BM_QzEigen(benchmark::State& state) {
  const Problem p = MakeProblem(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    sdre::detail::OrderedQz q = sdre::detail::EigenStableFirstQz(p.Ar, p.Er);
    benchmark::DoNotOptimize(q.Z.data());
  }
}

void BM_QzLapack(benchmark::State& state) {
  const Problem p = MakeProblem(static_cast<int>(state.range(0)));
  const Eigen::Index n = p.A.rows();
  sdre::detail::OrderedQz lapack;
  if (!sdre::detail::LapackStableFirstQz(p.Ar, p.Er, lapack)) state.SkipWithError("dgges failed");
  const sdre::detail::OrderedQz eigen = sdre::detail::EigenStableFirstQz(p.Ar, p.Er);
  state.counters["selected"] = lapack.n_selected == n && eigen.n_selected == n && eigen.converged;
  state.counters["subspace"] = ProjectorDistance(lapack.Z, eigen.Z, n);
  state.counters["residual_lapack"] = Residual(p, lapack.Z);
  state.counters["residual_eigen"] = Residual(p, eigen.Z);
  for (auto _ : state) {
    sdre::detail::OrderedQz q;
    benchmark::DoNotOptimize(sdre::detail::LapackStableFirstQz(p.Ar, p.Er, q));
    benchmark::DoNotOptimize(q.Z.data());
  }
}

// States 1 .. 32 (order 2 .. 64), denser at the small end where the choice could go either way.
void States(benchmark::internal::Benchmark* b) {
  for (int n : {1, 2, 3, 4, 5, 6, 8, 10, 12, 16, 20, 24, 28, 32}) b->Arg(n);
}

}  // namespace

BENCHMARK(BM_Baseline);
BENCHMARK(BM_SchurEigen)->Apply(States);
BENCHMARK(BM_SchurLapack)->Apply(States);
BENCHMARK(BM_QzEigen)->Apply(States);
BENCHMARK(BM_QzLapack)->Apply(States);
BENCHMARK_MAIN();
