#include <sdre/io/plot.hpp>
#include <sdre/io/scenario.hpp>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace sdre {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

bool GnuplotAvailable() { return std::system("gnuplot --version >/dev/null 2>&1") == 0; }

/// A fresh, empty directory, removed with the object.
class TempDir {
 public:
  TempDir() {
    static int counter = 0;
    path_ = fs::temp_directory_path() / ("sdre_plot_test_" + std::to_string(::getpid()) + "_" +
                                         std::to_string(counter++));
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

std::string ReadAll(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

std::set<std::string> Listing(const fs::path& dir) {
  std::set<std::string> names;
  if (!fs::exists(dir)) return names;
  for (const auto& entry : fs::directory_iterator(dir)) names.insert(entry.path().filename().string());
  return names;
}

/// Width and height from a PNG's IHDR chunk (bytes 16..23, big-endian).
std::array<std::uint32_t, 2> PngSize(const std::string& png) {
  auto word = [&](std::size_t at) {
    std::uint32_t v = 0;
    for (std::size_t i = 0; i < 4; ++i) v = (v << 8) | static_cast<unsigned char>(png[at + i]);
    return v;
  };
  return {word(16), word(20)};
}

const std::string kPngSignature("\x89PNG\r\n\x1a\n", 8);

/// The paper's SDRE and uncontrolled runs (Section V): one regulated, one diverged. Simulated
/// once for all tests.
struct PaperRuns {
  Model model;
  std::vector<Run> runs;
};
const PaperRuns& Paper() {
  static const PaperRuns paper = [] {
    const Scenario s = PaperScenario();
    return PaperRuns{s.model, {Simulate(s.model, SdreSpec{}, s.sim), Simulate(s.model, UncontrolledSpec{}, s.sim)}};
  }();
  return paper;
}
const Model& model() { return Paper().model; }
const std::vector<Run>& runs() { return Paper().runs; }

TEST(PlotTest, PaperRunsAreOneRegulatedAndOneDiverged) {
  ASSERT_EQ(runs().size(), 2u);
  EXPECT_EQ(runs()[0].status, RunStatus::kRegulated);
  EXPECT_EQ(runs()[1].status, RunStatus::kDiverged);
}

TEST(PlotTest, WritesEveryFigureInBothFormats) {
  if (!GnuplotAvailable()) GTEST_SKIP() << "gnuplot is not installed";
  TempDir tmp;
  const fs::path dir = tmp.path() / "figures";  // created by WriteFigures
  const PlotResult result = WriteFigures(dir, model(), runs());
  EXPECT_TRUE(result.drawn);
  EXPECT_TRUE(result.warning.empty()) << result.warning;

  std::set<std::string> expected;
  for (const char* stem : {"sdre", "uncontrolled", "states", "cost"})
    for (const char* ext : {".png", ".svg"}) expected.insert(std::string(stem) + ext);
  std::set<std::string> reported;
  for (const fs::path& f : result.files) {
    EXPECT_EQ(f.parent_path(), dir);
    reported.insert(f.filename().string());
  }
  EXPECT_EQ(reported, expected);
  EXPECT_EQ(Listing(dir), expected) << "temporary files or scripts left behind";

  for (const char* stem : {"sdre", "uncontrolled", "states", "cost"}) {
    const std::string png = ReadAll(dir / (std::string(stem) + ".png"));
    ASSERT_GT(png.size(), 5000u) << stem;
    EXPECT_EQ(png.substr(0, 8), kPngSignature) << stem;
    const std::string svg = ReadAll(dir / (std::string(stem) + ".svg"));
    EXPECT_THAT(svg, HasSubstr("<svg")) << stem;
    EXPECT_THAT(svg, HasSubstr("</svg>")) << stem;  // complete
  }
  // Default sizes: two panels at 700 x 800, the one-panel cost figure 3/5 as high.
  EXPECT_EQ(PngSize(ReadAll(dir / "sdre.png")), (std::array<std::uint32_t, 2>{700, 800}));
  EXPECT_EQ(PngSize(ReadAll(dir / "states.png")), (std::array<std::uint32_t, 2>{700, 800}));
  EXPECT_EQ(PngSize(ReadAll(dir / "cost.png")), (std::array<std::uint32_t, 2>{700, 480}));
}

TEST(PlotTest, FiguresCarryLabelsLegendsAndStatus) {
  if (!GnuplotAvailable()) GTEST_SKIP() << "gnuplot is not installed";
  TempDir tmp;
  PlotOptions options;
  options.png = false;
  const PlotResult result = WriteFigures(tmp.path(), model(), runs(), options);
  ASSERT_TRUE(result.drawn);
  EXPECT_EQ(result.files.size(), 4u);  // svg only

  const std::string sdre = ReadAll(tmp.path() / "sdre.svg");
  for (const char* text : {"time t [s]", "state", "gain K", ">x1<", ">x2<", ">K1<", ">K2<", "sdre: regulated"})
    EXPECT_THAT(sdre, HasSubstr(text));
  const std::string uncontrolled = ReadAll(tmp.path() / "uncontrolled.svg");
  EXPECT_THAT(uncontrolled, HasSubstr("uncontrolled: diverged at t = 1.07"));
  EXPECT_THAT(uncontrolled, HasSubstr("axis cut"));
  const std::string states = ReadAll(tmp.path() / "states.svg");
  for (const char* text : {"sdre: x1", "sdre: x2", "uncontrolled: x1", "uncontrolled: x2", "time t [s]"})
    EXPECT_THAT(states, HasSubstr(text));
  const std::string cost = ReadAll(tmp.path() / "cost.svg");
  EXPECT_THAT(cost, HasSubstr("accumulated cost"));
  EXPECT_THAT(cost, HasSubstr(">sdre<"));
  EXPECT_THAT(cost, HasSubstr(">uncontrolled<"));
}

TEST(PlotTest, WithoutGnuplotDrawsNothingAndSaysSo) {
  TempDir tmp;
  PlotOptions options;
  options.gnuplot = "/nonexistent/gnuplot";
  const PlotResult result = WriteFigures(tmp.path(), model(), runs(), options);
  EXPECT_FALSE(result.drawn);
  EXPECT_TRUE(result.files.empty());
  EXPECT_THAT(result.warning, HasSubstr("gnuplot"));
  EXPECT_THAT(result.warning, HasSubstr("skipped"));
  EXPECT_EQ(result.warning.find('\n'), std::string::npos) << "one line";
  EXPECT_TRUE(Listing(tmp.path()).empty());
}

TEST(PlotTest, UnwritableDirectoryThrowsNamingThePath) {
  if (!GnuplotAvailable()) GTEST_SKIP() << "gnuplot is not installed";
  TempDir tmp;
  const fs::path file = tmp.path() / "a_file";
  std::ofstream(file) << "not a directory\n";
  const fs::path dir = file / "figures";  // cannot exist, even for root
  try {
    WriteFigures(dir, model(), runs());
    FAIL() << "expected std::runtime_error";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr(dir.string()));
  }
}

// A figure gnuplot cannot draw is a warning, not a failure of the run: the data are written
// already; the figure is left out with nothing of it behind, and the warning says why.
TEST(PlotTest, FailingGnuplotWarnsAndLeavesNoFigure) {
  TempDir tmp;
  // Answers --version like gnuplot, fails on every script.
  const fs::path fake = tmp.path() / "fake_gnuplot";
  std::ofstream(fake) << "#!/bin/sh\n"
                         "if [ \"$1\" = --version ]; then echo 'gnuplot 5.4 patchlevel 4'; exit 0; fi\n"
                         "echo 'line 1: simulated error' >&2\n"
                         "exit 1\n";
  fs::permissions(fake, fs::perms::owner_all);
  const fs::path dir = tmp.path() / "figures";
  PlotOptions options;
  options.gnuplot = fake.string();
  const PlotResult r = WriteFigures(dir, model(), runs(), options);
  EXPECT_FALSE(r.drawn);
  EXPECT_TRUE(r.files.empty());
  EXPECT_THAT(r.warning, HasSubstr("figure sdre not drawn: gnuplot failed (exit code 1)"));
  EXPECT_THAT(r.warning, HasSubstr("simulated error"));
  EXPECT_THAT(r.warning, HasSubstr("more figures"));  // states and cost failed too
  EXPECT_EQ(r.warning.find('\n'), std::string::npos);
  EXPECT_EQ(Listing(dir), std::set<std::string>{});  // no figure, no script, no temporary
}

TEST(PlotTest, RepeatedControllerNamesGetDistinctFiles) {
  if (!GnuplotAvailable()) GTEST_SKIP() << "gnuplot is not installed";
  TempDir tmp;
  PlotOptions options;
  options.svg = false;
  const std::vector<sdre::Run> twice = {runs()[0], runs()[0]};
  const PlotResult result = WriteFigures(tmp.path(), model(), twice, options);
  ASSERT_TRUE(result.drawn);
  EXPECT_EQ(Listing(tmp.path()), (std::set<std::string>{"sdre.png", "sdre_2.png", "states.png", "cost.png"}));
}

TEST(PlotTest, RejectsCallerMistakes) {
  TempDir tmp;
  PlotOptions small;
  small.width_px = 50;
  EXPECT_THROW(WriteFigures(tmp.path(), model(), runs(), small), std::invalid_argument);

  sdre::Run broken = runs()[0];
  broken.x.pop_back();
  EXPECT_THROW(WriteFigures(tmp.path(), model(), {broken}, {}), std::invalid_argument);

  sdre::Run unnamed = runs()[0];
  unnamed.controller = "../escape";
  EXPECT_THROW(WriteFigures(tmp.path(), model(), {unnamed}, {}), std::invalid_argument);
  EXPECT_TRUE(Listing(tmp.path()).empty());
}

// ---- AccumulatedCost --------------------------------------------------------------------------

// Inside TEST bodies, Run names testing::Test::Run: the tests spell sdre::Run.
/// A hand-made run of the paper model (Q = I, R = 1) at constant x and u.
Run ConstantRun(const Eigen::Vector2d& x, double u, const std::vector<double>& t) {
  Run run;
  run.controller = "constant";
  run.t = t;
  run.x.assign(t.size(), x);
  run.u.assign(t.size(), Eigen::VectorXd::Constant(1, u));
  run.K.assign(t.size(), Eigen::MatrixXd::Zero(1, 2));
  return run;
}

TEST(AccumulatedCostTest, ConstantRateGivesAStraightLine) {
  // x'Qx + u'Ru = (1 + 4) + 9 = 14 at every point, so c(t) = 14 t exactly.
  const sdre::Run run = ConstantRun(Eigen::Vector2d(1.0, 2.0), 3.0, {0.0, 0.5, 1.5, 4.0});
  const std::vector<double> c = AccumulatedCost(PaperModel(), run);
  ASSERT_EQ(c.size(), 4u);
  for (std::size_t k = 0; k < c.size(); ++k) EXPECT_DOUBLE_EQ(c[k], 14.0 * run.t[k]);
}

TEST(AccumulatedCostTest, NonFinitePointsAndAllLaterOnesAreNaN) {
  sdre::Run run = ConstantRun(Eigen::Vector2d(1.0, 0.0), 0.0, {0.0, 1.0, 2.0, 3.0});
  run.x[2](1) = std::numeric_limits<double>::infinity();
  const std::vector<double> c = AccumulatedCost(PaperModel(), run);
  EXPECT_DOUBLE_EQ(c[1], 1.0);
  EXPECT_TRUE(std::isnan(c[2]));
  EXPECT_TRUE(std::isnan(c[3]));
}

TEST(PlotTest, AccumulatedCostEndsAtTheTrapzCostAndNeverDecreases) {
  const sdre::Run& sdre = runs()[0];
  const std::vector<double> c = AccumulatedCost(model(), sdre);
  ASSERT_EQ(c.size(), sdre.t.size());
  EXPECT_EQ(c.front(), 0.0);
  for (std::size_t k = 1; k < c.size(); ++k) EXPECT_GE(c[k], c[k - 1]);  // Q, R positive definite
  EXPECT_NEAR(c.back(), sdre.cost_trapz, 1e-12 * sdre.cost_trapz);
}

TEST(AccumulatedCostTest, RejectsMismatchedSizes) {
  sdre::Run run = ConstantRun(Eigen::Vector2d(1.0, 0.0), 0.0, {0.0, 1.0});
  run.u.pop_back();
  EXPECT_THROW(AccumulatedCost(PaperModel(), run), std::invalid_argument);
}

}  // namespace
}  // namespace sdre

