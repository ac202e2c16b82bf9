#pragma once
/// @file
/// A table of options, declared once per options struct: each key's name, command-line flag,
/// type, default, range and one line of documentation, with how it is stored into and read back
/// from the struct. The [simulation] table (sim/sim_options.hpp), the CARE options
/// (linalg/care_option_keys.hpp) and the controllers' scenario tables
/// (control/controller_option_keys.hpp) are tables of this kind; the TOML reader, the command
/// line, the Python keywords, the documented-defaults tests and the provenance in summary.json
/// walk them. Validation returns an OptionError (key, value, reason) that each front end formats
/// at its own key, flag or keyword, so no caller parses a message (issue 24, item 2).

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
  kRows,      ///< an array of equally long arrays of numbers (a matrix); its struct's own reader sets it (set is null)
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
  /// Where summary.json's provenance shows the key ("fixed_step", "control.options.hold",
  /// "care.residual_tolerance"; "": not at all), and when the key applies (null: always). In
  /// [simulation] a key that does not apply is null at the top level and left out inside an
  /// object (the control mode's options); in a controller's table a key may be declared once per
  /// kind of controller it applies to (irl_sdre's `window`: the paper learner's, the real-time
  /// learners'), and only the declaration that applies reads the value.
  std::string_view report_path;
  bool (*reported)(const S& options);
  /// Stores a value read as `type`; an error when the value is not one of the key's (an unknown
  /// spelling). Range checks are the struct's Check function's, so a struct set in C++ is checked
  /// the same way. Null for a key its struct's reader sets itself (a kRows matrix).
  std::optional<OptionError> (*set)(S& options, const OptionValue& value);
  /// The value the struct holds, as the front ends would give it (for the documented defaults and
  /// the tests that read each key back).
  OptionValue (*get)(const S& options);
};

/// "1e-06", "0.1", "-1e-20": a double in the fewest significant digits that read back as it
/// (at most 17), as the messages show values.
std::string ShowOptionNumber(double v);

/// A kNumber value as a double (a front end may give an integer for it).
double OptionNumber(const OptionValue& value);

/// The names of a table's keys in its order, each once (a key may be declared once per kind of
/// controller it applies to).
template <typename S>
std::vector<std::string> OptionNames(const std::vector<OptionKey<S>>& keys) {
  std::vector<std::string> names;
  for (const OptionKey<S>& k : keys) {
    bool seen = false;
    for (const std::string& n : names) seen = seen || n == k.name;
    if (!seen) names.emplace_back(k.name);
  }
  return names;
}

}  // namespace sdre
