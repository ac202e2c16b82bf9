// SimOptions' table of keys (sim_options.hpp) through every front end (issue 24, item 2): every
// key is documented in scenarios/README.md with the table's default, which is the struct's; every
// key is read from a scenario file into the member the table says; every key with a flag is a flag
// of `sdre run` that sets it or is refused naming the flag; and a refusal is data (key, value,
// reason), not a sentence to parse. The Python keywords are python/tests/test_option_keys.py's.
//
// The independent references are the README a user reads, values written in the test, and the
// values read back from summary.json's provenance (written by report.cpp, not by the table).
#include <sdre/io/scenario.hpp>
#include <sdre/sim/sim_options.hpp>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstdlib>
#include <filesystem>
#include <functional>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "support/cli_support.hpp"

namespace sdre {
namespace {

using ::testing::HasSubstr;

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The rows `| \`key\` | default | meaning |` of the README's [simulation] section: key -> default.
std::map<std::string, std::string> DocumentedDefaults() {
  const std::string text = ReadText(std::string(SDRE_SOURCE_DIR) + "/scenarios/README.md");
  const auto a = text.find("### `[simulation]`");
  const auto b = text.find("\n### ", a + 1);
  std::istringstream in(text.substr(a, b - a));
  std::map<std::string, std::string> out;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("| `", 0) != 0) continue;
    const auto k = line.find('`', 3);
    const auto d0 = line.find('|', k) + 1;
    const auto d1 = line.find('|', d0);
    std::string cell = line.substr(d0, d1 - d0);
    cell = cell.substr(cell.find_first_not_of(' '));
    cell = cell.substr(0, cell.find_last_not_of(' ') + 1);
    if (cell.size() >= 2 && cell.front() == '`') cell = cell.substr(1, cell.find('`', 1) - 1);
    if (cell.size() >= 2 && cell.front() == '"') cell = cell.substr(1, cell.size() - 2);
    out[line.substr(3, k - 3)] = cell;
  }
  return out;
}

// The struct's default against the table's default text: a number compared as a number, an enum
// or a flag by its spelling, "none" as nothing set, "required" as no default.
bool DefaultIs(const OptionValue& v, const std::string& text) {
  if (text == "required") return true;
  if (text == "none") {
    if (const auto* d = std::get_if<double>(&v)) return *d == 0.0;
    if (const auto* x = std::get_if<std::vector<double>>(&v)) return x->empty();
    if (const auto* t = std::get_if<std::vector<std::pair<std::string, double>>>(&v)) return t->empty();
    return false;
  }
  if (const auto* s = std::get_if<std::string>(&v)) return *s == text;
  if (const auto* b = std::get_if<bool>(&v)) return (*b ? "true" : "false") == text;
  char* end = nullptr;
  const double d = std::strtod(text.c_str(), &end);
  if (*end != '\0') return false;
  if (const auto* x = std::get_if<double>(&v)) return *x == d;
  if (const auto* i = std::get_if<long long>(&v)) return static_cast<double>(*i) == d;
  if (const auto* x = std::get_if<std::vector<double>>(&v)) return x->size() == 1 && (*x)[0] == d;
  return false;
}

TEST(SimOptionKeys, EveryKeyIsDocumentedWithTheTablesDefaultWhichIsTheStructs) {
  const std::map<std::string, std::string> documented = DocumentedDefaults();
  ASSERT_GE(documented.size(), 20u) << "the README's [simulation] table was not found";
  const SimOptions defaults;
  for (const OptionKey<SimOptions>& key : SimOptionKeys()) {
    const std::string name(key.name);
    const auto it = documented.find(name);
    ASSERT_NE(it, documented.end()) << name << " is a key of the table but not in scenarios/README.md";
    EXPECT_EQ(it->second, key.default_text) << name << ": the README's default is not the table's";
    EXPECT_TRUE(DefaultIs(key.get(defaults), std::string(key.default_text)))
        << name << ": SimOptions{} does not hold the documented default " << key.default_text;
    EXPECT_FALSE(key.doc.empty()) << name;
    EXPECT_FALSE(key.range.empty()) << name;
  }
}

// A value of each key other than its default, the TOML that writes it, and what the key needs
// around it (the mode or integrator it belongs to). A key added to the table without a line here
// fails EveryKeyHasASample.
struct Sample {
  std::string toml;
  OptionValue value;
  std::string context;  // more [simulation] lines
  /// The member, read here and not through the table (so a setter and getter that agree on the
  /// wrong member fail).
  std::function<OptionValue(const SimOptions&)> member;
};

