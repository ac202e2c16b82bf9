#pragma once
// The subcommands of the sdre tool. Each registers its options on the app and returns the
// function that runs it; that function returns the process exit code (0 done, 1 the numerical
// problem has no acceptable answer, 2 bad input, 3 a file could not be written).

#include <CLI/CLI.hpp>
#include <functional>

namespace sdre::cli {

using Command = std::function<int()>;

Command RegisterPaper(CLI::App& app);
Command RegisterRun(CLI::App& app);
Command RegisterCare(CLI::App& app);
Command RegisterLearn(CLI::App& app);

}  // namespace sdre::cli
