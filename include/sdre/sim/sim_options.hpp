#pragma once
/// @file
/// The keys of SimOptions (a scenario's [simulation] table), declared once: name, flag, type,
/// default, range and one line of documentation, with how each is stored into and read back from
/// the struct and how it is checked. The TOML reader, the command line, the Python keywords and
/// the documented-defaults test walk this table; validation returns an OptionError (key, value,
/// reason) that each of them formats at its own key, flag or keyword, so no caller parses a
/// message (issue 24, item 2).

#include <sdre/sim/simulate.hpp>
#include <sdre/util/option_table.hpp>

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

namespace sdre {

/// The keys of SimOptions, in the order Check() tests them.
const std::vector<OptionKey<SimOptions>>& SimOptionKeys();
/// The key named `name`, or null.
const OptionKey<SimOptions>* FindSimOption(std::string_view name);

/// The first thing wrong with options for n states, or nothing: the checks of SimOptions::IsValid,
/// as data. ControlOptions alone: CheckControl.
std::optional<OptionError> CheckSimOptions(const SimOptions& options, int n);
std::optional<OptionError> CheckControl(const ControlOptions& control);

}  // namespace sdre
