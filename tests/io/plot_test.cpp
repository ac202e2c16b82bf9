#include <sdre/io/plot.hpp>
#include <sdre/io/scenario.hpp>

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace sdre {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

bool GnuplotAvailable() { return std::system("gnuplot --version >/dev/null 2>&1") == 0; }
/// Asked of gnuplot independently of the code under test (which asks through GPVAL_TERMINALS too).
bool GnuplotHasPdfcairo() {
  return GnuplotAvailable() && std::system("gnuplot -e 'set terminal pdfcairo' >/dev/null 2>&1") == 0;
}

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

TEST(PlotTest, WritesEveryFigureInEveryFormat) {
  if (!GnuplotAvailable()) GTEST_SKIP() << "gnuplot is not installed";
  TempDir tmp;
  const fs::path dir = tmp.path() / "figures";  // created by WriteFigures
  const PlotResult result = WriteFigures(dir, model(), runs());
  EXPECT_TRUE(result.drawn);
  const bool pdf = GnuplotHasPdfcairo();
  EXPECT_EQ(result.warning.empty(), pdf) << result.warning;

  std::vector<std::string> extensions = {".png", ".svg"};
  if (pdf) extensions.push_back(".pdf");
  std::set<std::string> expected;
  for (const char* stem : {"sdre", "uncontrolled", "states", "cost", "phase"})
    for (const std::string& ext : extensions) expected.insert(stem + ext);
  std::set<std::string> reported;
  for (const fs::path& f : result.files) {
    EXPECT_EQ(f.parent_path(), dir);
    reported.insert(f.filename().string());
  }
  EXPECT_EQ(reported, expected);
  EXPECT_EQ(Listing(dir), expected) << "temporary files or scripts left behind";

  for (const char* stem : {"sdre", "uncontrolled", "states", "cost", "phase"}) {
    const std::string png = ReadAll(dir / (std::string(stem) + ".png"));
    ASSERT_GT(png.size(), 5000u) << stem;
    EXPECT_EQ(png.substr(0, 8), kPngSignature) << stem;
    const std::string svg = ReadAll(dir / (std::string(stem) + ".svg"));
    EXPECT_THAT(svg, HasSubstr("<svg")) << stem;
    EXPECT_THAT(svg, HasSubstr("</svg>")) << stem;  // complete
    if (pdf) {
      const std::string doc = ReadAll(dir / (std::string(stem) + ".pdf"));
      EXPECT_EQ(doc.substr(0, 5), "%PDF-") << stem;
      EXPECT_THAT(doc.substr(doc.size() - 32), HasSubstr("%%EOF")) << stem;  // complete
    }
  }
  // Default sizes: k stacked panels k/2 of 1000 px high at 1200 wide (three per controller, the
  // two states and ||x|| in the overlay), the one-panel cost figure 3/5, the phase portrait square.
  EXPECT_EQ(PngSize(ReadAll(dir / "sdre.png")), (std::array<std::uint32_t, 2>{1200, 1500}));
  EXPECT_EQ(PngSize(ReadAll(dir / "states.png")), (std::array<std::uint32_t, 2>{1200, 1500}));
  EXPECT_EQ(PngSize(ReadAll(dir / "cost.png")), (std::array<std::uint32_t, 2>{1200, 600}));
  EXPECT_EQ(PngSize(ReadAll(dir / "phase.png")), (std::array<std::uint32_t, 2>{1200, 1200}));
}

TEST(PlotTest, FiguresCarryLabelsLegendsAndStatus) {
  if (!GnuplotAvailable()) GTEST_SKIP() << "gnuplot is not installed";
  TempDir tmp;
  PlotOptions options;
  options.png = false;
  options.pdf = false;
  const PlotResult result = WriteFigures(tmp.path(), model(), runs(), options);
  ASSERT_TRUE(result.drawn);
  EXPECT_TRUE(result.warning.empty()) << result.warning;
  EXPECT_EQ(result.files.size(), 5u);  // svg only

  const std::string sdre = ReadAll(tmp.path() / "sdre.svg");
  for (const char* text : {"time t [s]", "state", "gain K", ">x1<", ">x2<", ">K1<", ">K2<", ">u<", "sdre: regulated"})
    EXPECT_THAT(sdre, HasSubstr(text));
  const std::string uncontrolled = ReadAll(tmp.path() / "uncontrolled.svg");
  EXPECT_THAT(uncontrolled, HasSubstr("uncontrolled: diverged at t = 1.07"));
  EXPECT_THAT(uncontrolled, HasSubstr("axes cut from t = "));
  const std::string states = ReadAll(tmp.path() / "states.svg");
  for (const char* text : {">sdre<", ">uncontrolled<", ">x1<", ">x2<", "||x|| (log scale)", "time t [s]"})
    EXPECT_THAT(states, HasSubstr(text));
  const std::string phase = ReadAll(tmp.path() / "phase.svg");
  for (const char* text : {"phase portrait", ">sdre<", ">uncontrolled<", ">start<", ">x1<", ">x2<"})
    EXPECT_THAT(phase, HasSubstr(text));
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

// A gnuplot that never finishes costs its time limit, not the run: the figure is left out with a
// warning that names it, nothing of it is left behind, and the other figures do not wait for it.
TEST(PlotTest, AGnuplotPastTheTimeLimitIsStoppedAndTheFigureNamed) {
  TempDir tmp;
  const fs::path fake = tmp.path() / "hanging_gnuplot";
  std::ofstream(fake) << "#!/bin/sh\n"
                         "if [ \"$1\" = --version ]; then echo 'gnuplot 5.4 patchlevel 4'; exit 0; fi\n"
                         "if [ \"$1\" = -e ]; then echo 'png svg pdfcairo'; exit 0; fi\n"
                         "sleep 60\n";
  fs::permissions(fake, fs::perms::owner_all);
  const fs::path dir = tmp.path() / "figures";
  PlotOptions options;
  options.gnuplot = fake.string();
  options.time_limit_s = 1.0;
  const auto start = std::chrono::steady_clock::now();
  const PlotResult r = WriteFigures(dir, model(), runs(), options);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_LT(seconds, 20.0);  // 4 figures of 1 s each, with time to spare on a loaded machine; not 4 x 60 s
  EXPECT_FALSE(r.drawn);
  EXPECT_TRUE(r.files.empty());
  EXPECT_THAT(r.warning, HasSubstr("figure sdre not drawn: gnuplot did not finish within the time limit of 1 s"));
  EXPECT_EQ(Listing(dir), std::set<std::string>{});  // no figure, no script, no temporary
  EXPECT_THROW(WriteFigures(dir, model(), runs(), PlotOptions{.time_limit_s = 0.0}), std::invalid_argument);
}

// gnuplot is started directly: its parent is this process, never a /bin/sh in between; its name
// and the script's path (in a folder whose name a shell would expand) reach it as they are.
TEST(PlotTest, GnuplotIsStartedWithoutAShell) {
  TempDir tmp;
  const fs::path odd = tmp.path() / "it's $(touch pwned) `touch pwned` ; & |";
  fs::create_directories(odd);
  const fs::path fake = odd / "gnuplot $HOME";
  const fs::path parents = tmp.path() / "parents";
  std::ofstream(fake) << "#!/bin/sh\n"
                         "cat /proc/$PPID/comm >> '" << parents.string() << "'\n"
                         "if [ \"$1\" = --version ]; then echo 'gnuplot 5.4 patchlevel 4'; exit 0; fi\n"
                         "if [ \"$1\" = -e ]; then echo 'png svg'; exit 0; fi\n"
                         "[ -f \"$1\" ] || exit 9\n"  // the script's path arrived whole
                         "exit 1\n";
  fs::permissions(fake, fs::perms::owner_all);
  PlotOptions options;
  options.gnuplot = fake.string();
  const PlotResult r = WriteFigures(odd / "figures", model(), runs(), options);
  EXPECT_THAT(r.warning, HasSubstr("gnuplot failed (exit code 1)"));  // it ran, and found its script
  std::ifstream self("/proc/self/comm");
  std::string own;
  std::getline(self, own);
  std::ifstream in(parents);
  int count = 0;
  for (std::string line; std::getline(in, line); ++count) EXPECT_EQ(line, own) << "gnuplot was started by " << line;
  EXPECT_GE(count, 3);  // --version, -e, a figure
  EXPECT_FALSE(fs::exists(tmp.path() / "pwned"));
  EXPECT_FALSE(fs::exists(fs::current_path() / "pwned"));
}

TEST(PlotTest, RepeatedControllerNamesGetDistinctFiles) {
  if (!GnuplotAvailable()) GTEST_SKIP() << "gnuplot is not installed";
  TempDir tmp;
  PlotOptions options;
  options.svg = false;
  options.pdf = false;
  const std::vector<sdre::Run> twice = {runs()[0], runs()[0]};
  const PlotResult result = WriteFigures(tmp.path(), model(), twice, options);
  ASSERT_TRUE(result.drawn);
  EXPECT_EQ(Listing(tmp.path()),
            (std::set<std::string>{"sdre.png", "sdre_2.png", "states.png", "cost.png", "phase.png"}));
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

// ---- The figures' scripts (detail::RunFigures) ------------------------------------------------

namespace sdre {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

const detail::GnuplotFigure* Find(const std::vector<detail::GnuplotFigure>& figures, const std::string& stem) {
  for (const auto& f : figures)
    if (f.stem == stem) return &f;
  return nullptr;
}

std::size_t Count(const std::string& text, const std::string& what) {
  std::size_t count = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++count;
  return count;
}

/// A data block of a script as rows of numbers (NaN for "NaN"), and the names of its columns
/// from its first comment line.
struct Block {
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;
};
Block ParseBlock(const std::string& data, const std::string& name) {
  Block block;
  const std::size_t start = data.find(name + " << EOD\n");
  EXPECT_NE(start, std::string::npos) << name;
  if (start == std::string::npos) return block;
  std::istringstream in(data.substr(start));
  std::string line;
  std::getline(in, line);  // the heredoc's first line
  while (std::getline(in, line) && line != "EOD") {
    std::istringstream fields(line);
    std::string field;
    if (line.rfind("# t ", 0) == 0) {
      while (fields >> field) block.columns.push_back(field);
      block.columns.erase(block.columns.begin());  // "#"
      continue;
    }
    if (line[0] == '#') continue;
    std::vector<double> row;
    while (fields >> field) row.push_back(field == "NaN" ? std::nan("") : std::stod(field));
    block.rows.push_back(row);
  }
  return block;
}

std::size_t ColumnOf(const Block& b, const std::string& name) {
  const auto it = std::find(b.columns.begin(), b.columns.end(), name);
  EXPECT_NE(it, b.columns.end()) << name;
  return static_cast<std::size_t>(it - b.columns.begin());
}

/// A paper-model run (Q = I, R = 1) through the given states, at t = 0, 1, 2, ...
sdre::Run RunThrough(const std::vector<Eigen::Vector2d>& xs, const std::string& name = "hand") {
  sdre::Run run;
  run.controller = name;
  run.status = RunStatus::kRegulated;
  for (std::size_t k = 0; k < xs.size(); ++k) {
    run.t.push_back(static_cast<double>(k));
    run.x.push_back(xs[k]);
    run.u.push_back(Eigen::VectorXd::Constant(1, -0.5 * static_cast<double>(k)));
    run.K.push_back(Eigen::MatrixXd::Constant(1, 2, 1.0));
  }
  return run;
}

TEST(PlotScriptTest, EveryControllerFigureHasStatesGainsAndInputs) {
  const auto figures = detail::RunFigures(model(), runs(), {});
  std::vector<std::string> stems;
  for (const auto& f : figures) stems.push_back(f.stem);
  EXPECT_EQ(stems, (std::vector<std::string>{"sdre", "uncontrolled", "states", "cost", "phase"}));
  for (const char* stem : {"sdre", "uncontrolled"}) {
    const std::string& body = Find(figures, stem)->body;
    EXPECT_THAT(body, HasSubstr("set multiplot layout 3,1")) << stem;
    EXPECT_EQ(Count(body, "\nplot "), 3u) << stem;
    // In order: states, gains, inputs.
    const std::size_t state = body.find("set ylabel \"state\""), gain = body.find("set ylabel \"gain K\""),
                      input = body.find("set ylabel \"u\"");
    EXPECT_LT(state, gain) << stem;
    EXPECT_LT(gain, input) << stem;
    EXPECT_NE(input, std::string::npos) << stem;
  }
  // The overlay of the states: one panel per state and one of ||x|| on a log axis, last.
  const std::string& states = Find(figures, "states")->body;
  EXPECT_THAT(states, HasSubstr("set multiplot layout 3,1"));
  EXPECT_EQ(Count(states, "\nplot "), 3u);
  EXPECT_GT(states.find("set logscale y"), states.rfind("set ylabel \"x2\""));
}

// The inputs drawn are Run::u at the drawn rows, in the column the third panel plots.
TEST(PlotScriptTest, InputPanelDrawsTheAppliedInput) {
  const sdre::Run& run = runs()[0];
  const auto figures = detail::RunFigures(model(), runs(), {});
  const detail::GnuplotFigure& figure = *Find(figures, "sdre");
  const Block block = ParseBlock(figure.data, "$run0");
  const std::size_t t = ColumnOf(block, "t"), u = ColumnOf(block, "u");
  const std::vector<std::size_t> rows = detail::PlotRows(run);
  ASSERT_EQ(block.rows.size(), rows.size());
  for (std::size_t k = 0; k < rows.size(); ++k) {
    // Written with 10 significant digits.
    EXPECT_NEAR(block.rows[k][t], run.t[rows[k]], 1e-9 * std::max(1.0, run.t[rows[k]])) << k;
    EXPECT_NEAR(block.rows[k][u], run.u[rows[k]](0), 1e-9 * std::max(1.0, std::abs(run.u[rows[k]](0)))) << k;
  }
  const std::string panel = figure.body.substr(figure.body.find("set ylabel \"u\""));
  EXPECT_THAT(panel, HasSubstr("$run0 using 1:" + std::to_string(u + 1) + " with lines"));  // gnuplot counts from 1
}

TEST(PlotScriptTest, FiniteInputLimitsAreThinDashedLines) {
  const auto without = detail::RunFigures(model(), runs(), {});
  EXPECT_THAT(Find(without, "sdre")->body, Not(HasSubstr("\nset arrow")));
  Model limited = model();
  limited.u_min = Eigen::VectorXd::Constant(1, -2.5);
  limited.u_max = Eigen::VectorXd::Constant(1, std::numeric_limits<double>::infinity());
  ASSERT_TRUE(limited.HasInputLimits());
  const std::string body = Find(detail::RunFigures(limited, runs(), {}), "sdre")->body;
  EXPECT_EQ(Count(body, "\nset arrow"), 1u) << "the infinite limit is not drawn";
  EXPECT_THAT(body, HasSubstr("set arrow from graph 0, first -2.5 to graph 1, first -2.5 nohead lw 1 dt 2"));
  EXPECT_THAT(body, HasSubstr("title \"limits [-2.5, inf]\""));
  // The SDRE input reaches about -3.7 on the paper's example: the limit lies within the range.
  const std::string input = body.substr(body.find("set ylabel \"u\""));
  const std::size_t at = input.find("set yrange [");
  ASSERT_NE(at, std::string::npos);
  EXPECT_LT(std::stod(input.substr(at + 12)), -2.5);
}

TEST(PlotScriptTest, NoPhasePortraitUnlessTwoStates) {
  Model one;
  one.name = "one";
  one.num_states = 1;
  one.num_inputs = 1;
  one.A = MatrixFunction::Constant(Eigen::MatrixXd::Constant(1, 1, 1.0));
  one.B = MatrixFunction::Constant(Eigen::MatrixXd::Constant(1, 1, 1.0));
  one.Q = MatrixFunction::Constant(Eigen::MatrixXd::Constant(1, 1, 1.0));
  one.R = MatrixFunction::Constant(Eigen::MatrixXd::Constant(1, 1, 1.0));
  sdre::Run run;
  run.controller = "sdre";
  for (int k = 0; k < 3; ++k) {
    run.t.push_back(k);
    run.x.push_back(Eigen::VectorXd::Constant(1, 1.0 / (1 + k)));
    run.u.push_back(Eigen::VectorXd::Constant(1, -1.0));
    run.K.push_back(Eigen::MatrixXd::Constant(1, 1, 2.0));
  }
  const auto figures = detail::RunFigures(one, {run}, {});
  EXPECT_EQ(Find(figures, "phase"), nullptr);
  EXPECT_NE(Find(figures, "states"), nullptr);
  EXPECT_NE(Find(detail::RunFigures(model(), runs(), {}), "phase"), nullptr);
  // A controller named like the figure does not overwrite it.
  sdre::Run named = runs()[0];
  named.controller = "phase";
  EXPECT_NE(Find(detail::RunFigures(model(), {named}, {}), "phase_2"), nullptr);
}

// ||x|| is drawn on a log axis: zeros and non-finite states are left out, the rest is the norm.
TEST(PlotScriptTest, NormPanelLeavesOutZerosAndNonFiniteStates) {
  const double inf = std::numeric_limits<double>::infinity();
  const sdre::Run run = RunThrough({{3.0, 4.0}, {0.0, 0.0}, {inf, 0.0}, {1e-3, 0.0}, {-0.6, 0.8}});
  const auto figures = detail::RunFigures(model(), {run}, {});
  const Block block = ParseBlock(Find(figures, "states")->data, "$run0");
  const std::size_t norm = ColumnOf(block, "norm");
  ASSERT_EQ(block.rows.size(), 5u);
  EXPECT_DOUBLE_EQ(block.rows[0][norm], 5.0);
  EXPECT_TRUE(std::isnan(block.rows[1][norm]));
  EXPECT_TRUE(std::isnan(block.rows[2][norm]));
  EXPECT_DOUBLE_EQ(block.rows[3][norm], 1e-3);
  EXPECT_DOUBLE_EQ(block.rows[4][norm], 1.0);
  // The log axis is positive and holds every drawn value.
  const std::string& body = Find(figures, "states")->body;
  const std::string panel = body.substr(body.find("set logscale y"));
  const std::size_t at = panel.find("set yrange [");
  ASSERT_NE(at, std::string::npos);
  const double lo = std::stod(panel.substr(at + 12));
  const double hi = std::stod(panel.substr(panel.find(':', at) + 1));
  EXPECT_GT(lo, 0.0);
  EXPECT_LT(lo, 1e-3);
  EXPECT_GT(hi, 5.0);
  EXPECT_THAT(panel, HasSubstr("$run0 using 1:" + std::to_string(norm + 1) + " with lines"));
}

TEST(PlotScriptTest, TitlesCanBeLeftOut) {
  PlotOptions options;
  for (const auto& f : detail::RunFigures(model(), runs(), options))
    EXPECT_THAT(f.body, testing::ContainsRegex("multiplot layout [0-9]+,1 title \"")) << f.stem;
  options.title = false;
  for (const auto& f : detail::RunFigures(model(), runs(), options)) {
    EXPECT_THAT(f.body, Not(testing::ContainsRegex("multiplot layout [0-9]+,1 title"))) << f.stem;
    EXPECT_THAT(f.body, Not(HasSubstr("set title"))) << f.stem;
    EXPECT_THAT(f.body, Not(HasSubstr("regulated"))) << f.stem;  // the status is in the title only
  }
}

/// The legend entries (keyentry lines) of a figure, by title.
std::map<std::string, std::string> LegendStyles(const std::string& body) {
  std::map<std::string, std::string> styles;
  std::istringstream in(body);
  std::string line;
  while (std::getline(in, line)) {
    const std::size_t key = line.find("keyentry with linespoints");
    if (key == std::string::npos) continue;
    const std::size_t title = line.find(" title \"", key);
    const std::size_t end = line.find('"', title + 8);
    styles[line.substr(title + 8, end - title - 8)] = line.substr(key, title - key);
  }
  return styles;
}

// A controller looks the same in every overlay, and no two look alike without colour: each has
// its own dash type and marker.
TEST(PlotScriptTest, EachControllerHasOneStyleInEveryOverlay) {
  const std::vector<sdre::Run> three = {runs()[0], runs()[1], RunThrough({{3, 1}, {1, 0}}, "third")};
  const auto figures = detail::RunFigures(model(), three, {});
  const auto reference = LegendStyles(Find(figures, "cost")->body);
  ASSERT_EQ(reference.size(), 3u);
  for (const char* stem : {"states", "phase"}) {
    const auto styles = LegendStyles(Find(figures, stem)->body);
    for (const auto& [name, style] : reference) EXPECT_EQ(styles.at(name), style) << stem << ": " << name;
  }
  std::set<std::string> dashes, points;
  for (const auto& [name, style] : reference) {
    std::smatch m;
    ASSERT_TRUE(std::regex_search(style, m, std::regex(" dt ([0-9]+) pt ([0-9]+)"))) << style;
    dashes.insert(m[1]);
    points.insert(m[2]);
  }
  EXPECT_EQ(dashes.size(), 3u);
  EXPECT_EQ(points.size(), 3u);
}

// Labels are the user's text: UTF-8, underscores, carets, braces, quotes, backslashes and
// backquotes (which gnuplot would run as a command inside double quotes) come out as written.
TEST(PlotTest, LabelsArePrintedLiterally) {
  if (!GnuplotAvailable()) GTEST_SKIP() << "gnuplot is not installed";
  TempDir tmp;
  Model labelled = model();
  labelled.state_labels = {"θ_1 [rad]", "say \"hi\" `echo INJECTED` x^2"};
  labelled.input_labels = {"F_{max} \\ [N]"};
  PlotOptions options;
  options.png = false;
  options.pdf = false;
  const PlotResult result = WriteFigures(tmp.path(), labelled, runs(), options);
  ASSERT_TRUE(result.drawn) << result.warning;
  const std::string sdre = ReadAll(tmp.path() / "sdre.svg");
  EXPECT_THAT(sdre, HasSubstr(">θ_1 [rad]<"));
  EXPECT_THAT(sdre, HasSubstr("say \"hi\" `echo INJECTED` x^2"));
  EXPECT_THAT(sdre, HasSubstr(">F_{max} \\ [N]<"));
  EXPECT_THAT(sdre, Not(HasSubstr(">INJECTED")));
  const std::string phase = ReadAll(tmp.path() / "phase.svg");
  EXPECT_THAT(phase, HasSubstr(">θ_1 [rad]<"));
  EXPECT_THAT(phase, HasSubstr("say \"hi\" `echo INJECTED` x^2"));
  EXPECT_THAT(ReadAll(tmp.path() / "states.svg"), HasSubstr(">θ_1 [rad]<"));
}

TEST(PlotTest, PdfFiguresWhenGnuplotHasPdfcairo) {
  if (!GnuplotHasPdfcairo()) GTEST_SKIP() << "gnuplot has no pdfcairo terminal";
  TempDir tmp;
  PlotOptions options;
  options.png = false;
  options.svg = false;
  const PlotResult result = WriteFigures(tmp.path(), model(), runs(), options);
  ASSERT_TRUE(result.drawn) << result.warning;
  EXPECT_TRUE(result.warning.empty()) << result.warning;
  EXPECT_EQ(Listing(tmp.path()), (std::set<std::string>{"sdre.pdf", "uncontrolled.pdf", "states.pdf", "cost.pdf",
                                                        "phase.pdf"}));
  for (const fs::path& f : result.files) EXPECT_EQ(ReadAll(f).substr(0, 5), "%PDF-") << f;
}

// Without pdfcairo the PNGs and SVGs are drawn, the PDFs skipped with one line, not a failure.
TEST(PlotTest, WithoutPdfcairoPdfIsSkippedWithAWarning) {
  if (!GnuplotAvailable()) GTEST_SKIP() << "gnuplot is not installed";
  TempDir tmp;
  // The real gnuplot, except that its terminals are listed without pdfcairo.
  const fs::path fake = tmp.path() / "gnuplot_without_pdf";
  std::ofstream(fake) << "#!/bin/sh\n"
                         "if [ \"$1\" = -e ]; then echo ' png pngcairo svg'; exit 0; fi\n"
                         "exec gnuplot \"$@\"\n";
  fs::permissions(fake, fs::perms::owner_all);
  const fs::path dir = tmp.path() / "figures";
  PlotOptions options;
  options.gnuplot = fake.string();
  options.svg = false;
  const PlotResult result = WriteFigures(dir, model(), runs(), options);
  EXPECT_TRUE(result.drawn);
  EXPECT_THAT(result.warning, HasSubstr("pdfcairo"));
  EXPECT_THAT(result.warning, HasSubstr("PDF figures skipped"));
  EXPECT_EQ(result.warning.find('\n'), std::string::npos);
  EXPECT_EQ(Listing(dir), (std::set<std::string>{"sdre.png", "uncontrolled.png", "states.png", "cost.png", "phase.png"}));
}

}  // namespace
}  // namespace sdre

// ---- Figures that show every run (issue 23, item 2) -------------------------------------------

namespace sdre {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

/// The y range ("set yrange [lo:hi]") that follows `label`'s "set ylabel" in a script; the
/// search starts at `from`.
std::pair<double, double> YRangeAfter(const std::string& body, const std::string& label, std::size_t from = 0) {
  const std::size_t at = body.find("set ylabel \"" + label + "\"", from);
  EXPECT_NE(at, std::string::npos) << label;
  if (at == std::string::npos) return {std::nan(""), std::nan("")};
  const std::size_t range = body.find("set yrange [", at);
  const std::size_t colon = body.find(':', range);
  return {std::stod(body.substr(range + 12)), std::stod(body.substr(colon + 1))};
}

/// Every "set yrange [lo:hi]" of a script with the text of its panel (up to the next plot's end).
struct Panel {
  std::string text;
  double lo, hi;
};
std::vector<Panel> Panels(const std::string& body) {
  std::vector<Panel> panels;
  std::size_t start = 0, stop = 0;
  for (std::size_t plot = body.find("\nplot "); plot != std::string::npos; plot = body.find("\nplot ", stop)) {
    stop = plot + 1;  // the plot command's end: the first line break not continued by a backslash
    while (stop < body.size() && !(body[stop] == '\n' && body[stop - 1] != '\\')) ++stop;
    const std::string text = body.substr(start, stop - start);
    const std::size_t range = text.rfind("set yrange [");
    double lo = std::nan(""), hi = std::nan("");
    if (range != std::string::npos) {
      lo = std::stod(text.substr(range + 12));
      hi = std::stod(text.substr(text.find(':', range) + 1));
    }
    panels.push_back({text, lo, hi});
    start = stop;
  }
  return panels;
}

/// The maglev's units: a 3-state model in mm, mm/s and A with one input in V (Q = I, R = 1;
/// the dynamics do not matter to the figures).
Model MixedUnitsModel(int inputs = 1) {
  Model model;
  model.name = "mixed";
  model.num_states = 3;
  model.num_inputs = inputs;
  model.A = MatrixFunction::Constant(Eigen::MatrixXd::Zero(3, 3));
  model.B = MatrixFunction::Constant(Eigen::MatrixXd::Ones(3, inputs));
  model.Q = MatrixFunction::Constant(Eigen::MatrixXd::Identity(3, 3));
  model.R = MatrixFunction::Constant(Eigen::MatrixXd::Identity(inputs, inputs));
  model.state_labels = {"position p [mm]", "velocity v [mm/s]", "current i [A]"};
  model.input_labels = inputs == 1 ? std::vector<std::string>{"voltage u [V]"}
                                   : std::vector<std::string>{"voltage u [V]", "force F [N]"};
  return model;
}

/// A maglev-like regulated run: from rest at p = 4 mm a fast velocity transient (to -400 mm/s)
/// takes p through -0.75 mm to 0, over t in [0, 1] (the shape of the filed report).
sdre::Run TransientRun(int inputs = 1) {
  sdre::Run run;
  run.controller = "sdre";
  run.status = RunStatus::kRegulated;
  const int points = 201;
  for (int k = 0; k < points; ++k) {
    const double t = k / 200.0;
    run.t.push_back(t);
    Eigen::VectorXd x(3);
    x << 4.0 * std::exp(-8.0 * t) - 4.75 * std::sin(3.14159 * t) * std::exp(-4.0 * t), -400.0 * t * std::exp(-10.0 * t) * 27.2,
        0.5 * std::exp(-20.0 * t);
    run.x.push_back(x);
    run.u.push_back(Eigen::VectorXd::Constant(inputs, 2.0 * std::exp(-5.0 * t)));
    Eigen::MatrixXd K(inputs, 3);
    for (int i = 0; i < inputs; ++i) K.row(i) << 10.0 * (i + 1), 0.1 * (i + 1), 3.0 * (i + 1);
    run.K.push_back(K);
  }
  return run;
}

// A regulated run is drawn whole: each state's panel holds all of that state, the time axis
// ends at t_final, the cost axis holds the run's final cost, and no title says it was cut. On
// main the run "left the plot" where ||x|| (mm/s added to mm) passed 10 ||x0||.
TEST(PlotFiguresTest, RegulatedRunWithALargeTransientIsDrawnToTheEnd) {
  const Model model = MixedUnitsModel();
  const sdre::Run run = TransientRun();
  const auto figures = detail::RunFigures(model, {run}, {});
  const std::string& states = Find(figures, "states")->body;
  for (int i = 0; i < 3; ++i) {
    double lo = 1e300, hi = -1e300;
    for (const auto& x : run.x) lo = std::min(lo, x(i)), hi = std::max(hi, x(i));
    const auto y = YRangeAfter(states, model.state_labels[static_cast<std::size_t>(i)]);
    EXPECT_LE(y.first, lo) << i;
    EXPECT_GE(y.second, hi) << i;
  }
  EXPECT_THAT(states, HasSubstr("set xrange [0:1]"));
  EXPECT_THAT(states, Not(HasSubstr("leaves the plot")));
  EXPECT_THAT(states, Not(HasSubstr("cut")));
  // The cost, by an independent trapz of x'x + u'u (Q = I, R = 1).
  double cost = 0.0;
  for (std::size_t k = 1; k < run.t.size(); ++k)
    cost += 0.5 * (run.t[k] - run.t[k - 1]) *
            (run.x[k].squaredNorm() + run.u[k].squaredNorm() + run.x[k - 1].squaredNorm() + run.u[k - 1].squaredNorm());
  const auto c = YRangeAfter(Find(figures, "cost")->body, "accumulated cost");
  EXPECT_GE(c.second, cost);
  EXPECT_LE(c.second, 1.1 * cost);
  // The run's own figure: every state in range too.
  const std::string& own = Find(figures, "sdre")->body;
  EXPECT_THAT(own, Not(HasSubstr("cut")));
}

// One panel per unit, each with its own range: millimetres are not flattened by mm/s. The
// position panel spans its own data (4 to about -0.75), within its 5 % padding.
TEST(PlotFiguresTest, StatesOfDifferentUnitsHaveTheirOwnPanelsAndRanges) {
  const Model model = MixedUnitsModel();
  const sdre::Run run = TransientRun();
  const auto figures = detail::RunFigures(model, {run}, {});
  const std::string& own = Find(figures, "sdre")->body;
  EXPECT_THAT(own, HasSubstr("set multiplot layout 5,1"));  // 3 state units, K, u
  EXPECT_THAT(own, Not(HasSubstr("set ylabel \"state\"")));
  for (int i = 0; i < 3; ++i) {
    double lo = 1e300, hi = -1e300;
    for (const auto& x : run.x) lo = std::min(lo, x(i)), hi = std::max(hi, x(i));
    const auto y = YRangeAfter(own, model.state_labels[static_cast<std::size_t>(i)]);
    EXPECT_LE(y.first, lo) << i;
    EXPECT_GE(y.second, hi) << i;
    EXPECT_LE(y.second - y.first, 1.2 * (hi - lo)) << i << ": the panel is about this state's range";
  }
  EXPECT_EQ(Find(figures, "sdre")->height_px, 5 * 1000 / 2);
  // ||x|| adds mm to A: the states' overlay leaves it out when the units differ.
  const std::string& states = Find(figures, "states")->body;
  EXPECT_THAT(states, HasSubstr("set multiplot layout 3,1"));
  EXPECT_THAT(states, Not(HasSubstr("||x||")));
  // States of one unit share a panel ("state [rad]"); states without units too (the paper's).
  Model same = model;
  same.state_labels = {"a [rad]", "b [rad]", "w [rad/s]"};
  const std::string grouped = Find(detail::RunFigures(same, {run}, {}), "sdre")->body;
  EXPECT_THAT(grouped, HasSubstr("set multiplot layout 4,1"));
  EXPECT_THAT(grouped, HasSubstr("set ylabel \"state [rad]\""));
  EXPECT_THAT(grouped, HasSubstr("set ylabel \"w [rad/s]\""));
  EXPECT_EQ(detail::LabelUnit("cart speed v [m/s]"), "m/s");
  EXPECT_EQ(detail::LabelUnit("x1"), "");
  EXPECT_EQ(detail::LabelUnit("a [b] c"), "");
}

// A diverged run is cut per state where a state passes 10 times its scale (the largest |x_i| of
// the runs that did not diverge, or of the starts): the regulated run's transient sets the
// velocity's scale, so the diverged run is cut where its position, not its velocity, leaves.
TEST(PlotFiguresTest, DivergedRunIsCutPerStateAndOthersNever) {
  const Model model = MixedUnitsModel();
  const sdre::Run regulated = TransientRun();
  sdre::Run diverged = regulated;
  diverged.controller = "uncontrolled";
  diverged.status = RunStatus::kDiverged;
  for (std::size_t k = 0; k < diverged.t.size(); ++k) {
    const double t = diverged.t[k];
    diverged.x[k] << 4.0 * std::exp(6.0 * t), 24.0 * std::exp(6.0 * t), 0.0;
  }
  const auto figures = detail::RunFigures(model, {regulated, diverged}, {});
  // p's scale is 4 (x0), v's the regulated run's peak |v| (about 400): p passes 40 at
  // t = ln(10)/6 = 0.384, v would pass 4000 only at 0.855.
  std::size_t first_out = 0;
  while (std::abs(diverged.x[first_out](0)) <= 40.0) ++first_out;
  const std::string& own = Find(figures, "uncontrolled")->body;
  EXPECT_THAT(own, HasSubstr(fmt::format("axes cut from t = {:.4g}, where position p [mm] passes 40", diverged.t[first_out])));
  const std::string& states = Find(figures, "states")->body;
  const auto p = YRangeAfter(states, "position p [mm]");
  EXPECT_GE(p.second, diverged.x[first_out - 1](0));
  EXPECT_LT(p.second, diverged.x[first_out](0) * 1.05);
  const auto v = YRangeAfter(states, "velocity v [mm/s]");
  double vmin = 0.0;
  for (const auto& x : regulated.x) vmin = std::min(vmin, x(1));
  EXPECT_LE(v.first, vmin);  // the regulated run's transient is in range
  EXPECT_THAT(states, HasSubstr("uncontrolled diverged at t = 1 (dotted line)"));
}

// A run that is not regulated is cut too when it ends off the plot (an uncontrolled maglev ball
// falls metres while the regulated one moves millimetres: not_regulated by the simulator's bound,
// which is in ||x0||), and never when it wanders within bounds (a limit cycle at 5 times the scale).
TEST(PlotFiguresTest, NotRegulatedRunIsCutOnlyWhenItEndsOffThePlot) {
  const Model model = MixedUnitsModel();
  const sdre::Run regulated = TransientRun();
  sdre::Run falling = regulated;
  falling.controller = "uncontrolled";
  falling.status = RunStatus::kNotRegulated;
  for (std::size_t k = 0; k < falling.t.size(); ++k) {
    const double t = falling.t[k];
    falling.x[k] << 4.0 + 5000.0 * t * t, 10000.0 * t, 0.0;
  }
  const auto figures = detail::RunFigures(model, {regulated, falling}, {});
  std::size_t first_out = 0;
  while (std::abs(falling.x[first_out](0)) <= 40.0) ++first_out;
  const std::string& states = Find(figures, "states")->body;
  const auto p = YRangeAfter(states, "position p [mm]");
  EXPECT_LT(p.second, falling.x[first_out](0) * 1.05);  // the regulated run's millimetres stay readable
  EXPECT_THAT(states, HasSubstr(fmt::format("uncontrolled leaves the plot at t = {:.4g}", falling.t[first_out])));
  EXPECT_THAT(states, Not(HasSubstr("uncontrolled diverged")));

  sdre::Run cycling = falling;  // bounded: 5 times the position's scale (x0 = 4), ends inside
  for (std::size_t k = 0; k < cycling.t.size(); ++k) {
    const double t = cycling.t[k];
    cycling.x[k] << 20.0 * std::cos(10.0 * t), 200.0 * std::sin(10.0 * t), 0.0;
  }
  cycling.x[cycling.x.size() - 1] << 20.0, 0.0, 0.0;
  const std::string bounded = Find(detail::RunFigures(model, {regulated, cycling}, {}), "states")->body;
  EXPECT_GE(YRangeAfter(bounded, "position p [mm]").second, 20.0);  // all of it in range
  EXPECT_THAT(bounded, Not(HasSubstr("leaves the plot")));
}

// A state flat to a part in 1e10 at 1e-300 (reproducer scenario-slow-07's x0) gets a range whose
// printed ends differ and hold it: a 5 % pad of its span printed to 10 digits was
// "[1e-300:1e-300]", an empty range on which gnuplot refused the whole figure.
TEST(PlotFiguresTest, NearlyConstantTinyStateGetsANonEmptyPrintedRange) {
  const Model model = MixedUnitsModel();
  sdre::Run run = TransientRun();
  for (std::size_t k = 0; k < run.t.size(); ++k) run.x[k](0) = 1e-300 * (1.0 + 1e-10 * static_cast<double>(k) / 200.0);
  const std::string states = Find(detail::RunFigures(model, {run}, {}), "states")->body;
  const auto p = YRangeAfter(states, "position p [mm]");
  EXPECT_LT(p.first, 1e-300);
  EXPECT_GT(p.second, 1e-300 * (1.0 + 1e-10));
  for (const Panel& panel : Panels(states)) EXPECT_LT(panel.lo, panel.hi) << panel.text;
}

// No limit line outside its panel: a limit within one data span of the inputs extends the range,
// a farther one is not drawn and the legend says so.
TEST(PlotFiguresTest, LimitsAreDrawnInsideTheirPanelsOnly) {
  Model model = MixedUnitsModel();
  model.u_min = Eigen::VectorXd::Constant(1, -100.0);  // far below u in [0, 2]
  model.u_max = Eigen::VectorXd::Constant(1, 3.0);     // within a span above
  const std::string own = Find(detail::RunFigures(model, {TransientRun()}, {}), "sdre")->body;
  for (const Panel& panel : Panels(own)) {
    const std::regex arrow("set arrow from graph 0, first ([-0-9.e+]+) to");
    for (auto it = std::sregex_iterator(panel.text.begin(), panel.text.end(), arrow); it != std::sregex_iterator(); ++it) {
      const double v = std::stod((*it)[1].str());
      EXPECT_GE(v, panel.lo) << panel.text;
      EXPECT_LE(v, panel.hi) << panel.text;
    }
  }
  EXPECT_THAT(own, HasSubstr("first 3 to graph 1, first 3"));
  EXPECT_THAT(own, Not(HasSubstr("first -100 ")));
  EXPECT_THAT(own, HasSubstr("limits [-100, 3] (-100 off the axis)"));
}

// With two inputs: one gain panel per row of K (its n entries), one input panel per unit.
TEST(PlotFiguresTest, TwoInputsHaveAGainPanelPerRowAndAnInputPanelPerUnit) {
  const Model model = MixedUnitsModel(2);
  const std::vector<detail::GnuplotFigure> figures = detail::RunFigures(model, {TransientRun(2)}, {});
  const std::string& own = Find(figures, "sdre")->body;
  EXPECT_THAT(own, HasSubstr("set multiplot layout 7,1"));  // 3 state units, 2 rows of K, 2 input units
  const Block block = ParseBlock(Find(figures, "sdre")->data, "$run0");
  for (int i = 0; i < 2; ++i) {
    const std::string label = fmt::format("gain K, row {} ({})", i + 1, model.input_labels[static_cast<std::size_t>(i)]);
    const std::size_t at = own.find("set ylabel \"" + label + "\"");
    ASSERT_NE(at, std::string::npos) << label;
    const std::string panel = own.substr(at, own.find("unset label 1", at) - at);
    for (int r = 0; r < 2; ++r)
      for (int j = 0; j < 3; ++j) {
        const std::string column = fmt::format("$run0 using 1:{} with lines", ColumnOf(block, fmt::format("K{}_{}", r + 1, j + 1)) + 1);
        EXPECT_EQ(panel.find(column) != std::string::npos, r == i) << label << ": K" << r + 1 << "_" << j + 1;
      }
    // Its range is its own row's: row 2 is twice row 1.
    const auto y = YRangeAfter(own, label);
    EXPECT_GE(y.second, 10.0 * (i + 1));
    EXPECT_LT(y.second, 10.0 * (i + 1) * 1.1);
  }
  EXPECT_THAT(own, HasSubstr("set ylabel \"voltage u [V]\""));
  EXPECT_THAT(own, HasSubstr("set ylabel \"force F [N]\""));
  // Inputs of one unit share their panel.
  Model same = model;
  same.input_labels = {"F1 [N]", "F2 [N]"};
  EXPECT_THAT(Find(detail::RunFigures(same, {TransientRun(2)}, {}), "sdre")->body, HasSubstr("set ylabel \"input u [N]\""));
}

// Sampled and triggered runs keep their update instants in the Run (whatever output_times
// keeps) and the figures tick them in the gain and input panels; continuous runs have none.
TEST(PlotFiguresTest, SampledAndTriggeredRunsMarkTheirUpdates) {
  const Scenario paper = PaperScenario();
  SimOptions sampled = paper.sim;
  sampled.control.mode = ControlMode::kSampled;
  sampled.control.period = 0.25;
  sampled.output_times = {0.0, 1.0, 5.0, 10.0};  // no row at most updates
  const sdre::Run s = Simulate(paper.model, SdreSpec{}, sampled);
  ASSERT_EQ(s.update_times.size(), 40u);  // t = 0, 0.25, ..., 9.75
  for (std::size_t k = 0; k < s.update_times.size(); ++k) EXPECT_NEAR(s.update_times[k], 0.25 * k, 1e-12) << k;
  EXPECT_EQ(static_cast<long>(s.update_times.size()), s.stats.gain_updates);
  const auto figures = detail::RunFigures(paper.model, {s}, {});
  const Block ticks = ParseBlock(Find(figures, "sdre")->data, "$upd0");
  ASSERT_EQ(ticks.rows.size(), 40u);
  for (std::size_t k = 0; k < ticks.rows.size(); ++k) EXPECT_NEAR(ticks.rows[k][0], 0.25 * k, 1e-9);
  const std::string& own = Find(figures, "sdre")->body;
  EXPECT_EQ(Count(own, "$upd0 using 1:"), 2u) << "the gain and the input panel";
  EXPECT_THAT(own, HasSubstr("title \"gain updates (40)\""));

  SimOptions triggered = paper.sim;
  triggered.control.mode = ControlMode::kTriggered;
  triggered.control.triggers.state = 0.2;
  const sdre::Run tr = Simulate(paper.model, SdreSpec{}, triggered);
  ASSERT_GT(tr.update_times.size(), 2u);
  EXPECT_EQ(static_cast<long>(tr.update_times.size()), tr.stats.gain_updates);
  EXPECT_TRUE(std::is_sorted(tr.update_times.begin(), tr.update_times.end()));
  for (const double t : tr.update_times)  // without output_times each update has its row
    EXPECT_TRUE(std::find(tr.t.begin(), tr.t.end(), t) != tr.t.end()) << t;
  EXPECT_THAT(Find(detail::RunFigures(paper.model, {tr}, {}), "sdre")->body, HasSubstr("$upd0 using 1:"));

  const sdre::Run continuous = Simulate(paper.model, SdreSpec{}, paper.sim);
  EXPECT_TRUE(continuous.update_times.empty());
  EXPECT_THAT(Find(detail::RunFigures(paper.model, {continuous}, {}), "sdre")->body, Not(HasSubstr("$upd")));
}

// Thousands of updates are thinned to at most kMaxUpdateMarks ticks, spread over the run.
TEST(PlotFiguresTest, ManyUpdatesAreThinned) {
  sdre::Run run;
  run.control.mode = ControlMode::kSampled;
  for (int k = 0; k < 100000; ++k) run.update_times.push_back(1e-4 * k);
  const std::vector<double> marks = detail::UpdateMarks(run);
  EXPECT_LE(marks.size(), detail::kMaxUpdateMarks);
  EXPECT_GT(marks.size(), detail::kMaxUpdateMarks / 2);
  EXPECT_EQ(marks.front(), 0.0);
  EXPECT_GT(marks.back(), 9.99);
  EXPECT_TRUE(std::is_sorted(marks.begin(), marks.end()));
}

}  // namespace
}  // namespace sdre
