#pragma once
// The real-time IRL-SDRE learners (known_b, model_free) and what every IRL-based controller
// reports about its distance to SDRE. Private to the library.

#include <sdre/control/controller.hpp>
#include <sdre/control/interval_data.hpp>
#include <sdre/control/irl_sdre.hpp>
#include <sdre/control/learning.hpp>
#include <sdre/linalg/care.hpp>

#include <array>
#include <memory>

namespace sdre::detail {

/// ||K - K_care||_F / ||K_care||_F of a learned gain against the SDRE gain of the same matrices,
/// accumulated over the committed points (the trajectory). A request only keeps its matrices
/// (Note); the CARE is solved when the point is committed, so trial stages and output points
/// that are not part of the trajectory cost a copy, not a Riccati solve.
class GainDistance {
 public:
  GainDistance(Eigen::Index n, Eigen::Index m) : care_(n, m) {}
  /// A new request's number.
  long NextRequest() { return requests_++; }
  /// Keeps the matrices of this request and marks `out` with a new request number.
  void Note(const SdcMatrices& s, GainOutput& out);
  /// The distance of out.K at the point `out` was computed for (skipped, and counted, when the
  /// CARE has no stabilizing solution there or the request is no longer kept).
  void Commit(const GainOutput& out);
  /// The distance of K at these matrices, for a request whose matrices the caller kept.
  void Measure(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R,
               const Eigen::MatrixXd& K);
  /// gain_error_max (in the table's work column) and gain_error_mean, keys of the result too.
  void AddTo(ControllerReport& report) const;

 private:
  struct Kept {
    long request = -1;
    Eigen::MatrixXd A, B, Q, R;
  };
  CareSolver care_;
  std::array<Kept, 4> kept_;  // the loop holds at most two outputs at a time
  long requests_ = 0;
  double max_ = 0.0, sum_ = 0.0;
  long count_ = 0, unmeasured_ = 0;
};

/// One request's learning on the frozen model, in fixed-size storage (the known_b fast path).
class FastLearner {
 public:
  virtual ~FastLearner() = default;
  /// Takes the request's matrices when they have the path's sizes, are finite, Q and R symmetric
  /// (as CheckSymmetric) and R positive definite; when not (false), the general checks give the
  /// message and the general path learns.
  virtual bool Load(const SdcMatrices& s) = 0;
  /// Learns at the matrices of the last successful Load. Null when the rollouts are not finite;
  /// the result is valid until the next call.
  virtual const LearnResult* Learn(const Eigen::MatrixXd& K0, bool cold) = 0;
  /// Keeps the loaded matrices under a request number (the last few), for the distance to SDRE
  /// at commit; Kept copies them out, false when that request is no longer kept.
  virtual void Keep(long request) = 0;
  virtual bool Kept(long request, Eigen::MatrixXd& A, Eigen::MatrixXd& B, Eigen::MatrixXd& Q,
                    Eigen::MatrixXd& R) const = 0;
};

/// The fixed-size known_b learner for (n, m) = (2, 1), (3, 1), (4, 1), (4, 2) and n(n+1)/2
/// rollout starts (columns of `starts`); null for any other case. automatic: each request's
/// window is rule.WindowFor(A - B K0), else data.window. warm / cold: the options of
/// Learn(K0, cold = false / true). Exposed for the tests that hold it against the general path.
std::unique_ptr<FastLearner> MakeFastKnownB(Eigen::Index n, Eigen::Index m, const Eigen::MatrixXd& starts,
                                            const DataOptions& data, bool automatic, const DataWindowRule& rule,
                                            const LearnOptions& warm, const LearnOptions& cold);

/// The controller of IrlSdreSpec with learner known_b or model_free (spec valid for the model).
/// fixed_size: known_b of (n, m) = (2, 1), (3, 1), (4, 1), (4, 2) with the default rollouts
/// runs in fixed-size storage (the same algorithm; false forces the general path, for tests).
std::unique_ptr<Controller> MakeRealTimeIrlController(const IrlSdreSpec& spec, const Model& model,
                                                      bool fixed_size = true);

}  // namespace sdre::detail
