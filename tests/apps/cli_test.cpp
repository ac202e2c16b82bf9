// The command-line tool as a user meets it: exit codes, messages, files written.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "support/cli_support.hpp"

#include <sdre/version.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <ctime>
#include <iterator>
#include <cmath>
#include <utility>
#include <vector>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <sys/stat.h>
#include <sys/wait.h>

namespace {

namespace fs = std::filesystem;
using testing::HasSubstr;

using sdre::test::FreshDir;
using sdre::test::Outcome;
using sdre::test::RunCli;

TEST(Cli, PaperWritesTableSummaryAndCsvs) {
  const fs::path dir = FreshDir("paper");
  const Outcome r = RunCli("paper --out " + dir.string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("9.2113285"));
  EXPECT_THAT(r.output, HasSubstr("cost(true)"));
  for (const char* f : {"summary.json", "sdre.csv", "irl_sdre.csv", "uncontrolled.csv"})
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  std::ifstream in(dir / "summary.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["scenario"], "paper");
  EXPECT_EQ(j["seed"], 1);
  ASSERT_EQ(j["results"].size(), 3u);
  EXPECT_EQ(j["results"][0]["approach"], "sdre");
  EXPECT_EQ(j["results"][0]["output_points"], 97);
  EXPECT_EQ(j["results"][0]["rhs_evaluations"], 151);
  EXPECT_EQ(j["results"][0]["diagnostics"]["care_solves"], 151 + 72);
  EXPECT_EQ(j["results"][0]["control"], "continuous");
  EXPECT_EQ(j["results"][0]["cause"], "none");
  EXPECT_EQ(j["results"][2]["cause"], "integrator.tolerance_not_met");
  EXPECT_EQ(j["results"][2]["status"], "diverged");
  EXPECT_TRUE(j["results"][2]["cost"].is_null());
  EXPECT_TRUE(j["results"][2]["cost_trapz"].is_null());
  std::ifstream csv(dir / "sdre.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header, "t,x1,x2,u,K1,K2");
  fs::remove_all(dir);
}

TEST(Cli, BadArgumentsExitWithCode2AndAMessage) {
  const fs::path dir = FreshDir("bad");
  for (const std::string args : {"paper --seed abc", "paper --rel-tol -1", "paper --repeat 0", "paper --bogus",
                                 "nosuchcommand", ""}) {
    const Outcome r = RunCli(args + " --out " + dir.string());
    EXPECT_EQ(r.code, 2) << args << "\n" << r.output;
    EXPECT_FALSE(r.output.empty()) << args;
    EXPECT_FALSE(fs::exists(dir)) << "bad input must write nothing: " << args;
  }
  const Outcome r = RunCli("paper --rel-tol -1");
  EXPECT_THAT(r.output, HasSubstr("--rel-tol"));
}

TEST(Cli, UnwritableOutputDirectoryIsAnErrorNotACrash) {
  const fs::path file = FreshDir("file");
  std::ofstream(file) << "a regular file";
  const Outcome r = RunCli("paper --out " + (file / "sub").string());
  EXPECT_EQ(r.code, 3);  // a file could not be written (a crash would be a signal, not 3)
  EXPECT_THAT(r.output, HasSubstr((file / "sub").string()));
  fs::remove(file);
}

TEST(Cli, HelpExitsZero) {
  const Outcome r = RunCli("paper --help");
  EXPECT_EQ(r.code, 0);
  EXPECT_THAT(r.output, HasSubstr("--seed"));
}

TEST(Cli, VersionIsTheProjectsVersion) {
  // project(sdre VERSION ...) in CMakeLists.txt, through the generated sdre/version.hpp.
  const Outcome r = RunCli("--version");
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(r.output, std::string("sdre ") + sdre::kVersion + "\n");
  EXPECT_THAT(std::string(sdre::kVersion), ::testing::MatchesRegex("[0-9]+\\.[0-9]+\\.[0-9]+"));
}

}  // namespace

namespace {

// The JSON without what depends on the moment and on how the scenario was named: the run
// times, the provenance's date and path (its SHA-256 stays: the built-in text is the file's).
std::string WithoutTimes(const std::string& json_text) {
  nlohmann::json j = nlohmann::json::parse(json_text);
  for (auto& r : j["results"]) r.erase("time_s");
  j["provenance"].erase("date");
  j["provenance"].erase("scenario_path");
  return j.dump();
}

TEST(CliRun, PaperScenarioFileGivesExactlyTheNumbersOfSdrePaper) {
  const fs::path dir = FreshDir("json");
  const Outcome run = RunCli(std::string("run ") + SDRE_SCENARIO_DIR + "/paper.toml --json");
  const Outcome paper = RunCli("paper --json --out " + dir.string());
  ASSERT_EQ(run.code, 0) << run.output;
  ASSERT_EQ(paper.code, 0) << paper.output;
  EXPECT_EQ(WithoutTimes(run.output), WithoutTimes(paper.output));
  for (const std::string seed : {"2", "5"}) {
    const Outcome a = RunCli(std::string("run ") + SDRE_SCENARIO_DIR + "/paper.toml --json --seed " + seed);
    const Outcome b = RunCli("paper --json --seed " + seed + " --out " + dir.string());
    EXPECT_EQ(WithoutTimes(a.output), WithoutTimes(b.output)) << "seed " << seed;
  }
  fs::remove_all(dir);
}

TEST(CliRun, WritesDataAndFigures) {
  const fs::path dir = FreshDir("run");
  const Outcome r = RunCli(std::string("run ") + SDRE_SCENARIO_DIR + "/van_der_pol.toml --controller sdre --out " + dir.string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(fs::exists(dir / "summary.json"));
  EXPECT_TRUE(fs::exists(dir / "sdre.csv"));
  EXPECT_FALSE(fs::exists(dir / "irl_sdre.csv")) << "--controller sdre runs only sdre";
  EXPECT_TRUE(fs::exists(dir / "sdre.png") || r.output.find("figures skipped") != std::string::npos);
  fs::remove_all(dir);
}

TEST(CliRun, BadScenarioIsOneErrorLineExitCode2AndNothingWritten) {
  const fs::path dir = FreshDir("badrun");
  const fs::path file = FreshDir("bad") .string() + ".toml";
  std::ofstream(file) << "name = \"bad\"\n[model]\nstates = [\"x1\"]\ninputs = [\"u\"]\nA = [[\"1 + y\"]]\n"
                         "B = [[1]]\n[cost]\nQ = [[1]]\nR = [[1]]\n[simulation]\nx0 = [1.0]\nt_final = 1.0\n"
                         "[controllers.sdre]\n";
  const Outcome r = RunCli("run " + file.string() + " --out " + dir.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr(file.string() + ":5:"));
  EXPECT_THAT(r.output, HasSubstr("unknown variable 'y'"));
  EXPECT_FALSE(fs::exists(dir));
  const Outcome missing = RunCli("run /nonexistent/scenario.toml --out " + dir.string());
  EXPECT_EQ(missing.code, 2);
  EXPECT_FALSE(fs::exists(dir));
  const Outcome x0 = RunCli(std::string("run ") + SDRE_SCENARIO_DIR + "/paper.toml --x0 1,abc --out " + dir.string());
  EXPECT_EQ(x0.code, 2);
  EXPECT_THAT(x0.output, HasSubstr("--x0"));
  EXPECT_FALSE(fs::exists(dir));
  fs::remove(file);
}

}  // namespace

namespace {

fs::path WriteJsonFile(const std::string& name, const std::string& text) {
  const fs::path p = FreshDir(name).string() + ".json";
  std::ofstream(p) << text;
  return p;
}

// The double integrator: P = [[sqrt 3, 1], [1, sqrt 3]] (derived in tests/linalg/care_test.cpp).
TEST(CliCare, SolvesAndPrintsJson) {
  const fs::path f = WriteJsonFile("care_ok", R"({"A": [[0, 1], [0, 0]], "B": [[0], [1]], "Q": [[1, 0], [0, 1]], "R": [[1]]})");
  for (const std::string method : {"auto", "schur", "closed_form", "newton", "pencil"}) {
    const Outcome r = RunCli("care " + f.string() + " --method " + method + " --repeat 5");
    ASSERT_EQ(r.code, 0) << r.output;
    const nlohmann::json j = nlohmann::json::parse(r.output);
    EXPECT_EQ(j["status"], "solved");
    EXPECT_NEAR(j["P"][0][0].get<double>(), std::sqrt(3.0), 1e-12) << method;
    EXPECT_NEAR(j["P"][0][1].get<double>(), 1.0, 1e-12) << method;
    EXPECT_NEAR(j["K"][0][1].get<double>(), std::sqrt(3.0), 1e-12) << method;
    EXPECT_LT(j["residual"].get<double>(), 1e-13);
    EXPECT_LT(j["closed_loop_abscissa"].get<double>(), 0.0);
    EXPECT_GT(j["time_ns"].get<double>(), 0.0);
    EXPECT_TRUE(j["method"].is_string());
    if (method == "pencil") EXPECT_EQ(j["method"], "pencil");
    EXPECT_FALSE(j.contains("warning")) << method;
  }
  fs::remove(f);
}

// CAREX 2.5 at eps = 0: the Hamiltonian's eigenvalues +-i are double, so the stabilizing solution
// exists only by rounding; the result is solved, with a warning in the JSON.
TEST(CliCare, SmallStabilityMarginIsWarned) {
  // CAREX 2.5 at eps = 1e-6: closed-loop eigenvalues -1e-6 +- i.
  const fs::path f = WriteJsonFile("care_warn", R"({"A": [[2.999999, 1], [4, 1.999999]], "B": [[1], [1]],
      "Q": [[-10.999996, -4.999998], [-4.999998, -1.999998]], "R": [[1]]})");
  const Outcome r = RunCli("care " + f.string());
  ASSERT_EQ(r.code, 0) << r.output;
  const nlohmann::json j = nlohmann::json::parse(r.output);
  EXPECT_EQ(j["status"], "solved");
  ASSERT_TRUE(j.contains("warning")) << r.output;
  EXPECT_THAT(j["warning"].get<std::string>(), HasSubstr("small stability margin"));
  fs::remove(f);
}

TEST(CliCare, DoubleEigenvalueOnTheAxisIsNoStabilizingSolution) {
  // CAREX 2.5 at eps = 0 (SciPy's CAREX #11): the only real solution leaves the closed loop at +-i.
  const fs::path f = WriteJsonFile("care_axis", R"({"A": [[3, 1], [4, 2]], "B": [[1], [1]], "Q": [[-11, -5], [-5, -2]], "R": [[1]]})");
  for (const char* method : {"auto", "schur", "pencil", "closed_form"}) {
    const Outcome r = RunCli("care " + f.string() + " --method " + method);
    EXPECT_EQ(r.code, 1) << method << ": " << r.output;
    // closed_form falls back here, and says so on stderr before the JSON.
    const nlohmann::json j = nlohmann::json::parse(r.output.substr(r.output.find('{')));
    EXPECT_EQ(j["status"], "imaginary_axis_eigenvalues") << method;
    EXPECT_TRUE(j["P"].is_null()) << method;
  }
  fs::remove(f);
}

TEST(CliCare, NoStabilizingSolutionExitsWith1AndPrintsNoP) {
  const fs::path f = WriteJsonFile("care_ns", R"({"A": [[0, 1], [0, 0]], "B": [[1], [0]], "Q": [[1, 0], [0, 1]], "R": [[1]]})");
  const Outcome r = RunCli("care " + f.string());
  EXPECT_EQ(r.code, 1) << r.output;
  const nlohmann::json j = nlohmann::json::parse(r.output);
  EXPECT_EQ(j["status"], "not_stabilizable");
  EXPECT_TRUE(j["P"].is_null());
  EXPECT_THAT(j["message"].get<std::string>(), HasSubstr("not stabilizable"));
  fs::remove(f);
}

TEST(CliCare, BadInputExitsWith2AndAMessage) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"{\"A\": [[1, 2], [3, 4]", "malformed JSON"},
      {R"({"A": [[1, 0], [0, 1]], "B": [[1], [1], [1]], "Q": [[1, 0], [0, 1]], "R": [[1]]})", "B must be 2 x m"},
      {R"({"A": [[1, 0], [0, 1]], "B": [[1], [1]], "Q": [[1, 0], [0, 1]], "R": [[-1]]})", "R must be positive definite"},
      // JSON has no NaN or Inf; an overflowing number is the nearest a file can get.
      {R"({"A": [[1e999, 0], [0, 1]], "B": [[1], [1]], "Q": [[1, 0], [0, 1]], "R": [[1]]})", "number overflow"},
      {R"({"A": [[1, 0], [0, 1]], "B": [[1], [1]], "Q": [[1, 2], [0, 1]], "R": [[1]]})", "Q must be symmetric"},
      {R"({"A": [[1, "x"], [0, 1]], "B": [[1], [1]], "Q": [[1, 0], [0, 1]], "R": [[1]]})", "\"A\"[0][1] must be a number"},
      {R"({"A": [[1, 0], [0, 1]], "B": [[1], [1]], "Q": [[1, 0], [0, 1]]})", "\"R\" is missing"},
      {R"({"A": [[1, 0], [0, 1]], "B": [[1], [1]], "Q": [[1, 0], [0, 1]], "R": [[1]], "S": 1})", "unknown key \"S\""},
  };
  for (const auto& [text, expected] : cases) {
    const fs::path f = WriteJsonFile("care_bad", text);
    const Outcome r = RunCli("care " + f.string());
    EXPECT_EQ(r.code, 2) << text << "\n" << r.output;
    EXPECT_THAT(r.output, HasSubstr(expected)) << text;
    fs::remove(f);
  }
  EXPECT_EQ(RunCli("care /nonexistent.json").code, 2);
  const fs::path f = WriteJsonFile("care_m", R"({"A": [[1]], "B": [[1]], "Q": [[1]], "R": [[1]]})");
  EXPECT_EQ(RunCli("care " + f.string() + " --method magic").code, 2);
  fs::remove(f);
}

}  // namespace

