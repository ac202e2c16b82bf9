#include <sdre/control/interval_data.hpp>
#include <sdre/control/random.hpp>
#include <sdre/ode/ode45.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "detail/checks.hpp"

namespace sdre {

Exploration Exploration::SumOfSinusoids(Eigen::Index m, double amplitude, int count, double max_frequency,
                                        std::uint64_t seed) {
  if (m < 1 || count < 1 || !(amplitude >= 0.0) || !std::isfinite(amplitude) || !(max_frequency > 0.0) ||
      !std::isfinite(max_frequency))
    throw std::invalid_argument("exploration: need m >= 1, count >= 1, amplitude >= 0 and max_frequency > 0, got m = " +
                                std::to_string(m) + ", count = " + std::to_string(count) + ", amplitude = " +
                                detail::FormatG(amplitude) + ", max_frequency = " + detail::FormatG(max_frequency));
  Exploration e;
  e.amplitude = amplitude;
  e.frequencies.resize(m, count);
  e.phases = Eigen::MatrixXd::Zero(m, count);
  NormalRng rng(seed);
  for (Eigen::Index c = 0; c < m; ++c)
    for (int j = 0; j < count; ++j) {
      const double u01 = static_cast<double>(rng.Bits() >> 11) * 0x1.0p-53;  // [0, 1)
      e.frequencies(c, j) = max_frequency * (2.0 * u01 - 1.0);
    }
  return e;
}

void Exploration::Add(double t, double* u) const {
  if (empty()) return;
  const double scale = amplitude / static_cast<double>(frequencies.cols());
  for (Eigen::Index c = 0; c < frequencies.rows(); ++c) {
    double s = 0.0;
    for (Eigen::Index j = 0; j < frequencies.cols(); ++j) s += std::sin(frequencies(c, j) * t + phases(c, j));
    u[c] += scale * s;
  }
}

bool DataOptions::IsValid(std::string* why) const {
  auto fail = [&](const std::string& msg) {
    if (why != nullptr) *why = msg;
    return false;
  };
  if (!(window > 0.0) || !std::isfinite(window)) return fail("window must be > 0, got " + detail::FormatG(window));
  if (steps < 1) return fail("steps must be >= 1, got " + std::to_string(steps));
  if (!(rel_tol > 0.0) || !(abs_tol > 0.0))
    return fail("rel_tol and abs_tol must be > 0, got " + detail::FormatG(rel_tol) + ", " + detail::FormatG(abs_tol));
  return true;
}

LinearDataSource::LinearDataSource(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B) : A_(A), B_(B) {
  detail::CheckSquare("A", A, A.rows());
  detail::CheckSize("B", B, A.rows(), B.cols());
  if (A.rows() < 1 || B.cols() < 1) throw std::invalid_argument("linear data source: A and B must not be empty");
  detail::CheckFinite("A", A);
  detail::CheckFinite("B", B);
}

// dz = [A x + B u, vech(x x'), x u'] with u = -Kb x + e(t).
void LinearDataSource::Derivative(const Eigen::MatrixXd& Kb, double t, const double* x, const Exploration& e,
                                  double* dz) {
  const Eigen::Index n = A_.rows(), m = B_.cols(), n1 = VechSize(n);
  const Eigen::Map<const Eigen::VectorXd> xv(x, n);
  u_.noalias() = -Kb * xv;
  e.Add(t, u_.data());
  Eigen::Map<Eigen::VectorXd> dx(dz, n);
  dx.noalias() = A_ * xv;
  dx.noalias() += B_ * u_;
  double* s = dz + n;
  for (Eigen::Index a = 0; a < n; ++a)
    for (Eigen::Index b = a; b < n; ++b) s[VechIndex(n, a, b)] = x[a] * x[b];
  double* w = dz + n + n1;
  for (Eigen::Index c = 0; c < m; ++c)
    for (Eigen::Index d = 0; d < n; ++d) w[d + n * c] = x[d] * u_(c);
}

bool LinearDataSource::Window(const Eigen::MatrixXd& Kb, double t, Eigen::VectorXd& x, const Exploration& e,
                              const DataOptions& o, IntervalData& out, Eigen::Index i) {
  const Eigen::Index n = A_.rows(), m = B_.cols(), n1 = VechSize(n), size = n + n1 + n * m;
  out.x0.col(i) = x;
  if (o.integrator == DataIntegrator::kAdaptive) {
    Eigen::VectorXd z0 = Eigen::VectorXd::Zero(size);
    z0.head(n) = x;
    Ode45Options opt;
    opt.rel_tol = o.rel_tol;
    opt.abs_tol = Eigen::VectorXd::Constant(1, o.abs_tol);
    opt.refine = 1;
    const auto rhs = [&](double tt, const Eigen::VectorXd& z) {
      Eigen::VectorXd dz(size);
      Derivative(Kb, tt, z.data(), e, dz.data());
      return dz;
    };
    const IntegrationResult r = Ode45(rhs, t, t + o.window, z0, opt);
    if (r.status != IntegrationStatus::kSuccess) return false;
    z_ = r.trajectory.x[r.trajectory.size() - 1];
  } else {
    z_.setZero(size);
    z_.head(n) = x;
    zs_.resize(size);
    dz_.resize(size);
    acc_.resize(size);
    const double h = o.window / o.steps;
    for (int k = 0; k < o.steps; ++k) {
      const double tk = t + k * h;
      // classical RK4: acc = k1 + 2 k2 + 2 k3 + k4; the integrals' stages depend on x only
      Derivative(Kb, tk, z_.data(), e, dz_.data());
      acc_ = dz_;
      zs_.head(n) = z_.head(n) + 0.5 * h * dz_.head(n);
      Derivative(Kb, tk + 0.5 * h, zs_.data(), e, dz_.data());
      acc_ += 2.0 * dz_;
      zs_.head(n) = z_.head(n) + 0.5 * h * dz_.head(n);
      Derivative(Kb, tk + 0.5 * h, zs_.data(), e, dz_.data());
      acc_ += 2.0 * dz_;
      zs_.head(n) = z_.head(n) + h * dz_.head(n);
      Derivative(Kb, tk + h, zs_.data(), e, dz_.data());
      acc_ += dz_;
      z_ += (h / 6.0) * acc_;
    }
  }
  if (!z_.allFinite()) return false;
  x = z_.head(n);
  out.x1.col(i) = x;
  out.S.col(i) = z_.segment(n, n1);
  out.W.col(i) = z_.tail(n * m);
  return true;
}

bool LinearDataSource::Rollouts(const Eigen::MatrixXd& Kb, const Eigen::MatrixXd& starts, const Exploration& e,
                                const DataOptions& options, IntervalData& out) {
  const Eigen::Index n = A_.rows(), m = B_.cols();
  if (out.n != n || out.m != m || out.rows() != starts.cols()) out = IntervalData(n, m, starts.cols());
  Eigen::VectorXd x(n);
  for (Eigen::Index r = 0; r < starts.cols(); ++r) {
    x = starts.col(r);
    if (!Window(Kb, static_cast<double>(r) * options.window, x, e, options, out, r)) return false;
  }
  return true;
}

bool LinearDataSource::Trajectory(const Eigen::MatrixXd& Kb, const Eigen::VectorXd& x0, Eigen::Index rows,
                                  const Exploration& e, const DataOptions& options, IntervalData& out) {
  const Eigen::Index n = A_.rows(), m = B_.cols();
  if (out.n != n || out.m != m || out.rows() != rows) out = IntervalData(n, m, rows);
  Eigen::VectorXd x = x0;
  for (Eigen::Index i = 0; i < rows; ++i)
    if (!Window(Kb, static_cast<double>(i) * options.window, x, e, options, out, i)) return false;
  return true;
}

Eigen::MatrixXd RolloutStarts(Eigen::Index n, Eigen::Index count) {
  std::vector<Eigen::VectorXd> dirs;
  const auto unit = [&](Eigen::Index i) { return Eigen::VectorXd::Unit(n, i); };
  for (Eigen::Index i = 0; i < n; ++i) dirs.push_back(unit(i));
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = i + 1; j < n; ++j) dirs.push_back((unit(i) + unit(j)) / std::sqrt(2.0));
  for (Eigen::Index i = 0; i < n && static_cast<Eigen::Index>(dirs.size()) < count; ++i)
    for (Eigen::Index j = i + 1; j < n; ++j) dirs.push_back((unit(i) - unit(j)) / std::sqrt(2.0));
  for (Eigen::Index i = 0; i < n && static_cast<Eigen::Index>(dirs.size()) < count; ++i)
    for (Eigen::Index j = 0; j < n; ++j)
      if (j != i) dirs.push_back((2.0 * unit(i) + unit(j)) / std::sqrt(5.0));
  if (n == 1)
    while (static_cast<Eigen::Index>(dirs.size()) < count) dirs.push_back(-unit(0) * (1.0 + 0.5 * dirs.size()));
  if (static_cast<Eigen::Index>(dirs.size()) < count)
    throw std::invalid_argument("RolloutStarts: at most " + std::to_string(dirs.size()) + " directions for n = " +
                                std::to_string(n) + ", asked for " + std::to_string(count));
  Eigen::MatrixXd out(n, count);
  for (Eigen::Index r = 0; r < count; ++r) out.col(r) = dirs[static_cast<std::size_t>(r)];
  return out;
}

