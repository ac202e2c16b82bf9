#pragma once
/// @file
/// The keys of CareOptions, declared once (util/option_table.hpp): the Python keywords of
/// sdre.care / sdre.lqr, the `care.*` options summary.json shows for a controller, and the
/// checks of CareOptions::IsValid as data.

#include <sdre/linalg/care.hpp>
#include <sdre/util/option_table.hpp>

#include <optional>
#include <string_view>
#include <vector>

namespace sdre {

/// Every member of CareOptions, in the order of its declaration; the names are the members'.
const std::vector<OptionKey<CareOptions>>& CareOptionKeys();
/// The key named `name`, or null.
const OptionKey<CareOptions>* FindCareOption(std::string_view name);

/// The first thing wrong with the options, or nothing. The error's key is the member's name; its
/// reason names it too ("min_rcond must be in [0, 1), got 2").
std::optional<OptionError> CheckCareOptions(const CareOptions& options);

}  // namespace sdre