const std::string kSampled = "control = \"sampled\"\ncontrol_period = 0.1\n";
const std::string kTriggered = "control = \"triggered\"\ntriggers = {periodic = 0.1}\n";

OptionValue Vec(const Eigen::VectorXd& v) { return std::vector<double>(v.data(), v.data() + v.size()); }

std::map<std::string, Sample> Samples() {
  using Triggers = std::vector<std::pair<std::string, double>>;
  using O = const SimOptions&;
  const auto triggers = [](O o) -> OptionValue {
    Triggers t;
    if (o.control.triggers.sdc) t.emplace_back("sdc", *o.control.triggers.sdc);
    if (o.control.triggers.state) t.emplace_back("state", *o.control.triggers.state);
    if (o.control.triggers.lyapunov) t.emplace_back("lyapunov", *o.control.triggers.lyapunov);
    if (o.control.triggers.periodic) t.emplace_back("periodic", *o.control.triggers.periodic);
    return t;
  };
  return {
      {"x0", {"[0.5]", std::vector<double>{0.5}, "", [](O o) { return Vec(o.x0); }}},
      {"t0", {"0.25", 0.25, "", [](O o) -> OptionValue { return o.t0; }}},
      {"t_final", {"2.5", 2.5, "", [](O o) -> OptionValue { return o.t_final; }}},
      {"integrator", {"\"rk4\"", std::string("rk4"), "step = 0.01\n",
                      [](O o) -> OptionValue { return std::string(NameOf(o.integrator)); }}},
      {"rel_tol", {"1e-4", 1e-4, "", [](O o) -> OptionValue { return o.ode45.rel_tol; }}},
      {"abs_tol", {"[1e-8]", std::vector<double>{1e-8}, "", [](O o) { return Vec(o.ode45.abs_tol); }}},
      {"refine", {"2", 2LL, "", [](O o) -> OptionValue { return static_cast<long long>(o.ode45.refine); }}},
      {"max_step", {"0.05", 0.05, "", [](O o) -> OptionValue { return o.ode45.max_step; }}},
      {"initial_step", {"0.001", 0.001, "", [](O o) -> OptionValue { return o.ode45.initial_step; }}},
      {"step", {"0.02", 0.02, "integrator = \"euler\"\n", [](O o) -> OptionValue { return o.fixed_step; }}},
      {"regulation_tolerance", {"0.02", 0.02, "", [](O o) -> OptionValue { return o.regulation_tolerance; }}},
      {"regulation_scale_max", {"10.0", 10.0, "", [](O o) -> OptionValue { return o.regulation_scale_max; }}},
      {"regulation_trend_multiple", {"3.0", 3.0, "", [](O o) -> OptionValue { return o.regulation_trend_multiple; }}},
      {"regulation_trend_decay", {"0.5", 0.5, "", [](O o) -> OptionValue { return o.regulation_trend_decay; }}},
      {"output_times", {"[0.0, 0.5, 1.0]", std::vector<double>{0.0, 0.5, 1.0}, "",
                        [](O o) -> OptionValue { return o.output_times; }}},
      {"max_rhs_evaluations", {"1000", 1000LL, "",
                               [](O o) -> OptionValue { return static_cast<long long>(o.max_rhs_evaluations); }}},
      {"max_time", {"5.0", 5.0, "", [](O o) -> OptionValue { return o.max_time; }}},
      {"divergence_ratio", {"100.0", 100.0, "", [](O o) -> OptionValue { return o.divergence_ratio; }}},
      {"true_cost", {"false", false, "", [](O o) -> OptionValue { return o.true_cost; }}},
      {"tolerance_check", {"false", false, "", [](O o) -> OptionValue { return o.tolerance_check; }}},
      {"control", {"\"sampled\"", std::string("sampled"), "control_period = 0.1\n",
                   [](O o) -> OptionValue { return std::string(NameOf(o.control.mode)); }}},
      {"control_period", {"0.125", 0.125, "control = \"sampled\"\n", [](O o) -> OptionValue { return o.control.period; }}},
      {"hold", {"\"gain\"", std::string("gain"), kSampled,
                [](O o) -> OptionValue { return std::string(NameOf(o.control.hold)); }}},
      {"triggers", {"{sdc = 0.2}", Triggers{{"sdc", 0.2}}, "control = \"triggered\"\n", triggers}},
      {"min_update_gap", {"0.01", 0.01, kTriggered, [](O o) -> OptionValue { return o.control.min_update_gap; }}},
  };
}

