#pragma once
// The real-time IRL-SDRE learners (known_b, model_free) and what every IRL-based controller
// reports about its distance to SDRE. Private to the library.

#include <sdre/control/controller.hpp>
#include <sdre/control/irl_sdre.hpp>
#include <sdre/control/learning.hpp>
#include <sdre/linalg/care.hpp>

#include <memory>

namespace sdre::detail {

/// ||K - K_care||_F / ||K_care||_F of a learned gain against the SDRE gain of the same matrices,
/// measured at each request and accumulated over the committed points (the trajectory).
class GainDistance {
 public:
  GainDistance(Eigen::Index n, Eigen::Index m) : care_(n, m) {}
  /// The distance at these matrices (NaN when the CARE has no stabilizing solution there).
  double At(const SdcMatrices& s, const Eigen::MatrixXd& K);
  void Commit(double distance);
  /// gain_error_max (in the table's work column) and gain_error_mean, keys of the result too.
  void AddTo(ControllerReport& report) const;

 private:
  CareSolver care_;
  double max_ = 0.0, sum_ = 0.0;
  long count_ = 0;
};

/// One request's learning on the frozen model, in fixed-size storage (the known_b fast path).
class FastLearner {
 public:
  virtual ~FastLearner() = default;
  /// Null when the rollouts are not finite; the result is valid until the next call.
  virtual const LearnResult* Learn(const SdcMatrices& s, const Eigen::MatrixXd& K0, bool cold) = 0;
};

/// The controller of IrlSdreSpec with learner known_b or model_free (spec valid for the model).
/// fixed_size: known_b of (n, m) = (2, 1), (3, 1), (4, 1), (4, 2) with the default rollouts
/// runs in fixed-size storage (the same algorithm; false forces the general path, for tests).
std::unique_ptr<Controller> MakeRealTimeIrlController(const IrlSdreSpec& spec, const Model& model,
                                                      bool fixed_size = true);

}  // namespace sdre::detail
