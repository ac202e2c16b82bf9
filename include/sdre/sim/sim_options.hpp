#pragma once
/// @file
/// The keys of SimOptions (a scenario's [simulation] table), declared once: name, flag, type,
/// default, range and one line of documentation, with how each is stored into and read back from
/// the struct and how it is checked. The TOML reader, the command line, the Python keywords and
/// the documented-defaults test walk this table; validation returns an OptionError (key, value,
/// reason) that each of them formats at its own key, flag or keyword, so no caller parses a
/// message (issue 24, item 2).

#include <sdre/sim/simulate.hpp>

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

namespace sdre {

/// Why an option was refused, as data: the key, the entry inside the key's value when the fault
/// is there (a trigger's name, an index of an array), the offending value as text, and a reason
/// that reads on its own (it names the key, as IsValid's message always did).
struct OptionError {
  std::string key;                   ///< the table's key: "rel_tol", "triggers", "output_times"
  std::string entry;                 ///< inside the value: "sdc" (triggers), "" for the whole value
  std::optional<std::size_t> index;  ///< inside an array value: the entry at fault
  std::string value;                 ///< the value refused, as text ("" when it is missing)
  std::string reason;                ///< one sentence, naming the key
  /// The sentence IsValid gives: "triggers.sdc: " + reason for an entry of a table, else reason.
  std::string Message() const;
};

/// What a key's value is, so a front end knows how to read it from its own source.
enum class OptionType {
  kNumber,    ///< a finite number
  kInteger,   ///< a whole number in [min, max]
  kBool,      ///< true or false
  kEnum,      ///< one of the spellings of an EnumNames table
  kNumbers,   ///< an array of finite numbers (x0)
  kTolerance, ///< a number or an array of numbers, one per state (abs_tol)
  kTimes,     ///< an array of times or a grid text "from:step:to" (output_times); the front end parses the grid
  kTriggers,  ///< a table of trigger names to numbers
};

/// A value as a front end read it, before it is stored into the struct.
using OptionValue = std::variant<double, long long, bool, std::string, std::vector<double>,
                                 std::vector<std::pair<std::string, double>>>;

/// One key of a table of options of the struct S.
template <typename S>
struct OptionKey {
  std::string_view name;     ///< the key of the scenario table and the Python keyword
  std::string_view flag;     ///< the command-line flag that sets it ("--rel-tol"), or "" for none
  OptionType type;
  std::string_view default_text;  ///< the default as scenarios/README.md states it (its leading token)
  std::string_view range;    ///< the values taken, in words
  std::string_view doc;      ///< one line
  long long min = 0, max = 0;  ///< kInteger: the values the readers accept
  /// Where summary.json's provenance shows the key ("fixed_step", "control.options.hold"; "": not
  /// at all), and when (null: always). A key that does not apply is null at the top level and left
  /// out inside an object (the control mode's options).
  std::string_view report_path;
  bool (*reported)(const S& options);
  /// Stores a value read as `type`; an error when the value is not one of the key's (an unknown
  /// spelling). Range checks are Check()'s, so a struct set in C++ is checked the same way.
  std::optional<OptionError> (*set)(S& options, const OptionValue& value);
  /// The value the struct holds, as the front ends would give it (for the documented defaults and
  /// the tests that read each key back).
  OptionValue (*get)(const S& options);
};

/// The keys of SimOptions, in the order Check() tests them.
const std::vector<OptionKey<SimOptions>>& SimOptionKeys();
/// The key named `name`, or null.
const OptionKey<SimOptions>* FindSimOption(std::string_view name);

/// The first thing wrong with options for n states, or nothing: the checks of SimOptions::IsValid,
/// as data. ControlOptions alone: CheckControl.
std::optional<OptionError> CheckSimOptions(const SimOptions& options, int n);
std::optional<OptionError> CheckControl(const ControlOptions& control);

/// "1e-06", "0.10000000000000001": a double with 17 significant digits, as the messages show values.
std::string ShowOptionNumber(double v);

}  // namespace sdre
