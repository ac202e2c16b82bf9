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

/// IRL-based SDRE. The defaults are the paper's variant, which behaves as the reference code:
/// Euler rollouts of the frozen model, trapz leaving out the last interval, K0 by pole placement
/// at every call (docs/paper-reproduction.md).
struct IrlSdreSpec {
  static constexpr std::string_view kName = "irl_sdre";
  static constexpr std::string_view kSummary = "IRL-based SDRE: P learned by policy iteration at every gain request";
  /// Whether its gains come with a P (the lyapunov trigger needs one).
  static constexpr bool kHasP = true;
  static std::vector<std::string> Keys() {
    return {"variant", "max_iterations", "rollouts", "sample_time", "window", "noise", "tolerance", "initial_poles",
            "seed"};
  }
  static IrlSdreSpec Read(const SettingsTable& table, int num_states);
  bool IsValid(int num_states, std::string* why) const;

  IrlOptions irl;
  IrlDataSourceKind source = IrlDataSourceKind::kEulerLocalModel;
  std::vector<double> initial_poles;  ///< n poles for K0; empty means -1, -2, ..., -n
  /// Seed of the random draws. Each gain request at (t, x) draws from a stream seeded by
  /// (seed, t, x), so a request gives the same gain whenever it is repeated.
  std::uint64_t seed = 1;
  /// The paper's variant with the whole window integrated by RK4 (no left-out interval).
  static IrlSdreSpec Rk4Variant();
};

/// @throws std::invalid_argument on invalid options or a model that fails Model::Validate().
std::unique_ptr<Controller> MakeController(const IrlSdreSpec& spec, const Model& model);

}  // namespace sdre
