// Every option of every controller spec, as summary.json's provenance shows it.
#include <sdre/control/spec_options.hpp>

#include <sdre/io/scenario.hpp>

#include <gtest/gtest.h>

#include <set>
#include <string>
#include <vector>

namespace sdre {
namespace {

std::set<std::string> KeysOf(const std::vector<SpecOption>& options) {
  std::set<std::string> keys;
  for (const SpecOption& o : options) keys.insert(o.key);
  return keys;
}

TEST(SpecOptions, KeysAreUniqueForEveryController) {
  for (const ControllerEntry& e : Controllers()) {
    const std::vector<SpecOption> options = SpecOptions(e.defaults);
    EXPECT_EQ(KeysOf(options).size(), options.size()) << e.name;
  }
}

TEST(SpecOptions, DefaultsAreTheSpecsDefaults) {
  // The documented defaults (sdre.hpp, care.hpp, irl.hpp), not the code's output.
  const std::vector<SpecOption> sdre = SpecOptions(ControllerSpec(SdreSpec{}));
  const auto find = [](const std::vector<SpecOption>& v, const std::string& key) -> const SpecOptionValue* {
    for (const SpecOption& o : v)
      if (o.key == key) return &o.value;
    return nullptr;
  };
  ASSERT_NE(find(sdre, "care.residual_tolerance"), nullptr);
  EXPECT_EQ(std::get<double>(*find(sdre, "care.residual_tolerance")), 1e-8);
  EXPECT_EQ(std::get<std::string>(*find(sdre, "care.method")), "auto");
  EXPECT_EQ(std::get<std::string>(*find(sdre, "warm_start")), "none");
  EXPECT_EQ(std::get<bool>(*find(sdre, "care.balance")), true);
  const std::vector<SpecOption> irl = SpecOptions(ControllerSpec(IrlSdreSpec{}));
  EXPECT_EQ(std::get<std::string>(*find(irl, "learner")), "paper");
  EXPECT_EQ(std::get<std::int64_t>(*find(irl, "irl.max_iterations")), 100);
  EXPECT_EQ(std::get<double>(*find(irl, "irl.window")), 0.1);
  EXPECT_EQ(std::get<std::uint64_t>(*find(irl, "seed")), 1u);
  EXPECT_TRUE(SpecOptions(ControllerSpec(UncontrolledSpec{})).empty());
}

// Each key a scenario's [controllers.NAME] table takes, set to a value other than its default,
// changes an option whose key ends in that key (or, for the keys whose member is named
// otherwise, in that member): nothing a scenario can set is missing from the provenance.
TEST(SpecOptions, EveryScenarioKeyShowsUp) {
  struct Case {
    std::string controller, setting, key, member;  // member: "" for the key itself
  };
  const std::vector<Case> cases = {
      {"sdre", "residual_tolerance = 1e-9", "residual_tolerance", ""},
      {"sdre", "care_method = \"schur\"", "care_method", "method"},
      {"sdre", "warm_start = true", "warm_start", ""},
      {"irl_sdre", "learner = \"paper\"", "learner", ""},  // an empty table is known_b
      {"irl_sdre", "variant = \"rk4\"", "variant", "source"},
      {"irl_sdre", "max_iterations = 7", "max_iterations", ""},
      {"irl_sdre", "rollouts = 20", "rollouts", ""},
      {"irl_sdre", "sample_time = 0.002", "sample_time", ""},
      {"irl_sdre", "window = 0.2", "window", ""},
      {"irl_sdre", "noise = 0.02", "noise", ""},
      {"irl_sdre", "tolerance = 1e-5", "tolerance", ""},
      {"irl_sdre", "initial_poles = [-3.0, -4.0]", "initial_poles", ""},
      {"irl_sdre", "seed = 9", "seed", ""},
      {"irl_sdre", "max_rollout_samples = 1e6", "max_rollout_samples", ""},
      {"irl_sdre", "learner = \"known_b\"\niterations = 5", "iterations", ""},
      {"irl_sdre", "learner = \"known_b\"\nsteps = 3", "steps", ""},
      {"irl_sdre", "learner = \"model_free\"\nexploration = 0.5", "exploration", ""},
      {"irl_sdre", "learner = \"known_b\"\ninitial_gain = [[1.0, 2.0]]", "initial_gain", ""},
  };
  const std::string model = R"(
[model]
states = ["x1", "x2"]
inputs = ["u"]
A = [["0", "1"], ["-1", "0"]]
B = [[0], [1]]
[cost]
Q = [[1, 0], [0, 1]]
R = [[1]]
[simulation]
x0 = [1.0, 0.0]
t_final = 1.0
)";
  std::set<std::string> covered;
  for (const Case& c : cases) {
    // The learner alone as the baseline of a learner's own keys.
    const bool own = c.setting.find('\n') != std::string::npos;
    const std::string base_setting = own ? c.setting.substr(0, c.setting.find('\n')) : "";
    const Scenario base = ParseScenario(model + "[controllers." + c.controller + "]\n" + base_setting + "\n", "t.toml");
    const Scenario set = ParseScenario(model + "[controllers." + c.controller + "]\n" + c.setting + "\n", "t.toml");
    const std::vector<SpecOption> before = SpecOptions(base.controllers.at(0)), after = SpecOptions(set.controllers.at(0));
    ASSERT_EQ(KeysOf(before), KeysOf(after));
    const std::string member = c.member.empty() ? c.key : c.member;
    bool changed = false;
    for (std::size_t i = 0; i < before.size(); ++i) {
      const std::string& k = before[i].key;
      const bool named = k == member || (k.size() > member.size() && k.compare(k.size() - member.size() - 1, std::string::npos, "." + member) == 0);
      if (named && before[i].value != after[i].value) changed = true;
    }
    EXPECT_TRUE(changed) << c.controller << ": " << c.setting;
    covered.insert(c.controller + "." + c.key);
  }
  // The cases cover every key of every controller's table.
  for (const ControllerEntry& e : Controllers())
    for (const std::string& key : e.keys) EXPECT_EQ(covered.count(e.name + "." + key), 1u) << e.name << "." << key;
}

}  // namespace
}  // namespace sdre
