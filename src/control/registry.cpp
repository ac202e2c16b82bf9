#include <sdre/control/registry.hpp>

#include <algorithm>

namespace sdre {
namespace {

template <typename Spec>
ControllerSpec ReadAs(const SettingsTable& table, int num_states) {
  return Spec::Read(table, num_states);
}

// What an empty scenario table gives: Spec::ScenarioDefaults() where a spec has one (irl_sdre's
// learner), else the struct's defaults. The command line's --controller and Python go through it.
template <typename Spec>
ControllerSpec DefaultsOf() {
  if constexpr (requires { Spec::ScenarioDefaults(); })
    return Spec::ScenarioDefaults();
  else
    return Spec{};
}

// ControllerEntry::tighter: a learner's rollout budget three times the samples this run used,
// plus 1e5 (as the check's evaluations: three times the run's, plus a little).
template <typename Spec>
ControllerSpec TighterOf(const ControllerSpec& spec, const std::vector<Diagnostic>& report) {
  Spec s = std::get<Spec>(spec);
  if constexpr (requires { s.max_rollout_samples; })
    for (const Diagnostic& d : report)
      if (d.name == "irl_rollout_samples") s.max_rollout_samples = std::min(s.max_rollout_samples, 3.0 * d.value + 1e5);
  return s;
}

template <typename Spec>
ControllerEntry EntryOf() {
  ControllerEntry entry{std::string(Spec::kName), std::string(Spec::kSummary), Spec::Keys(), Spec::kHasP,
                        DefaultsOf<Spec>(), &ReadAs<Spec>};
  entry.tighter = &TighterOf<Spec>;
  return entry;
}

template <std::size_t... I>
std::vector<ControllerEntry> AllEntries(std::index_sequence<I...>) {
  return {EntryOf<std::variant_alternative_t<I, ControllerSpec>>()...};
}

}  // namespace

const std::vector<ControllerEntry>& Controllers() {
  static const std::vector<ControllerEntry> entries =
      AllEntries(std::make_index_sequence<std::variant_size_v<ControllerSpec>>{});
  return entries;
}

const ControllerEntry* FindController(std::string_view name) {
  for (const ControllerEntry& e : Controllers())
    if (e.name == name) return &e;
  return nullptr;
}

std::string ControllerNameList() {
  std::string out;
  for (const ControllerEntry& e : Controllers()) out += (out.empty() ? "" : ", ") + e.name;
  return out;
}

std::string ControllerName(const ControllerSpec& spec) {
  return std::visit([](const auto& s) { return std::string(std::decay_t<decltype(s)>::kName); }, spec);
}

bool IsValid(const ControllerSpec& spec, int num_states, std::string* why) {
  return std::visit([&](const auto& s) { return s.IsValid(num_states, why); }, spec);
}

std::unique_ptr<Controller> MakeController(const ControllerSpec& spec, const Model& model) {
  return std::visit([&](const auto& s) { return MakeController(s, model); }, spec);
}

}  // namespace sdre
