#pragma once
/// @file
/// Conventional SDRE (paper, Algorithm 1): at every gain request, the CARE for
/// (A(x), B(x), Q(x), R(x)) and K = R^-1 B' P.

#include <sdre/control/controller.hpp>
#include <sdre/control/settings.hpp>
#include <sdre/linalg/care.hpp>
#include <sdre/model/model.hpp>

#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace sdre {

/// Where an SDRE controller's CARE solve starts.
enum class CareWarmStart {
  kNone,              ///< SolveCare() at every call (closed form for n = 1 and n = 2, m = 1)
  kPreviousSolution,  ///< SolveCareNewton() from the committed P (falls back to SolveCare())
};

/// Conventional SDRE: a CARE solve per gain request.
struct SdreSpec {
  static constexpr std::string_view kName = "sdre";
  static constexpr std::string_view kSummary = "conventional SDRE: the CARE solved at every gain request";
  /// Whether its gains come with a P (the lyapunov trigger needs one).
  static constexpr bool kHasP = true;
  /// The keys of its scenario table (SdreSpecKeys(), controller_option_keys.hpp).
  static std::vector<std::string> Keys();
  /// Reads the keys of its scenario table (missing keys keep the defaults).
  static SdreSpec Read(const SettingsTable& table, int num_states);
  /// True when usable for n states; otherwise false and a message in *why (if not null).
  bool IsValid(int num_states, std::string* why) const;

  CareOptions care;
  /// Along a trajectory consecutive states are close, so the committed P (of the last accepted
  /// point) is a good start for Newton-Kleinman; worth it for n > 2, where no closed form applies.
  CareWarmStart warm_start = CareWarmStart::kNone;
};

/// @throws std::invalid_argument on invalid options or a model that fails Model::Validate().
std::unique_ptr<Controller> MakeController(const SdreSpec& spec, const Model& model);

}  // namespace sdre