namespace sdre {
namespace {

// Long runs are thinned for drawing, but never lose a state's extreme: a spike of one row in
// 50,000 and the last row are drawn.
TEST(PlotRowsTest, LongRunsKeepEveryStatesExtremesAndTheEnds) {
  sdre::Run run;
  const std::size_t points = 50000;
  for (std::size_t k = 0; k < points; ++k) {
    run.t.push_back(1e-3 * static_cast<double>(k));
    Eigen::VectorXd x(2);
    x << std::sin(1e-3 * static_cast<double>(k)), std::cos(3e-3 * static_cast<double>(k));
    run.x.push_back(x);
  }
  run.x[31415](1) = 100.0;   // a spike up
  run.x[27182](0) = -100.0;  // and down
  const std::vector<std::size_t> rows = detail::PlotRows(run);
  EXPECT_LT(rows.size(), 1000u * 5 + 2);
  EXPECT_GT(rows.size(), 999u);
  EXPECT_EQ(rows.front(), 0u);
  EXPECT_EQ(rows.back(), points - 1);
  EXPECT_TRUE(std::is_sorted(rows.begin(), rows.end()));
  EXPECT_EQ(std::adjacent_find(rows.begin(), rows.end()), rows.end()) << "a row twice";
  EXPECT_TRUE(std::binary_search(rows.begin(), rows.end(), 31415u));
  EXPECT_TRUE(std::binary_search(rows.begin(), rows.end(), 27182u));
  // Every bucket's extremes: the drawn range of each state is the data's.
  for (int i = 0; i < 2; ++i) {
    double lo = 1e300, hi = -1e300, dlo = 1e300, dhi = -1e300;
    for (std::size_t k = 0; k < points; ++k) lo = std::min(lo, run.x[k](i)), hi = std::max(hi, run.x[k](i));
    for (std::size_t k : rows) dlo = std::min(dlo, run.x[k](i)), dhi = std::max(dhi, run.x[k](i));
    EXPECT_EQ(lo, dlo);
    EXPECT_EQ(hi, dhi);
  }
  // Short runs are drawn whole.
  sdre::Run short_run;
  for (std::size_t k = 0; k < 4000; ++k) {
    short_run.t.push_back(static_cast<double>(k));
    short_run.x.push_back(run.x[k]);
  }
  EXPECT_EQ(detail::PlotRows(short_run).size(), 4000u);
}

}  // namespace
}  // namespace sdre
