// sdre sweep from the command line: rows equal to `sdre run` with that x0 and seed (bit for bit,
// both read back from their files), the summary consistent with the rows, the figures of one,
// two and three axes, and bad input refused in one line with nothing written.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "support/cli_support.hpp"

namespace sdre::test {
namespace {

namespace fs = std::filesystem;

std::string Scenario(const std::string& name) { return std::string(SDRE_SCENARIO_DIR) + "/" + name; }

std::string ReadFile(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// sweep.csv as rows of named fields.
std::vector<std::map<std::string, std::string>> ReadCsv(const fs::path& p) {
  std::ifstream in(p);
  std::string line;
  std::vector<std::string> header;
  std::vector<std::map<std::string, std::string>> rows;
  const auto split = [](const std::string& s) {
    std::vector<std::string> out;
    std::string item;
    std::stringstream ss(s);
    while (std::getline(ss, item, ',')) out.push_back(item);
    if (!s.empty() && s.back() == ',') out.push_back("");
    return out;
  };
  if (std::getline(in, line)) header = split(line);
  while (std::getline(in, line)) {
    const std::vector<std::string> f = split(line);
    std::map<std::string, std::string> row;
    for (std::size_t i = 0; i < header.size() && i < f.size(); ++i) row[header[i]] = f[i];
    rows.push_back(row);
  }
  return rows;
}

double Number(const std::string& s) { return std::strtod(s.c_str(), nullptr); }

TEST(SweepCli, RowsAreSdreRunWithThatPointBitForBit) {
  const fs::path dir = FreshDir("sweep_rows");
  const Outcome s = RunCli("sweep " + Scenario("paper.toml") +
                           " --axis x1=-4:4:3 --axis x2=-2:2:3 --seeds 3:4 --controller sdre --controller irl_sdre"
                           " --t-final 4 --quiet --no-figures --threads 2 --out " + dir.string());
  ASSERT_EQ(s.code, 0) << s.output;
  const auto rows = ReadCsv(dir / "sweep.csv");
  ASSERT_EQ(rows.size(), 3u * 3u * 2u * 2u);  // x1 x x2 x seeds, two controllers
  int checked = 0;
  for (std::size_t k : {0u, 7u, 13u, 34u}) {  // a few rows of both controllers and seeds
    const auto& row = rows[k];
    const Outcome r = RunCli("run " + Scenario("paper.toml") + " --x0 " + row.at("x1") + "," + row.at("x2") +
                             " --seed " + row.at("seed") + " --controller " + row.at("controller") + " --t-final 4 --json");
    ASSERT_EQ(r.code, 0) << r.output;
    const nlohmann::json run = nlohmann::json::parse(r.output)["results"][0];
    EXPECT_EQ(run["status"].get<std::string>(), row.at("status")) << "row " << k;
    EXPECT_EQ(run["cause"].get<std::string>(), row.at("cause")) << "row " << k;
    EXPECT_EQ(run["cost"].get<double>(), Number(row.at("cost"))) << "row " << k;
    EXPECT_EQ(run["cost_trapz"].get<double>(), Number(row.at("cost_trapz"))) << "row " << k;
    EXPECT_EQ(run["t_end"].get<double>(), Number(row.at("t_end"))) << "row " << k;
    EXPECT_EQ(run["rhs_evaluations"].get<long>(), std::stol(row.at("rhs_evaluations"))) << "row " << k;
    ++checked;
  }
  EXPECT_EQ(checked, 4);
  // The seed is the run's: irl_sdre rows of the same x0 differ between seeds 3 and 4.
  EXPECT_EQ(rows[1].at("controller"), "irl_sdre");
  EXPECT_NE(rows[1].at("cost"), rows[3].at("cost"));
  // summary.json agrees with the rows.
  const nlohmann::json sum = nlohmann::json::parse(ReadFile(dir / "summary.json"));
  for (const std::string c : {"sdre", "irl_sdre"}) {
    int regulated = 0, all = 0;
    double lo = 1e300, hi = -1e300;
    for (const auto& row : rows)
      if (row.at("controller") == c) {
        ++all;
        if (row.at("outcome") == "regulated") {
          ++regulated;
          lo = std::min(lo, Number(row.at("cost")));
          hi = std::max(hi, Number(row.at("cost")));
        }
      }
    EXPECT_DOUBLE_EQ(sum["controllers"][c]["fraction_regulated"].get<double>(), double(regulated) / all) << c;
    if (regulated > 0) {
      EXPECT_EQ(sum["controllers"][c]["cost_min"].get<double>(), lo) << c;
      EXPECT_EQ(sum["controllers"][c]["cost_max"].get<double>(), hi) << c;
    }
  }
  fs::remove_all(dir);
}

TEST(SweepCli, FailingPointsAreRowsAndTheSweepGoesOn) {
  const fs::path dir = FreshDir("sweep_fail");
  const Outcome s = RunCli("sweep " + Scenario("paper.toml") +
                           " --axis x1=-3:3:3 --axis x2=-3:3:3 --controller uncontrolled --quiet --no-figures --out " +
                           dir.string());
  ASSERT_EQ(s.code, 0) << s.output;
  const auto rows = ReadCsv(dir / "sweep.csv");
  ASSERT_EQ(rows.size(), 9u);
  int diverged = 0;
  for (const auto& row : rows) diverged += row.at("status") == "diverged";
  EXPECT_GE(diverged, 4) << "the uncontrolled plant escapes from most states";
  EXPECT_EQ(rows[4].at("status"), "regulated") << "x0 = 0 stays at the origin";
  fs::remove_all(dir);
}

TEST(SweepCli, FiguresOfOneTwoAndThreeAxes) {
  const fs::path dir = FreshDir("sweep_figs");
  Outcome s = RunCli("sweep " + Scenario("van_der_pol_mismatch.toml") +
                     " --axis mu_plant=0.5:2:4 --controller sdre --t-final 5 --quiet --out " + (dir / "one").string());
  ASSERT_EQ(s.code, 0) << s.output;
  EXPECT_TRUE(fs::exists(dir / "one" / "cost.png")) << s.output;
  EXPECT_TRUE(fs::exists(dir / "one" / "cost.svg")) << s.output;
  s = RunCli("sweep " + Scenario("paper.toml") + " --axis x1=-3:3:4 --axis x2=-3:3:4 --t-final 4 --quiet --out " +
             (dir / "two").string());
  ASSERT_EQ(s.code, 0) << s.output;
  for (const std::string c : {"sdre", "uncontrolled"}) {
    EXPECT_TRUE(fs::exists(dir / "two" / ("roa_" + c + ".png"))) << s.output;
    EXPECT_TRUE(fs::exists(dir / "two" / ("cost_" + c + ".png"))) << s.output;
  }
  s = RunCli("sweep " + Scenario("van_der_pol_mismatch.toml") +
             " --axis x1=-2:2:3 --axis x2=-2:2:3 --axis mu_plant=1:2:2 --controller sdre --t-final 4 --quiet --out " +
             (dir / "three").string());
  ASSERT_EQ(s.code, 0) << s.output;
  for (const std::string pair : {"x1_x2", "x1_mu_plant", "x2_mu_plant"})
    EXPECT_TRUE(fs::exists(dir / "three" / ("roa_sdre_" + pair + ".png"))) << pair << ": " << s.output;
  EXPECT_EQ(s.output.find("warning"), std::string::npos) << s.output;
  fs::remove_all(dir);
}

TEST(SweepCli, BadInputIsOneLineExit2AndNothingWritten) {
  const fs::path dir = FreshDir("sweep_bad");
  const std::string paper = Scenario("paper.toml");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {paper + " --axis x3=0:1:3", "unknown axis 'x3'"},
      {paper + " --axis mu=0:1:3", "a constant of [constants] (the scenario has none)"},
      {paper + " --axis x1=0:1:0", "POINTS must be >= 1"},
      {paper + " --axis x1=1:0:3", "FROM must be < TO"},
      {paper + " --axis x1=0:1", "expected FROM:TO:POINTS"},
      {paper + " --axis x1=-5:5:2000 --axis x2=-5:5:1000", "exceed the limit of 1000000 (raise it with --max-points N, or give --force)"},
      {paper + " --axis x1=-5:5:3 --controller sdre --seeds 1:3", "a seed axis needs the irl_sdre controller"},
      {paper + " --seeds 3:1", "0 <= A <= B"},
      {paper + " --axis x1=-5:5:3 --samples 0", "--samples"},
      {paper + " --axis x1=-5:5:3 --controller nope", "unknown controller 'nope'"},
      {Scenario("van_der_pol_mismatch.toml") + " --axis mu_plnt=0:1:2", "(gain_plant, mu, mu_plant)"},
      {"/nonexistent.toml --axis x1=0:1:2", "/nonexistent.toml"},
  };
  for (const auto& [args, expected] : cases) {
    const Outcome s = RunCli("sweep " + args + " --quiet --out " + dir.string());
    EXPECT_EQ(s.code, 2) << args << ": " << s.output;
    EXPECT_NE(s.output.find(expected), std::string::npos) << args << ": " << s.output;
    EXPECT_EQ(std::count(s.output.begin(), s.output.end(), '\n'), 1) << args << ": " << s.output;
    EXPECT_FALSE(fs::exists(dir)) << args;
  }
}

// The current-limited maglev, whose Dormand-Prince cost went negative: sweep.csv says each
// point's cost_status, no cost is negative, and summary.json's statistics are over the points not
// in doubt, which it counts.
TEST(SweepCli, MaglevCostsAreNonnegativeAndFlagged) {
  const fs::path dir = FreshDir("sweep_maglev");
  const Outcome s = RunCli("sweep " + Scenario("maglev.toml") +
                           " --axis p=-2:2:3 --axis v=-200:200:3 --controller sdre --quiet --no-figures --threads 2"
                           " --out " + dir.string());
  ASSERT_EQ(s.code, 0) << s.output;
  const auto rows = ReadCsv(dir / "sweep.csv");
  ASSERT_EQ(rows.size(), 9u);
  int regulated = 0, doubtful = 0;
  double lo = 1e300;
  for (const auto& row : rows) {
    ASSERT_EQ(row.count("cost_status"), 1u);
    if (row.at("outcome") != "regulated") continue;
    ++regulated;
    EXPECT_GE(Number(row.at("cost")), 0.0) << "point " << row.at("point");
    if (row.at("cost_status") == "in_doubt") ++doubtful;
    else if (row.at("cost_status") == "ok") lo = std::min(lo, Number(row.at("cost")));
    else ADD_FAILURE() << "point " << row.at("point") << ": cost_status " << row.at("cost_status");
  }
  ASSERT_GT(regulated, 0);
  const nlohmann::json sum = nlohmann::json::parse(ReadFile(dir / "summary.json"))["controllers"]["sdre"];
  EXPECT_EQ(sum["cost_in_doubt"].get<int>(), doubtful);
  EXPECT_EQ(sum["cost_points"].get<int>(), regulated - doubtful);
  if (regulated > doubtful) EXPECT_EQ(sum["cost_min"].get<double>(), lo);
}

// `sdre sweep --out` writes through the output folder `sdre run` uses: a manifest of its files,
// the earlier run's files (a `sdre paper` report there) replaced, the user's own left alone.
TEST(SweepCli, TheOutputFolderReplacesTheEarlierRunsFilesAndKeepsTheUsers) {
  const fs::path dir = FreshDir("sweep_folder");
  const Outcome paper = RunCli("paper --controller sdre --t-final 1 --out " + dir.string());
  ASSERT_EQ(paper.code, 0) << paper.output;
  ASSERT_TRUE(fs::exists(dir / "sdre.csv"));
  { std::ofstream(dir / "notes.txt") << "the user's\n"; }
  const std::string sweep = "sweep " + Scenario("paper.toml") +
                            " --axis x1=-1:1:2 --controller sdre --t-final 1 --quiet --no-figures --out " + dir.string();
  const Outcome one = RunCli(sweep);
  ASSERT_EQ(one.code, 0) << one.output;
  EXPECT_NE(one.output.find("removed"), std::string::npos) << one.output;
  std::set<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.insert(e.path().filename().string());
  EXPECT_EQ(names, (std::set<std::string>{".sdre-manifest", "notes.txt", "run.json", "summary.json", "sweep.csv",
                                          "timing.csv"}));
  EXPECT_EQ(ReadFile(dir / ".sdre-manifest"), "run.json\nsummary.json\nsweep.csv\ntiming.csv\n");
  EXPECT_EQ(ReadFile(dir / "notes.txt"), "the user's\n");
  const Outcome two = RunCli(sweep);  // the same files again: nothing to remove
  ASSERT_EQ(two.code, 0) << two.output;
  EXPECT_EQ(two.output.find("removed"), std::string::npos) << two.output;
  fs::remove_all(dir);
}

// An output path that is a file is refused, as `sdre run` refuses it, and the file is kept.
TEST(SweepCli, AnOutputPathThatIsAFileIsRefused) {
  const fs::path dir = FreshDir("sweep_out_file");
  fs::create_directories(dir);
  { std::ofstream(dir / "file") << "mine\n"; }
  const Outcome s = RunCli("sweep " + Scenario("paper.toml") + " --axis x1=-1:1:2 --controller sdre --t-final 1 --quiet "
                           "--no-figures --out " + (dir / "file").string());
  EXPECT_EQ(s.code, 3) << s.output;
  EXPECT_NE(s.output.find("cannot create the output directory " + (dir / "file").string()), std::string::npos) << s.output;
  EXPECT_EQ(ReadFile(dir / "file"), "mine\n");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace sdre::test
