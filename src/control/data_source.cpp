#include <sdre/control/data_source.hpp>

#include <algorithm>
#include <stdexcept>
#include <vector>
#include <string>

namespace sdre {
namespace {

// x'Mx for small dynamic sizes without temporaries (this runs once per sample).
double QuadForm(const Eigen::MatrixXd& M, const double* x, Eigen::Index n) {
  double s = 0.0;
  for (Eigen::Index j = 0; j < n; ++j) {
    double col = 0.0;
    for (Eigen::Index i = 0; i < n; ++i) col += M(i, j) * x[i];
    s += col * x[j];
  }
  return s;
}

}  // namespace

std::optional<double> RunningCostIntegral(const Rollout& r, const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R,
                                          double ts, IrlQuadrature quadrature) {
  const Eigen::Index steps = r.U.cols();  // Nt - 1
  const Eigen::Index n = r.X.rows(), m = r.U.rows();
  auto cost = [&](Eigen::Index k, Eigen::Index ku) {
    return QuadForm(Q, r.X.data() + k * n, n) + QuadForm(R, r.U.data() + ku * m, m);
  };
  double sum = 0.0;
  switch (quadrature) {
    case IrlQuadrature::kPaperTrapz: {
      // trapz over r_0 .. r_{Nt-2}: the reference code leaves out [T - Ts, T]
      double prev = cost(0, 0);
      for (Eigen::Index k = 0; k + 1 < steps; ++k) {
        const double next = cost(k + 1, k + 1);
        sum += 0.5 * ts * (prev + next);
        prev = next;
      }
      return sum;
    }
    case IrlQuadrature::kTrapz: {
      double prev = cost(0, 0);
      for (Eigen::Index k = 0; k < steps; ++k) {
        const double next = cost(k + 1, std::min(k + 1, steps - 1));
        sum += 0.5 * ts * (prev + next);
        prev = next;
      }
      return sum;
    }
    case IrlQuadrature::kSource:
      return r.integral;
  }
  return sum;
}

bool DataSource::CollectBatch(const Eigen::MatrixXd& K, double ts, const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R,
                              IrlQuadrature quadrature, RolloutBatch& batch) const {
  const Eigen::Index rollouts = batch.x0.cols(), m = K.rows();
  const Eigen::Index steps = batch.noise.cols() / std::max<Eigen::Index>(rollouts, 1);
  for (Eigen::Index r = 0; r < rollouts; ++r) {
    const Rollout roll =
        Collect(K, batch.x0.col(r), batch.noise.block(0, r * steps, m, steps), ts, Q, R);
    const std::optional<double> integral = RunningCostIntegral(roll, Q, R, ts, quadrature);
    if (!integral) return false;
    batch.x0.col(r) = roll.X.col(0);  // where it really started (a source may ignore x0)
    batch.x_end.col(r) = roll.X.col(roll.X.cols() - 1);
    batch.cost(r) = *integral;
  }
  return true;
}

Rollout EulerLocalModel::Collect(const Eigen::MatrixXd& K, const Eigen::VectorXd& x0,
                                 const Eigen::MatrixXd& noise, double ts, const Eigen::MatrixXd&,
                                 const Eigen::MatrixXd&) const {
  const Eigen::Index steps = noise.cols(), n = x0.size(), m = K.rows();
  Rollout r;
  r.X.resize(n, steps + 1);
  r.U.resize(m, steps);
  r.X.col(0) = x0;
  // Plain loops: at the sizes IRL-SDRE lives on (n, m of a few) they beat Eigen's dynamic-size
  // matrix-vector products several times, and this loop is IRL's inner loop.
  const double* a = A_.data();
  const double* b = B_.data();
  const double* kk = K.data();
  for (Eigen::Index k = 0; k < steps; ++k) {
    const double* x = r.X.data() + k * n;
    double* u = r.U.data() + k * m;
    double* xn = r.X.data() + (k + 1) * n;
    for (Eigen::Index i = 0; i < m; ++i) {
      double acc = noise(i, k);
      for (Eigen::Index j = 0; j < n; ++j) acc -= kk[i + j * m] * x[j];
      u[i] = acc;
    }
    // x_{k+1} = x_k + Ts (A x_k + B u_k), as the reference code.
    for (Eigen::Index i = 0; i < n; ++i) {
      double dx = 0.0;
      for (Eigen::Index j = 0; j < n; ++j) dx += a[i + j * n] * x[j];
      for (Eigen::Index j = 0; j < m; ++j) dx += b[i + j * n] * u[j];
      xn[i] = x[i] + ts * dx;
    }
  }
  return r;
}

namespace {

// The Euler rollouts of EulerLocalModel::CollectBatch with n and m known to the compiler for the
// small sizes (N, M > 0) or not (0). Per rollout the arithmetic is Collect()'s and
// RunningCostIntegral()'s, in the same order, so the results are the same to the bit; the rollouts
// advance together, a step of each in turn, so that their independent chains overlap.
template <int N, int M>
void EulerBatch(const double* a, const double* b, const double* kk, const double* q, const double* rw, Eigen::Index n_dyn,
                Eigen::Index m_dyn, double ts, Eigen::Index steps, bool paper, RolloutBatch& batch) {
  constexpr int kMaxN = 16, kMaxM = 8;
  const Eigen::Index n = N > 0 ? N : n_dyn, m = M > 0 ? M : m_dyn;
  const Eigen::Index rollouts = batch.x0.cols();
  double* xs = batch.x_end.data();  // the states, advanced in place: rollout r at xs + r n
  std::copy(batch.x0.data(), batch.x0.data() + n * rollouts, xs);
  double* sums = batch.cost.data();
  const double* noise = batch.noise.data();
  // c_{k-1} per rollout (the running cost at the previous sample).
  double prev[64];
  const bool heap = rollouts > 64;
  std::vector<double> prev_heap(heap ? static_cast<std::size_t>(rollouts) : 0);
  double* prev_cost = heap ? prev_heap.data() : prev;
  auto running = [&](const double* x, const double* u) {
    double s = 0.0;
    for (Eigen::Index j = 0; j < n; ++j) {
      double col = 0.0;
      for (Eigen::Index i = 0; i < n; ++i) col += q[i + j * n] * x[i];
      s += col * x[j];
    }
    double t = 0.0;
    for (Eigen::Index j = 0; j < m; ++j) {
      double col = 0.0;
      for (Eigen::Index i = 0; i < m; ++i) col += rw[i + j * m] * u[i];
      t += col * u[j];
    }
    return s + t;
  };
  for (Eigen::Index r = 0; r < rollouts; ++r) sums[r] = 0.0;
  for (Eigen::Index k = 0; k < steps; ++k) {
    for (Eigen::Index r = 0; r < rollouts; ++r) {
      double* x = xs + r * n;
      const double* e = noise + (r * steps + k) * m;
      double u[kMaxM];
      for (Eigen::Index i = 0; i < m; ++i) {
        double acc = e[i];
        for (Eigen::Index j = 0; j < n; ++j) acc -= kk[i + j * m] * x[j];
        u[i] = acc;
      }
      const double c = running(x, u);
      // trapz over r_0 .. r_{steps-1} (the paper's quadrature); the full one adds the last
      // interval below.
      if (k > 0) sums[r] += 0.5 * ts * (prev_cost[r] + c);
      prev_cost[r] = c;
      double dx[kMaxN];
      for (Eigen::Index i = 0; i < n; ++i) {
        double d = 0.0;
        for (Eigen::Index j = 0; j < n; ++j) d += a[i + j * n] * x[j];
        for (Eigen::Index j = 0; j < m; ++j) d += b[i + j * n] * u[j];
        dx[i] = d;
      }
      for (Eigen::Index i = 0; i < n; ++i) x[i] = x[i] + ts * dx[i];
      // The full trapz: the last sample's cost with the last input held.
      if (!paper && k + 1 == steps) sums[r] += 0.5 * ts * (prev_cost[r] + running(x, u));
    }
  }
}

}  // namespace

bool EulerLocalModel::CollectBatch(const Eigen::MatrixXd& K, double ts, const Eigen::MatrixXd& Q,
                                   const Eigen::MatrixXd& R, IrlQuadrature quadrature, RolloutBatch& batch) const {
  if (quadrature == IrlQuadrature::kSource) return false;  // no integral measured
  const Eigen::Index n = A_.rows(), m = B_.cols();
  const Eigen::Index rollouts = batch.x0.cols();
  const Eigen::Index steps = batch.noise.cols() / std::max<Eigen::Index>(rollouts, 1);
  if (n > 16 || m > 8) return DataSource::CollectBatch(K, ts, Q, R, quadrature, batch);
  const bool paper = quadrature == IrlQuadrature::kPaperTrapz;
  const double *a = A_.data(), *b = B_.data(), *k = K.data(), *q = Q.data(), *r = R.data();
  // Sizes known to the compiler for the common small systems (the same arithmetic in the same
  // order as the dynamic-size loop, so the same bits; fixed sizes run about twice as fast).
  if (n == 2 && m == 1) EulerBatch<2, 1>(a, b, k, q, r, n, m, ts, steps, paper, batch);
  else if (n == 2 && m == 2) EulerBatch<2, 2>(a, b, k, q, r, n, m, ts, steps, paper, batch);
  else if (n == 3 && m == 1) EulerBatch<3, 1>(a, b, k, q, r, n, m, ts, steps, paper, batch);
  else if (n == 3 && m == 3) EulerBatch<3, 3>(a, b, k, q, r, n, m, ts, steps, paper, batch);
  else if (n == 4 && m == 1) EulerBatch<4, 1>(a, b, k, q, r, n, m, ts, steps, paper, batch);
  else if (n == 4 && m == 2) EulerBatch<4, 2>(a, b, k, q, r, n, m, ts, steps, paper, batch);
  else EulerBatch<0, 0>(a, b, k, q, r, n, m, ts, steps, paper, batch);
  return true;
}

Rollout Rk4LocalModel::Collect(const Eigen::MatrixXd& K, const Eigen::VectorXd& x0,
                               const Eigen::MatrixXd& noise, double ts, const Eigen::MatrixXd& Q,
                               const Eigen::MatrixXd& R) const {
  const Eigen::Index steps = noise.cols(), n = x0.size(), m = K.rows();
  Rollout r;
  r.X.resize(n, steps + 1);
  r.U.resize(m, steps);
  r.X.col(0) = x0;
  // Plain loops over one scratch buffer (the stages and their states), allocated once per
  // rollout: Eigen's dynamic-size temporaries cost an allocation each, several per step, and
  // this is IRL's inner loop (scenario-slow-06 spent 40 % of its time in malloc and free).
  std::vector<double> scratch(static_cast<std::size_t>(6 * n));
  double* k1 = scratch.data();
  double* k2 = k1 + n;
  double* k3 = k2 + n;
  double* k4 = k3 + n;
  double* bu = k4 + n;
  double* xs = bu + n;  // a stage's state
  const double* a = A_.data();
  const double* b = B_.data();
  const double* kk = K.data();
  const double* q = Q.data();
  const double* rw = R.data();
  auto quad = [](const double* M, const double* v, Eigen::Index d) {
    double s = 0.0;
    for (Eigen::Index j = 0; j < d; ++j) {
      double col = 0.0;
      for (Eigen::Index i = 0; i < d; ++i) col += M[i + j * d] * v[i];
      s += col * v[j];
    }
    return s;
  };
  // k = A v + B u (B u precomputed), c = v'Qv + u'Ru
  auto stage = [&](const double* v, double* kout) {
    for (Eigen::Index i = 0; i < n; ++i) {
      double d = 0.0;
      for (Eigen::Index j = 0; j < n; ++j) d += a[i + j * n] * v[j];
      kout[i] = d + bu[i];
    }
  };
  double integral = 0.0;
  for (Eigen::Index k = 0; k < steps; ++k) {
    const double* x = r.X.data() + k * n;
    double* u = r.U.data() + k * m;
    for (Eigen::Index i = 0; i < m; ++i) {
      double acc = 0.0;
      for (Eigen::Index j = 0; j < n; ++j) acc += kk[i + j * m] * x[j];
      u[i] = noise(i, k) - acc;
    }
    for (Eigen::Index i = 0; i < n; ++i) {
      double d = 0.0;
      for (Eigen::Index j = 0; j < m; ++j) d += b[i + j * n] * u[j];
      bu[i] = d;
    }
    const double uru = quad(rw, u, m);
    // x' = A x + B u, c' = x'Qx + u'Ru with u constant over the sample.
    stage(x, k1);
    const double c1 = quad(q, x, n) + uru;
    for (Eigen::Index i = 0; i < n; ++i) xs[i] = x[i] + 0.5 * ts * k1[i];
    stage(xs, k2);
    const double c2 = quad(q, xs, n) + uru;
    for (Eigen::Index i = 0; i < n; ++i) xs[i] = x[i] + 0.5 * ts * k2[i];
    stage(xs, k3);
    const double c3 = quad(q, xs, n) + uru;
    for (Eigen::Index i = 0; i < n; ++i) xs[i] = x[i] + ts * k3[i];
    stage(xs, k4);
    const double c4 = quad(q, xs, n) + uru;
    double* xn = r.X.data() + (k + 1) * n;
    for (Eigen::Index i = 0; i < n; ++i) xn[i] = x[i] + (ts / 6.0) * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    integral += (ts / 6.0) * (c1 + 2.0 * c2 + 2.0 * c3 + c4);
  }
  r.integral = integral;
  return r;
}

}  // namespace sdre
