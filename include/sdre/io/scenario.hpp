#pragma once
/// @file
/// A scenario: a model, the simulation settings and the controllers to compare.

#include <sdre/control/controller.hpp>
#include <sdre/model/model.hpp>
#include <sdre/sim/simulate.hpp>
#include <sdre/io/sweep_plan.hpp>

#include <cstdint>
#include <map>
#include <optional>
#include <utility>
#include <filesystem>
#include <stdexcept>
#include <string_view>
#include <string>
#include <vector>

namespace sdre {

struct Scenario {
  std::string name;
  Model model;
  SimOptions sim;
  std::vector<ControllerSpec> controllers;  ///< run in this order
  std::map<std::string, double> constants;  ///< the file's [constants], as read (or overridden)
  /// The file's [sweep] table (axes named and checked against the model; `sdre sweep` runs it).
  std::optional<SweepPlan> sweep;
  /// Where the scenario came from: the path given to LoadScenario(), the `source` of
  /// ParseScenario(), "builtin:paper.toml" for BuiltinPaperScenario(), "" for one built in code.
  std::string source;
  /// The TOML text it was parsed from ("" for one built in code): its SHA-256 is the provenance.
  std::string source_text;
};

/// A scenario file that cannot be used: where ("paper.toml:12:5" or "paper.toml: [model].A[1][0]")
/// and what was expected. what() is the one-line message for the user.
class ScenarioError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// Parses a scenario in TOML (the format of scenarios/paper.toml). `source` names the text in
/// messages (a file name). Unknown keys and tables are errors, reported by name.
/// @throws ScenarioError with the location and what was expected.
Scenario ParseScenario(std::string_view toml_text, const std::string& source);
/// The same with some [constants] replaced by the given values before anything is built from them
/// (a sweep over a constant). @throws ScenarioError also for a name not in [constants].
Scenario ParseScenario(std::string_view toml_text, const std::string& source,
                       const std::vector<std::pair<std::string, double>>& constants);

/// Reads and parses a scenario file. @throws ScenarioError (also when the file cannot be read).
Scenario LoadScenario(const std::filesystem::path& path);

/// The text of scenarios/paper.toml, compiled into the library.
std::string_view BuiltinPaperScenarioToml();

/// ParseScenario() of the built-in paper.toml: what `sdre paper` runs. Gives the same numbers as
/// PaperScenario(), through the expression-evaluated model.
Scenario BuiltinPaperScenario();

/// Simulates every controller of the scenario in order; each run's time_s is the median of
/// `repeats` runs (SimulateTimed). @throws std::invalid_argument as Simulate().
std::vector<Run> RunScenario(const Scenario& scenario, int repeats = 1);

/// The paper's experiment (Section V): the paper model, x0 = [3, 1], t in [0, 10], ode45 at
/// MATLAB's defaults, and the controllers SDRE, IRL-SDRE (paper variant, the given seed) and
/// uncontrolled, in the order of Table I.
Scenario PaperScenario(std::uint64_t seed = 1);

}  // namespace sdre
