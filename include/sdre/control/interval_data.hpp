#pragma once
/// @file
/// Where interval data (learning.hpp) come from: a linear system integrated with the integrals
/// as extra states (the frozen local model of IRL-SDRE, or a known plant in tests), and sampled
/// logs of an experiment with the input held between samples. docs/learning.md, Algorithm D.

#include <sdre/control/learning.hpp>

#include <Eigen/Dense>
#include <cstdint>
#include <string>
#include <vector>

namespace sdre {

/// Exploration for the model-free learner: per input channel c,
/// e_c(t) = (amplitude / N_f) sum_j sin(w_cj t + phi_cj). The peak is at most `amplitude`.
struct Exploration {
  double amplitude = 0.0;       ///< a; 0: no exploration
  Eigen::MatrixXd frequencies;  ///< m x N_f, rad/s
  Eigen::MatrixXd phases;       ///< m x N_f, rad

  /// N_f frequencies per channel drawn from U(-max_frequency, max_frequency) with the given seed,
  /// phases 0 (docs/learning.md 2.4; defaults there: a = 1, N_f = 20, 50 rad/s).
  static Exploration SumOfSinusoids(Eigen::Index m, double amplitude, int count = 20, double max_frequency = 50.0,
                                    std::uint64_t seed = 1);
  bool empty() const { return amplitude == 0.0 || frequencies.size() == 0; }
  /// u += e(t) (m entries).
  void Add(double t, double* u) const;
};

/// How a linear data source integrates.
enum class DataIntegrator {
  kRk4,       ///< classical RK4 on the augmented state, `steps` steps per window
  kAdaptive,  ///< ode45 on the augmented state at rel_tol / abs_tol, each window separately
};

template <>
struct EnumNames<DataIntegrator> {
  static constexpr std::pair<DataIntegrator, std::string_view> kNames[] = {
      {DataIntegrator::kRk4, "rk4"},
      {DataIntegrator::kAdaptive, "adaptive"},
  };
};

/// Options of LinearDataSource.
struct DataOptions {
  double window = 0.01;  ///< T, the length of one interval
  int steps = 2;         ///< RK4 steps per window (h = T / steps)
  DataIntegrator integrator = DataIntegrator::kRk4;
  double rel_tol = 1e-11, abs_tol = 1e-13;  ///< of the adaptive integrator
  /// True when usable; otherwise false and a message naming the option in *why (if not null).
  bool IsValid(std::string* why) const;
};

/// x' = A x + B u with u = -Kb x + e(t) (the behaviour policy plus exploration), integrated with
/// the state, the integral of x x' and that of x u' as one augmented state (reset at every
/// interval). Only this class sees A and B; what it returns is IntervalData.
class LinearDataSource {
 public:
  /// @throws std::invalid_argument on wrong sizes or non-finite entries.
  LinearDataSource(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B);
  /// The model, replaced (same sizes; no checks: the hot path of IRL-SDRE).
  void SetModel(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B) {
    A_ = A;
    B_ = B;
  }
  /// One window from each column of starts (rollout r sees e(t + r T)); out gets one row per rollout.
  /// Returns false when a state became non-finite (out is then incomplete).
  bool Rollouts(const Eigen::MatrixXd& Kb, const Eigen::MatrixXd& starts, const Exploration& e,
                const DataOptions& options, IntervalData& out);
  /// One trajectory from x0 (at t = 0) over `rows` consecutive windows.
  bool Trajectory(const Eigen::MatrixXd& Kb, const Eigen::VectorXd& x0, Eigen::Index rows, const Exploration& e,
                  const DataOptions& options, IntervalData& out);

