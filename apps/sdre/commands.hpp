#pragma once
// The subcommands of the sdre tool. Each registers its options on the app and returns the
// function that runs it; that function returns the process exit code (0 done, 1 the numerical
// problem has no acceptable answer, 2 bad input, 3 a file could not be written, 4 a run that
// failed under --strict; main adds 70, an internal error: ExitCodeOf()). The function owns the values the options are parsed into: keep it until
// app.parse() is done (the fuzz target fuzz/cli.cpp read freed memory when it dropped them).

#include <CLI/CLI.hpp>
#include <exception>
#include <new>
#include <sdre/io/report.hpp>
#include <stdexcept>
#include <cmath>
#include <functional>
#include <limits>
#include <sstream>
#include <string>

namespace sdre::cli {

/// The exit codes of every command and of every MPI rank (README, "Statuses and exit codes"). An
/// exception nobody expected is a bug, told apart from every documented outcome by the code of
/// sysexits.h's EX_SOFTWARE.
inline constexpr int kExitOk = 0;
inline constexpr int kExitNoAnswer = 1;  ///< the numerical problem has no acceptable answer (care, learn)
inline constexpr int kExitBadInput = 2;
inline constexpr int kExitUnwritable = 3;
inline constexpr int kExitRunFailed = 4;  ///< `--strict`: a controller's run did not end `regulated`
inline constexpr int kExitInternalError = 70;

/// The exit code of an exception escaping a command: main() prints it and returns this; sweep
/// ranks other than 0 return it silently, so that an error is said once.
inline int ExitCodeOf(const std::exception_ptr& e) {
  try {
    std::rethrow_exception(e);
  } catch (const std::invalid_argument&) {
    return kExitBadInput;
  } catch (const WriteError&) {
    return kExitUnwritable;
  } catch (const std::bad_alloc&) {
    return kExitBadInput;  // the input asks for more memory than the process has
  } catch (...) {
    return kExitInternalError;
  }
}

/// The one line main() prints for an exception escaping a command (with ExitCodeOf()'s code).
inline std::string ErrorLine(const std::exception_ptr& e);

using Command = std::function<int()>;

/// A message as one line: line breaks (from an input's text quoted in it) shown as "\n".
inline std::string OneLine(const std::string& text) {
  std::string out;
  for (const char c : text) {
    if (c == '\n') out += "\\n";
    else if (c == '\r') out += "\\r";
    else out += c;
  }
  while (!out.empty() && (out.back() == ' ')) out.pop_back();
  return out;
}

inline std::string ErrorLine(const std::exception_ptr& e) {
  try {
    std::rethrow_exception(e);
  } catch (const std::bad_alloc&) {
    return "sdre: error: out of memory: the input asks for more memory than this machine gives the process "
           "(a smaller problem, fewer output points or a shorter horizon)";
  } catch (const std::exception& x) {
    if (ExitCodeOf(e) == kExitInternalError)
      return "sdre: internal error: " + OneLine(x.what()) + " (please report it with the command line and the input)";
    return "sdre: error: " + OneLine(x.what());
  } catch (...) {
    return "sdre: internal error: an unknown exception (please report it with the command line and the input)";
  }
}

/// A flag's value that must be a finite number > 0 (and < `below`, when given). CLI11's
/// PositiveNumber says "not in range 0.000000 to 1797693...", the largest double in 309 digits.
inline CLI::Validator PositiveNumberBelow(double below = std::numeric_limits<double>::infinity(),
                                         const std::string& hint = "") {
  return CLI::Validator(
      [below, hint](std::string& text) -> std::string {
        std::size_t used = 0;
        double v = 0.0;
        try {
          v = std::stod(text, &used);
        } catch (const std::exception&) {
          used = 0;
        }
        if (used == 0 || used != text.size() || !std::isfinite(v)) return "'" + text + "' is not a finite number";
        if (std::isinf(below)) return v > 0.0 ? std::string() : "must be > 0, got " + text;
        if (v > 0.0 && v < below) return {};
        std::ostringstream os;
        os << "must be in (0, " << below << ")" << hint << ", got " << text;
        return os.str();
      },
      std::isinf(below) ? "> 0" : "in (0, 1)");
}

Command RegisterPaper(CLI::App& app);
Command RegisterRun(CLI::App& app);
Command RegisterCare(CLI::App& app);
Command RegisterLearn(CLI::App& app);
Command RegisterSweep(CLI::App& app);

}  // namespace sdre::cli
