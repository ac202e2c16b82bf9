#pragma once
/// @file
/// Where IRL's data come from. A data source runs the policy u = -K x + xi(t_k) on the system
/// being learned, from a given initial state, and returns the sampled states and inputs. The IRL
/// solver sees only these samples; the drift matrix lives here, never in the solver.

#include <Eigen/Dense>
#include <optional>

namespace sdre {

/// How the learner integrates the running cost from the samples of a rollout.
enum class IrlQuadrature {
  /// trapz over r_0 .. r_{Nt-2}: the last interval [T - Ts, T] is left out, exactly as the
  /// reference code does (it biases P by about -0.9% on the paper's problem).
  kPaperTrapz,
  /// trapz over all Nt samples, the last input held (zero-order hold) for r_{Nt-1}.
  kTrapz,
  /// the integral the data source measures itself (Rk4LocalModel); an error if it has none.
  kSource,
};

/// The integral of x'Qx + u'Ru over a rollout by the quadrature asked for (Rollout::integral for
/// kSource; empty when the rollout has none).
std::optional<double> RunningCostIntegral(const struct Rollout& rollout, const Eigen::MatrixXd& Q,
                                          const Eigen::MatrixXd& R, double ts, IrlQuadrature quadrature);

/// The rollouts of one policy evaluation, in storage the learner owns and reuses across
/// iterations: the starts and the exploration it draws, and what the source measures.
struct RolloutBatch {
  Eigen::MatrixXd x0;     ///< n x M: where each rollout starts (a source that starts elsewhere overwrites it)
  Eigen::MatrixXd noise;  ///< m x M (Nt - 1): rollout r's noise in columns r (Nt - 1) .. (r + 1)(Nt - 1) - 1
  Eigen::MatrixXd x_end;  ///< n x M: x(T) of each rollout (filled by the source)
  Eigen::VectorXd cost;   ///< M: the running cost's integral over each rollout (filled by the source)
};

/// One rollout of Nt samples over [0, (Nt - 1) Ts].
struct Rollout {
  Eigen::MatrixXd X;  ///< n x Nt: x(t_k)
  Eigen::MatrixXd U;  ///< m x (Nt - 1): the input held on [t_k, t_k+1)
  /// The integral of x'Qx + u'Ru over the whole window when the source measures it itself
  /// (an integrator state of the experiment); empty when the learner must use quadrature.
  std::optional<double> integral;
};

/// Interface of a data source (an experiment on the plant).
class DataSource {
 public:
  virtual ~DataSource() = default;
  /// Runs u_k = -K x_k + noise.col(k) for k = 0 .. Nt-2 from x0 with sample time ts.
  /// K: m x n; x0: n; noise: m x (Nt - 1); Q, R: the weights the integral (if any) is taken with.
  virtual Rollout Collect(const Eigen::MatrixXd& K, const Eigen::VectorXd& x0,
                          const Eigen::MatrixXd& noise, double ts, const Eigen::MatrixXd& Q,
                          const Eigen::MatrixXd& R) const = 0;
  /// Every rollout of one policy evaluation at once (batch.x0 and batch.noise given, x_end and cost
  /// filled, sized already). The default runs Collect() per rollout; a source overrides it with a
  /// loop that allocates nothing. Returns false when the source measures no integral and the
  /// quadrature is kSource.
  virtual bool CollectBatch(const Eigen::MatrixXd& K, double ts, const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R,
                            IrlQuadrature quadrature, RolloutBatch& batch) const;
};

/// The reference code's source: forward Euler on the frozen local model x' = A x + B u,
/// x_{k+1} = x_k + Ts (A x_k + B u_k). No integral (the learner uses quadrature).
class EulerLocalModel final : public DataSource {
 public:
  EulerLocalModel(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B) : A_(A), B_(B) {}
  Rollout Collect(const Eigen::MatrixXd& K, const Eigen::VectorXd& x0, const Eigen::MatrixXd& noise,
                  double ts, const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R) const override;
  /// The same arithmetic as Collect() per rollout, with the rollouts advanced together (their
  /// steps are independent, so the processor overlaps them) and the cost summed on the fly.
  bool CollectBatch(const Eigen::MatrixXd& K, double ts, const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R,
                    IrlQuadrature quadrature, RolloutBatch& batch) const override;

 private:
  Eigen::MatrixXd A_, B_;
};

/// Classical RK4 on the frozen local model with the input held over each sample (zero-order
/// hold), and the running cost x'Qx + u'Ru integrated by the same RK4 as an extra state over the
/// whole window: the measurement an experiment with a cost integrator provides.
class Rk4LocalModel final : public DataSource {
 public:
  Rk4LocalModel(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B) : A_(A), B_(B) {}
  Rollout Collect(const Eigen::MatrixXd& K, const Eigen::VectorXd& x0, const Eigen::MatrixXd& noise,
                  double ts, const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R) const override;

 private:
  Eigen::MatrixXd A_, B_;
};

}  // namespace sdre
