#pragma once
/// @file
/// IRL-based SDRE (paper, Algorithm 3): at every gain request, K0 = place(A(x), B(x), poles) and
/// IRL policy iteration (irl.hpp) on data of the frozen local model.

#include <sdre/control/controller.hpp>
#include <sdre/control/irl.hpp>
#include <sdre/control/settings.hpp>
#include <sdre/model/model.hpp>

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace sdre {

/// Where the IRL-SDRE controller's data come from.
enum class IrlDataSourceKind {
  kEulerLocalModel,  ///< the reference code's: forward Euler on the frozen A(x), B(x)
  kRk4LocalModel,    ///< RK4 with the cost integrated as a state
};

/// Which learner answers a gain request.
enum class IrlLearner {
  kPaper,      ///< the paper's on-policy IRL (Euler rollouts, K0 by pole placement at every request)
  kKnownB,     ///< Algorithm KB: B known, off-policy, data once per request, warm start
  kModelFree,  ///< Algorithm J (Jiang & Jiang 2012): neither A nor B in the learner, warm start
};

template <>
struct EnumNames<IrlLearner> {
  static constexpr std::pair<IrlLearner, std::string_view> kNames[] = {
      {IrlLearner::kPaper, "paper"},
      {IrlLearner::kKnownB, "known_b"},
      {IrlLearner::kModelFree, "model_free"},
  };
};

/// Settings of the real-time learners (known_b, model_free; docs/learning.md, Algorithm RT). At
/// every request the frozen model A(x), B(x) is the experiment: one window from each rollout
/// start, integrated by RK4 with the integrals as states; then the learner iterates from the
/// gain of the last committed point (the first request, or a warm gain that fails, starts from
/// pole placement and iterates to convergence).
struct RealTimeIrlOptions {
  int iterations = 3;        ///< per request; ignored in tolerance mode
  double tolerance = 0.0;    ///< > 0: iterate until ||dK||_F <= tolerance max(1, ||K||_F) instead (e.g. 1e-9)
  int max_iterations = 30;   ///< cap of the tolerance mode and of a converged (first or restarted) request
  /// T; 0 (automatic): known_b per request DataWindowRule (learning.hpp), min(0.01 s, 0.05 /
  /// rho(A - B K_start)), so the window follows the closed loop's time scale; model_free 0.02 s.
  double window = 0.0;
  int steps = 0;             ///< RK4 steps per window; 0: 2 (known_b), 4 (model_free)
  int rollouts = 0;          ///< 0: n(n+1)/2 (known_b), n(n+1)/2 + mn (model_free)
  double exploration = 1.0;  ///< model_free: peak of the sum of sinusoids (the starts have unit norm)
  int frequencies = 20;      ///< model_free: sinusoids per input
  double max_frequency = 50.0;  ///< model_free: rad/s, frequencies from U(-w, w)
};

/// IRL-based SDRE. The struct's defaults are the paper's variant, which behaves as the reference
/// code: Euler rollouts of the frozen model, trapz leaving out the last interval, K0 by pole
/// placement at every call (docs/paper-reproduction.md). A scenario table or a Python dict that
/// names no learner gets ScenarioDefaults() instead: the paper's learner was tuned on the paper's
/// system and fails on others (non-finite rollouts, rank deficiency, its budget spent), while
/// known_b converges wherever the frozen model's B is known, which it always is here.
struct IrlSdreSpec {
  static constexpr std::string_view kName = "irl_sdre";
  static constexpr std::string_view kSummary = "IRL-based SDRE: P learned by policy iteration at every gain request";
  /// Whether its gains come with a P (the lyapunov trigger needs one).
  static constexpr bool kHasP = true;
  /// Every request draws its own rollouts (registry.hpp, ControllerEntry::noisy_gain).
  static constexpr bool kNoisyGain = true;
  /// The table shows the learner beside the name unless it is the paper's: "irl_sdre[known_b]".
  static constexpr std::string_view kVariantLabel = "learner";
  static constexpr std::string_view kDefaultVariant = "paper";
  /// The keys of its scenario table (IrlSdreSpecKeys(), controller_option_keys.hpp).
  static std::vector<std::string> Keys();
  /// Reads a [controllers.irl_sdre] table. Without `learner`: known_b, unless the table sets a
  /// key only the paper's learner has (PaperOnlyKeys), which asks for it (so files written for
  /// the paper's learner keep it).
  static IrlSdreSpec Read(const SettingsTable& table, int num_states);
  /// What an empty table gives (the registry's defaults): learner known_b, everything else the
  /// struct's defaults.
  static IrlSdreSpec ScenarioDefaults();
  /// The keys of the paper's learner alone: variant, sample_time, noise, max_rollout_samples.
  static std::vector<std::string> PaperOnlyKeys();
  bool IsValid(int num_states, std::string* why) const;
  /// Pole placement with several inputs (the first gain) takes distinct poles only (place.cpp,
  /// CheckMultiInputPoles): known from the table, so said at its key rather than at the first
  /// gain request of the run.
  void CheckInputs(const SettingsTable& table, int num_inputs) const;
  /// Its command-line flags: --learner, --irl-iterations, --irl-tolerance (the keys of
  /// IrlSdreSpecKeys() with a flag).
  static std::vector<ControllerFlag> Flags();
  /// Applies its flags (Flags(), in that order) to this spec. @throws std::invalid_argument
  /// naming the flag.
  void ApplyFlags(const ControllerFlagValues& values, int num_states);
  static IrlOptions AutomaticRollouts() {
    IrlOptions o;
    o.rollouts = 0;
    return o;
  }
  /// The paper learner's options for n states (the rollouts' automatic default filled in).
  IrlOptions PaperOptions(int num_states) const;

  IrlLearner learner = IrlLearner::kPaper;
  /// The paper learner's options; irl.rollouts = 0 (the default) scales with n:
  /// max(15, 2 n(n+1)/2), the paper's 15 for n <= 3.
  IrlOptions irl = AutomaticRollouts();
  RealTimeIrlOptions rt;  ///< the known_b and model_free learners' options
  IrlDataSourceKind source = IrlDataSourceKind::kEulerLocalModel;
  std::vector<double> initial_poles;  ///< n poles for K0; empty means -1, -2, ..., -n
  /// known_b, model_free: a stabilizing first gain (m x n) instead of pole placement; used at the
  /// first request and when a warm gain fails. Empty: pole placement.
  Eigen::MatrixXd initial_gain;
  /// Seed of the random draws. Each gain request at (t, x) draws from a stream seeded by
  /// (seed, t, x), so a request gives the same gain whenever it is repeated.
  std::uint64_t seed = 1;
  /// The paper learner's work budget for a whole run: the rollout samples (Euler or RK4 steps of
  /// the local model, over every iteration of every request) it may spend; the request that would
  /// start beyond it fails with cause irl.learning_budget. Each request costs up to
  /// max_iterations x rollouts x window / sample_time samples (150,000 with the defaults) and the
  /// integrator may ask for tens of thousands of requests, so without it a run's time has no useful
  /// bound. The default, 5e7 (about 1 s for n = 2, 2 s for n = 3 with m = 3 here), is 7 to 30
  /// times what the shipped scenarios spend (1.3e6 to 6.7e6).
  double max_rollout_samples = kDefaultMaxRolloutSamples;
  static constexpr double kDefaultMaxRolloutSamples = 5e7;
  static constexpr double kMaxMaxRolloutSamples = 1e13;
  /// The paper's variant with the whole window integrated by RK4 (no left-out interval).
  static IrlSdreSpec Rk4Variant();
};

/// @throws std::invalid_argument on invalid options or a model that fails Model::Validate().
std::unique_ptr<Controller> MakeController(const IrlSdreSpec& spec, const Model& model);

}  // namespace sdre