std::string Scenario1(const std::string& simulation_lines) {
  return "[model]\nstates = [\"x1\"]\ninputs = [\"u\"]\nA = [[1.0]]\nB = [[1.0]]\n"
         "[cost]\nQ = [[1.0]]\nR = [[1.0]]\n[simulation]\n" +
         simulation_lines + "[controllers.sdre]\n";
}

TEST(SimOptionKeys, EveryKeyHasASample) {
  const std::map<std::string, Sample> samples = Samples();
  for (const OptionKey<SimOptions>& key : SimOptionKeys())
    EXPECT_TRUE(samples.count(std::string(key.name))) << key.name << ": add a sample value to Samples()";
  EXPECT_EQ(samples.size(), SimOptionKeys().size());
}

TEST(SimOptionKeys, EveryKeyIsReadFromAScenarioFileIntoItsMember) {
  for (const auto& [name, sample] : Samples()) {
    const OptionKey<SimOptions>* key = FindSimOption(name);
    ASSERT_NE(key, nullptr) << name;
    std::string lines = sample.context;
    if (name != "x0") lines += "x0 = [1.0]\n";
    if (name != "t_final") lines += "t_final = 1.0\n";
    lines += name + " = " + sample.toml + "\n";
    Scenario s;
    try {
      s = ParseScenario(Scenario1(lines), "keys.toml");
    } catch (const std::exception& e) {
      ADD_FAILURE() << name << ": refused: " << e.what();
      continue;
    }
    EXPECT_TRUE(sample.member(s.sim) == sample.value) << name << " was not read into its member";
    EXPECT_TRUE(key->get(s.sim) == sample.value) << name << ": the table's getter reads another member";
    EXPECT_FALSE(key->get(SimOptions{}) == sample.value) << name << ": the sample is the default, so it shows nothing";
  }
}

// ---- the command line --------------------------------------------------------------------

std::filesystem::path WriteScenario(const std::string& name, const std::string& simulation_lines) {
  const std::filesystem::path path = std::filesystem::temp_directory_path() / (name + std::to_string(::getpid()) + ".toml");
  std::ofstream(path) << Scenario1(simulation_lines);
  return path;
}

TEST(SimOptionKeys, EveryFlagOfTheTableIsAFlagOfRun) {
  const test::Outcome help = test::RunCli("run --help");
  ASSERT_EQ(help.code, 0) << help.output;
  int flags = 0;
  for (const OptionKey<SimOptions>& key : SimOptionKeys()) {
    if (key.flag.empty()) continue;
    ++flags;
    EXPECT_THAT(help.output, HasSubstr(std::string(key.flag) + " ")) << key.name;
  }
  EXPECT_GE(flags, 10);
}

// A flag's value lands in the run: summary.json's provenance shows it.
TEST(SimOptionKeys, TheFlagsSetTheirKeys) {
  const std::filesystem::path file = WriteScenario("flags", "x0 = [1.0]\nt_final = 1.0\n");
  const test::Outcome r =
      test::RunCli("run " + file.string() + " --json --x0 0.5 --t-final 0.75 --rel-tol 1e-4 --abs-tol 1e-8 "
                   "--output-times 0:0.25:0.75 --control triggered --trigger sdc=0.2 --min-update-gap 0.01 --max-time 100");
  ASSERT_EQ(r.code, 0) << r.output;
  const nlohmann::json p = nlohmann::json::parse(r.output.substr(r.output.find('{')))["provenance"];
  EXPECT_EQ(p["x0"], nlohmann::json::array({0.5}));
  EXPECT_EQ(p["t_final"], 0.75);
  EXPECT_EQ(p["rel_tol"], 1e-4);
  EXPECT_EQ(p["abs_tol"], 1e-8);
  EXPECT_EQ(p["output_times"]["count"], 4);
  EXPECT_EQ(p["control"]["mode"], "triggered");
  EXPECT_EQ(p["control"]["options"]["triggers"]["sdc"], 0.2);
  EXPECT_EQ(p["control"]["options"]["min_update_gap"], 0.01);
  const test::Outcome sampled =
      test::RunCli("run " + file.string() + " --json --control sampled --control-period 0.125 --hold gain");
  ASSERT_EQ(sampled.code, 0) << sampled.output;
  const nlohmann::json q = nlohmann::json::parse(sampled.output.substr(sampled.output.find('{')))["provenance"];
  EXPECT_EQ(q["control"]["options"]["control_period"], 0.125);
  EXPECT_EQ(q["control"]["options"]["hold"], "gain");
  std::filesystem::remove(file);
}

