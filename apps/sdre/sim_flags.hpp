#pragma once
// The [simulation] keys a command takes as flags (--t-final, --rel-tol, --control, ...), from
// SimOptions' table (sdre/sim/sim_options.hpp): each flag is registered with the table's
// spelling, documentation and range, its text is kept by key, and applying it goes through the
// key's setter, so a flag takes what the scenario file's key takes and a refusal names the flag.

#include <sdre/sim/sim_options.hpp>

#include <CLI/CLI.hpp>

#include <initializer_list>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace sdre::cli {

class SimFlags {
 public:
  /// Registers the flags of `keys` on sub. A number's flag refuses text that is not a finite
  /// number when the command line is parsed; ranges are the table's checks, applied with the
  /// scenario. Returns the options by key, for a command's own extra checks.
  std::map<std::string, CLI::Option*> Add(CLI::App* sub, std::initializer_list<std::string_view> keys);
  /// True when the command line gave the flag of `key`.
  bool Given(std::string_view key) const;
  /// The value of a given flag, as the table types it (n: the number of states, for x0).
  /// @throws std::invalid_argument naming the flag when the text is not such a value.
  OptionValue Value(std::string_view key, int n) const;
  /// Sets `key` from its flag when given. @throws std::invalid_argument naming the flag.
  void Apply(std::string_view key, SimOptions& options, int n) const;
  /// The flag of `key` ("--rel-tol").
  static std::string FlagOf(std::string_view key);

 private:
  std::map<std::string, std::vector<std::string>, std::less<>> texts_;
};

}  // namespace sdre::cli
