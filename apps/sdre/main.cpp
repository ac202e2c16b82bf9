// sdre: optimal regulation of nonlinear input-affine systems by SDRE and IRL-SDRE.
#include <fmt/format.h>

#include <exception>
#include <stdexcept>

#include "commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{"sdre: SDRE and IRL-based SDRE control of nonlinear input-affine systems"};
  app.require_subcommand(1);
  const sdre::cli::Command paper = sdre::cli::RegisterPaper(app);
  const sdre::cli::Command run = sdre::cli::RegisterRun(app);
  const sdre::cli::Command care = sdre::cli::RegisterCare(app);
  const sdre::cli::Command learn = sdre::cli::RegisterLearn(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  try {
    if (app.got_subcommand("paper")) return paper();
    if (app.got_subcommand("run")) return run();
    if (app.got_subcommand("care")) return care();
    if (app.got_subcommand("learn")) return learn();
  } catch (const std::invalid_argument& e) {
    fmt::print(stderr, "sdre: error: {}\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    fmt::print(stderr, "sdre: error: {}\n", e.what());
    return 3;
  }
  return 2;
}
