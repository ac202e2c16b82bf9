#pragma once
// Running a helper program (gnuplot) without a shell and with a time limit.

#include <string>
#include <vector>

namespace sdre::detail {

/// A program to run: `program` is looked up on PATH unless it contains a '/'; `arguments` reach
/// it as they are (no shell sees them: no quoting, no expansion, no redirection). Its standard
/// input is /dev/null; standard output and standard error are collected together.
struct ProgramRun {
  std::string program;
  std::vector<std::string> arguments;
  /// Wall-clock limit in seconds: after it the program, and every process it started in its
  /// process group, is killed (SIGKILL). Must be > 0.
  double time_limit_s = 60.0;
  /// At most this many bytes of output are kept (the rest is read and dropped).
  std::size_t max_output = 1 << 16;
};

/// How a ProgramRun ended.
struct ProgramResult {
  enum class End {
    kExited,      ///< exit_code is the program's exit status
    kSignaled,    ///< killed by a signal it did not ask for (exit_code -1)
    kTimedOut,    ///< killed at time_limit_s (exit_code -1)
    kNotStarted,  ///< could not be started (not found, not executable): `output` says why
  };
  End end = End::kNotStarted;
  int exit_code = -1;
  std::string output;  ///< its standard output and error, interleaved, at most max_output bytes
  bool ok() const { return end == End::kExited && exit_code == 0; }
};

/// Runs the program to its end or its time limit, in a process group of its own
/// (posix_spawnp(3); descriptors of other threads' runs are close-on-exec, so concurrent runs do
/// not hold each other's pipes open). Reentrant: threads may run programs at the same time.
/// @throws std::invalid_argument for an empty program or a time limit that is not > 0.
ProgramResult RunProgram(const ProgramRun& run);

}  // namespace sdre::detail
