#pragma once
/// @file
/// Every option of a controller spec as (key, value) pairs, for a report that says how a run was
/// made (summary.json's provenance). The keys are the spec's member paths ("care.min_rcond",
/// "irl.window", "seed"), so each names the C++ member it shows; enums are their spellings.
/// Each spec type has an overload, so a controller added to ControllerSpec without one does not
/// compile.

#include <sdre/control/registry.hpp>

#include <cstdint>
#include <string>
#include <variant>
#include <vector>

namespace sdre {

/// A value of one option: a flag, an integer, a number, a spelling, a list or a matrix (rows).
using SpecOptionValue = std::variant<bool, std::int64_t, std::uint64_t, double, std::string, std::vector<double>,
                                     std::vector<std::vector<double>>>;

/// One option: its member path and its value.
struct SpecOption {
  std::string key;
  SpecOptionValue value;
};

/// All options of a spec, in the order of its members.
std::vector<SpecOption> SpecOptions(const SdreSpec& spec);
std::vector<SpecOption> SpecOptions(const IrlSdreSpec& spec);
std::vector<SpecOption> SpecOptions(const UncontrolledSpec& spec);
/// The options of whichever spec it holds.
std::vector<SpecOption> SpecOptions(const ControllerSpec& spec);

}  // namespace sdre
