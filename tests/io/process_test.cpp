// Running a helper program (src/io/process.hpp): no shell between sdre and the program, and a
// time limit that stops it and whatever it started.
#include "io/process.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>

namespace fs = std::filesystem;

namespace {

using sdre::detail::ProgramResult;
using sdre::detail::ProgramRun;
using sdre::detail::RunProgram;
using ::testing::HasSubstr;

double SecondsOf(const std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

TEST(RunProgram, ArgumentsReachTheProgramAsTheyAre) {
  // What a shell would expand, split or run: printf prints it back literally, and nothing runs.
  const fs::path marker = fs::temp_directory_path() / ("sdre_process_test_" + std::to_string(getpid()));
  const std::vector<std::string> arguments = {"%s|",        "$(touch " + marker.string() + ")", "`touch " + marker.string() + "`",
                                              "a b  c",     "'quoted' \"twice\"",                 "; echo injected",
                                              "$HOME",      "*",                                  ""};
  ProgramRun run{"printf", arguments, 10.0};
  const ProgramResult r = RunProgram(run);
  ASSERT_TRUE(r.ok()) << r.output;
  std::string expected;
  for (std::size_t i = 1; i < arguments.size(); ++i) expected += arguments[i] + "|";
  EXPECT_EQ(r.output, expected);
  EXPECT_FALSE(fs::exists(marker));
}

TEST(RunProgram, TheProgramIsNotStartedByAShell) {
  // The parent of the program is this process, not a /bin/sh in between.
  const ProgramResult r = RunProgram({"sh", {"-c", "cat /proc/$PPID/comm"}, 10.0});
  ASSERT_TRUE(r.ok()) << r.output;
  std::ifstream self("/proc/self/comm");
  std::string own;
  std::getline(self, own);
  EXPECT_EQ(r.output, own + "\n");
}

TEST(RunProgram, AProgramPastItsTimeLimitIsKilledWithWhatItStarted) {
  // sh starts a sleep that holds the output pipe open too: the whole group goes.
  const auto start = std::chrono::steady_clock::now();
  const ProgramResult r = RunProgram({"sh", {"-c", "echo started; sleep 60 & sleep 60"}, 0.5});
  const double seconds = SecondsOf(start);
  EXPECT_EQ(r.end, ProgramResult::End::kTimedOut);
  EXPECT_FALSE(r.ok());
  EXPECT_GE(seconds, 0.5);
  EXPECT_LT(seconds, 10.0);
}

TEST(RunProgram, ExitCodesAndOutputOfBothStreams) {
  const ProgramResult r = RunProgram({"sh", {"-c", "echo out; echo err >&2; exit 3"}, 10.0});
  EXPECT_EQ(r.end, ProgramResult::End::kExited);
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_THAT(r.output, HasSubstr("out\n"));
  EXPECT_THAT(r.output, HasSubstr("err\n"));
  EXPECT_FALSE(r.ok());
}

TEST(RunProgram, AProgramThatIsNotThereIsNotStarted) {
  const ProgramResult r = RunProgram({"/nonexistent/gnuplot", {"--version"}, 10.0});
  EXPECT_EQ(r.end, ProgramResult::End::kNotStarted);
  EXPECT_THAT(r.output, HasSubstr("/nonexistent/gnuplot"));
  EXPECT_THAT(r.output, HasSubstr("No such file or directory"));
}

TEST(RunProgram, StandardInputIsEmpty) {
  // A program that reads its input ends at once instead of waiting for a terminal.
  const ProgramResult r = RunProgram({"cat", {}, 10.0});
  EXPECT_TRUE(r.ok());
  EXPECT_EQ(r.output, "");
}

TEST(RunProgram, OutputIsKeptUpToTheLimit) {
  ProgramRun run{"sh", {"-c", "yes | head -c 100000"}, 10.0};
  run.max_output = 1000;
  const ProgramResult r = RunProgram(run);
  EXPECT_TRUE(r.ok());
  EXPECT_EQ(r.output.size(), 1000u);
}

TEST(RunProgram, RefusesWhatCannotBeRun) {
  EXPECT_THROW(RunProgram({"", {}, 1.0}), std::invalid_argument);
  EXPECT_THROW(RunProgram({"true", {}, 0.0}), std::invalid_argument);
}

}  // namespace
