// The controllers' option tables (controller_option_keys.hpp, care_option_keys.hpp) through their
// front ends (issue 24, item 2): every key of [controllers.sdre] and [controllers.irl_sdre] is
// documented in scenarios/README.md with the table's default, which is the struct's; every CARE
// option's documented default is CareOptions{}'s; a refusal is data (key, value, reason); and a
// bad option in a scenario file or on the command line is refused naming the key or flag and the
// value the user wrote. The Python keywords are python/tests/test_controller_option_keys.py's.
//
// The independent references are the README a user reads and values written in the test.
#include <sdre/control/controller_option_keys.hpp>
#include <sdre/control/registry.hpp>
#include <sdre/control/spec_options.hpp>
#include <sdre/io/scenario.hpp>
#include <sdre/linalg/care_option_keys.hpp>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <limits>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "support/cli_support.hpp"

namespace sdre {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The rows `| \`key\` | default | meaning |` of the README's section that starts with `heading`
// (up to the next heading of any level): key -> default, backticks and quotes removed.
std::map<std::string, std::string> DocumentedDefaults(const std::string& heading) {
  const std::string text = ReadText(std::string(SDRE_SOURCE_DIR) + "/scenarios/README.md");
  const auto a = text.find("\n" + heading + "\n");
  EXPECT_NE(a, std::string::npos) << heading << " is not a heading of scenarios/README.md";
  if (a == std::string::npos) return {};
  const auto b = text.find("\n#", a + 1);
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

// The struct's value against a default's text: a number as a number, a spelling or a flag as
// written, "automatic" as 0 or nothing (the struct's "fill in" value), "none" as nothing set.
bool DefaultIs(const OptionValue& v, const std::string& text) {
  if (text == "automatic" || text == "none") {
    if (const auto* d = std::get_if<double>(&v)) return *d == 0.0;
    if (const auto* i = std::get_if<long long>(&v)) return *i == 0;
    if (const auto* x = std::get_if<std::vector<double>>(&v)) return x->empty();
    return false;
  }
  if (const auto* s = std::get_if<std::string>(&v)) return *s == text;
  if (const auto* b = std::get_if<bool>(&v)) return (*b ? "true" : "false") == text;
  char* end = nullptr;
  const double d = std::strtod(text.c_str(), &end);
  if (end == text.c_str() || *end != '\0') return false;
  if (const auto* x = std::get_if<double>(&v)) return *x == d;
  if (const auto* i = std::get_if<long long>(&v)) return static_cast<double>(*i) == d;
  return false;
}

template <typename S>
void ExpectDocumented(const OptionKey<S>& key, const std::map<std::string, std::string>& documented, const S& defaults,
                      const std::string& where) {
  const std::string name(key.name);
  const auto it = documented.find(name);
  ASSERT_NE(it, documented.end()) << name << " is a key of the table but not in " << where;
  EXPECT_EQ(it->second, key.default_text) << where << " " << name << ": the README's default is not the table's";
  EXPECT_TRUE(DefaultIs(key.get(defaults), std::string(key.default_text)))
      << where << " " << name << ": the struct does not hold the documented default " << key.default_text;
  EXPECT_FALSE(key.doc.empty()) << name;
  EXPECT_FALSE(key.range.empty()) << name;
}

TEST(ControllerOptionKeys, TheSdreKeysAreDocumentedWithTheTablesDefaultWhichIsTheStructs) {
  const auto documented = DocumentedDefaults("### `[controllers.sdre]`");
  ASSERT_EQ(documented.size(), SdreSpecKeys().size()) << "a documented key the table lacks, or the reverse";
  for (const OptionKey<SdreSpec>& key : SdreSpecKeys()) ExpectDocumented(key, documented, SdreSpec{}, "[controllers.sdre]");
  EXPECT_EQ(SdreSpec::Keys(), std::vector<std::string>({"residual_tolerance", "care_method", "warm_start"}));
}

// Each declaration against the README's table of the learners it applies to: every learner's keys
// against an empty table's spec (known_b), the paper's against IrlSdreSpec{} (the paper's learner),
// the real-time learners' against the empty table's.
TEST(ControllerOptionKeys, TheIrlSdreKeysAreDocumentedWithTheTablesDefaultWhichIsTheStructs) {
  const auto every = DocumentedDefaults("### `[controllers.irl_sdre]`");
  const auto paper = DocumentedDefaults("#### `[controllers.irl_sdre]` with learner `paper`");
  const auto real_time = DocumentedDefaults("#### `[controllers.irl_sdre]` with learner `known_b` or `model_free`");
  ASSERT_GE(every.size() + paper.size() + real_time.size(), 18u) << "the README's tables were not found";
  const IrlSdreSpec scenario = IrlSdreSpec::ScenarioDefaults(), paper_spec;
  std::size_t declared[3] = {0, 0, 0};
  for (const OptionKey<IrlSdreSpec>& key : IrlSdreSpecKeys()) {
    if (key.reported == nullptr) {
      ExpectDocumented(key, every, scenario, "every learner's table");
      ++declared[0];
    } else if (key.reported(paper_spec)) {
      EXPECT_FALSE(key.reported(scenario)) << key.name << " is declared for both kinds of learner at once";
      ExpectDocumented(key, paper, paper_spec, "the paper learner's table");
      ++declared[1];
    } else {
      ExpectDocumented(key, real_time, scenario, "the real-time learners' table");
      ++declared[2];
    }
  }
  EXPECT_EQ(declared[0], every.size()) << "every learner's table documents a key the option table lacks";
  EXPECT_EQ(declared[1], paper.size()) << "the paper learner's table documents a key the option table lacks";
  EXPECT_EQ(declared[2], real_time.size()) << "the real-time table documents a key the option table lacks";
  EXPECT_EQ(IrlSdreSpec::PaperOnlyKeys(), std::vector<std::string>({"variant", "sample_time", "noise", "max_rollout_samples"}));
}

// CareOptions has no README table of its own (only residual_tolerance and the method are a
// scenario's); its documented defaults are the header's, written here.
TEST(ControllerOptionKeys, TheCareOptionsTableHoldsTheStructsDefaults) {
  const std::map<std::string, std::string> header = {
      {"method", "auto"},         {"imaginary_axis_tolerance", "1e-10"}, {"min_rcond", "1e-13"},
      {"stability_margin", "4.4408920985006262e-16"},                    {"axis_rounding_factor", "1"},
      {"warn_margin", "1e-6"},    {"residual_tolerance", "1e-8"},        {"scale", "true"},
      {"balance", "true"},        {"max_refinement_steps", "8"},         {"refine_above", "1e-14"},
      {"fast_path_residual", "1e-13"}, {"pencil_below_rcond", "1e-6"},   {"max_newton_iterations", "8"}};
  EXPECT_EQ(CareOptionKeys().size(), header.size());
  for (const OptionKey<CareOptions>& key : CareOptionKeys()) {
    ASSERT_TRUE(header.count(std::string(key.name))) << key.name;
    EXPECT_EQ(header.at(std::string(key.name)), key.default_text) << key.name;
    EXPECT_TRUE(DefaultIs(key.get(CareOptions{}), std::string(key.default_text))) << key.name;
  }
  EXPECT_EQ(CareOptions{}.stability_margin, 2.0 * std::numeric_limits<double>::epsilon());
}

TEST(ControllerOptionKeys, ARefusalIsDataNamingTheKeyAndTheValue) {
  SdreSpec sdre;
  sdre.care.residual_tolerance = -1e-20;
  auto e = CheckSdreSpec(sdre, 2);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->key, "residual_tolerance");
  EXPECT_EQ(e->value, "-1e-20");
  EXPECT_THAT(e->reason, HasSubstr("residual_tolerance must be finite and > 0, got -1e-20"));
  std::string why;
  EXPECT_FALSE(sdre.care.IsValid(&why));  // the library's text form keeps its prefix
  EXPECT_EQ(why, "CareOptions::" + e->reason);

  IrlSdreSpec known_b = IrlSdreSpec::ScenarioDefaults();
  known_b.rt.max_iterations = 200000;
  e = CheckIrlSdreSpec(known_b, 2);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->key, "max_iterations");  // the message names both iterations keys: the key is the one at fault
  EXPECT_EQ(e->value, "200000");

