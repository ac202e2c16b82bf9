#pragma once
// What `sdre run` and `sdre paper` share: command-line overrides of a scenario, running it, and
// printing / writing the results.

#include <sdre/io/scenario.hpp>

#include "sim_flags.hpp"

#include <CLI/CLI.hpp>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace sdre::cli {

struct ScenarioArgs {
  std::vector<std::string> controllers;  // --controller, repeatable
  std::string out;                       // --out; empty: no files
  bool json = false;                     // --json
  std::optional<std::uint64_t> seed;     // --seed
  /// --x0, --t-final, --rel-tol, --abs-tol, --max-time, --output-times, --control,
  /// --control-period, --hold, --trigger, --min-update-gap: SimOptions' table (sim_flags.hpp).
  SimFlags sim;
  int repeat = 1;
  /// The controllers' own flags (ControllerEntry::flags: irl_sdre's --learner, ...), by name.
  std::map<std::string, std::optional<std::string>> controller_flags;
  bool strict = false;                   // --strict: exit kExitRunFailed when a controller's run fails
  std::optional<std::string> figure_size;   // --figure-size WxH (pixels)
  bool no_title = false;                 // --no-title
};

/// Registers the options shared by `run` and `paper` on sub.
void AddScenarioOptions(CLI::App* sub, ScenarioArgs& args);

/// Applies the overrides, runs, prints the table (or the JSON) and writes --out. Returns the exit
/// code. @throws std::invalid_argument for overrides that do not fit the scenario.
int RunScenarioCommand(Scenario scenario, const ScenarioArgs& args);

}  // namespace sdre::cli
