#include <sdre/io/report.hpp>

#include <sdre/io/scenario.hpp>
#include <sdre/version.hpp>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <set>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace sdre {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) out.push_back(line);
  return out;
}

std::vector<double> ParseRow(const std::string& line) {
  std::vector<double> v;
  std::istringstream ls(line);
  std::string cell;
  while (std::getline(ls, cell, ',')) {
    char* end = nullptr;
    v.push_back(std::strtod(cell.c_str(), &end));
    EXPECT_EQ(*end, '\0') << "cell '" << cell << "'";
  }
  return v;
}

std::string ReadFile(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

// A fresh, empty directory under the system temp directory, removed at the end of the test.
class TempDir {
 public:
  TempDir() {
    std::string tmpl = (fs::temp_directory_path() / "sdre_report_test_XXXXXX").string();
    if (mkdtemp(tmpl.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    path_ = tmpl;
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

// A model with 3 states and 2 inputs (only its sizes and names matter to the CSV).
Model ThreeStateTwoInputModel() {
  Model m;
  m.name = "three_two";
  m.num_states = 3;
  m.num_inputs = 2;
  m.A = [](const Eigen::VectorXd&) { return Eigen::MatrixXd::Zero(3, 3).eval(); };
  m.B = [](const Eigen::VectorXd&) { return Eigen::MatrixXd::Ones(3, 2).eval(); };
  m.Q = [](const Eigen::VectorXd&) { return Eigen::MatrixXd::Identity(3, 3).eval(); };
  m.R = [](const Eigen::VectorXd&) { return Eigen::MatrixXd::Identity(2, 2).eval(); };
  return m;
}

// A hand-made run whose numbers need all 17 significant digits.
sdre::Run SyntheticRun(int n, int m, int points) {
  sdre::Run r;
  r.controller = "synthetic";
  r.status = RunStatus::kRegulated;
  for (int k = 0; k < points; ++k) {
    r.t.push_back(k / 3.0);
    Eigen::VectorXd x(n);
    for (int i = 0; i < n; ++i) x(i) = std::nextafter(1.0 + i, 2.0 + i) / (k + 7.0) * (i % 2 ? -1 : 1);
    r.x.push_back(x);
    Eigen::VectorXd u(m);
    for (int i = 0; i < m; ++i) u(i) = -M_PI * (i + 1) * 1e-7 / (k + 1);
    r.u.push_back(u);
    Eigen::MatrixXd K(m, n);
    for (int i = 0; i < m; ++i)
      for (int j = 0; j < n; ++j) K(i, j) = std::sqrt(2.0 + 10 * i + j + k) * (k == 1 ? 1e-310 : 1.0);
    r.K.push_back(K);
  }
  r.t_end = r.t.back();
  r.x_end = r.x.back();
  r.cost_trapz = 1.0 / 7.0;
  r.cost = 2.0 / 7.0;
  return r;
}

void ExpectCsvRoundTrips(const Model& model, const sdre::Run& run) {
  const int n = model.num_states, m = model.num_inputs;
  const std::vector<std::string> lines = Lines(RunCsv(model, run));
  ASSERT_EQ(lines.size(), run.t.size() + 1);
  for (std::size_t k = 0; k < run.t.size(); ++k) {
    SCOPED_TRACE("row " + std::to_string(k));
    const std::vector<double> v = ParseRow(lines[k + 1]);
    ASSERT_EQ(v.size(), static_cast<std::size_t>(1 + n + m + m * n));
    std::size_t c = 0;
    EXPECT_EQ(v[c++], run.t[k]);
    for (int i = 0; i < n; ++i) EXPECT_EQ(v[c++], run.x[k](i));
    for (int i = 0; i < m; ++i) EXPECT_EQ(v[c++], run.u[k](i));
    for (int i = 0; i < m; ++i)  // row-major
      for (int j = 0; j < n; ++j) EXPECT_EQ(v[c++], run.K[k](i, j));
  }
}

TEST(RunCsv, PaperHeader) {
  const Model model = PaperModel();
  const std::vector<std::string> lines = Lines(RunCsv(model, SyntheticRun(2, 1, 3)));
  ASSERT_FALSE(lines.empty());
  EXPECT_EQ(lines[0], "t,x1,x2,u,K1,K2");
}

TEST(RunCsv, SeveralInputsUseRowMajorGainColumns) {
  const Model model = ThreeStateTwoInputModel();
  const std::vector<std::string> lines = Lines(RunCsv(model, SyntheticRun(3, 2, 2)));
  ASSERT_FALSE(lines.empty());
  EXPECT_EQ(lines[0], "t,x1,x2,x3,u1,u2,K1_1,K1_2,K1_3,K2_1,K2_2,K2_3");
}

TEST(RunCsv, ValuesRoundTripExactly) {
  ExpectCsvRoundTrips(ThreeStateTwoInputModel(), SyntheticRun(3, 2, 5));
  ExpectCsvRoundTrips(PaperModel(), SyntheticRun(2, 1, 5));
  const Scenario sc = PaperScenario();
  ExpectCsvRoundTrips(sc.model, Simulate(sc.model, SdreSpec{}, sc.sim));
}

TEST(RunCsv, EmptyRunIsJustTheHeader) {
  sdre::Run r;
  r.controller = "empty";
  EXPECT_EQ(RunCsv(PaperModel(), r), "t,x1,x2,u,K1,K2\n");
}

std::vector<sdre::Run> PaperRuns() {
  const Scenario sc = PaperScenario();
  SimOptions o = sc.sim;
  std::vector<sdre::Run> runs;
  runs.push_back(Simulate(sc.model, SdreSpec{}, o));
  runs.push_back(Simulate(sc.model, UncontrolledSpec{}, o));
  return runs;
}

TEST(SummaryJson, ParsesWithTheRequiredKeys) {
  const std::vector<sdre::Run> runs = PaperRuns();
  ReportHeader h;
  h.scenario = "paper";
  h.seed = 42;
  h.rel_tol = 1e-3;
  h.abs_tol = 1e-6;
  const nlohmann::json j = nlohmann::json::parse(SummaryJson(h, runs));
  EXPECT_EQ(j.at("scenario"), "paper");
  EXPECT_EQ(j.at("seed"), 42);
  EXPECT_EQ(j.at("rel_tol").get<double>(), 1e-3);
  EXPECT_EQ(j.at("abs_tol").get<double>(), 1e-6);
  ASSERT_TRUE(j.at("results").is_array());
  ASSERT_EQ(j.at("results").size(), runs.size());
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const nlohmann::json& e = j["results"][i];
    for (const char* key : {"approach", "control", "status", "cause", "cost_trapz", "cost", "time_s", "output_points",
                            "rhs_evaluations", "gain_updates", "last_update_t", "min_update_gap", "diagnostics",
                            "warnings", "t_end", "x_end"})
      EXPECT_TRUE(e.contains(key)) << "results[" << i << "] lacks " << key;
    EXPECT_EQ(e.at("approach"), runs[i].controller);
    EXPECT_EQ(e.at("control"), "continuous");
    EXPECT_EQ(e.at("status"), NameOf(runs[i].status));
    EXPECT_EQ(e.at("cause"), runs[i].cause.Name());
    EXPECT_EQ(e.at("output_points").get<long>(), runs[i].stats.output_points);
    EXPECT_EQ(e.at("rhs_evaluations").get<long>(), runs[i].stats.rhs_evaluations);
    EXPECT_EQ(e.at("gain_updates").get<long>(), runs[i].stats.gain_updates);
    // The controller's numbers travel as a generic payload, printed without knowing the controller.
    ASSERT_EQ(e.at("diagnostics").size(), runs[i].diagnostics.size());
    for (const Diagnostic& d : runs[i].diagnostics) EXPECT_EQ(e["diagnostics"].at(d.name).get<double>(), d.value);
    EXPECT_EQ(e.at("t_end").get<double>(), runs[i].t_end);
    ASSERT_EQ(e.at("x_end").size(), static_cast<std::size_t>(runs[i].x_end.size()));
  }
  const nlohmann::json& sdre = j["results"][0];
  EXPECT_EQ(sdre.at("approach"), "sdre");
  EXPECT_EQ(sdre.at("cost_trapz").get<double>(), runs[0].cost_trapz);  // dumped at full precision
  EXPECT_EQ(sdre.at("cost").get<double>(), runs[0].cost);
  const nlohmann::json& unc = j["results"][1];
  EXPECT_EQ(unc.at("approach"), "uncontrolled");
  EXPECT_EQ(unc.at("status"), "diverged");
  EXPECT_EQ(unc.at("cause"), "integrator.tolerance_not_met");
  EXPECT_EQ(sdre.at("cause"), "none");
  EXPECT_EQ(sdre.at("diagnostics").at("care_solves").get<long>(), 151 + 72);
  EXPECT_TRUE(unc.at("cost_trapz").is_null());
  EXPECT_TRUE(unc.at("cost").is_null());
}

TEST(SummaryJson, UnavailableCostIsNull) {
  sdre::Run r = SyntheticRun(2, 1, 2);
  r.cost = std::numeric_limits<double>::quiet_NaN();
  r.cost_trapz = -std::numeric_limits<double>::infinity();
  const nlohmann::json j = nlohmann::json::parse(SummaryJson(ReportHeader{}, {r}));
  EXPECT_TRUE(j["results"][0].at("cost").is_null());
  EXPECT_TRUE(j["results"][0].at("cost_trapz").is_null());
}

TEST(FormatTable, ShowsEveryRunAndInfinity) {
  const std::vector<sdre::Run> runs = PaperRuns();
  ReportHeader h;
  h.scenario = "paper";
  const std::string table = FormatTable(h, runs);
  // Each run's row, split into words: its status is a word of its own ("regulated" inside
  // "not_regulated" does not count), and the diverged run's costs are the word "inf".
  std::map<std::string, std::vector<std::string>> rows;
  std::istringstream lines(table);
  for (std::string line; std::getline(lines, line);) {
    std::istringstream words(line);
    std::vector<std::string> w{std::istream_iterator<std::string>(words), std::istream_iterator<std::string>()};
    if (!w.empty() && (w[0] == "sdre" || w[0] == "uncontrolled")) rows[w[0]] = w;
  }
  ASSERT_EQ(rows.size(), 2u) << table;
  const auto has = [](const std::vector<std::string>& w, const std::string& word) {
    return std::find(w.begin(), w.end(), word) != w.end();
  };
  EXPECT_TRUE(has(rows["sdre"], "regulated")) << table;
  EXPECT_FALSE(has(rows["sdre"], "inf")) << table;
  EXPECT_EQ(rows["uncontrolled"][1], "inf") << table;  // cost(trapz)
  EXPECT_EQ(rows["uncontrolled"][2], "inf") << table;  // cost(true)
  EXPECT_TRUE(std::any_of(rows["uncontrolled"].begin(), rows["uncontrolled"].end(),
                          [](const std::string& w) { return w.rfind("diverged", 0) == 0; }))
      << table;
  EXPECT_FALSE(has(rows["uncontrolled"], "regulated")) << table;
}

TEST(FormatTable, LargeCostsStayNumbersInTheirColumns) {
  // Costs as large as a diverging or badly integrated run gives (2.6e22; scenario-bad_success-02 in
  // tests/reproducers) used to run into the next column in fixed form.
  std::vector<sdre::Run> runs = PaperRuns();
  runs[0].cost_trapz = 2.6310603036338801e22;
  runs[0].cost = -2.67057515196596912e20;
  ReportHeader h;
  h.scenario = "paper";
  const std::string table = FormatTable(h, runs);
  std::istringstream lines(table);
  bool seen = false;
  for (std::string line; std::getline(lines, line);) {
    std::istringstream words(line);
    std::vector<std::string> w{std::istream_iterator<std::string>(words), std::istream_iterator<std::string>()};
    if (w.size() < 3 || w[0] != "sdre") continue;
    seen = true;
    std::size_t used = 0;
    EXPECT_DOUBLE_EQ(std::stod(w[1], &used), 2.631060e22) << table;
    EXPECT_EQ(used, w[1].size()) << table;
    EXPECT_DOUBLE_EQ(std::stod(w[2], &used), -2.670575e20) << table;
    EXPECT_EQ(used, w[2].size()) << table;
  }
  EXPECT_TRUE(seen) << table;
}

TEST(WriteReport, WritesSummaryAndOneCsvPerRunWithoutTempFiles) {
  const std::vector<sdre::Run> runs = PaperRuns();
  const Model model = PaperModel();
  ReportHeader h;
  h.scenario = "paper";
  TempDir tmp;
  const fs::path dir = tmp.path() / "out" / "nested";  // created by WriteReport
  WriteReport(dir, h, model, runs);

  EXPECT_TRUE(fs::is_regular_file(dir / "summary.json"));
  EXPECT_TRUE(fs::is_regular_file(dir / "sdre.csv"));
  EXPECT_TRUE(fs::is_regular_file(dir / "uncontrolled.csv"));
  int files = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    ++files;
    EXPECT_NE(entry.path().extension(), ".tmp") << entry.path();
  }
  EXPECT_EQ(files, 4);  // and the manifest, .sdre-manifest
  // summary.json is SummaryJson() with the list of the other files.
  nlohmann::json written = nlohmann::json::parse(ReadFile(dir / "summary.json"));
  EXPECT_EQ(written.at("files"), nlohmann::json({"sdre.csv", "uncontrolled.csv"}));
  written.erase("files");
  EXPECT_EQ(written, nlohmann::json::parse(SummaryJson(h, runs)));
  EXPECT_EQ(ReadFile(dir / "sdre.csv"), RunCsv(model, runs[0]));
  EXPECT_EQ(ReadFile(dir / "uncontrolled.csv"), RunCsv(model, runs[1]));
  EXPECT_NO_THROW((void)nlohmann::json::parse(ReadFile(dir / "summary.json")));

  // Writing again over an existing report replaces it.
  EXPECT_NO_THROW(WriteReport(dir, h, model, runs));
}

TEST(WriteReport, UnwritablePathThrowsNamingThePath) {
  TempDir tmp;
  const fs::path file = tmp.path() / "a_regular_file";
  { std::ofstream(file) << "not a directory\n"; }
  const fs::path dir = file / "report";
  try {
    WriteReport(dir, ReportHeader{}, PaperModel(), {SyntheticRun(2, 1, 2)});
    ADD_FAILURE() << "expected std::runtime_error";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr(dir.string()));
  }
  EXPECT_EQ(ReadFile(file), "not a directory\n");
}

// The files of a folder, by name (hidden ones too).
std::set<std::string> Listing(const fs::path& dir) {
  std::set<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.insert(e.path().filename().string());
  return names;
}

TEST(WriteReport, ReplacesAnEarlierReportAndLeavesOtherFilesAlone) {
  const Model model = PaperModel();
  sdre::Run a = SyntheticRun(2, 1, 3), b = SyntheticRun(2, 1, 3);
  a.controller = "first";
  b.controller = "second";
  TempDir tmp;
  const fs::path dir = tmp.path() / "out";
  const ReportResult one = WriteReport(dir, ReportHeader{}, model, {a, b});
  EXPECT_EQ(one.files, (std::vector<std::string>{"first.csv", "second.csv", "summary.json"}));
  EXPECT_TRUE(one.removed.empty());
  { std::ofstream(dir / "notes.txt") << "mine\n"; }
  { std::ofstream(tmp.path() / "outside.csv") << "not in the folder\n"; }

  b.controller = "third";
  const ReportResult two = WriteReport(dir, ReportHeader{}, model, {b});
  EXPECT_EQ(two.removed, (std::vector<std::string>{"first.csv", "second.csv"}));
  EXPECT_EQ(Listing(dir), (std::set<std::string>{".sdre-manifest", "notes.txt", "summary.json", "third.csv"}));
  EXPECT_EQ(ReadFile(dir / "notes.txt"), "mine\n");
  EXPECT_EQ(ReadFile(dir / ".sdre-manifest"), "summary.json\nthird.csv\n");
  const nlohmann::json j = nlohmann::json::parse(ReadFile(dir / "summary.json"));
  EXPECT_EQ(j.at("files"), nlohmann::json({"third.csv"}));
  ASSERT_EQ(j.at("results").size(), 1u);
  EXPECT_EQ(j["results"][0].at("approach"), "third");

  // What a crash part-way leaves: a staging folder and a manifest naming both runs' files (one
  // of them already renamed in). The next report finishes the clean-up; a manifest entry that
  // leads out of the folder is not followed.
  fs::create_directories(dir / ".sdre-staging");
  { std::ofstream(dir / ".sdre-staging" / "half.csv") << "t,x1\n0"; }
  { std::ofstream(dir / "stale.csv") << "an interrupted run's\n"; }
  { std::ofstream(dir / ".sdre-manifest") << "summary.json\nthird.csv\nstale.csv\n../outside.csv\n"; }
  fs::remove(dir / "summary.json");
  a.controller = "fourth";
  const ReportResult three = WriteReport(dir, ReportHeader{}, model, {a});
  EXPECT_EQ(three.removed, (std::vector<std::string>{"stale.csv", "third.csv"}));
  EXPECT_EQ(Listing(dir), (std::set<std::string>{".sdre-manifest", "fourth.csv", "notes.txt", "summary.json"}));
  EXPECT_TRUE(fs::exists(tmp.path() / "outside.csv"));
}

TEST(WriteReport, AFailureBeforeTheSwapLeavesTheEarlierReportAsItWas) {
  const Model model = PaperModel();
  TempDir tmp;
  const fs::path dir = tmp.path() / "out";
  sdre::Run a = SyntheticRun(2, 1, 3);
  a.controller = "first";
  WriteReport(dir, ReportHeader{}, model, {a});
  const std::string summary = ReadFile(dir / "summary.json");
  sdre::Run bad = SyntheticRun(2, 1, 3);
  bad.controller = "../escape";  // a name that cannot name a file in the folder
  EXPECT_THROW(WriteReport(dir, ReportHeader{}, model, {a, bad}, ReportOptions{PlotOptions{}}), std::invalid_argument);
  // WriteFigures refuses after the CSVs are staged: they never reach the folder.
  PlotOptions tiny;
  tiny.width_px = 50;
  a.controller = "second";
  EXPECT_THROW(WriteReport(dir, ReportHeader{}, model, {a}, ReportOptions{tiny}), std::invalid_argument);
  EXPECT_EQ(Listing(dir), (std::set<std::string>{".sdre-manifest", "first.csv", "summary.json"}));
  EXPECT_EQ(ReadFile(dir / "summary.json"), summary);
}

TEST(Sha256Hex, MatchesTheFipsExamples) {
  // FIPS 180-2, Appendix B.1 and B.2, and the digest of no bytes.
  EXPECT_EQ(Sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(Sha256Hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(Sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
}

TEST(IsoDateUtc, IsIso8601InUtc) {
  using std::chrono::system_clock;
  EXPECT_EQ(IsoDateUtc(system_clock::from_time_t(0)), "1970-01-01T00:00:00Z");
  EXPECT_EQ(IsoDateUtc(system_clock::from_time_t(1700000000)), "2023-11-14T22:13:20Z");  // date -u -d @1700000000
}

TEST(Provenance, SaysWhatTheRunsWereMadeFrom) {
  // A Q that depends on the state, so "at x0" is visible: Q(x0) = diag(1 + x1^2, 1).
  const std::string toml = R"(name = "prov"
[model]
states = ["x1", "x2"]
inputs = ["u"]
A = [["0", "1"], ["-1", "0"]]
B = [[0], [1]]
[cost]
Q = [["1 + x1^2", "0"], ["0", "1"]]
R = [[2]]
[simulation]
x0 = [2.0, -1.0]
t_final = 3.0
control = "sampled"
control_period = 0.05
[controllers.sdre]
residual_tolerance = 1e-9
[controllers.irl_sdre]
seed = 17
)";
  const Scenario sc = ParseScenario(toml, "prov.toml");
  const Provenance p = MakeProvenance(sc, std::chrono::system_clock::from_time_t(86400));
  ReportHeader h;
  h.provenance = p;
  const nlohmann::json j = nlohmann::json::parse(SummaryJson(h, {})).at("provenance");
  EXPECT_EQ(j.at("program_version"), kVersion);
  EXPECT_EQ(j.at("scenario_path"), "prov.toml");
  EXPECT_EQ(j.at("scenario_sha256"), Sha256Hex(toml));
  EXPECT_EQ(j.at("x0"), nlohmann::json({2.0, -1.0}));
  EXPECT_EQ(j.at("t_final"), 3.0);
  EXPECT_EQ(j.at("Q"), nlohmann::json({{5.0, 0.0}, {0.0, 1.0}}));
  EXPECT_EQ(j.at("R"), nlohmann::json({{2.0}}));
  EXPECT_EQ(j.at("integrator"), "ode45");
  EXPECT_EQ(j.at("rel_tol"), 1e-3);  // MATLAB's defaults
  EXPECT_EQ(j.at("abs_tol"), 1e-6);
  EXPECT_EQ(j.at("control").at("mode"), "sampled");
  EXPECT_EQ(j.at("control").at("options").at("control_period"), 0.05);
  EXPECT_EQ(j.at("control").at("options").at("hold"), "input");
  ASSERT_EQ(j.at("controllers").size(), 2u);
  EXPECT_EQ(j["controllers"][0].at("name"), "sdre");
  EXPECT_EQ(j["controllers"][0].at("options").at("care").at("residual_tolerance"), 1e-9);
  EXPECT_EQ(j["controllers"][0].at("options").at("warm_start"), "none");
  EXPECT_EQ(j["controllers"][1].at("name"), "irl_sdre");
  EXPECT_EQ(j["controllers"][1].at("options").at("seed"), 17);
  EXPECT_EQ(j["controllers"][1].at("options").at("irl").at("window"), 0.1);
  EXPECT_EQ(j.at("date"), "1970-01-02T00:00:00Z");
  EXPECT_TRUE(j.at("input_limits").is_null());
  EXPECT_TRUE(j.at("output_times").is_null());
  // Without provenance (a report made in code) the key is there and null.
  EXPECT_TRUE(nlohmann::json::parse(SummaryJson(ReportHeader{}, {})).at("provenance").is_null());
}

TEST(SummaryJson, SaturationTimesPerRun) {
  sdre::Run limited = SyntheticRun(2, 2, 3), free = SyntheticRun(2, 2, 3);
  limited.controller = "limited";
  limited.stats.input_saturation_time = {0.25, 1.5};
  limited.stats.saturation_time = 1.625;
  free.controller = "free";
  const nlohmann::json j = nlohmann::json::parse(SummaryJson(ReportHeader{}, {limited, free}));
  EXPECT_EQ(j["results"][0].at("input_saturation_time"), nlohmann::json({0.25, 1.5}));
  EXPECT_EQ(j["results"][0].at("saturation_time"), 1.625);
  EXPECT_EQ(j["results"][1].at("input_saturation_time"), nlohmann::json::array());
  EXPECT_EQ(j["results"][1].at("saturation_time"), 0.0);
}

TEST(FormatTable, SaturationColumnOnlyWithLimits) {
  sdre::Run r = SyntheticRun(2, 1, 3);
  EXPECT_THAT(FormatTable(ReportHeader{}, {r}), ::testing::Not(HasSubstr("sat[s]")));
  r.stats.input_saturation_time = {0.75};
  r.stats.saturation_time = 0.75;
  const std::string table = FormatTable(ReportHeader{}, {r});
  ASSERT_THAT(table, HasSubstr("sat[s]"));
  // The value sits under its header.
  std::vector<std::string> lines = Lines(table);
  const auto header = std::find_if(lines.begin(), lines.end(), [](const std::string& l) { return l.rfind("approach", 0) == 0; });
  ASSERT_NE(header, lines.end());
  const std::string& row = *(header + 1);
  const std::size_t end = header->find("sat[s]") + std::string("sat[s]").size();
  EXPECT_EQ(row.substr(end - 4, 4), "0.75") << table;
}

}  // namespace
}  // namespace sdre