  IrlSdreSpec paper;
  paper.irl.window = 1e-7;
  e = CheckIrlSdreSpec(paper, 2);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->key, "window");
  EXPECT_EQ(e->value, "1e-07");

  paper = IrlSdreSpec{};
  paper.irl.quadrature = IrlQuadrature::kSource;  // no key of the table sets it: the member's path
  e = CheckIrlSdreSpec(paper, 2);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->key, "irl.quadrature");
}

const char* const kScenario = R"([model]
states = ["x1", "x2"]
inputs = ["u"]
A = [[0.0, 1.0], [-1.0, 0.0]]
B = [[0.0], [1.0]]
[cost]
Q = [[1.0, 0.0], [0.0, 1.0]]
R = [[1.0]]
[simulation]
x0 = [1.0, 0.5]
t_final = 0.01
)";

std::string Refusal(const std::string& controllers) {
  try {
    ParseScenario(std::string(kScenario) + controllers, "bad.toml");
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "accepted";
}

// Main showed std::to_string's six decimals: -1e-20 as "-0.000000", 1e-7 as "0.000000".
TEST(ControllerOptionKeys, ABadControllerOptionInAScenarioFileNamesTheKeyAndTheValue) {
  EXPECT_THAT(Refusal("[controllers.sdre]\nresidual_tolerance = -1e-20\n"),
              HasSubstr("bad.toml:13:22: [controllers.sdre].residual_tolerance: residual_tolerance must be finite and "
                        "> 0, got -1e-20"));
  EXPECT_THAT(Refusal("[controllers.irl_sdre]\nlearner = \"paper\"\nwindow = 1e-7\n"),
              HasSubstr("[controllers.irl_sdre].window: window must be finite and >= sample_time, got 1e-07"));
  EXPECT_THAT(Refusal("[controllers.irl_sdre]\nlearner = \"known_b\"\ntolerance = -0.25\n"),
              HasSubstr("[controllers.irl_sdre].tolerance: tolerance must be >= 0 (0: a fixed number of iterations), "
                        "got -0.25"));
}

// Main named --learner for any refusal of the spec the flags made, and showed -1e-20 as
// "-0.000000".
TEST(ControllerOptionKeys, ABadControllerFlagNamesTheFlagAndTheValue) {
  const std::filesystem::path dir = test::FreshDir("controller_flags");
  std::filesystem::create_directories(dir);
  const std::string file = (dir / "s.toml").string();
  std::ofstream(file) << kScenario << "[controllers.irl_sdre]\n";
  const auto run = [&](const std::string& flags) { return test::RunCli("run " + file + " " + flags); };
  test::Outcome o = run("--learner known_b --irl-iterations 0");
  EXPECT_EQ(o.code, 2);
  EXPECT_EQ(o.output, "sdre: error: --irl-iterations: iterations must be >= 1, got 0\n");
  o = run("--learner known_b --irl-iterations 200000");
  EXPECT_EQ(o.code, 2);
  EXPECT_THAT(o.output, StartsWith("sdre: error: --irl-iterations: iterations and max_iterations must be at most 100000"));
  EXPECT_THAT(o.output, HasSubstr("200000\n"));
  o = run("--irl-tolerance -1e-20");
  EXPECT_EQ(o.code, 2);
  EXPECT_EQ(o.output, "sdre: error: --irl-tolerance: must be > 0, got -1e-20\n");
  std::filesystem::remove_all(dir);
}

// The flags are the table's keys with a flag; each flag's help is its declarations' lines.
TEST(ControllerOptionKeys, IrlSdresFlagsAreTheTablesKeysWithAFlag) {
  std::set<std::string> flags;
  for (const ControllerFlag& f : IrlSdreSpec::Flags()) {
    flags.insert(f.name);
    bool declared = false;
    for (const OptionKey<IrlSdreSpec>& k : IrlSdreSpecKeys())
      if (k.flag == f.name) {
        declared = true;
        EXPECT_THAT(f.help, HasSubstr(std::string(k.doc))) << f.name;
      }
    EXPECT_TRUE(declared) << f.name;
  }
  EXPECT_EQ(flags, std::set<std::string>({"--learner", "--irl-iterations", "--irl-tolerance"}));
}

// summary.json's controller options: every key of a table with a report path is there, at it, with
// the value the table reads from the struct.
TEST(ControllerOptionKeys, TheReportShowsEveryKeyAtItsPath) {
  SdreSpec sdre;
  sdre.care.residual_tolerance = 3e-9;
  std::map<std::string, SpecOptionValue> shown;
  for (const SpecOption& o : SpecOptions(ControllerSpec{sdre})) shown[o.key] = o.value;
  for (const OptionKey<CareOptions>& k : CareOptionKeys()) EXPECT_TRUE(shown.count(std::string(k.report_path))) << k.name;
  EXPECT_EQ(std::get<double>(shown.at("care.residual_tolerance")), 3e-9);
  IrlSdreSpec irl = IrlSdreSpec::ScenarioDefaults();
  irl.rt.window = 0.125;
  shown.clear();
  for (const SpecOption& o : SpecOptions(ControllerSpec{irl})) shown[o.key] = o.value;
  for (const OptionKey<IrlSdreSpec>& k : IrlSdreSpecKeys())
    if (!k.report_path.empty()) EXPECT_TRUE(shown.count(std::string(k.report_path))) << k.report_path;
  EXPECT_EQ(std::get<double>(shown.at("rt.window")), 0.125);
}

}  // namespace
}  // namespace sdre
