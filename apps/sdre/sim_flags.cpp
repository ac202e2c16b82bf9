#include "sim_flags.hpp"

#include <sdre/io/output_times.hpp>

#include <cctype>
#include <cmath>
#include <optional>
#include <sstream>
#include <stdexcept>

namespace sdre::cli {
namespace {

// A finite number and nothing else, or nullopt.
std::optional<double> FiniteNumber(const std::string& text) {
  std::size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    return std::nullopt;
  }
  while (used < text.size() && std::isspace(static_cast<unsigned char>(text[used]))) ++used;
  if (text.empty() || used != text.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

// --x0 a,b,...: n numbers.
std::vector<double> ParseVector(const std::string& flag, const std::string& text, int n) {
  std::vector<double> values;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    const std::optional<double> v = FiniteNumber(item);
    if (!v)
      throw std::invalid_argument(flag + ": '" + item + "' is not a finite number (expected a,b,... with " +
                                  std::to_string(n) + " numbers)");
    values.push_back(*v);
  }
  if (static_cast<int>(values.size()) != n)
    throw std::invalid_argument(flag + ": expected " + std::to_string(n) + " numbers (one per state), got " +
                                std::to_string(values.size()));
  return values;
}

// --trigger NAME=VALUE, repeatable: the names are the key's setter's to check.
std::vector<std::pair<std::string, double>> ParseTriggers(const std::string& flag, const std::vector<std::string>& texts) {
  std::vector<std::pair<std::string, double>> out;
  for (const std::string& t : texts) {
    const auto eq = t.find('=');
    const std::string name = t.substr(0, eq);
    if (!EnumFromName<TriggerKind>(name))
      throw std::invalid_argument(flag + ": unknown trigger '" + name + "' in '" + t + "'; known: " +
                                  EnumNameList<TriggerKind>() + " (write NAME=VALUE, e.g. --trigger sdc=0.1)");
    if (eq == std::string::npos) throw std::invalid_argument(flag + ": '" + t + "' has no value; write " + name + "=VALUE");
    const std::optional<double> v = FiniteNumber(t.substr(eq + 1));
    if (!v) throw std::invalid_argument(flag + ": the value of " + name + " in '" + t + "' is not a finite number");
    out.emplace_back(name, *v);
  }
  return out;
}

std::string Help(const OptionKey<SimOptions>& key) {
  std::string help(key.doc);
  help[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(help[0])));
  return help + " (" + std::string(key.range) + ")";
}

}  // namespace

std::string SimFlags::FlagOf(std::string_view key) { return std::string(FindSimOption(key)->flag); }

std::map<std::string, CLI::Option*> SimFlags::Add(CLI::App* sub, std::initializer_list<std::string_view> keys) {
  std::map<std::string, CLI::Option*> out;
  for (const std::string_view name : keys) {
    const OptionKey<SimOptions>& key = *FindSimOption(name);
    std::vector<std::string>& texts = texts_[std::string(name)];
    CLI::Option* o = sub->add_option(std::string(key.flag), texts, Help(key));
    if (key.type != OptionType::kTriggers) o->expected(1)->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
    if (key.type == OptionType::kNumber || key.type == OptionType::kTolerance)
      o->check(CLI::Validator(
          [](std::string& text) -> std::string {
            return FiniteNumber(text) ? std::string() : "'" + text + "' is not a finite number";
          },
          "NUMBER"));
    out[std::string(name)] = o;
  }
  return out;
}

bool SimFlags::Given(std::string_view key) const {
  const auto it = texts_.find(key);
  return it != texts_.end() && !it->second.empty();
}

OptionValue SimFlags::Value(std::string_view name, int n) const {
  const OptionKey<SimOptions>& key = *FindSimOption(name);
  const std::vector<std::string>& texts = texts_.find(name)->second;
  const std::string flag(key.flag);
  const std::string& text = texts.back();
  const auto number = [&] {
    const std::optional<double> v = FiniteNumber(text);
    if (!v) throw std::invalid_argument(flag + ": '" + text + "' is not a finite number");
    return *v;
  };
  switch (key.type) {
    case OptionType::kNumber: return number();
    case OptionType::kTolerance: return std::vector<double>{number()};
    case OptionType::kInteger: {
      const double v = number();
      if (v != std::floor(v)) throw std::invalid_argument(flag + ": '" + text + "' is not a whole number");
      return static_cast<long long>(v);
    }
    case OptionType::kBool:
      if (text != "true" && text != "false") throw std::invalid_argument(flag + ": expected true or false, got '" + text + "'");
      return text == "true";
    case OptionType::kEnum: return text;
    case OptionType::kNumbers: return ParseVector(flag, text, n);
    case OptionType::kTimes:
      try {
        return ParseOutputTimes(text);
      } catch (const std::invalid_argument& e) {
        throw std::invalid_argument(flag + ": " + e.what());
      }
    case OptionType::kTriggers: return ParseTriggers(flag, texts);
    case OptionType::kRows: break;  // no [simulation] key is a matrix
  }
  throw std::invalid_argument(flag + ": a key of unknown type");
}

void SimFlags::Apply(std::string_view key, SimOptions& options, int n) const {
  if (!Given(key)) return;
  if (const std::optional<OptionError> e = FindSimOption(key)->set(options, Value(key, n)))
    throw std::invalid_argument(FlagOf(key) + ": " + e->Message());
}

}  // namespace sdre::cli
