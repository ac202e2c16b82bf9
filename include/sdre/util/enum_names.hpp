#pragma once
/// @file
/// One spelling per enum value. Every place that shows or reads a value (the table, summary.json,
/// scenario keys, command-line flags, Python) goes through these tables, so `closed_form` is
/// spelled the same everywhere.
///
/// An enum takes part by specializing EnumNames next to its definition:
///
///     template <> struct EnumNames<CareMethod> {
///       static constexpr std::pair<CareMethod, std::string_view> kNames[] = {
///           {CareMethod::kAuto, "auto"}, ...};
///     };

#include <optional>
#include <string>
#include <string_view>
#include <utility>

namespace sdre {

/// Specialized for every enum with names (see the file comment).
template <typename E>
struct EnumNames;

/// The spelling of a value ("unknown" for a value outside the table, which is a bug).
template <typename E>
constexpr std::string_view NameOf(E value) {
  for (const auto& entry : EnumNames<E>::kNames)
    if (entry.first == value) return entry.second;
  return "unknown";
}

/// The value spelled `name`, if any (exact match: one spelling only).
template <typename E>
constexpr std::optional<E> EnumFromName(std::string_view name) {
  for (const auto& entry : EnumNames<E>::kNames)
    if (entry.second == name) return entry.first;
  return std::nullopt;
}

/// All spellings in table order, for messages: "continuous, sampled, triggered".
template <typename E>
std::string EnumNameList(std::string_view separator = ", ") {
  std::string out;
  for (const auto& entry : EnumNames<E>::kNames) {
    if (!out.empty()) out += separator;
    out += entry.second;
  }
  return out;
}

}  // namespace sdre
