// The ordered Schur and QZ forms under the general CARE (LAPACK's dgees / dgges with the
// stable-first selection, whose reordering is dtrsen / dtgsen) for Hamiltonians of 1 .. 32 states
// (order 2 .. 64) and the extended pencils of the same problems.
//
//   build/benchmarks/reorder_benchmark --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
//
// Until issue 24 SolveCare took these below order 64 from Eigen's RealSchur / RealQZ and
// adjacent-block swaps written by hand. This benchmark, at commit 6c342c0 (where it still timed
// both, BM_SchurEigen / BM_QzEigen beside these rows), measured LAPACK faster at every order from
// 2 to 64, with the same stable subspaces; the hand-written code went (docs/architecture.md, "The
// ordered Schur forms", has the numbers). The machines are shared and noisy: BM_Baseline (the RK4
// loop of paper_benchmark.cpp) runs in the same process, so quote each row as its ratio to it.
// The answers are checked once per size before the timing (counters): `subspace` is the distance
// ||P1 - P2||_F of the orthogonal projectors onto the computed stable subspace and onto the span of
// the stable eigenvectors (Eigen's EigenSolver, of H or of Er^-1 Ar), `residual` the relative CARE
// residual of X = U21 U11^-1 (no Newton refinement), `selected` 1 when n eigenvalues were selected.
#include <benchmark/benchmark.h>

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>

#include <cmath>
#include <random>

#include "baseline.hpp"  // BM_Baseline, the same as the other benchmark programs'
#include "linalg/lapack.hpp"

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

// The orthogonal projector onto the span of M's eigenvectors of eigenvalues with Re < 0.
MatrixXd StableProjector(const MatrixXd& M) {
  Eigen::EigenSolver<MatrixXd> es(M);
  const Eigen::Index n = M.rows();
  Eigen::MatrixXcd V(n, n);
  Eigen::Index k = 0;
  for (Eigen::Index j = 0; j < n; ++j)
    if (es.eigenvalues()(j).real() < 0.0) V.col(k++) = es.eigenvectors().col(j);
  Eigen::HouseholderQR<Eigen::MatrixXcd> qr(V.leftCols(k));
  const Eigen::MatrixXcd U = qr.householderQ() * Eigen::MatrixXcd::Identity(n, k);
  return (U * U.adjoint()).real();
}

void Check(benchmark::State& state, const Problem& p, const MatrixXd& M, const MatrixXd& U, int n_selected) {
  const Eigen::Index n = p.A.rows();
  state.counters["selected"] = n_selected == n;
  state.counters["subspace"] = (U.leftCols(n) * U.leftCols(n).transpose() - StableProjector(M)).norm();
  state.counters["residual"] = Residual(p, U);
}

void BM_Schur(benchmark::State& state) {
  const Problem p = MakeProblem(static_cast<int>(state.range(0)));
  const sdre::detail::OrderedSchur once = sdre::detail::StableFirstSchur(p.H);
  if (!once.converged) state.SkipWithError("dgees failed");
  Check(state, p, p.H, once.U, once.n_selected);
  for (auto _ : state) {
    sdre::detail::OrderedSchur s = sdre::detail::StableFirstSchur(p.H);
    benchmark::DoNotOptimize(s.U.data());
  }
}

void BM_Qz(benchmark::State& state) {
  const Problem p = MakeProblem(static_cast<int>(state.range(0)));
  const sdre::detail::OrderedQz once = sdre::detail::StableFirstQz(p.Ar, p.Er);
  if (!once.converged) state.SkipWithError("dgges failed");
  Check(state, p, p.Er.partialPivLu().solve(p.Ar), once.Z, once.n_selected);
  for (auto _ : state) {
    sdre::detail::OrderedQz q = sdre::detail::StableFirstQz(p.Ar, p.Er);
    benchmark::DoNotOptimize(q.Z.data());
  }
}

// States 1 .. 32 (order 2 .. 64), denser at the small end where the choice could go either way.
void States(benchmark::internal::Benchmark* b) {
  for (int n : {1, 2, 3, 4, 5, 6, 8, 10, 12, 16, 20, 24, 28, 32}) b->Arg(n);
}

}  // namespace

BENCHMARK(BM_Schur)->Apply(States);
BENCHMARK(BM_Qz)->Apply(States);
BENCHMARK_MAIN();