IntervalData IntervalsFromSamples(const Eigen::VectorXd& t, const Eigen::MatrixXd& X, const Eigen::MatrixXd& U,
                                  Eigen::Index per_interval, SampleQuadrature q) {
  const Eigen::Index N = t.size(), n = X.rows(), m = U.rows();
  if (n < 1 || m < 1) throw std::invalid_argument("samples: need at least one state and one input");
  if (X.cols() != N || U.cols() != N)
    throw std::invalid_argument("samples: t has " + std::to_string(N) + " entries but X has " +
                                std::to_string(X.cols()) + " and U " + std::to_string(U.cols()) + " columns");
  if (per_interval < 1) throw std::invalid_argument("samples: per_interval must be >= 1, got " + std::to_string(per_interval));
  for (Eigen::Index k = 0; k < N; ++k) {
    if (!std::isfinite(t(k)) || !X.col(k).allFinite() || !U.col(k).allFinite())
      throw std::invalid_argument("samples: sample " + std::to_string(k) + " is not finite");
    if (k > 0 && !(t(k) > t(k - 1)))
      throw std::invalid_argument("samples: t must increase strictly, but t[" + std::to_string(k) + "] = " +
                                  detail::FormatG(t(k), 12) + " follows t[" + std::to_string(k - 1) +
                                  "] = " + detail::FormatG(t(k - 1), 12));
  }
  if (N < 2) throw std::invalid_argument("samples: need at least 2 samples, got " + std::to_string(N));
  const Eigen::Index n1 = VechSize(n), l = (N - 1) / per_interval;
  IntervalData d(n, m, l);
  // f_k = [vech(x_k x_k'), x_k]: the integrands; W = (integral of x) u_j' per sample step.
  Eigen::MatrixXd F(n1 + n, N);
  for (Eigen::Index k = 0; k < N; ++k) {
    for (Eigen::Index a = 0; a < n; ++a)
      for (Eigen::Index b = a; b < n; ++b) F(VechIndex(n, a, b), k) = X(a, k) * X(b, k);
    F.block(n1, k, n, 1) = X.col(k);
  }
  Eigen::VectorXd g(n1 + n);
  for (Eigen::Index i = 0; i < l; ++i) {
    const Eigen::Index k0 = i * per_interval;
    d.x0.col(i) = X.col(k0);
    d.x1.col(i) = X.col(k0 + per_interval);
    d.S.col(i).setZero();
    d.W.col(i).setZero();
    for (Eigen::Index j = k0; j < k0 + per_interval; ++j) {
      const double h = t(j + 1) - t(j);
      switch (q) {
        case SampleQuadrature::kRectangle: g = h * F.col(j); break;
        case SampleQuadrature::kTrapezoid: g = 0.5 * h * (F.col(j) + F.col(j + 1)); break;
      }
      d.S.col(i) += g.head(n1);
      for (Eigen::Index c = 0; c < m; ++c) d.W.col(i).segment(n * c, n) += g.tail(n) * U(c, j);
    }
  }
  return d;
}

