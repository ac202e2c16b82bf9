#include <sdre/io/scenario.hpp>
#include <sdre/linalg/care.hpp>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#ifndef SDRE_SCENARIO_DIR
#error "SDRE_SCENARIO_DIR must name the scenarios/ directory"
#endif

namespace sdre {
namespace {

using ::testing::HasSubstr;

const std::filesystem::path kScenarios = SDRE_SCENARIO_DIR;

std::vector<std::filesystem::path> ShippedScenarios() {
  std::vector<std::filesystem::path> out;
  for (const auto& e : std::filesystem::directory_iterator(kScenarios))
    if (e.path().extension() == ".toml") out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

// A small valid scenario; the line numbers are those the error tests expect.
const char* const kValid =
    "name = \"t\"\n"                                        // 1
    "[model]\n"                                             // 2
    "states = [\"x1\", \"x2\"]\n"                           // 3
    "inputs = [\"u\"]\n"                                    // 4
    "A = [[\"1 - x1^2\", \"1\"], [\"1 + x1*x2\", \"-1\"]]\n"  // 5
    "B = [[1], [1]]\n"                                      // 6
    "[cost]\n"                                              // 7
    "Q = [[1, 0], [0, 1]]\n"                                // 8
    "R = [[1]]\n"                                           // 9
    "[simulation]\n"                                        // 10
    "x0 = [3.0, 1.0]\n"                                     // 11
    "t_final = 10.0\n"                                      // 12
    "[controllers.sdre]\n";                                 // 13

// kValid with the first occurrence of `from` replaced by `to`.
std::string With(const std::string& from, const std::string& to) {
  std::string s = kValid;
  const auto pos = s.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  if (pos != std::string::npos) s.replace(pos, from.size(), to);
  return s;
}

// The message of the ScenarioError that parsing `text` (as "bad.toml") throws.
std::string ErrorOf(const std::string& text) {
  try {
    ParseScenario(text, "bad.toml");
  } catch (const ScenarioError& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected a ScenarioError for:\n" << text;
  return {};
}

void ExpectSameModel(const Model& a, const Model& b) {
  ASSERT_EQ(a.num_states, b.num_states);
  ASSERT_EQ(a.num_inputs, b.num_inputs);
  std::mt19937_64 gen(7);
  std::uniform_real_distribution<double> d(-4.0, 4.0);
  for (int k = 0; k < 100; ++k) {
    Eigen::VectorXd x(a.num_states);
    for (Eigen::Index i = 0; i < x.size(); ++i) x(i) = d(gen);
    const Eigen::VectorXd u = Eigen::VectorXd::Constant(a.num_inputs, d(gen));
    const SdcMatrices sa = a.Evaluate(x), sb = b.Evaluate(x);
    EXPECT_EQ(sa.A, sb.A);
    EXPECT_EQ(sa.B, sb.B);
    EXPECT_EQ(sa.Q, sb.Q);
    EXPECT_EQ(sa.R, sb.R);
    EXPECT_EQ(a.PlantRhs(x, u), b.PlantRhs(x, u));
  }
}

void ExpectSameRun(const Run& a, const Run& b) {
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.cost_trapz, b.cost_trapz);
  EXPECT_EQ(a.cost, b.cost);
  EXPECT_EQ(a.stats.rhs_evaluations, b.stats.rhs_evaluations);
  EXPECT_EQ(a.stats.output_points, b.stats.output_points);
  ASSERT_EQ(a.t.size(), b.t.size());
  for (std::size_t k = 0; k < a.t.size(); ++k) {
    EXPECT_EQ(a.t[k], b.t[k]);
    EXPECT_EQ(a.x[k], b.x[k]);
    EXPECT_EQ(a.u[k], b.u[k]);
  }
}

TEST(PaperToml, IsThePaperScenario) {
  const Scenario file = LoadScenario(kScenarios / "paper.toml");
  const Scenario paper = PaperScenario(1);
  EXPECT_EQ(file.name, "paper");
  ExpectSameModel(file.model, paper.model);
  EXPECT_FALSE(static_cast<bool>(file.model.f));
  EXPECT_FALSE(static_cast<bool>(file.model.g));

  EXPECT_EQ(file.sim.x0, paper.sim.x0);
  EXPECT_EQ(file.sim.t0, paper.sim.t0);
  EXPECT_EQ(file.sim.t_final, paper.sim.t_final);
  EXPECT_EQ(file.sim.integrator, paper.sim.integrator);
  EXPECT_EQ(file.sim.ode45.rel_tol, paper.sim.ode45.rel_tol);
  EXPECT_EQ(file.sim.ode45.abs_tol, paper.sim.ode45.abs_tol);
  EXPECT_EQ(file.sim.ode45.refine, paper.sim.ode45.refine);
  EXPECT_EQ(file.sim.ode45.max_step, paper.sim.ode45.max_step);
  EXPECT_EQ(file.sim.regulation_tolerance, paper.sim.regulation_tolerance);
  EXPECT_EQ(file.sim.max_rhs_evaluations, paper.sim.max_rhs_evaluations);

  ASSERT_EQ(file.controllers.size(), paper.controllers.size());
  for (std::size_t i = 0; i < file.controllers.size(); ++i)
    EXPECT_EQ(ControllerName(file.controllers[i]), ControllerName(paper.controllers[i]));
  const auto& fi = std::get<IrlSdreSpec>(file.controllers[1]);
  const auto& pi = std::get<IrlSdreSpec>(paper.controllers[1]);
  EXPECT_EQ(fi.source, pi.source);
  EXPECT_EQ(fi.seed, pi.seed);
  EXPECT_EQ(fi.irl.max_iterations, pi.irl.max_iterations);
  EXPECT_EQ(fi.irl.rollouts, pi.irl.rollouts);
  EXPECT_EQ(fi.irl.sample_time, pi.irl.sample_time);
  EXPECT_EQ(fi.irl.window, pi.irl.window);
  EXPECT_EQ(fi.irl.noise, pi.irl.noise);
  EXPECT_EQ(fi.irl.tolerance, pi.irl.tolerance);
  EXPECT_EQ(fi.irl.quadrature, pi.irl.quadrature);
  EXPECT_EQ(fi.initial_poles, (std::vector<double>{-1.0, -2.0}));  // the default -1, ..., -n

  // The same numbers, run for run.
  for (std::size_t i = 0; i < 2; ++i) {
    SCOPED_TRACE(ControllerName(file.controllers[i]));
    ExpectSameRun(Simulate(file.model, file.controllers[i], file.sim),
                  Simulate(paper.model, paper.controllers[i], paper.sim));
  }
}

TEST(ShippedScenarios, ParseAndSdreRegulatesWithAccurateCareSolutions) {
  const std::vector<std::filesystem::path> files = ShippedScenarios();
  EXPECT_GE(files.size(), 5u);
  for (const auto& path : files) {
    SCOPED_TRACE(path.filename().string());
    Scenario s;
    ASSERT_NO_THROW(s = LoadScenario(path));
    EXPECT_EQ(s.name, path.stem().string());
    {  // the first line says where the scenario comes from
      std::ifstream in(path);
      std::string first;
      std::getline(in, first);
      EXPECT_EQ(first.rfind("# ", 0), 0u) << first;
    }
    const auto sdre = std::find_if(s.controllers.begin(), s.controllers.end(),
                                   [](const ControllerSpec& c) { return ControllerName(c) == "sdre"; });
    ASSERT_NE(sdre, s.controllers.end());
    const sdre::Run run = Simulate(s.model, *sdre, s.sim);
    ASSERT_GT(run.x.size(), 2u);
    if (s.name == "duffing_forced") {
      // A persistent forcing gamma cos(omega t) that the SDC model does not know: no controller
      // brings the state to rest, so the honest status is not_regulated. What SDRE does is hold
      // it near the origin: over the last quarter |x| stays below 0.1, where the uncontrolled
      // double-well oscillator swings between the wells at |x| ~ 1.
      EXPECT_EQ(run.status, RunStatus::kNotRegulated) << run.message;
      double late = 0.0;
      for (std::size_t k = 0; k < run.t.size(); ++k)
        if (run.t[k] >= 0.75 * s.sim.t_final) late = std::max(late, run.x[k].norm());
      EXPECT_LT(late, 0.1);
    } else {
      EXPECT_EQ(run.status, RunStatus::kRegulated) << run.message;
    }
    double worst = 0.0;
    for (const Eigen::VectorXd& x : run.x) {
      const SdcMatrices m = s.model.Evaluate(x);
      const CareResult care = SolveCare(m.A, m.B, m.Q, m.R);
      ASSERT_TRUE(care.ok()) << care.message;
      worst = std::max(worst, CareResidual(m.A, m.B, m.Q, m.R, care.P));
    }
    EXPECT_LT(worst, 1e-10);
  }
}

TEST(ScenarioFile, ControllersRunInTheCanonicalOrderAndEmptyTablesMeanDefaults) {
  const Scenario s = ParseScenario(With("[controllers.sdre]\n", "[controllers.uncontrolled]\n[controllers.irl_sdre]\n"
                                                               "variant = \"rk4\"\nseed = 7\n[controllers.sdre]\n"),
                                   "order.toml");
  ASSERT_EQ(s.controllers.size(), 3u);
  EXPECT_EQ(ControllerName(s.controllers[0]), "sdre");
  EXPECT_EQ(ControllerName(s.controllers[1]), "irl_sdre");
  EXPECT_EQ(ControllerName(s.controllers[2]), "uncontrolled");
  const auto& irl = std::get<IrlSdreSpec>(s.controllers[1]);
  const IrlSdreSpec rk4 = IrlSdreSpec::Rk4Variant();
  EXPECT_EQ(irl.source, rk4.source);
  EXPECT_EQ(irl.irl.quadrature, rk4.irl.quadrature);
  EXPECT_EQ(irl.seed, 7u);
  EXPECT_EQ(std::get<SdreSpec>(s.controllers[0]).care.residual_tolerance, CareOptions{}.residual_tolerance);
}

// care_method and warm_start reach the controller, and every choice gives the default's
// trajectory (the CARE has one stabilizing solution) on the 3-state, 3-input shipped scenario.
TEST(ScenarioFile, SdreCareMethodAndWarmStart) {
  const Scenario s = ParseScenario(With("[controllers.sdre]\n", "[controllers.sdre]\ncare_method = \"pencil\"\n"
                                                               "warm_start = true\n"),
                                   "care.toml");
  const auto& spec = std::get<SdreSpec>(s.controllers[0]);
  EXPECT_EQ(spec.care.method, CareMethod::kPencil);
  EXPECT_EQ(spec.warm_start, CareWarmStart::kPreviousSolution);
  EXPECT_THAT(ErrorOf(With("[controllers.sdre]\n", "[controllers.sdre]\ncare_method = \"qz\"\n")),
              HasSubstr("[controllers.sdre].care_method: unknown CARE method \"qz\""));
  EXPECT_THAT(ErrorOf(With("[controllers.sdre]\n", "[controllers.sdre]\nwarm_start = 1\n")),
              HasSubstr("[controllers.sdre].warm_start"));

  const Scenario sc = LoadScenario(std::filesystem::path(SDRE_SCENARIO_DIR) / "spacecraft_detumbling.toml");
  const SdreSpec base = std::get<SdreSpec>(sc.controllers[0]);
  const sdre::Run ref = Simulate(sc.model, base, sc.sim);
  ASSERT_EQ(ref.status, RunStatus::kRegulated) << ref.message;
  for (const char* method : {"schur", "pencil"})
    for (bool warm : {false, true}) {
      SCOPED_TRACE(std::string(method) + (warm ? ", warm start" : ""));
      SdreSpec spec2 = base;
      spec2.care.method = std::string(method) == "pencil" ? CareMethod::kPencil : CareMethod::kSchur;
      spec2.warm_start = warm ? CareWarmStart::kPreviousSolution : CareWarmStart::kNone;
      const sdre::Run run = Simulate(sc.model, spec2, sc.sim);
      ASSERT_EQ(run.status, RunStatus::kRegulated) << run.message;
      ASSERT_EQ(run.x.size(), ref.x.size());
      EXPECT_NEAR(run.cost_trapz, ref.cost_trapz, 1e-9 * ref.cost_trapz);
      EXPECT_LT((run.x.back() - ref.x.back()).norm(), 1e-9);
    }
}

TEST(ScenarioFile, SimulationOptions) {
  Scenario s = ParseScenario(With("t_final = 10.0\n", "t_final = 5\nt0 = 1\nrel_tol = 1e-6\nabs_tol = [1e-8, 1e-9]\n"
                                                      "refine = 1\nmax_step = 0.5\nregulation_tolerance = 0.1\n"
                                                      "max_rhs_evaluations = 500\ntrue_cost = false\n"),
                             "sim.toml");
  EXPECT_EQ(s.sim.t0, 1.0);
  EXPECT_EQ(s.sim.t_final, 5.0);
  EXPECT_EQ(s.sim.ode45.rel_tol, 1e-6);
  EXPECT_EQ(s.sim.ode45.abs_tol, Eigen::Vector2d(1e-8, 1e-9));
  EXPECT_EQ(s.sim.ode45.refine, 1);
  EXPECT_EQ(s.sim.ode45.max_step, 0.5);
  EXPECT_EQ(s.sim.regulation_tolerance, 0.1);
  EXPECT_EQ(s.sim.max_rhs_evaluations, 500);
  EXPECT_FALSE(s.sim.true_cost);
  s = ParseScenario(With("t_final = 10.0\n", "t_final = 10.0\nintegrator = \"rk4\"\nstep = 0.01\n"), "rk4.toml");
  EXPECT_EQ(s.sim.integrator, IntegratorKind::kRk4);
  EXPECT_EQ(s.sim.fixed_step, 0.01);
  EXPECT_EQ(Simulate(s.model, s.controllers[0], s.sim).status, RunStatus::kRegulated);
  // The name defaults to the file's stem; numbers may be integers.
  s = ParseScenario(With("name = \"t\"\n", ""), "dir/my_scenario.toml");
  EXPECT_EQ(s.name, "my_scenario");
  s = ParseScenario(With("x0 = [3.0, 1.0]", "x0 = [3, 1]"), "int.toml");
  EXPECT_EQ(s.sim.x0, Eigen::Vector2d(3.0, 1.0));
}

TEST(ScenarioFile, ConstantsAndModelMismatch) {
  const Scenario s = ParseScenario(
      With("[model]\n", "[constants]\nk = 2\nc = 0.5\n[model]\nf = [\"x1 - x1^3 + x2\", \"c*x1\"]\ng = [[\"k\"], [0]]\n"),
      "mismatch.toml");
  const Eigen::Vector2d x(0.5, 2.0);
  const Eigen::VectorXd u = Eigen::VectorXd::Constant(1, 3.0);
  const Eigen::VectorXd rhs = s.model.PlantRhs(x, u);
  EXPECT_DOUBLE_EQ(rhs(0), 0.5 - 0.125 + 2.0 + 2.0 * 3.0);
  EXPECT_DOUBLE_EQ(rhs(1), 0.25);
}

// ---- errors: each names the place ("bad.toml:LINE:COLUMN" or the key) and what was expected ----

TEST(ScenarioFileErrors, TomlSyntaxError) {
  const std::string e = ErrorOf(With("t_final = 10.0", "t_final = = 10.0"));
  EXPECT_THAT(e, HasSubstr("bad.toml:12:"));
  EXPECT_THAT(e, HasSubstr("TOML syntax error"));
}

TEST(ScenarioFileErrors, MissingSection) {
  const std::string e = ErrorOf(With("[cost]\nQ = [[1, 0], [0, 1]]\nR = [[1]]\n", ""));
  EXPECT_THAT(e, HasSubstr("bad.toml: [cost]: missing section"));
  EXPECT_THAT(ErrorOf(With("[controllers.sdre]\n", "")), HasSubstr("[controllers]: missing section"));
  EXPECT_THAT(ErrorOf(With("[controllers.sdre]\n", "[controllers]\n")), HasSubstr("no controller"));
}

TEST(ScenarioFileErrors, MissingKey) {
  std::string e = ErrorOf(With("x0 = [3.0, 1.0]\n", ""));
  EXPECT_THAT(e, HasSubstr("bad.toml:10:"));
  EXPECT_THAT(e, HasSubstr("[simulation]: missing key 'x0'"));
  e = ErrorOf(With("B = [[1], [1]]\n", ""));
  EXPECT_THAT(e, HasSubstr("bad.toml:2:"));
  EXPECT_THAT(e, HasSubstr("missing key 'B'"));
  EXPECT_THAT(ErrorOf(With("t_final = 10.0\n", "integrator = \"euler\"\n")), HasSubstr("missing key 't_final'"));
  EXPECT_THAT(ErrorOf(With("t_final = 10.0\n", "t_final = 10.0\nintegrator = \"euler\"\n")),
              HasSubstr("missing key 'step'"));
}

TEST(ScenarioFileErrors, WrongType) {
  std::string e = ErrorOf(With("x0 = [3.0, 1.0]", "x0 = \"3, 1\""));
  EXPECT_THAT(e, HasSubstr("bad.toml:11:6: [simulation].x0: expected an array of numbers, got a string"));
  e = ErrorOf(With("x0 = [3.0, 1.0]", "x0 = [3.0, \"one\"]"));
  EXPECT_THAT(e, HasSubstr("bad.toml:11:12: [simulation].x0[1]: expected a number, got a string (\"one\")"));
  e = ErrorOf(With("t_final = 10.0", "t_final = \"10\""));
  EXPECT_THAT(e, HasSubstr("[simulation].t_final: expected a number, got a string"));
  e = ErrorOf(With("B = [[1], [1]]", "B = [1, 1]"));
  EXPECT_THAT(e, HasSubstr("bad.toml:6:6: [model].B[0]: expected a row"));
  e = ErrorOf(With("B = [[1], [1]]", "B = [[true], [1]]"));
  EXPECT_THAT(e, HasSubstr("[model].B[0][0]: expected a number or an expression string, got a boolean"));
  // (a string is an expression of earlier constants since issue 13: scenario_language_test.cpp)
  e = ErrorOf(With("[model]\n", "[constants]\nk = true\n[model]\n"));
  EXPECT_THAT(e, HasSubstr("bad.toml:3:5: [constants].k: expected a number or an expression of earlier constants"));
  e = ErrorOf(With("t_final = 10.0\n", "t_final = 10.0\nrefine = 2.5\n"));
  EXPECT_THAT(e, HasSubstr("[simulation].refine: expected an integer, got a float (2.5)"));
  e = ErrorOf(With("[controllers.sdre]\n", "[controllers]\nsdre = true\n"));
  EXPECT_THAT(e, HasSubstr("[controllers].sdre: expected a table"));
}

TEST(ScenarioFileErrors, WrongMatrixSize) {
  std::string e = ErrorOf(With("[\"1 + x1*x2\", \"-1\"]]", "[\"1 + x1*x2\", \"-1\", \"0\"]]"));
  EXPECT_THAT(e, HasSubstr("bad.toml:5:"));
  EXPECT_THAT(e, HasSubstr("[model].A[1]: row 1 of A must have 2 entries (A is 2 x 2), got 3"));
  e = ErrorOf(With("Q = [[1, 0], [0, 1]]", "Q = [[1, 0], [0, 1], [0, 0]]"));
  EXPECT_THAT(e, HasSubstr("bad.toml:8:5: [cost].Q: must be 2 x 2, got 3 rows"));
  e = ErrorOf(With("R = [[1]]", "R = [[1, 0], [0, 1]]"));
  EXPECT_THAT(e, HasSubstr("[cost].R: must be 1 x 1"));
  e = ErrorOf(With("x0 = [3.0, 1.0]", "x0 = [3.0, 1.0, 2.0]"));
  EXPECT_THAT(e, HasSubstr("bad.toml:11:6: [simulation].x0: x0 must have 2 entries, got 3"));
}

TEST(ScenarioFileErrors, UnknownVariableInAnExpression) {
  const std::string e = ErrorOf(With("\"1 + x1*x2\"", "\"1 + x1*y\""));
  EXPECT_THAT(e, HasSubstr("bad.toml:5:26: [model].A[1][0]: unknown variable 'y' in '1 + x1*y'"));
  EXPECT_THAT(e, HasSubstr("the states are x1, x2"));
}

TEST(ScenarioFileErrors, SyntaxErrorInAnExpression) {
  const std::string e = ErrorOf(With("\"1 - x1^2\"", "\"1 -* x1^2\""));
  EXPECT_THAT(e, HasSubstr("bad.toml:5:7: [model].A[0][0]: syntax error in '1 -* x1^2'"));
  EXPECT_THAT(e, HasSubstr("position"));
}

TEST(ScenarioFileErrors, BadNames) {
  EXPECT_THAT(ErrorOf(With("states = [\"x1\", \"x2\"]", "states = [\"x1\", \"x 2\"]")),
              HasSubstr("bad.toml:3:17: [model].states[1]: 'x 2' is not a valid name"));
  EXPECT_THAT(ErrorOf(With("[model]\n", "[constants]\nx1 = 2\n[model]\n")),
              HasSubstr("bad.toml:3:6: [constants].x1: the name 'x1' is also a state or input name"));
}

TEST(ScenarioFileErrors, NegativeTolerances) {
  std::string e = ErrorOf(With("t_final = 10.0\n", "t_final = 10.0\nrel_tol = -1e-3\n"));
  EXPECT_THAT(e, HasSubstr("bad.toml:13:11: [simulation].rel_tol: rel_tol = "));
  EXPECT_THAT(e, HasSubstr("must be finite and > 0"));
  e = ErrorOf(With("t_final = 10.0\n", "t_final = 10.0\nabs_tol = [1e-6, -1e-6]\n"));
  EXPECT_THAT(e, HasSubstr("[simulation].abs_tol"));
  e = ErrorOf(With("t_final = 10.0\n", "t_final = 10.0\nregulation_tolerance = -1\n"));
  EXPECT_THAT(e, HasSubstr("[simulation].regulation_tolerance: regulation_tolerance must be > 0"));
  e = ErrorOf(With("[controllers.sdre]\n", "[controllers.irl_sdre]\ntolerance = -1e-4\n"));
  // (the default learner, known_b, has its own tolerance: 0 means a fixed number of iterations)
  EXPECT_THAT(e, HasSubstr("bad.toml:14:13: [controllers.irl_sdre].tolerance: tolerance must be >= 0"));
  e = ErrorOf(With("[controllers.sdre]\n", "[controllers.sdre]\nresidual_tolerance = -1\n"));
  EXPECT_THAT(e, HasSubstr("[controllers.sdre].residual_tolerance: residual_tolerance must be finite and > 0"));
}

TEST(ScenarioFileErrors, InvalidOptionsReportTheirMessages) {
  EXPECT_THAT(ErrorOf(With("[controllers.sdre]\n", "[controllers.irl_sdre]\nrollouts = 2\n")),
              HasSubstr("bad.toml:14:12: [controllers.irl_sdre].rollouts: rollouts must be >= n(n+1)/2 = 3"));
  EXPECT_THAT(ErrorOf(With("[controllers.sdre]\n", "[controllers.irl_sdre]\ninitial_poles = [-1.0]\n")),
              HasSubstr("[controllers.irl_sdre].initial_poles: must have one pole per state (2), got 1"));
  EXPECT_THAT(ErrorOf(With("[controllers.sdre]\n", "[controllers.irl_sdre]\ninitial_poles = [-1.0, 2.0]\n")),
              HasSubstr("[controllers.irl_sdre].initial_poles[1]: the poles of the initial gain must be < 0"));
  EXPECT_THAT(ErrorOf(With("[controllers.sdre]\n", "[controllers.irl_sdre]\nvariant = \"fast\"\n")),
              HasSubstr("[controllers.irl_sdre].variant: unknown variant \"fast\""));
  EXPECT_THAT(ErrorOf(With("[controllers.sdre]\n", "[controllers.irl_sdre]\nseed = -1\n")),
              HasSubstr("[controllers.irl_sdre].seed: must be in [0, "));
  EXPECT_THAT(ErrorOf(With("t_final = 10.0", "t_final = -1.0")), HasSubstr("[simulation].t_final: t_final must be"));
  EXPECT_THAT(ErrorOf(With("t_final = 10.0\n", "t_final = 10.0\nintegrator = \"rk45\"\n")),
              HasSubstr("bad.toml:13:14: [simulation].integrator: unknown integrator \"rk45\"; known: ode45, rk4, euler"));
  EXPECT_THAT(ErrorOf(With("t_final = 10.0\n", "t_final = 10.0\nstep = 0.01\n")),
              HasSubstr("[simulation].step: step is an option of the fixed-step integrators"));
  EXPECT_THAT(ErrorOf(With("t_final = 10.0\n", "t_final = 10.0\nintegrator = \"rk4\"\nstep = 0.01\nrel_tol = 1e-3\n")),
              HasSubstr("[simulation].rel_tol: rel_tol is an option of ode45"));
}

TEST(ScenarioFileErrors, WeightsAreCheckedAtTheInitialState) {
  EXPECT_THAT(ErrorOf(With("R = [[1]]", "R = [[\"1 - x1^2\"]]")),
              HasSubstr("bad.toml:9:5: [cost].R: R(x0) must be positive definite, got [[-8]] (1 x 1) at x0 = [3, 1]"));
  EXPECT_THAT(ErrorOf(With("Q = [[1, 0], [0, 1]]", "Q = [[1, \"x1\"], [0, 1]]")),
              HasSubstr("bad.toml:8:5: [cost].Q: Q(x0) must be symmetric"));
  EXPECT_THAT(ErrorOf(With("B = [[1], [1]]", "B = [[1], [\"1/(x1 - 3)\"]]")),
              HasSubstr("bad.toml:6:5: [model].B: B(x0) is not finite"));
}

TEST(ScenarioFileErrors, UnknownController) {
  const std::string e = ErrorOf(With("[controllers.sdre]\n", "[controllers.lqr]\n"));
  EXPECT_THAT(e, HasSubstr("bad.toml:13:"));
  EXPECT_THAT(e, HasSubstr("unknown controller 'lqr'; known: sdre, irl_sdre, uncontrolled"));
}

TEST(ScenarioFileErrors, UnknownKeysAreReportedByName) {
  std::string e = ErrorOf(With("t_final = 10.0\n", "t_final = 10.0\nrel_tl = 1e-3\n"));
  EXPECT_THAT(e, HasSubstr("bad.toml:13:1: [simulation].rel_tl: unknown key in [simulation]; did you mean 'rel_tol'?"));
  e = ErrorOf(With("t_final = 10.0", "t_finall = 10.0"));
  EXPECT_THAT(e, HasSubstr("bad.toml:12:1: [simulation].t_finall: unknown key"));
  EXPECT_THAT(e, HasSubstr("did you mean 't_final'?"));
  EXPECT_THAT(ErrorOf(With("inputs = [\"u\"]", "input = [\"u\"]")), HasSubstr("[model].input: unknown key"));
  EXPECT_THAT(ErrorOf(With("R = [[1]]", "R = [[1]]\nS = [[1]]")), HasSubstr("[cost].S: unknown key"));
  EXPECT_THAT(ErrorOf(With("name = \"t\"", "name = \"t\"\ndescription = \"x\"")),
              HasSubstr("bad.toml:2:1: description: unknown key in the top level"));
  EXPECT_THAT(ErrorOf(With("[controllers.sdre]\n", "[controllers.sdre]\ntolerance = 1\n")),
              HasSubstr("[controllers.sdre].tolerance: unknown key"));
  EXPECT_THAT(ErrorOf(With("[controllers.sdre]\n", "[controllers.irl_sdre]\nwindows = 0.1\n")),
              HasSubstr("[controllers.irl_sdre].windows: unknown key in [controllers.irl_sdre]; did you mean 'window'?"));
  EXPECT_THAT(ErrorOf(With("[controllers.sdre]\n", "[controllers.uncontrolled]\nseed = 1\n")),
              HasSubstr("[controllers.uncontrolled].seed: unknown key in [controllers.uncontrolled]; this table takes no keys"));
}

TEST(ScenarioFileErrors, LoadScenarioNamesTheFile) {
  EXPECT_THAT([] {
    try {
      LoadScenario(kScenarios / "no_such_scenario.toml");
    } catch (const ScenarioError& e) {
      return std::string(e.what());
    }
    return std::string();
  }(), HasSubstr("no_such_scenario.toml: no such scenario file"));

  const std::filesystem::path path = std::filesystem::temp_directory_path() / "sdre_scenario_file_test_bad.toml";
  {
    std::ofstream out(path);
    out << With("\"1 + x1*x2\"", "\"1 + x1*y\"");
  }
  std::string what;
  try {
    LoadScenario(path);
  } catch (const ScenarioError& e) {
    what = e.what();
  }
  std::filesystem::remove(path);
  EXPECT_THAT(what, HasSubstr("sdre_scenario_file_test_bad.toml:5:26: [model].A[1][0]: unknown variable 'y'"));
}

}  // namespace
}  // namespace sdre

namespace sdre {
namespace {

// ---- [simulation] keys of the control modes ---------------------------------------------------

TEST(ScenarioControl, ModesAndTheirKeys) {
  const Scenario sampled = ParseScenario(With("t_final = 10.0\n", "t_final = 10.0\ncontrol = \"sampled\"\n"
                                                                  "control_period = 0.01\nhold = \"gain\"\n"),
                                         "s.toml");
  EXPECT_EQ(sampled.sim.control.mode, ControlMode::kSampled);
  EXPECT_EQ(sampled.sim.control.period, 0.01);
  EXPECT_EQ(sampled.sim.control.hold, Hold::kGain);
  const Scenario triggered = ParseScenario(
      With("t_final = 10.0\n", "t_final = 10.0\ncontrol = \"triggered\"\ntriggers = {sdc = 0.1, lyapunov = 0.5}\n"
                               "min_update_gap = 0.001\n"),
      "t.toml");
  EXPECT_EQ(triggered.sim.control.mode, ControlMode::kTriggered);
  EXPECT_EQ(triggered.sim.control.triggers.sdc, 0.1);
  EXPECT_EQ(triggered.sim.control.triggers.lyapunov, 0.5);
  EXPECT_FALSE(triggered.sim.control.triggers.state);
  EXPECT_EQ(triggered.sim.control.min_update_gap, 0.001);
  EXPECT_EQ(ParseScenario(kValid, "c.toml").sim.control.mode, ControlMode::kContinuous);
}

TEST(ScenarioControl, BadValuesNameTheKeyAndTheValue) {
  auto error = [](const std::string& lines) { return ErrorOf(With("t_final = 10.0\n", "t_final = 10.0\n" + lines)); };
  EXPECT_THAT(error("control = \"digital\"\n"),
              HasSubstr("bad.toml:13:11: [simulation].control: unknown control mode \"digital\"; known: continuous, "
                        "sampled, triggered"));
  EXPECT_THAT(error("control = \"sampled\"\n"), HasSubstr("[simulation]"));
  // Issue 23: a missing period said "got 0"; it is said to be missing, at the control key.
  EXPECT_THAT(error("control = \"sampled\"\n"),
              HasSubstr("bad.toml:13:11: [simulation].control_period: missing: control = \"sampled\" needs control_period"));
  EXPECT_THAT(error("control = \"sampled\"\ncontrol_period = -0.1\n"),
              HasSubstr("bad.toml:14:18: [simulation].control_period: control_period must be finite and > 0"));
  EXPECT_THAT(error("control = \"sampled\"\ncontrol_period = 0.1\nhold = \"state\"\n"),
              HasSubstr("[simulation].hold: unknown hold \"state\"; known: input, gain"));
  EXPECT_THAT(error("control = \"triggered\"\n"), HasSubstr("needs at least one of sdc, state, lyapunov, periodic"));
  EXPECT_THAT(error("control = \"triggered\"\ntriggers = {sdcc = 0.1}\n"),
              HasSubstr("bad.toml:14:13: [simulation].triggers.sdcc: unknown trigger 'sdcc'; known: sdc, state, "
                        "lyapunov, periodic"));
  EXPECT_THAT(error("control = \"triggered\"\ntriggers = {lyapunov = 1.5}\n"),
              HasSubstr("[simulation].triggers.lyapunov: sigma must be in (0, 1), got 1.5"));
  EXPECT_THAT(error("control = \"triggered\"\ntriggers = {sdc = -1}\n"),
              HasSubstr("[simulation].triggers.sdc: delta_A must be finite and > 0, got -1"));
  EXPECT_THAT(error("control = \"triggered\"\ntriggers = 0.1\n"), HasSubstr("[simulation].triggers: expected a table"));
  EXPECT_THAT(error("control = \"triggered\"\ntriggers = {sdc = 0.1}\nmin_update_gap = -1\n"),
              HasSubstr("[simulation].min_update_gap: min_update_gap must be finite and >= 0"));
  EXPECT_THAT(error("control_period = 0.1\n"),
              HasSubstr("[simulation].control_period: control_period applies to control = sampled, not continuous"));
  EXPECT_THAT(error("triggers = {sdc = 0.1}\n"), HasSubstr("[simulation].triggers: triggers apply to control = triggered"));
}

}  // namespace
}  // namespace sdre

namespace sdre {
namespace {

// Several inputs: the first gain's pole placement takes distinct poles only; said at the key.
TEST(ScenarioFile, RepeatedInitialPolesWithSeveralInputsAreRefusedAtTheKey) {
  std::string text = With("inputs = [\"u\"]\n", "inputs = [\"u1\", \"u2\"]\n");
  const auto replace = [&](const std::string& from, const std::string& to) {
    const auto pos = text.find(from);
    ASSERT_NE(pos, std::string::npos) << from;
    text.replace(pos, from.size(), to);
  };
  replace("B = [[1], [1]]\n", "B = [[1, 0], [0, 1]]\n");
  replace("R = [[1]]\n", "R = [[1, 0], [0, 1]]\n");
  replace("[controllers.sdre]\n", "[controllers.irl_sdre]\ninitial_poles = [-2, -2]\n");
  const std::string e = ErrorOf(text);
  EXPECT_THAT(e, HasSubstr("bad.toml:14:"));
  EXPECT_THAT(e, HasSubstr("initial_poles[1]"));
  EXPECT_THAT(e, HasSubstr("distinct poles"));
  replace("initial_poles = [-2, -2]", "initial_poles = [-2, -3]");
  EXPECT_NO_THROW(ParseScenario(text, "ok.toml"));
}

}  // namespace
}  // namespace sdre

namespace sdre {
namespace {

// A scenario of n states with A = -I, B = 1, Q = I, R = 1 and the given controllers.
std::string Diagonal(int n, const std::string& extra_simulation, const std::string& controllers) {
  std::ostringstream os;
  os << "[model]\nstates = [";
  for (int i = 0; i < n; ++i) os << (i ? ", " : "") << "\"x" << i << "\"";
  os << "]\ninputs = [\"u\"]\n";
  auto matrix = [&](const char* name, double diag) {
    os << name << " = [";
    for (int i = 0; i < n; ++i) {
      os << (i ? ", " : "") << "[";
      for (int j = 0; j < n; ++j) os << (j ? ", " : "") << (i == j ? diag : 0.0);
      os << "]";
    }
    os << "]\n";
  };
  matrix("A", -1.0);
  os << "B = [";
  for (int i = 0; i < n; ++i) os << (i ? ", " : "") << "[1]";
  os << "]\n[cost]\n";
  matrix("Q", 1.0);
  os << "R = [[1]]\n[simulation]\nx0 = [";
  for (int i = 0; i < n; ++i) os << (i ? ", " : "") << "0.1";
  os << "]\nt_final = 1.0\n" << extra_simulation << controllers;
  return os.str();
}

// Bounded work: more than 100 states with a controller that solves a problem of the model's size
// at every request is refused at [model].states, naming the key that raises the limit.
TEST(ScenarioFile, StateLimitForGainComputingControllers) {
  const std::string e = ErrorOf(Diagonal(101, "", "[controllers.sdre]\n"));
  EXPECT_THAT(e, HasSubstr("[model].states: 101 states"));
  EXPECT_THAT(e, HasSubstr("max_states"));
  EXPECT_THAT(ErrorOf(Diagonal(101, "", "[controllers.irl_sdre]\nlearner = \"known_b\"\n")),
              HasSubstr("[controllers.irl_sdre] takes at most 100"));
  EXPECT_NO_THROW(ParseScenario(Diagonal(101, "", "[controllers.uncontrolled]\n"), "ok.toml"));
  EXPECT_NO_THROW(ParseScenario(Diagonal(101, "max_states = 101\n", "[controllers.sdre]\n"), "ok.toml"));
  EXPECT_NO_THROW(ParseScenario(Diagonal(100, "", "[controllers.sdre]\n"), "ok.toml"));
  EXPECT_THAT(ErrorOf(Diagonal(3, "max_states = 0\n", "[controllers.sdre]\n")), HasSubstr("max_states"));
}

}  // namespace
}  // namespace sdre
