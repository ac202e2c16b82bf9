#pragma once
/// @file
/// The uncontrolled plant: u = 0 (the paper's third row).

#include <sdre/control/controller.hpp>
#include <sdre/control/settings.hpp>
#include <sdre/model/model.hpp>

#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace sdre {

/// u = 0 (K = 0).
struct UncontrolledSpec {
  static constexpr std::string_view kName = "uncontrolled";
  static constexpr std::string_view kSummary = "the plant without control, u = 0";
  /// Whether its gains come with a P (the lyapunov trigger needs one).
  static constexpr bool kHasP = false;
  /// The plant without control: a reference, not a controller that can fail (--strict).
  static constexpr bool kBaseline = true;
  /// K = 0 costs nothing per request, so [simulation] max_states does not bound its model.
  static constexpr bool kSolvesPerRequest = false;
  /// The keys of its scenario table: none.
  static std::vector<std::string> Keys() { return {}; }
  static UncontrolledSpec Read(const SettingsTable&, int) { return {}; }
  bool IsValid(int, std::string*) const { return true; }
};

std::unique_ptr<Controller> MakeController(const UncontrolledSpec& spec, const Model& model);

}  // namespace sdre
