#include <sdre/io/sim_options_json.hpp>

#include <cmath>
#include <string>

namespace sdre {
namespace {

// A value as its type is shown: a tolerance of one entry as a number, output times as a summary
// (a grid may have ten million points), triggers as an object.
nlohmann::json ValueJson(OptionType type, const OptionValue& value) {
  if (const auto* x = std::get_if<std::vector<double>>(&value)) {
    if (type == OptionType::kTolerance && x->size() == 1) return (*x)[0];
    if (type == OptionType::kTimes)
      return x->empty() ? nlohmann::json(nullptr)
                        : nlohmann::json{{"count", x->size()}, {"first", x->front()}, {"last", x->back()}};
    nlohmann::json a = nlohmann::json::array();
    for (const double v : *x) a.push_back(std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr));
    return a;
  }
  if (const auto* t = std::get_if<std::vector<std::pair<std::string, double>>>(&value)) {
    nlohmann::json o = nlohmann::json::object();
    for (const auto& [name, v] : *t) o[name] = v;
    return o;
  }
  return std::visit([](const auto& v) -> nlohmann::json {
    if constexpr (std::is_same_v<std::decay_t<decltype(v)>, std::vector<std::pair<std::string, double>>>)
      return nullptr;  // handled above
    else
      return nlohmann::json(v);
  }, value);
}

}  // namespace

nlohmann::json SimOptionsJson(const SimOptions& options) {
  nlohmann::json j = nlohmann::json::object();
  for (const OptionKey<SimOptions>& key : SimOptionKeys()) {
    if (key.report_path.empty()) continue;
    const bool applies = key.reported == nullptr || key.reported(options);
    // "control.options.hold": the objects on the way exist whether or not the leaf applies.
    nlohmann::json* at = &j;
    std::string_view path = key.report_path;
    for (auto dot = path.find('.'); dot != std::string_view::npos; dot = path.find('.')) {
      nlohmann::json& next = (*at)[std::string(path.substr(0, dot))];
      if (next.is_null()) next = nlohmann::json::object();
      at = &next;
      path.remove_prefix(dot + 1);
    }
    const bool nested = at != &j;
    if (applies) (*at)[std::string(path)] = ValueJson(key.type, key.get(options));
    else if (!nested) (*at)[std::string(path)] = nullptr;
  }
  return j;
}

}  // namespace sdre
