#pragma once
/// @file
/// How a spec type becomes a registry entry (ControllerEntry): the one template that makes the
/// entries of the paper's controllers and of any controller added from outside the library, and
/// ControllerRegistrar, the one line that adds such a controller:
///
///     const sdre::ControllerRegistrar<ToySpec> kRegistered;  // in the controller's own file
///
/// The spec type has what every controller has (registry.hpp) and, where it applies:
/// - `seed` (a std::uint64_t member): its random seed, set by a sweep's seed axis and --seed;
/// - `void CheckInputs(const SettingsTable&, int num_inputs) const`: checks that need m;
/// - `static std::vector<ControllerFlag> Flags()` and `void ApplyFlags(const ControllerFlagValues&,
///   int num_states)`: its command-line flags;
/// - `static constexpr bool kNoisyGain`, `kBaseline`, `kSolvesPerRequest`: ControllerEntry's flags;
/// - `static constexpr std::string_view kVariantLabel, kDefaultVariant`: its variant in the table;
/// - `static Spec ScenarioDefaults()`: what an empty table gives, when not the struct's defaults.

#include <sdre/control/registry.hpp>
#include <sdre/control/spec_options.hpp>

#include <algorithm>
#include <cstdint>
#include <memory>
#include <type_traits>
#include <utility>
#include <variant>

namespace sdre {
namespace detail {

template <typename Spec>
inline constexpr bool kBuiltIn =
    std::is_same_v<Spec, SdreSpec> || std::is_same_v<Spec, IrlSdreSpec> || std::is_same_v<Spec, UncontrolledSpec>;

/// A registered spec's value (RegisteredSpec): the spec type's own functions behind the interface.
template <typename Spec>
class RegisteredSpecOf final : public RegisteredSpecValue {
 public:
  explicit RegisteredSpecOf(Spec spec) : spec_(std::move(spec)) {}
  std::string_view Name() const override { return Spec::kName; }
  bool IsValid(int num_states, std::string* why) const override { return spec_.IsValid(num_states, why); }
  std::unique_ptr<Controller> Make(const Model& model) const override { return MakeController(spec_, model); }
  std::vector<SpecOption> Options() const override { return SpecOptions(spec_); }
  const Spec& spec() const { return spec_; }

 private:
  Spec spec_;
};

/// The spec as a ControllerSpec: the alternative itself for the paper's, else a RegisteredSpec.
template <typename Spec>
ControllerSpec Wrap(Spec spec) {
  if constexpr (kBuiltIn<Spec>)
    return ControllerSpec(std::move(spec));
  else
    return ControllerSpec(RegisteredSpec{std::make_shared<const RegisteredSpecOf<Spec>>(std::move(spec))});
}

/// The Spec a ControllerSpec holds (the registry calls a hook only with its own controller's).
template <typename Spec>
const Spec& As(const ControllerSpec& spec) {
  if constexpr (kBuiltIn<Spec>)
    return std::get<Spec>(spec);
  else
    return dynamic_cast<const RegisteredSpecOf<Spec>&>(*std::get<RegisteredSpec>(spec).value).spec();
}

/// The hooks of one spec type, as the functions ControllerEntry points to.
template <typename Spec>
struct EntryHooks {
  static ControllerSpec Read(const SettingsTable& table, int num_states) { return Wrap(Spec::Read(table, num_states)); }
  static void CheckInputs(const SettingsTable& table, const ControllerSpec& spec, int num_inputs) {
    As<Spec>(spec).CheckInputs(table, num_inputs);
  }
  static std::uint64_t Seed(const ControllerSpec& spec) { return As<Spec>(spec).seed; }
  static void SetSeed(ControllerSpec& spec, std::uint64_t seed) {
    if constexpr (kBuiltIn<Spec>) {
      std::get<Spec>(spec).seed = seed;
    } else {
      Spec changed = As<Spec>(spec);
      changed.seed = seed;
      spec = Wrap(std::move(changed));
    }
  }
  static void ApplyFlags(ControllerSpec& spec, const ControllerFlagValues& values, int num_states) {
    Spec changed = As<Spec>(spec);
    changed.ApplyFlags(values, num_states);
    spec = Wrap(std::move(changed));
  }
  /// ControllerEntry::tighter: a learner's rollout budget three times the samples this run used,
  /// plus 1e5 (as the check's evaluations: three times the run's, plus a little); else itself.
  static ControllerSpec Tighter(const ControllerSpec& spec, const std::vector<Diagnostic>& report) {
    if constexpr (requires(Spec& s) { s.max_rollout_samples = 1.0; }) {
      Spec s = As<Spec>(spec);
      for (const Diagnostic& d : report)
        if (d.name == "irl_rollout_samples") s.max_rollout_samples = std::min(s.max_rollout_samples, 3.0 * d.value + 1e5);
      return Wrap(std::move(s));
    } else {
      return spec;
    }
  }
  static ControllerSpec Defaults() {
    if constexpr (requires { Spec::ScenarioDefaults(); })
      return Wrap(Spec::ScenarioDefaults());
    else
      return Wrap(Spec{});
  }
};

}  // namespace detail

/// The registry's entry of a spec type (see the file comment for what it may declare).
template <typename Spec>
ControllerEntry MakeControllerEntry() {
  using H = detail::EntryHooks<Spec>;
  ControllerEntry e;
  e.name = std::string(Spec::kName);
  e.summary = std::string(Spec::kSummary);
  e.keys = Spec::Keys();
  e.has_P = Spec::kHasP;
  e.defaults = H::Defaults();
  e.read = &H::Read;
  e.tighter = &H::Tighter;
  if constexpr (requires(const Spec& s, const SettingsTable& t) { s.CheckInputs(t, 1); }) e.check_inputs = &H::CheckInputs;
  if constexpr (requires { Spec::kNoisyGain; }) e.noisy_gain = Spec::kNoisyGain;
  if constexpr (requires { Spec::kBaseline; }) e.baseline = Spec::kBaseline;
  if constexpr (requires { Spec::kSolvesPerRequest; }) e.solves_per_request = Spec::kSolvesPerRequest;
  if constexpr (requires { Spec::kVariantLabel; }) {
    e.variant_label = std::string(Spec::kVariantLabel);
    e.default_variant = std::string(Spec::kDefaultVariant);
  }
  if constexpr (requires(Spec& s) { s.seed = std::uint64_t{1}; }) {
    e.seed = &H::Seed;
    e.set_seed = &H::SetSeed;
  }
  if constexpr (requires(Spec& s, const ControllerFlagValues& v) {
                  Spec::Flags();
                  s.ApplyFlags(v, 1);
                }) {
    e.flags = Spec::Flags();
    e.apply_flags = &H::ApplyFlags;
  }
  return e;
}

/// Registers Spec's controller before main() runs: the one line a controller outside the library
/// adds, in its own file, as a constant at namespace scope.
template <typename Spec>
struct ControllerRegistrar {
  ControllerRegistrar() { RegisterController(MakeControllerEntry<Spec>()); }
};

}  // namespace sdre