// Each flag's refusal names the flag (exit 2, one line).
TEST(SimOptionKeys, AFlagsBadValueIsRefusedAtTheFlag) {
  const std::filesystem::path file = WriteScenario("bad_flags", "x0 = [1.0]\nt_final = 1.0\n");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"--x0 1,2", "--x0"},
      {"--t-final -1", "--t-final"},
      {"--rel-tol 2", "--rel-tol"},
      {"--abs-tol -1", "--abs-tol"},
      {"--max-time -1", "--max-time"},
      {"--control digital", "--control"},
      {"--control sampled --control-period -1", "--control-period"},
      {"--hold gain", "--hold"},
      {"--control triggered --trigger foo=1", "--trigger"},
      {"--control triggered --trigger sdc=-1", "--trigger"},
      {"--control triggered --trigger sdc=1 --min-update-gap -1", "--min-update-gap"},
      {"--output-times 0.5:0.5:3", "--output-times"},
  };
  for (const auto& [flags, named] : cases) {
    const test::Outcome r = test::RunCli("run " + file.string() + " " + flags);
    EXPECT_EQ(r.code, 2) << flags << ": " << r.output;
    EXPECT_THAT(r.output, HasSubstr(named)) << flags;
  }
  std::filesystem::remove(file);
}

// ---- a refusal is data ---------------------------------------------------------------------

TEST(SimOptionKeys, ARefusalNamesTheKeyTheValueAndTheReason) {
  SimOptions o;
  o.x0 = Eigen::VectorXd::Ones(2);
  o.ode45.rel_tol = 2.0;
  std::optional<OptionError> e = CheckSimOptions(o, 2);
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->key, "rel_tol");
  EXPECT_EQ(e->value, "2");
  EXPECT_THAT(e->reason, HasSubstr("must be < 1"));
  EXPECT_EQ(e->Message(), e->reason);

  o.ode45.rel_tol = 1e-3;
  o.output_times = {0.0, 0.5, 0.25};
  e = CheckSimOptions(o, 2);
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->key, "output_times");
  ASSERT_TRUE(e->index.has_value());
  EXPECT_EQ(*e->index, 2u);
  EXPECT_EQ(e->value, "0.25");
  EXPECT_THAT(e->reason, HasSubstr("strictly increasing"));

  o.output_times.clear();
  o.control.mode = ControlMode::kTriggered;
  o.control.triggers.sdc = -1.0;
  e = CheckSimOptions(o, 2);
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->key, "triggers");
  EXPECT_EQ(e->entry, "sdc");
  EXPECT_EQ(e->value, "-1");
  EXPECT_THAT(e->reason, HasSubstr("delta_A must be finite and > 0"));
  EXPECT_EQ(e->Message(), "triggers.sdc: " + e->reason);  // IsValid's sentence, as before
  std::string why;
  EXPECT_FALSE(o.IsValid(2, &why));
  EXPECT_EQ(why, e->Message());

  // A spelling the key does not know: the setter's refusal, before any check.
  SimOptions p;
  e = FindSimOption("integrator")->set(p, std::string("rk5"));
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->key, "integrator");
  EXPECT_EQ(e->value, "rk5");
  EXPECT_THAT(e->reason, HasSubstr("known: ode45, rk4, euler"));
}

// The scenario file puts each refusal at the value's line and column, by the error's key.
TEST(SimOptionKeys, TheScenarioReaderPutsARefusalAtItsValue) {
  const auto refusal = [](const std::string& lines) {
    try {
      ParseScenario(Scenario1("x0 = [1.0]\nt_final = 1.0\n" + lines), "at.toml");
    } catch (const ScenarioError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  // line 10 of the file is the first of `lines`
  EXPECT_THAT(refusal("rel_tol = 2.0\n"), HasSubstr("at.toml:12:11: [simulation].rel_tol: rel_tol = 2 must be < 1"));
  EXPECT_THAT(refusal("output_times = [0.0, 0.5, 2.0]\n"), HasSubstr("at.toml:12:16: [simulation].output_times: "));
  EXPECT_THAT(refusal("control = \"triggered\"\ntriggers = {sdc = -1.0}\n"),
              HasSubstr("at.toml:13:19: [simulation].triggers.sdc: delta_A must be finite and > 0, got -1"));
  EXPECT_THAT(refusal("regulation_trend_decay = 1.5\n"),
              HasSubstr("at.toml:12:26: [simulation].regulation_trend_decay: regulation_trend_decay must be in (0, 1)"));
}

}  // namespace
}  // namespace sdre