SamplingCheck CheckSampling(const Eigen::VectorXd& t, double bound) {
  if (t.size() < 2) throw std::invalid_argument("samples: need at least 2 samples, got " + std::to_string(t.size()));
  if (!(bound > 0.0)) throw std::invalid_argument("sampling bound must be > 0, got " + detail::FormatG(bound));
  SamplingCheck c;
  c.bound = bound;
  c.steps = t.size() - 1;
  std::vector<double> dt(static_cast<std::size_t>(c.steps));
  for (Eigen::Index k = 0; k < c.steps; ++k) dt[static_cast<std::size_t>(k)] = t(k + 1) - t(k);
  std::vector<double> sorted = dt;
  const auto mid = sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2);
  std::nth_element(sorted.begin(), mid, sorted.end());
  c.median_step = *mid;
  if (sorted.size() % 2 == 0) c.median_step = 0.5 * (c.median_step + *std::max_element(sorted.begin(), mid));
  for (Eigen::Index k = 0; k < c.steps; ++k) {
    const double deviation = std::abs(dt[static_cast<std::size_t>(k)] - c.median_step) / c.median_step;
    c.max_deviation = std::max(c.max_deviation, deviation);
    if (!(deviation <= bound)) {
      ++c.irregular;
      if (c.first.size() < SamplingCheck::kFirst) c.first.push_back(k + 1);
    }
  }
  return c;
}

std::string SamplingCheck::Warning(const std::string& label, const std::vector<std::string>& labels) const {
  if (regular()) return {};
  std::string list;
  for (const std::string& l : labels) list += (list.empty() ? "" : ", ") + l;
  if (static_cast<std::size_t>(irregular) > labels.size()) list += ", ...";
  return "irregular sampling: " + std::to_string(irregular) + " of " + std::to_string(steps) +
         " time steps differ from the median step " + detail::FormatG(median_step) + " s by more than " +
         detail::FormatG(100.0 * bound) + " % of it (" + label + " " + list + "; largest deviation " +
         detail::FormatG(100.0 * max_deviation, 3) +
         " %): a dropped row or a jittery clock; the learners take the input as held from each row to the next, "
         "so the learned gain may be off (docs/learning.md, irregular sampling)";
}

}  // namespace sdre
