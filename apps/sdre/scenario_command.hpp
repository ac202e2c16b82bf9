#pragma once
// What `sdre run` and `sdre paper` share: command-line overrides of a scenario, running it, and
// printing / writing the results.

#include <sdre/io/scenario.hpp>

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
  std::optional<double> rel_tol, abs_tol, t_final;
  std::optional<double> max_time;        // --max-time S (SimOptions::max_time)
  std::string x0;                        // --x0 a,b,...
  int repeat = 1;
  std::optional<std::string> control;    // --control continuous|sampled|triggered
  std::optional<double> control_period;  // --control-period H
  std::optional<std::string> hold;       // --hold input|gain
  std::vector<std::string> triggers;     // --trigger NAME=VALUE, repeatable
  std::optional<double> min_update_gap;  // --min-update-gap T
  /// The controllers' own flags (ControllerEntry::flags: irl_sdre's --learner, ...), by name.
  std::map<std::string, std::optional<std::string>> controller_flags;
  std::optional<std::string> output_times;  // --output-times from:step:to | a,b,c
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
