#pragma once
/// @file
/// The controllers sdre knows, in one place: name, summary, scenario-table keys, defaults, reader,
/// factory, and the hooks through which the loop, the scenario reader, the sweep and the command
/// line ask a controller what only it knows (its seed, its flags, what it reports). Nothing
/// outside a controller's own files names a controller or its spec type.
///
/// A controller is a spec type with kName, kSummary, kHasP, Keys(), Read(), IsValid(), a
/// MakeController overload and a SpecOptions overload (spec_options.hpp), plus the optional
/// members MakeControllerEntry (controller_registrar.hpp) turns into hooks. The three of the
/// paper are alternatives of ControllerSpec; any other is added by one line in its own file,
/// `const sdre::ControllerRegistrar<MySpec> kRegistered;`, and travels as a RegisteredSpec.

#include <sdre/control/controller.hpp>
#include <sdre/control/irl_sdre.hpp>
#include <sdre/control/sdre.hpp>
#include <sdre/control/settings.hpp>
#include <sdre/control/uncontrolled.hpp>
#include <sdre/model/model.hpp>

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace sdre {

struct SpecOption;  // spec_options.hpp

/// The spec of a controller registered at start-up (ControllerRegistrar): its value behind an
/// interface, so that a controller outside the library is a ControllerSpec like the paper's.
class RegisteredSpecValue {
 public:
  virtual ~RegisteredSpecValue() = default;
  virtual std::string_view Name() const = 0;
  virtual bool IsValid(int num_states, std::string* why) const = 0;
  virtual std::unique_ptr<Controller> Make(const Model& model) const = 0;
  virtual std::vector<SpecOption> Options() const = 0;
};

/// A registered controller's spec as a value: copies share the immutable spec (so a spec may
/// serve many threads), and a change (a seed, a flag) makes a new one.
struct RegisteredSpec {
  std::shared_ptr<const RegisteredSpecValue> value;
  bool IsValid(int num_states, std::string* why) const { return value->IsValid(num_states, why); }
};

std::unique_ptr<Controller> MakeController(const RegisteredSpec& spec, const Model& model);
std::vector<SpecOption> SpecOptions(const RegisteredSpec& spec);

/// Every controller's spec. The order is the order of the paper's Table I, which is the order
/// a scenario's controllers run in; registered controllers come after, in registration order.
using ControllerSpec = std::variant<SdreSpec, IrlSdreSpec, UncontrolledSpec, RegisteredSpec>;

/// One controller as the registry knows it. The hooks are null where a controller has nothing to
/// say; the flags say what the loop, the report and the tools need to know about it.
struct ControllerEntry {
  std::string name;
  std::string summary;
  std::vector<std::string> keys;  ///< the keys of its scenario table
  bool has_P = false;             ///< its gains come with a P (the lyapunov trigger needs one)
  ControllerSpec defaults;  ///< what an empty scenario table gives (irl_sdre: IrlSdreSpec::ScenarioDefaults())
  /// Reads its scenario table (the keys are already checked against `keys`).
  ControllerSpec (*read)(const SettingsTable& table, int num_states) = nullptr;
  /// Checks what its reader made against the model's number of inputs, failing at the table's key
  /// (irl_sdre: pole placement with several inputs takes distinct poles).
  void (*check_inputs)(const SettingsTable& table, const ControllerSpec& spec, int num_inputs) = nullptr;
  /// Its gain is drawn at random at every request (irl_sdre): an adaptive integrator at tight
  /// tolerances cannot step over it, which a run stopped at the evaluation budget says.
  bool noisy_gain = false;
  /// The plant without control (uncontrolled): a reference, not a controller that can fail
  /// (--strict does not count its runs).
  bool baseline = false;
  /// Every request solves a problem of the model's size (a CARE, a least-squares fit: O(n^3)), so
  /// [simulation] max_states bounds its model.
  bool solves_per_request = true;
  /// The result label that names its variant, shown beside its name in the table unless it is
  /// `default_variant` (irl_sdre: "learner", "paper" gives "irl_sdre[known_b]"); empty: none.
  std::string variant_label, default_variant;
  /// Its random seed; null when it draws nothing (a sweep's seed axis and --seed leave it alone).
  std::uint64_t (*seed)(const ControllerSpec& spec) = nullptr;
  void (*set_seed)(ControllerSpec& spec, std::uint64_t seed) = nullptr;
  /// The command-line flags it owns, and how they change its spec (throws std::invalid_argument
  /// naming the flag). `values` holds only its own flags, in the order of `flags`.
  std::vector<ControllerFlag> flags;
  void (*apply_flags)(ControllerSpec& spec, const ControllerFlagValues& values, int num_states) = nullptr;
  /// The same controller for the tolerance check (SimOptions::tolerance_check), given what the
  /// checked run reported (Controller::Report): a budget of its own is bounded as the check's
  /// integrator is, by three times the run's work (irl_sdre: max_rollout_samples); else itself.
  ControllerSpec (*tighter)(const ControllerSpec& spec, const std::vector<Diagnostic>& report) = nullptr;
};

/// All controllers: ControllerSpec's built-in alternatives, then the registered ones.
const std::vector<ControllerEntry>& Controllers();
/// The entry named `name`, or null.
const ControllerEntry* FindController(std::string_view name);
/// The entry of the controller the spec is for.
const ControllerEntry& ControllerEntryOf(const ControllerSpec& spec);
/// "sdre, irl_sdre, uncontrolled".
std::string ControllerNameList();
/// The names of the controllers for which `has` is true: "a", "a or b", "a, b or c" (with
/// `conjunction` "or").
std::string ControllerNamesWhere(bool (*has)(const ControllerEntry&), std::string_view conjunction = "or");

/// Adds a controller to the registry. Called before main() by a ControllerRegistrar (the registry
/// is read-only once the program runs, so threads may read it); a name already taken throws
/// std::logic_error.
void RegisterController(ControllerEntry entry);

/// The spec's name ("sdre", "irl_sdre", "uncontrolled").
std::string ControllerName(const ControllerSpec& spec);
/// True when the spec is usable for n states; otherwise false and a message in *why.
bool IsValid(const ControllerSpec& spec, int num_states, std::string* why);

/// The spec's seed, or nothing for a controller without one.
std::optional<std::uint64_t> SeedOf(const ControllerSpec& spec);
/// Sets the spec's seed; false (and the spec unchanged) for a controller without one.
bool SetSeed(ControllerSpec& spec, std::uint64_t seed);

/// Applies the controllers' own command-line flags (`given`: any controller's, in any order) to
/// every spec of the controller that owns each. @throws std::invalid_argument naming the flag
/// when its controller rejects it or is not among `specs`.
void ApplyControllerFlags(std::vector<ControllerSpec>& specs, const ControllerFlagValues& given, int num_states);

/// A fresh controller for the model. @throws std::invalid_argument on invalid options or a
/// model that fails Model::Validate().
std::unique_ptr<Controller> MakeController(const ControllerSpec& spec, const Model& model);

}  // namespace sdre
