// The model language's bad input through the command line (issue 13): exit 2, one line naming
// the file, line, column and key, and nothing written. And the shipped systems of the issue run.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "support/cli_support.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <iterator>
#include <fstream>
#include <string>

#ifndef SDRE_SCENARIO_DIR
#error "SDRE_SCENARIO_DIR must name the scenarios/ directory"
#endif

namespace {

namespace fs = std::filesystem;
using testing::HasSubstr;
using sdre::test::FreshDir;
using sdre::test::Outcome;
using sdre::test::RunCli;

std::string Read(const fs::path& p) {
  std::ifstream in(p);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// scenarios/cart_pole_limited.toml with the first `from` replaced by `to`, written to dir/bad.toml.
fs::path Variant(const fs::path& dir, const std::string& from, const std::string& to) {
  std::string text = Read(fs::path(SDRE_SCENARIO_DIR) / "cart_pole_limited.toml");
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  fs::create_directories(dir);
  std::ofstream(dir / "bad.toml") << text;
  return dir / "bad.toml";
}

TEST(LanguageCli, BadModelTextExitsWith2OnOneLineNamingFileLineAndKey) {
  const fs::path dir = FreshDir("language_bad");
  const std::pair<std::pair<std::string, std::string>, std::string> cases[] = {
      {{"D = \"mc + mp*s^2\"", "D = \"mc + mp*D^2\""}, "[expressions].D: 'mc + mp*D^2' refers to itself"},
      {{"s = \"sin(theta)\"", "s = \"sin(theta)*c\""}, "[expressions].s: 'sin(theta)*c' refers to 'c', which is defined after it"},
      {{"gs = \"g*sinc(theta)\"", "gs = \"g*sync(theta)\""}, "[expressions].gs: unknown function 'sync'"},
      {{"[0, \"-mp*gs*c/D\"", "[0, \"-mp*gs*c/D*cos(t)\""}, "[model].A[2][1]: the time 't'"},
      {{"u_min = [-10.0]", "u_min = [10.0]"}, "[model].u_max[0]: u_min must be below u_max"},
      {{"input_labels = [\"F [N]\"]", "input_labels = [\"F [N]\", \"G\"]"}, "[model].input_labels: must have 1 labels"},
      {{"t_final = 10.0", "t_final = 10.0\noutput_times = \"0:0.1\""}, "[simulation].output_times: '0:0.1': a grid is from:step:to"},
  };
  for (const auto& [change, expected] : cases) {
    const fs::path file = Variant(dir, change.first, change.second);
    const fs::path out = dir / "out";
    const Outcome r = RunCli("run " + file.string() + " --out " + out.string());
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_THAT(r.output, HasSubstr(file.string() + ":"));
    EXPECT_THAT(r.output, HasSubstr(expected));
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
    EXPECT_FALSE(fs::exists(out)) << "bad input must write nothing";
  }
  fs::remove_all(dir);
}

TEST(LanguageCli, CartPoleWithForceLimitsRegulatesAndReportsItsSaturation) {
  const fs::path dir = FreshDir("language_cart_pole");
  const Outcome r = RunCli("run " + (fs::path(SDRE_SCENARIO_DIR) / "cart_pole_limited.toml").string() +
                           " --controller sdre --out " + dir.string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("at a limit"));  // the warning says so
  const nlohmann::json j = nlohmann::json::parse(Read(dir / "summary.json"));
  fs::remove_all(dir);
  const nlohmann::json& run = j["results"][0];
  EXPECT_EQ(run["status"], "regulated");
  // The SDRE's unconstrained force at theta0 = 0.6 is above 10 N, so the limit is reached; the
  // clamped run still regulates.
  ASSERT_TRUE(run.contains("saturation_time")) << run.dump();
  EXPECT_GT(run["saturation_time"].get<double>(), 0.0);
  EXPECT_LT(run["saturation_time"].get<double>(), 10.0);
}

}  // namespace