 private:
  // One window [t, t + T] from x (overwritten with x(t + T)) into row i of out.
  bool Window(const Eigen::MatrixXd& Kb, double t, Eigen::VectorXd& x, const Exploration& e, const DataOptions& o,
              IntervalData& out, Eigen::Index i);
  void Derivative(const Eigen::MatrixXd& Kb, double t, const double* x, const Exploration& e, double* dz);
  Eigen::MatrixXd A_, B_;
  Eigen::VectorXd z_, zs_, dz_, acc_, u_;
};

/// The rollout starts of docs/learning.md 2.3: the unit directions e_i and (e_i + e_j)/sqrt(2),
/// i < j (n(n+1)/2 of them: their outer products span the symmetric matrices), then, for count
/// beyond that, (e_i - e_j)/sqrt(2) and (2 e_i + e_j)/sqrt(5). n x count.
Eigen::MatrixXd RolloutStarts(Eigen::Index n, Eigen::Index count);

/// How integrals over one sample interval are formed from samples (the input held over it).
/// With a zero-order hold the slope of x jumps at every sample (by B times the input's change),
/// so no rule of higher order than the trapezoid gains anything from the samples alone: a
/// four-point rule measured 5x worse than the trapezoid on such logs (docs/learning.md).
enum class SampleQuadrature {
  kRectangle,  ///< h f_j (consistent with forward Euler; first order)
  kTrapezoid,  ///< h (f_j + f_j+1) / 2 (second order; the default)
};

template <>
struct EnumNames<SampleQuadrature> {
  static constexpr std::pair<SampleQuadrature, std::string_view> kNames[] = {
      {SampleQuadrature::kRectangle, "rectangle"},
      {SampleQuadrature::kTrapezoid, "trapezoid"},
  };
};

/// Interval data from samples of one experiment: t (N, strictly increasing), X (n x N), U (m x N,
/// U.col(k) held on [t_k, t_k+1); the last column unused); intervals of `per_interval` sample
/// steps each (the last incomplete one dropped).
/// @throws std::invalid_argument on inconsistent sizes, non-finite or non-increasing t, per_interval
///   < 1, or fewer than 2 samples.
IntervalData IntervalsFromSamples(const Eigen::VectorXd& t, const Eigen::MatrixXd& X, const Eigen::MatrixXd& U,
                                  Eigen::Index per_interval, SampleQuadrature quadrature);

/// The default bound of CheckSampling(): a step is irregular when |dt - median dt| > 1e-3 median dt.
/// A log stamped by a clock of 1/1000 of the sample period (microseconds at 1 kHz) is regular by
/// it; a dropped row (a step of 2 median dt) or jitter of 0.1 % of the period are not
/// (docs/learning.md, "Noise, irregular sampling and the choice of method").
inline constexpr double kSamplingJitterBound = 1e-3;

/// How regular the sampling of a log is. The learners take the input as held from each sample
/// to the next; a dropped row hides the input change at the missing instant, which no quadrature
/// can see (K 3 % off at one row in seven dropped), so irregular steps are reported, not fixed.
struct SamplingCheck {
  double median_step = 0.0;           ///< median of dt_k = t[k+1] - t[k]
  double max_deviation = 0.0;         ///< max over k of |dt_k - median| / median
  double bound = kSamplingJitterBound;  ///< the relative bound the steps were held to
  Eigen::Index steps = 0;             ///< N - 1
  Eigen::Index irregular = 0;         ///< steps with |dt_k - median| > bound * median
  /// Up to kFirst of them, as the index k + 1 of the sample that ends the step (0-based).
  std::vector<Eigen::Index> first;
  static constexpr std::size_t kFirst = 5;
  bool regular() const { return irregular == 0; }
  /// One line: "irregular sampling: C of S time steps differ from the median step H s by more
  /// than B (LABEL a, b, ...; largest deviation D): ...". `labels` names the samples in `first`
  /// as the caller counts them (a file's row numbers, array indices); `label` is their noun.
  /// "" when regular().
  std::string Warning(const std::string& label, const std::vector<std::string>& labels) const;
};

/// The steps of t (N >= 2, strictly increasing, as IntervalsFromSamples needs) against their
/// median. @throws std::invalid_argument when t has fewer than 2 entries or `bound` is not > 0.
SamplingCheck CheckSampling(const Eigen::VectorXd& t, double bound = kSamplingJitterBound);

}  // namespace sdre
