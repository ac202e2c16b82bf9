#pragma once
/// @file
/// The controller contract: a state-feedback law u = -K(t, x) x that the closed loop
/// (sim/simulate.hpp) evaluates at the points it chooses, against state that the controller
/// advances only when the loop commits a point.
///
/// The loop calls Compute() at trial points (the integrator's stages, the stages of rejected
/// steps, root finding for a trigger) and at the points it keeps. The result of Compute() must
/// depend on (t, x), the model's matrices there and the committed state only, so a trial leaves
/// no trace but work counters. Commit() tells the controller that the point of a computed gain is
/// part of the trajectory (the end of an accepted step, a gain update): warm starts and learned
/// gains advance there. A random controller draws from a stream seeded by its seed and the point
/// (t, x), so the same request gives the same gain, whatever was tried before.

#include <sdre/control/cause.hpp>
#include <sdre/model/model.hpp>
#include <sdre/util/enum_names.hpp>

#include <Eigen/Dense>
#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace sdre {

/// Whether a gain computation produced a usable gain.
enum class GainStatus {
  kNotRun,  ///< nothing computed yet
  kOk,      ///< K (and P when the controller has one) usable
  kFailed,  ///< no gain at this point: cause and message say why
};

template <>
struct EnumNames<GainStatus> {
  static constexpr std::pair<GainStatus, std::string_view> kNames[] = {
      {GainStatus::kNotRun, "not_run"}, {GainStatus::kOk, "ok"}, {GainStatus::kFailed, "failed"}};
};

/// What a controller computed at one point. The loop allocates it once (MakeGainOutput) and
/// reuses it, so a computation writes into storage of the right size.
struct GainOutput {
  GainStatus status = GainStatus::kNotRun;
  Eigen::MatrixXd K;    ///< m x n; u = -K x
  Eigen::MatrixXd P;    ///< n x n, filled when has_P (a Riccati solution, computed or learned); else empty
  bool has_P = false;
  /// The controller's number of the request that produced this output (its own bookkeeping: a
  /// learner measures its distance to SDRE only at the points that are committed).
  long request = -1;
  Cause cause;          ///< why, when status == kFailed
  std::string message;  ///< one line naming the point, when status == kFailed
  bool ok() const { return status == GainStatus::kOk; }
  /// Marks the computation failed: status kFailed, the cause, and `why` followed by the point x.
  void Fail(Cause why_cause, const std::string& why, const Eigen::Ref<const Eigen::VectorXd>& x);
};

/// A GainOutput with K sized for m inputs and n states.
GainOutput MakeGainOutput(int m, int n);

/// One number a controller reports about its run: work (CARE solves, IRL iterations) or quality
/// (the smallest least-squares rank). Reports print them without knowing the controller.
struct Diagnostic {
  std::string name;          ///< snake_case key, as in summary.json ("care_solves")
  double value = 0.0;
  bool integer = true;       ///< a count: printed without a fraction
  bool headline = false;     ///< shown in the table's work column
  bool result_key = false;   ///< also a key of the result itself in summary.json (gain_error_max)
};

/// What a controller says about its run: its numbers and its warnings (first few, one line each).
struct ControllerReport {
  std::vector<Diagnostic> values;
  /// Named words, keys of the result in summary.json (learner = "known_b").
  std::vector<std::pair<std::string, std::string>> labels;
  std::vector<std::string> warnings;
};

/// How a controller's command-line flag is checked before the controller sees its text.
enum class ControllerFlagKind {
  kText,     ///< any word (the controller checks it)
  kInteger,  ///< a whole number
  kNumber,   ///< a number
};

/// A command-line flag of `sdre run` and `sdre paper` that a controller owns (irl_sdre's
/// --learner): the tool registers it from the registry and hands its text to the controller's
/// ApplyFlags, so the tool knows no controller's settings.
struct ControllerFlag {
  std::string name;  ///< "--learner"
  std::string help;
  ControllerFlagKind kind = ControllerFlagKind::kText;
};

/// Flags given on a command line, (name, text), in the order the controller declared them.
using ControllerFlagValues = std::vector<std::pair<std::string, std::string>>;

/// A state-feedback law u = -K(t, x) x with committed state (see the file comment). One object
/// serves one simulation at a time; the spec it was made from is the shareable value.
class Controller {
 public:
  virtual ~Controller() = default;
  /// The gain at (t, x) into out (made by MakeGainOutput for the model's m, n); sdc holds the
  /// model's matrices at (t, x). Sets out.status, and on failure out.cause and out.message.
  virtual void Compute(double t, const Eigen::Ref<const Eigen::VectorXd>& x, const SdcMatrices& sdc,
                       GainOutput& out) = 0;
  /// The point where `out` was computed is part of the trajectory: advance the committed state.
  virtual void Commit(const GainOutput& out) { (void)out; }
  /// Asks Compute() to fill P (a Lyapunov trigger needs it); false when the controller has none.
  virtual bool EnableP() { return false; }
  /// True when the gain is the same at every point (the uncontrolled plant's K = 0): the loop then
  /// computes it once instead of at every evaluation.
  virtual bool ConstantGain() const { return false; }
  /// Work counters, quality measures and warnings of the run so far.
  virtual ControllerReport Report() const { return {}; }
};

}  // namespace sdre
