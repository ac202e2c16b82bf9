#pragma once
/// @file
/// The keys of the controllers' scenario tables ([controllers.sdre], [controllers.irl_sdre]),
/// declared once each (util/option_table.hpp): name, command-line flag, type, documented default,
/// range and documentation line, and how each is stored into the spec. The specs' readers (a
/// scenario file's table, a Python dict: SettingsTable), their Keys(), irl_sdre's flags and the
/// documented-defaults test walk these tables; the checks return an OptionError whose key is the
/// table's key, so a front end names it without reading a message.

#include <sdre/control/irl.hpp>
#include <sdre/control/irl_sdre.hpp>
#include <sdre/control/sdre.hpp>
#include <sdre/control/settings.hpp>
#include <sdre/util/option_table.hpp>

#include <optional>
#include <vector>

namespace sdre {

/// [controllers.sdre]: residual_tolerance, care_method, warm_start.
const std::vector<OptionKey<SdreSpec>>& SdreSpecKeys();
/// [controllers.irl_sdre]. A key of both kinds of learner (max_iterations, rollouts, window,
/// tolerance) is declared once per kind, with that kind's default; `reported` says which applies.
const std::vector<OptionKey<IrlSdreSpec>>& IrlSdreSpecKeys();

/// The first thing wrong with an SDRE spec: CheckCareOptions (the key is the CARE member's name,
/// which is the table's key where the table has one: residual_tolerance).
std::optional<OptionError> CheckSdreSpec(const SdreSpec& spec, int num_states);
/// The first thing wrong with IRL options for n states (IrlOptions::IsValid as data).
std::optional<OptionError> CheckIrlOptions(const IrlOptions& options, int num_states);
/// The first thing wrong with an IRL-SDRE spec for n states (n = 0: the checks that need no n).
/// The key is the scenario table's where one sets the member ("window", "iterations"), else the
/// member's path ("irl.quadrature").
std::optional<OptionError> CheckIrlSdreSpec(const IrlSdreSpec& spec, int num_states);

/// A key's value from a settings table as the key's type says (kRows is its reader's own).
template <typename S>
OptionValue ReadSetting(const SettingsTable& table, const OptionKey<S>& key);

/// Reads every key of `keys` the table has into `spec`, in the table's order: the declaration
/// that applies to the spec as read so far (OptionKey::reported) stores it. A value the key's
/// setter refuses fails at the key.
template <typename S>
void ReadOptionKeys(const SettingsTable& table, const std::vector<OptionKey<S>>& keys, S& spec) {
  for (const OptionKey<S>& key : keys) {
    if (key.set == nullptr || (key.reported != nullptr && !key.reported(spec)) || !table.Has(key.name)) continue;
    if (const std::optional<OptionError> e = key.set(spec, ReadSetting(table, key))) table.FailOption(*e);
  }
}

namespace detail {
OptionValue ReadSettingValue(const SettingsTable& table, std::string_view name, OptionType type, long long min,
                             long long max);
}  // namespace detail

template <typename S>
OptionValue ReadSetting(const SettingsTable& table, const OptionKey<S>& key) {
  return detail::ReadSettingValue(table, key.name, key.type, key.min, key.max);
}

}  // namespace sdre
