#pragma once
/// @file
/// The controllers sdre knows, in one place: name, summary, scenario-table keys, defaults, reader
/// and factory. The scenario reader, the command line and the Python module all go through it, so
/// adding a controller means writing its own header and source (a spec with kName, kSummary,
/// kHasP, Keys(), Read(), IsValid(), a MakeController overload and a SpecOptions overload in
/// spec_options.hpp) and adding it to ControllerSpec.

#include <sdre/control/controller.hpp>
#include <sdre/control/irl_sdre.hpp>
#include <sdre/control/sdre.hpp>
#include <sdre/control/settings.hpp>
#include <sdre/control/uncontrolled.hpp>
#include <sdre/model/model.hpp>

#include <memory>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace sdre {

/// Every controller's spec. The order is the order of the paper's Table I, which is the order
/// a scenario's controllers run in.
using ControllerSpec = std::variant<SdreSpec, IrlSdreSpec, UncontrolledSpec>;

/// One controller as the registry knows it.
struct ControllerEntry {
  std::string name;
  std::string summary;
  std::vector<std::string> keys;  ///< the keys of its scenario table
  bool has_P = false;             ///< its gains come with a P (the lyapunov trigger needs one)
  ControllerSpec defaults;  ///< what an empty scenario table gives (irl_sdre: IrlSdreSpec::ScenarioDefaults())
  /// Reads its scenario table (the keys are already checked against `keys`).
  ControllerSpec (*read)(const SettingsTable& table, int num_states);
  /// The same controller for the tolerance check (SimOptions::tolerance_check), given what the
  /// checked run reported (Controller::Report): a budget of its own is bounded as the check's
  /// integrator is, by three times the run's work (irl_sdre: max_rollout_samples); else itself.
  ControllerSpec (*tighter)(const ControllerSpec& spec, const std::vector<Diagnostic>& report) = nullptr;
};

/// All controllers, in ControllerSpec's order.
const std::vector<ControllerEntry>& Controllers();
/// The entry named `name`, or null.
const ControllerEntry* FindController(std::string_view name);
/// "sdre, irl_sdre, uncontrolled".
std::string ControllerNameList();

/// The spec's name ("sdre", "irl_sdre", "uncontrolled").
std::string ControllerName(const ControllerSpec& spec);
/// True when the spec is usable for n states; otherwise false and a message in *why.
bool IsValid(const ControllerSpec& spec, int num_states, std::string* why);

/// A fresh controller for the model. @throws std::invalid_argument on invalid options or a
/// model that fails Model::Validate().
std::unique_ptr<Controller> MakeController(const ControllerSpec& spec, const Model& model);

}  // namespace sdre