namespace sdre {
namespace {

// `sdre run --control sampled` writes the same files as a continuous run, with the updates in
// summary.json and the held gains as steps (two rows at each sample instant) in the CSV.
TEST(CliControl, SampledRunWritesTheUsualFilesWithTheUpdates) {
  const fs::path dir = FreshDir("sampled");
  const Outcome r = RunCli(std::string("run ") + SDRE_SCENARIO_DIR +
                           "/paper.toml --control sampled --control-period 0.01 --out " + dir.string());
  ASSERT_EQ(r.code, 0) << r.output;
  for (const char* f : {"summary.json", "sdre.csv", "irl_sdre.csv", "uncontrolled.csv"})
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  std::ifstream in(dir / "summary.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  const nlohmann::json& sdre = j["results"][0];
  EXPECT_EQ(sdre["control"], "sampled");
  EXPECT_EQ(sdre["control_options"]["control_period"], 0.01);
  EXPECT_EQ(sdre["control_options"]["hold"], "input");
  EXPECT_EQ(sdre["gain_updates"], 1000);
  EXPECT_NEAR(sdre["min_update_gap"].get<double>(), 0.01, 1e-12);
  EXPECT_NEAR(sdre["last_update_t"].get<double>(), 9.99, 1e-9);
  std::ifstream csv(dir / "sdre.csv");
  std::string line, previous_t;
  std::getline(csv, line);
  int repeated = 0;
  while (std::getline(csv, line)) {
    const std::string t = line.substr(0, line.find(','));
    if (t == previous_t) ++repeated;
    previous_t = t;
  }
  EXPECT_EQ(repeated, 999);  // every sample instant after t0
  fs::remove_all(dir);
}

TEST(CliControl, TriggeredRunReportsTheUpdatesAndTheGuard) {
  const Outcome r = RunCli(std::string("run ") + SDRE_SCENARIO_DIR +
                           "/paper.toml --controller sdre --control triggered --trigger sdc=0.1 --trigger "
                           "lyapunov=0.5 --json");
  ASSERT_EQ(r.code, 0) << r.output;
  const nlohmann::json j = nlohmann::json::parse(r.output);
  const nlohmann::json& sdre = j["results"][0];
  EXPECT_EQ(sdre["control"], "triggered");
  EXPECT_EQ(sdre["status"], "regulated");
  EXPECT_EQ(sdre["control_options"]["triggers"]["sdc"], 0.1);
  EXPECT_TRUE(sdre.contains("guard_fired"));
  EXPECT_GT(sdre["gain_updates"].get<long>(), 1);
  EXPECT_TRUE(sdre["last_update_t"].is_number());
  EXPECT_TRUE(sdre["min_update_gap"].is_number());
}

TEST(CliControl, BadControlFlagsExit2NamingTheFlagAndWriteNothing) {
  const fs::path dir = FreshDir("badcontrol");
  const std::pair<const char*, const char*> cases[] = {
      {"--control digital", "--control: unknown control mode 'digital'"},
      // Issue 23: a missing period said "got 0"; it says it is missing, naming the flag.
      {"--control sampled", "--control-period: missing: --control sampled needs --control-period H"},
      {"--control sampled --control-period 0", "--control-period: must be finite and > 0, got 0"},
      {"--control sampled --control-period -1", "--control-period: must be finite and > 0, got -1"},
      {"--control sampled --control-period 0.01 --hold state", "--hold: unknown hold 'state'"},
      {"--control-period 0.01", "--control-period: control_period applies to control = sampled"},
      {"--control triggered", "--trigger: triggers: control = triggered needs at least one"},
      {"--control triggered --trigger foo=1", "--trigger: unknown trigger 'foo'"},
      {"--control triggered --trigger sdc", "--trigger: 'sdc' has no value"},
      {"--control triggered --trigger sdc=abc", "--trigger: the value of sdc in 'sdc=abc' is not a finite number"},
      {"--control triggered --trigger sdc=-1", "--trigger: triggers.sdc: delta_A must be finite and > 0, got -1"},
      {"--control triggered --trigger lyapunov=1", "--trigger: triggers.lyapunov: sigma must be in (0, 1), got 1"},
      {"--control triggered --trigger state=0", "--trigger: triggers.state: delta must be finite and > 0, got 0"},
      {"--control triggered --trigger sdc=0.1 --min-update-gap -1", "--min-update-gap: min_update_gap must be"},
      {"--control triggered --trigger lyapunov=0.5 --controller uncontrolled",
       "--trigger lyapunov: the uncontrolled controller has no P"},
  };
  for (const auto& [flags, message] : cases) {
    const Outcome r = RunCli(std::string("paper ") + flags + " --out " + dir.string());
    EXPECT_EQ(r.code, 2) << flags << "\n" << r.output;
    EXPECT_THAT(r.output, HasSubstr(message)) << flags;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << "one line: " << r.output;
    EXPECT_FALSE(fs::exists(dir)) << "bad input must write nothing: " << flags;
  }
}

TEST(CliController, UnknownNameSuggestsTheClosest) {
  const Outcome r = RunCli("paper --controller sdr --json");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("--controller: unknown controller 'sdr'; did you mean 'sdre'? known: sdre, irl_sdre"));
  const Outcome far = RunCli("paper --controller pid --json");
  EXPECT_EQ(far.code, 2) << far.output;
  EXPECT_THAT(far.output, HasSubstr("unknown controller 'pid'; known:"));
}

TEST(CliCare, MethodsHaveOneSpelling) {
  const Outcome r = RunCli("care /dev/null --method closed-form");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.output, HasSubstr("--method: unknown CARE method 'closed-form'; did you mean 'closed_form'? known: auto, schur, closed_form"));
}

}  // namespace
}  // namespace sdre

