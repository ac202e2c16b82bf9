#include <sdre/control/cause.hpp>

#include <type_traits>

namespace sdre {

std::string_view Cause::part() const {
  struct Visitor {
    std::string_view operator()(std::monostate) const { return "none"; }
    std::string_view operator()(IntegrationStatus) const { return "integrator"; }
    std::string_view operator()(ModelFault) const { return "model"; }
    std::string_view operator()(CareStatus) const { return "care"; }
    std::string_view operator()(IrlStatus) const { return "irl"; }
    std::string_view operator()(PlaceStatus) const { return "place"; }
    std::string_view operator()(LearnStatus) const { return "learner"; }
  };
  return std::visit(Visitor{}, v_);
}

std::string Cause::Name() const {
  const std::string_view status = std::visit(
      [](auto e) -> std::string_view {
        if constexpr (std::is_same_v<decltype(e), std::monostate>)
          return {};
        else
          return NameOf(e);
      },
      v_);
  if (status.empty()) return "none";
  return std::string(part()) + "." + std::string(status);
}

namespace {

template <typename E>
void AddAll(std::vector<std::string>& out) {
  for (const auto& entry : EnumNames<E>::kNames) {
    const Cause c(entry.first);
    // Not-run states and successes are never the cause of a failure.
    if (entry.second == "not_run" || entry.second == "success" || entry.second == "solved" ||
        entry.second == "converged" || entry.second == "placed" || entry.second == "stopped" ||
        entry.second == "completed" || entry.second == "stalled")
      continue;
    out.push_back(c.Name());
  }
}

}  // namespace

std::vector<std::string> AllCauseNames() {
  std::vector<std::string> out = {"none"};
  AddAll<IntegrationStatus>(out);
  AddAll<ModelFault>(out);
  AddAll<CareStatus>(out);
  AddAll<IrlStatus>(out);
  AddAll<PlaceStatus>(out);
  AddAll<LearnStatus>(out);
  return out;
}

}  // namespace sdre
