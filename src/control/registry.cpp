#include <sdre/control/controller_registrar.hpp>
#include <sdre/control/registry.hpp>
#include <sdre/control/spec_options.hpp>

#include <stdexcept>

#include <algorithm>

namespace sdre {
namespace {

template <std::size_t... I>
std::vector<ControllerEntry> BuiltInEntries(std::index_sequence<I...>) {
  return {MakeControllerEntry<std::variant_alternative_t<I, ControllerSpec>>()...};
}

static_assert(std::is_same_v<std::variant_alternative_t<std::variant_size_v<ControllerSpec> - 1, ControllerSpec>,
                             RegisteredSpec>,
              "RegisteredSpec is ControllerSpec's last alternative: the others are the built-in controllers");

// The paper's controllers (every alternative of ControllerSpec but the last, RegisteredSpec),
// then those registered before main(). Written only during static initialization.
std::vector<ControllerEntry>& Entries() {
  static std::vector<ControllerEntry> entries =
      BuiltInEntries(std::make_index_sequence<std::variant_size_v<ControllerSpec> - 1>{});
  return entries;
}

std::string Join(const std::vector<std::string>& names, std::string_view conjunction) {
  const std::string last = " " + std::string(conjunction) + " ";
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i) out += (i == 0 ? "" : i + 1 == names.size() ? last : ", ") + names[i];
  return out;
}

}  // namespace

std::unique_ptr<Controller> MakeController(const RegisteredSpec& spec, const Model& model) {
  return spec.value->Make(model);
}

std::vector<SpecOption> SpecOptions(const RegisteredSpec& spec) { return spec.value->Options(); }

const std::vector<ControllerEntry>& Controllers() { return Entries(); }

void RegisterController(ControllerEntry entry) {
  if (FindController(entry.name) != nullptr)
    throw std::logic_error("RegisterController: a controller named '" + entry.name + "' is registered already");
  Entries().push_back(std::move(entry));
}

const ControllerEntry* FindController(std::string_view name) {
  for (const ControllerEntry& e : Controllers())
    if (e.name == name) return &e;
  return nullptr;
}

const ControllerEntry& ControllerEntryOf(const ControllerSpec& spec) {
  const ControllerEntry* e = FindController(ControllerName(spec));
  if (e == nullptr) throw std::logic_error("ControllerEntryOf: '" + ControllerName(spec) + "' is not registered");
  return *e;
}

std::string ControllerNameList() {
  std::string out;
  for (const ControllerEntry& e : Controllers()) out += (out.empty() ? "" : ", ") + e.name;
  return out;
}

std::string ControllerNamesWhere(bool (*has)(const ControllerEntry&), std::string_view conjunction) {
  std::vector<std::string> names;
  for (const ControllerEntry& e : Controllers())
    if (has(e)) names.push_back(e.name);
  return Join(names, conjunction);
}

std::string ControllerName(const ControllerSpec& spec) {
  return std::visit(
      [](const auto& s) {
        using Spec = std::decay_t<decltype(s)>;
        if constexpr (std::is_same_v<Spec, RegisteredSpec>) return std::string(s.value->Name());
        else return std::string(Spec::kName);
      },
      spec);
}

bool IsValid(const ControllerSpec& spec, int num_states, std::string* why) {
  return std::visit([&](const auto& s) { return s.IsValid(num_states, why); }, spec);
}

std::optional<std::uint64_t> SeedOf(const ControllerSpec& spec) {
  const ControllerEntry& e = ControllerEntryOf(spec);
  if (e.seed == nullptr) return std::nullopt;
  return e.seed(spec);
}

bool SetSeed(ControllerSpec& spec, std::uint64_t seed) {
  const ControllerEntry& e = ControllerEntryOf(spec);
  if (e.set_seed == nullptr) return false;
  e.set_seed(spec, seed);
  return true;
}

void ApplyControllerFlags(std::vector<ControllerSpec>& specs, const ControllerFlagValues& given, int num_states) {
  for (const ControllerEntry& e : Controllers()) {
    ControllerFlagValues own;  // in the order the controller declared its flags
    for (const ControllerFlag& f : e.flags)
      for (const auto& [name, text] : given)
        if (name == f.name) own.emplace_back(name, text);
    if (own.empty()) continue;
    bool any = false;
    for (ControllerSpec& spec : specs)
      if (ControllerName(spec) == e.name) {
        e.apply_flags(spec, own, num_states);
        any = true;
      }
    if (!any) throw std::invalid_argument(own.front().first + ": the run has no " + e.name + " controller");
  }
}

std::unique_ptr<Controller> MakeController(const ControllerSpec& spec, const Model& model) {
  return std::visit([&](const auto& s) { return MakeController(s, model); }, spec);
}

}  // namespace sdre
