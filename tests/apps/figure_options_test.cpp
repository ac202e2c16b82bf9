// --figure-size and --no-title (apps/sdre/figure_options.hpp) on `sdre sweep` as on `sdre run`:
// the sizes reach the PNGs, the titles go, and a bad size is one line, exit 2, nothing written.
#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "support/cli_support.hpp"

namespace sdre::test {
namespace {

namespace fs = std::filesystem;

std::string Scenario(const std::string& name) { return std::string(SDRE_SCENARIO_DIR) + "/" + name; }

std::string ReadAll(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

/// Width and height from a PNG's IHDR chunk (bytes 16..23, big-endian).
std::array<std::uint32_t, 2> PngSize(const fs::path& p) {
  const std::string png = ReadAll(p);
  if (png.size() < 24) return {0, 0};
  auto word = [&](std::size_t at) {
    std::uint32_t v = 0;
    for (std::size_t i = 0; i < 4; ++i) v = (v << 8) | static_cast<unsigned char>(png[at + i]);
    return v;
  };
  return {word(16), word(20)};
}

bool GnuplotAvailable() { return std::system("gnuplot --version >/dev/null 2>&1") == 0; }

const std::string kSmallSweep = " --axis p=-9:9:3 --axis v=-400:400:3 --t-final 0.2 --quiet";

TEST(FigureOptionsCli, SweepTakesTheFigureSizeAndNoTitle) {
  if (!GnuplotAvailable()) GTEST_SKIP() << "gnuplot is not installed";
  const fs::path dir = FreshDir("sweep_figure_options");
  const Outcome s = RunCli("sweep " + Scenario("maglev_coil.toml") + kSmallSweep +
                           " --figure-size 640x500 --no-title --out " + dir.string());
  ASSERT_EQ(s.code, 0) << s.output;
  EXPECT_EQ(PngSize(dir / "roa_sdre.png"), (std::array<std::uint32_t, 2>{640, 640}));
  EXPECT_EQ(PngSize(dir / "cost_sdre.png"), (std::array<std::uint32_t, 2>{640, 512}));
  const std::string svg = ReadAll(dir / "roa_sdre.svg");
  EXPECT_NE(svg.find("initial ball position p [mm]"), std::string::npos);
  EXPECT_EQ(svg.find("region of attraction"), std::string::npos) << "no title";
  fs::remove_all(dir);
}

TEST(FigureOptionsCli, BadSizesAreOneLineExit2AndNothingWritten) {
  for (const std::string command : {"sweep " + Scenario("maglev_coil.toml") + kSmallSweep,
                                    "run " + Scenario("maglev_coil.toml")}) {
    for (const std::string& size : {std::string("50x50"), std::string("12x"), std::string("1200x20000")}) {
      const fs::path dir = FreshDir("figure_options_bad");
      const Outcome s = RunCli(command + " --figure-size " + size + " --out " + dir.string());
      EXPECT_EQ(s.code, 2) << command << " " << size << ": " << s.output;
      EXPECT_EQ(s.output.rfind("sdre: error: --figure-size: ", 0), 0u) << s.output;
      EXPECT_NE(s.output.find(size), std::string::npos) << s.output;
      EXPECT_EQ(s.output.find('\n'), s.output.size() - 1) << "one line: " << s.output;
      EXPECT_FALSE(fs::exists(dir)) << command << " " << size;
    }
  }
}

}  // namespace
}  // namespace sdre::test