namespace {

std::string ReadText(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

nlohmann::json ReadJson(const fs::path& p) { return nlohmann::json::parse(ReadText(p)); }

// The SHA-256 of a file by coreutils' sha256sum: an implementation other than sdre's.
std::string Sha256sum(const fs::path& file) {
  FILE* pipe = popen(("sha256sum '" + file.string() + "'").c_str(), "r");
  if (pipe == nullptr) return "popen failed";
  std::array<char, 256> buf{};
  std::string out;
  while (std::fgets(buf.data(), buf.size(), pipe) != nullptr) out += buf.data();
  pclose(pipe);
  return out.substr(0, out.find(' '));
}

// The files in a folder by name, hidden ones too.
std::vector<std::string> Listing(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

TEST(CliProvenance, SummarySaysWhatTheRunsWereMadeFrom) {
  // A Q that depends on x, so that "at x0" shows: Q(x0) = diag(1 + x1^2, 1) = diag(5, 1) at x1 = -2.
  const fs::path dir = FreshDir("prov");
  const fs::path file = FreshDir("prov_scenario").string() + ".toml";
  std::ofstream(file) << "name = \"prov\"\n[model]\nstates = [\"x1\", \"x2\"]\ninputs = [\"u\"]\n"
                         "A = [[\"0\", \"1\"], [\"-1\", \"0\"]]\nB = [[0], [1]]\n[cost]\n"
                         "Q = [[\"1 + x1^2\", \"0\"], [\"0\", \"1\"]]\nR = [[3]]\n[simulation]\nx0 = [1.0, 0.0]\nt_final = 1.0\n"
                         "[controllers.sdre]\nresidual_tolerance = 1e-9\n[controllers.irl_sdre]\n";
  const auto before = std::chrono::system_clock::now();
  const Outcome r = RunCli("run " + file.string() + " --x0 -2,0.5 --t-final 2 --rel-tol 1e-4 --seed 7 --control sampled "
                           "--control-period 0.05 --out " + dir.string());
  ASSERT_EQ(r.code, 0) << r.output;
  const nlohmann::json p = ReadJson(dir / "summary.json").at("provenance");
  EXPECT_EQ(p.at("program_version"), sdre::kVersion);
  EXPECT_EQ(p.at("scenario_path"), file.string());
  EXPECT_EQ(p.at("scenario_sha256"), Sha256sum(file));
  EXPECT_THAT(p.at("scenario_sha256").get<std::string>(), ::testing::MatchesRegex("[0-9a-f]{64}"));
  EXPECT_EQ(p.at("x0"), nlohmann::json({-2.0, 0.5}));
  EXPECT_EQ(p.at("t_final"), 2.0);
  EXPECT_EQ(p.at("Q"), nlohmann::json({{5.0, 0.0}, {0.0, 1.0}}));
  EXPECT_EQ(p.at("R"), nlohmann::json({{3.0}}));
  EXPECT_EQ(p.at("integrator"), "ode45");
  EXPECT_EQ(p.at("rel_tol"), 1e-4);
  EXPECT_EQ(p.at("abs_tol"), 1e-6);
  EXPECT_EQ(p.at("control").at("mode"), "sampled");
  EXPECT_EQ(p.at("control").at("options").at("control_period"), 0.05);
  ASSERT_EQ(p.at("controllers").size(), 2u);
  EXPECT_EQ(p["controllers"][0].at("name"), "sdre");
  EXPECT_EQ(p["controllers"][0]["options"]["care"].at("residual_tolerance"), 1e-9);
  EXPECT_EQ(p["controllers"][1].at("name"), "irl_sdre");
  EXPECT_EQ(p["controllers"][1]["options"].at("seed"), 7);  // --seed, as run
  // ISO 8601 in UTC, and now: within the minute around the run.
  const std::string date = p.at("date");
  ASSERT_THAT(date, ::testing::MatchesRegex("[0-9]{4}-[0-9]{2}-[0-9]{2}T[0-9]{2}:[0-9]{2}:[0-9]{2}Z"));
  std::tm tm{};
  ASSERT_NE(strptime(date.c_str(), "%Y-%m-%dT%H:%M:%SZ", &tm), nullptr);
  const auto at = std::chrono::system_clock::from_time_t(timegm(&tm));
  EXPECT_LT(std::chrono::abs(at - before), std::chrono::minutes(1)) << date;
  fs::remove_all(dir);
  fs::remove(file);
}

TEST(CliProvenance, BuiltInPaperScenarioIsTheShippedFile) {
  const Outcome r = RunCli("paper --controller sdre --json");
  ASSERT_EQ(r.code, 0) << r.output;
  const nlohmann::json p = nlohmann::json::parse(r.output).at("provenance");
  EXPECT_EQ(p.at("scenario_path"), "paper.toml (built in)");
  EXPECT_EQ(p.at("scenario_sha256"), Sha256sum(fs::path(SDRE_SCENARIO_DIR) / "paper.toml"));
  EXPECT_EQ(p.at("x0"), nlohmann::json({3.0, 1.0}));  // the paper, Section V
  EXPECT_EQ(p.at("Q"), nlohmann::json({{1.0, 0.0}, {0.0, 1.0}}));
  EXPECT_EQ(p.at("R"), nlohmann::json({{1.0}}));
}

TEST(CliOut, RerunReplacesTheEarlierRunAndKeepsTheUsersFiles) {
  const fs::path dir = FreshDir("rerun");
  const Outcome first = RunCli("paper --out " + dir.string());
  ASSERT_EQ(first.code, 0) << first.output;
  EXPECT_TRUE(fs::exists(dir / "uncontrolled.csv"));
  std::ofstream(dir / "notes.txt") << "the user's\n";
  const Outcome second = RunCli("paper --controller sdre --out " + dir.string());
  ASSERT_EQ(second.code, 0) << second.output;
  const nlohmann::json j = ReadJson(dir / "summary.json");
  ASSERT_EQ(j.at("results").size(), 1u);
  // The folder holds exactly the second run's files, its manifest and the user's file.
  std::vector<std::string> expected = j.at("files").get<std::vector<std::string>>();
  for (const char* f : {"summary.json", ".sdre-manifest", "notes.txt"}) expected.push_back(f);
  std::sort(expected.begin(), expected.end());
  EXPECT_EQ(Listing(dir), expected);
  EXPECT_THAT(j.at("files"), ::testing::Contains("sdre.csv"));
  for (const std::string& f : Listing(dir)) {
    EXPECT_EQ(f.rfind("irl_sdre", 0), std::string::npos) << f;
    EXPECT_EQ(f.rfind("uncontrolled", 0), std::string::npos) << f;
  }
  EXPECT_EQ(ReadText(dir / "notes.txt"), "the user's\n");
  fs::remove_all(dir);
}

TEST(CliStrict, FailedControllerRunExits4AndTheBaselineDoesNot) {
  const fs::path dir = FreshDir("strict");
  // At t = 0.5 SDRE has not brought x from [3, 1] near the origin: not_regulated.
  const Outcome failed = RunCli("paper --controller sdre --t-final 0.5 --strict --out " + dir.string());
  EXPECT_EQ(failed.code, 4) << failed.output;
  EXPECT_THAT(failed.output, HasSubstr("--strict: not regulated: sdre (not_regulated)"));
  EXPECT_TRUE(fs::exists(dir / "summary.json")) << "--strict still writes the results";
  EXPECT_EQ(ReadJson(dir / "summary.json")["results"][0]["status"], "not_regulated");
  // The paper's uncontrolled row diverges by design; the controllers regulate.
  const Outcome paper = RunCli("paper --strict --out " + dir.string());
  EXPECT_EQ(paper.code, 0) << paper.output;
  // Without --strict the same failure is a status, exit 0.
  EXPECT_EQ(RunCli("paper --controller sdre --t-final 0.5 --out " + dir.string()).code, 0);
  const Outcome help = RunCli("paper --help");
  EXPECT_THAT(help.output, HasSubstr("--strict"));
  fs::remove_all(dir);
}

TEST(CliFigures, FigureSizeAndOutputTimesRefuseNonsense) {
  const fs::path dir = FreshDir("figsize");
  const std::pair<const char*, const char*> cases[] = {
      {"--figure-size 12x", "--figure-size: '12x' is not WIDTHxHEIGHT"},
      {"--figure-size 0x100", "--figure-size: the width in '0x100' is 0 pixels"},
      {"--figure-size 1200x50", "--figure-size: the height in '1200x50' is 50 pixels"},
      {"--figure-size 1200x900x3", "--figure-size: '1200x900x3' is not WIDTHxHEIGHT"},
      {"--figure-size 1200X900", "is not WIDTHxHEIGHT"},
      {"--figure-size 99999x900", "must be in [100, 10000]"},
      {"--output-times 0:0:1", "--output-times: "},
      {"--output-times 0:0.1", "--output-times: "},
      {"--output-times 1:0.1:0", "--output-times: "},
      {"--output-times 0,0.5,abc", "--output-times: "},
      {"--output-times 0.5,0.2", "--output-times: "},
  };
  for (const auto& [flags, message] : cases) {
    const Outcome r = RunCli(std::string("paper ") + flags + " --out " + dir.string());
    EXPECT_EQ(r.code, 2) << flags << "\n" << r.output;
    EXPECT_THAT(r.output, HasSubstr(message)) << flags;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << "one line: " << r.output;
    EXPECT_FALSE(fs::exists(dir)) << "bad input must write nothing: " << flags;
  }
}

// The PNG's size from its IHDR chunk (bytes 16..23: width, height, big-endian).
std::pair<unsigned, unsigned> PngSize(const fs::path& png) {
  const std::string bytes = ReadText(png);
  if (bytes.size() < 24 || bytes.compare(1, 3, "PNG") != 0) return {0, 0};
  const auto be = [&](std::size_t at) {
    unsigned v = 0;
    for (std::size_t i = 0; i < 4; ++i) v = v << 8 | static_cast<unsigned char>(bytes[at + i]);
    return v;
  };
  return {be(16), be(20)};
}

TEST(CliFigures, FigureSizeSetsThePixels) {
  const fs::path dir = FreshDir("figsize_ok");
  const Outcome r = RunCli("paper --controller sdre --figure-size 1000x600 --no-title --out " + dir.string());
  ASSERT_EQ(r.code, 0) << r.output;
  if (!fs::exists(dir / "sdre.png")) GTEST_SKIP() << "no gnuplot: " << r.output;
  // Every figure is W wide; the time plots are H times a multiple of 1/10 high (plot.hpp: a
  // two-panel figure is W x H, one of k panels k/2 H, one panel 3/5 H), the phase portrait square.
  int pngs = 0;
  for (const std::string& f : Listing(dir)) {
    if (fs::path(f).extension() != ".png") continue;
    ++pngs;
    const auto [w, h] = PngSize(dir / f);
    EXPECT_EQ(w, 1000u) << f;
    if (f.rfind("phase", 0) == 0) EXPECT_EQ(h, 1000u) << f;
    else EXPECT_EQ(h % 60, 0u) << f << ": " << h;
    EXPECT_GT(h, 0u) << f;
  }
  EXPECT_GE(pngs, 3);
  fs::remove_all(dir);
}

}  // namespace

// Issue 23, items 7 and 8: bad input found by the second mutation run (tests/reproducers), and
// the messages of the smaller items.
namespace {

namespace fs = std::filesystem;
using sdre::test::FreshDir;
using sdre::test::Outcome;
using sdre::test::RunCli;
using testing::HasSubstr;
using testing::Not;

int Lines(const std::string& text) { return static_cast<int>(std::count(text.begin(), text.end(), '\n')); }

// Every command that reads a file, with that file in the place of its input.
std::vector<std::string> Readers(const std::string& file, const fs::path& out) {
  return {"run " + file + " --json", "care " + file,
          "learn " + file + " --Q '[[1]]' --R '[[1]]' --K0 '[[1]]'",
          "learn " + file + " --config " + file + " --Q '[[1]]' --R '[[1]]' --K0 '[[1]]'",
          "sweep " + file + " --axis x1=0:1:2 --out " + out.string()};
}

// care-crash-02 (`sdre care .` exited 70 with "basic_filebuf::underflow") and its kin: a
// directory given where a file is read is exit 2, one line naming it, for every command.
TEST(CliInputFiles, DirectoryIsRefusedByNameEverywhere) {
  const fs::path out = FreshDir("input_dir_out");
  const fs::path dir = FreshDir("input_dir");
  fs::create_directories(dir);
  for (const std::string& cmd : Readers(dir.string(), out)) {
    const Outcome r = RunCli(cmd);
    EXPECT_EQ(r.code, 2) << cmd << "\n" << r.output;
    EXPECT_THAT(r.output, HasSubstr(dir.string() + ": is a directory")) << cmd;
    EXPECT_EQ(Lines(r.output), 1) << cmd << "\n" << r.output;
  }
  EXPECT_FALSE(fs::exists(out));
  fs::remove_all(dir);
}

// cli-hang-05 (`sdre run /dev/zero` read 4.2 GB in 30 s): devices and FIFOs are refused before a
// byte is read; a FIFO nobody writes to would block an open() forever, so this also shows that
// the check does not open it. The test has a 20 s budget per command (ctest's timeout is larger).
TEST(CliInputFiles, DevicesAndFifosAreRefusedWithoutReading) {
  const fs::path out = FreshDir("input_dev_out");
  const fs::path fifo = FreshDir("input_fifo");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  for (const auto& [file, kind] : {std::pair<std::string, std::string>{"/dev/zero", "is a character device"},
                                   std::pair<std::string, std::string>{fifo.string(), "is a FIFO"}}) {
    for (const std::string& cmd : Readers(file, out)) {
      const auto start = std::chrono::steady_clock::now();
      const Outcome r = RunCli(cmd);
      const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      EXPECT_EQ(r.code, 2) << cmd << "\n" << r.output;
      EXPECT_THAT(r.output, HasSubstr(file + ": " + kind)) << cmd;
      EXPECT_EQ(Lines(r.output), 1) << cmd << "\n" << r.output;
      EXPECT_LT(seconds, 20.0) << cmd;
    }
  }
  fs::remove(fifo);
  EXPECT_FALSE(fs::exists(out));
}

// The documented size limit (64 MiB, include/sdre/io/input_file.hpp): a sparse file one byte
// over it is refused by its size, naming the file and the limit, before it is read.
TEST(CliInputFiles, FileOverTheSizeLimitIsRefused) {
  const fs::path out = FreshDir("input_big_out");
  const fs::path big = FreshDir("input_big") += ".toml";
  { std::ofstream(big.string()).put('#'); }
  fs::resize_file(big, (std::uintmax_t{64} << 20) + 1);  // sparse: no disk space used
  for (const std::string& cmd : Readers(big.string(), out)) {
    const Outcome r = RunCli(cmd);
    EXPECT_EQ(r.code, 2) << cmd << "\n" << r.output;
    EXPECT_THAT(r.output, HasSubstr(big.string() + ": is 64.0 MiB (67108865 bytes), more than the limit of 64.0 MiB"))
        << cmd;
    EXPECT_EQ(Lines(r.output), 1) << cmd << "\n" << r.output;
  }
  // At the limit exactly it is read (and then refused for what it says: not TOML, not a scenario).
  fs::resize_file(big, std::uintmax_t{64} << 20);
  const Outcome at = RunCli("run " + big.string());
  EXPECT_EQ(at.code, 2) << at.output;
  EXPECT_THAT(at.output, Not(HasSubstr("more than the limit"))) << at.output;
  fs::remove(big);
}

// --rel-tol 0 printed the range "0.000000 to 1797693...", the largest double in 309 digits.
TEST(CliMessages, NonPositiveToleranceFlagsSayTheRangeShortly) {
  const std::pair<std::string, std::string> cases[] = {
      {"run " SDRE_SCENARIO_DIR "/paper.toml --rel-tol 0", "--rel-tol: must be in (0, 1) (MATLAB's default is 1e-3), got 0"},
      {"paper --rel-tol 1e300", "--rel-tol: must be in (0, 1) (MATLAB's default is 1e-3), got 1e300"},
      {"paper --rel-tol abc", "--rel-tol: 'abc' is not a finite number"},
      {"paper --abs-tol 0", "--abs-tol: must be > 0, got 0"},
      {"sweep " SDRE_SCENARIO_DIR "/paper.toml --axis x1=0:1:2 --abs-tol -1", "--abs-tol: must be > 0, got -1"},
  };
  for (const auto& [cmd, expected] : cases) {
    const Outcome r = RunCli(cmd);
    EXPECT_EQ(r.code, 2) << cmd << "\n" << r.output;
    EXPECT_THAT(r.output, HasSubstr(expected)) << cmd;
    EXPECT_EQ(Lines(r.output), 1) << r.output;
    EXPECT_LT(r.output.size(), 200u) << r.output;
  }
}

// A sampled scenario without control_period said "got 0"; the file's message names the key and
// says it is missing.
TEST(CliMessages, MissingControlPeriodIsSaidToBeMissing) {
  const fs::path f = FreshDir("no_period") += ".toml";
  std::string text;
  {
    std::ifstream in(SDRE_SCENARIO_DIR "/paper.toml");
    text.assign(std::istreambuf_iterator<char>(in), {});
  }
  const std::string at = "[simulation]\n";
  ASSERT_NE(text.find(at), std::string::npos);
  text.insert(text.find(at) + at.size(), "control = \"sampled\"\n");
  std::ofstream(f.string()) << text;
  const Outcome r = RunCli("run " + f.string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("[simulation].control_period: missing: control = \"sampled\" needs control_period"));
  EXPECT_THAT(r.output, Not(HasSubstr("got 0")));
  EXPECT_EQ(Lines(r.output), 1) << r.output;
  fs::remove(f);
}

// Without gnuplot the warning said "the data are in DIR/.sdre-staging", a folder removed when
// the run ends: it names DIR, where the CSVs and summary.json are.
TEST(CliMessages, NoGnuplotWarningNamesTheFolderTheDataAreIn) {
  const fs::path dir = FreshDir("no_gnuplot");
  const std::string cmd = "PATH=/nonexistent " + std::string(SDRE_CLI_PATH) + " paper --controller sdre --out " +
                          dir.string() + " 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string output;
  for (char buf[4096]; std::fgets(buf, sizeof buf, pipe) != nullptr;) output += buf;
  ASSERT_EQ(WEXITSTATUS(pclose(pipe)), 0) << output;
  EXPECT_THAT(output, HasSubstr("gnuplot not found"));
  EXPECT_THAT(output, HasSubstr("the data are in " + dir.string() + "\n")) << output;
  EXPECT_THAT(output, Not(HasSubstr(".sdre-staging"))) << output;
  EXPECT_TRUE(fs::exists(dir / "sdre.csv"));
  EXPECT_TRUE(fs::exists(dir / "summary.json"));
  EXPECT_FALSE(fs::exists(dir / ".sdre-staging"));
  fs::remove_all(dir);
}

// Issue 23, item 4: the region-of-attraction map colours a point by its row's outcome, and a
// point whose state blew up before the CARE failed was "controller_failed" (black) rather than
// "diverged". x1'' = x1^3 + u / (1 + x1^6), |u| <= 1, escapes from every x1 >= 1 at rest.
TEST(CliSweep, BlowUpsBeforeAControllerFailureAreDivergedPoints) {
  const fs::path dir = FreshDir("sweep_escape");
  const fs::path f = FreshDir("sweep_escape_file") += ".toml";
  std::ofstream(f.string()) << R"toml(name = "escape"
[model]
states = ["x1", "x2"]
inputs = ["u"]
A = [[0, 1], ["x1^2", 0]]
B = [[0], ["1/(1 + x1^6)"]]
u_min = [-1]
u_max = [1]
[cost]
Q = [[1, 0], [0, 1]]
R = [[1]]
[simulation]
x0 = [3.0, 0.0]
t_final = 10.0
[controllers.sdre]
)toml";
  const Outcome r = RunCli("sweep " + f.string() + " --axis x1=1:3:3 --no-figures --out " + dir.string());
  ASSERT_EQ(r.code, 0) << r.output;
  std::ifstream csv(dir / "sweep.csv");
  std::string line;
  std::getline(csv, line);
  ASSERT_EQ(line.rfind("point,x1,controller,status,outcome,cause,", 0), 0u) << line;
  int rows = 0;
  while (std::getline(csv, line)) {
    ++rows;
    EXPECT_THAT(line, HasSubstr(",sdre,diverged,diverged,care.")) << line;
  }
  EXPECT_EQ(rows, 3);
  fs::remove_all(dir);
  fs::remove(f);
}

}  // namespace
