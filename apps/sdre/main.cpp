// sdre: optimal regulation of nonlinear input-affine systems by SDRE and IRL-SDRE.
#include <sdre/io/report.hpp>
#include <sdre/version.hpp>

#include <fmt/format.h>

#include <exception>
#include <new>
#include <stdexcept>
#include <string>

#include "commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{"sdre: SDRE and IRL-based SDRE control of nonlinear input-affine systems"};
  app.set_version_flag("--version", std::string("sdre ") + sdre::kVersion, "Print the version and exit");
  app.require_subcommand(1);
  const sdre::cli::Command paper = sdre::cli::RegisterPaper(app);
  const sdre::cli::Command run = sdre::cli::RegisterRun(app);
  const sdre::cli::Command care = sdre::cli::RegisterCare(app);
  const sdre::cli::Command learn = sdre::cli::RegisterLearn(app);
  const sdre::cli::Command sweep = sdre::cli::RegisterSweep(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {  // one line, as every other input error
    fmt::print(stderr, "sdre: error: {} (sdre --help, sdre COMMAND --help)\n", sdre::cli::OneLine(e.what()));
    return sdre::cli::kExitBadInput;
  }
  // Exit codes (README): one table, sdre::cli::ExitCodeOf, which the sweep's other ranks return too.
  try {
    if (app.got_subcommand("paper")) return paper();
    if (app.got_subcommand("run")) return run();
    if (app.got_subcommand("care")) return care();
    if (app.got_subcommand("learn")) return learn();
    if (app.got_subcommand("sweep")) return sweep();
  } catch (...) {
    fmt::print(stderr, "{}\n", sdre::cli::ErrorLine(std::current_exception()));
    return sdre::cli::ExitCodeOf(std::current_exception());
  }
  return sdre::cli::kExitBadInput;
}
