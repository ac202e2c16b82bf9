// sdre learn LOG.csv: data-driven LQR from an experiment log (Jiang & Jiang 2012 without a
// model; Algorithm KB with B known). The log: a header row t,x1..xn,u1..um, one sample per row,
// the input held from its row to the next.
#include <sdre/control/interval_data.hpp>
#include <sdre/control/learning.hpp>
#include <sdre/io/input_file.hpp>
#include <sdre/linalg/care.hpp>

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <istream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <toml++/toml.h>
#include <vector>

#include "commands.hpp"
#include "json_matrix.hpp"
#include "learn_log.hpp"

namespace sdre::cli {
namespace {

struct LearnArgs {
  std::string log;
  std::string config;
  std::string Q, R, K0, B;
  std::string method;
  std::string quadrature;
  double interval = 0.0;
  double tolerance = -1.0;
  int max_iterations = 0;
  bool json = false;
};

Eigen::MatrixXd MatrixFromFlag(const std::string& text, const std::string& flag) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception&) {
    throw std::invalid_argument(flag + ": not a JSON array of rows: " + text);
  }
  return MatrixFromJson(j, flag);
}

Eigen::MatrixXd MatrixFromToml(const toml::node& node, const std::string& where) {
  const toml::array* rows = node.as_array();
  if (rows == nullptr || rows->empty()) throw std::invalid_argument(where + ": expected an array of rows, e.g. [[1, 0], [0, 1]]");
  nlohmann::json j = nlohmann::json::array();
  for (std::size_t i = 0; i < rows->size(); ++i) {
    const toml::array* row = (*rows)[i].as_array();
    if (row == nullptr) throw std::invalid_argument(fmt::format("{}: row {} must be an array of numbers", where, i));
    nlohmann::json jr = nlohmann::json::array();
    for (std::size_t k = 0; k < row->size(); ++k) {
      const auto v = (*row)[k].value<double>();
      if (!v) throw std::invalid_argument(fmt::format("{}: entry [{}][{}] must be a number", where, i, k));
      jr.push_back(*v);
    }
    j.push_back(jr);
  }
  return MatrixFromJson(j, where);
}

// Splits a CSV line at commas (no quoting: a log is numbers).
std::vector<std::string> SplitCsv(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, ',')) out.push_back(cell);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

std::string Trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

std::string ShowMatrix(const Eigen::MatrixXd& M) {
  std::string out;
  for (Eigen::Index i = 0; i < M.rows(); ++i) {
    out += "  ";
    for (Eigen::Index k = 0; k < M.cols(); ++k) out += fmt::format("{:>16.9g}", M(i, k));
    out += "\n";
  }
  return out;
}

// With B known, the closed-loop check: A identified by least squares from the same intervals,
// x(t_i) - x(t_{i-1}) = A int x + B int u, then the spectral abscissa of A_id - B K and the
// distance of K to the CARE gain of (A_id, B, Q, R).
struct Check {
  double open_loop_abscissa = 0.0, closed_loop_abscissa = 0.0, care_distance = 0.0;
  bool care_ok = false;
};

Check ClosedLoopCheck(const LearnLog& log, Eigen::Index per, SampleQuadrature q, const Eigen::MatrixXd& B,
                      const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R, const Eigen::MatrixXd& K) {
  const Eigen::Index n = log.X.rows(), m = log.U.rows();
  // [x; 1] as the "state": vech(z z') holds int x (entries (a, n)), z u' holds int u (row n).
  Eigen::MatrixXd Z(n + 1, log.X.cols());
  Z.topRows(n) = log.X;
  Z.row(n).setOnes();
  const IntervalData d = IntervalsFromSamples(log.t, Z, log.U, per, q);
  const Eigen::Index l = d.rows();
  Eigen::MatrixXd IX(n, l), D(n, l);
  for (Eigen::Index i = 0; i < l; ++i) {
    Eigen::VectorXd iu(m);
    for (Eigen::Index a = 0; a < n; ++a) IX(a, i) = d.S(VechIndex(n + 1, a, n), i);
    for (Eigen::Index c = 0; c < m; ++c) iu(c) = d.W(n + (n + 1) * c, i);
    D.col(i) = d.x1.col(i).head(n) - d.x0.col(i).head(n) - B * iu;
  }
  const Eigen::MatrixXd A_id = IX.transpose().colPivHouseholderQr().solve(D.transpose()).transpose();
  Check c;
  c.open_loop_abscissa = A_id.eigenvalues().real().maxCoeff();
  c.closed_loop_abscissa = (A_id - B * K).eigenvalues().real().maxCoeff();
  const CareResult care = SolveCare(A_id, B, Q, R);
  if (care.ok()) {
    c.care_ok = true;
    c.care_distance = (K - care.K).norm() / care.K.norm();
  }
  return c;
}

}  // namespace

LearnLog ReadLearnLog(std::istream& in, const std::string& file, Eigen::Index n, Eigen::Index m) {
  std::string line;
  if (!std::getline(in, line)) throw std::invalid_argument(file + ": empty (expected a header row t,x1..xn,u1..um)");
  const std::size_t want = static_cast<std::size_t>(1 + n + m);
  const std::vector<std::string> header = SplitCsv(line);
  if (header.size() != want)
    throw std::invalid_argument(fmt::format("{}: the header has {} columns, but K0 ({} x {}) asks for 1 + {} + {} = {} (t, the states, the inputs)",
                                            file, header.size(), m, n, n, m, want));
  std::vector<double> values;
  std::vector<std::size_t> rows;
  std::size_t row = 1;
  while (std::getline(in, line)) {
    ++row;
    if (Trim(line).empty()) continue;
    const std::vector<std::string> cells = SplitCsv(line);
    if (cells.size() != want)
      throw std::invalid_argument(fmt::format("{}: row {} has {} columns, the header {}", file, row, cells.size(), want));
    for (std::size_t c = 0; c < want; ++c) {
      const std::string cell = Trim(cells[c]);
      char* end = nullptr;
      errno = 0;
      const double v = std::strtod(cell.c_str(), &end);
      if (cell.empty() || end != cell.c_str() + cell.size() || errno == ERANGE)
        throw std::invalid_argument(fmt::format("{}: row {}, column {} (\"{}\"): not a number: \"{}\"", file, row, c + 1,
                                                Trim(header[c]), cell));
      if (!std::isfinite(v))
        throw std::invalid_argument(fmt::format("{}: row {}, column {} (\"{}\"): not finite", file, row, c + 1, Trim(header[c])));
      values.push_back(v);
    }
    rows.push_back(row);
    const std::size_t k = values.size() / want - 1;
    if (k > 0 && !(values[k * want] > values[(k - 1) * want]))
      throw std::invalid_argument(fmt::format("{}: row {}: t = {} does not increase (previous row t = {})", file, row,
                                              values[k * want], values[(k - 1) * want]));
  }
  const Eigen::Index N = static_cast<Eigen::Index>(values.size() / want);
  LearnLog log;
  log.t.resize(N);
  log.X.resize(n, N);
  log.U.resize(m, N);
  for (Eigen::Index k = 0; k < N; ++k) {
    const double* r = values.data() + k * static_cast<Eigen::Index>(want);
    log.t(k) = r[0];
    for (Eigen::Index i = 0; i < n; ++i) log.X(i, k) = r[1 + i];
    for (Eigen::Index c = 0; c < m; ++c) log.U(c, k) = r[1 + n + c];
  }
  log.rows = std::move(rows);
  return log;
}

std::string SamplingWarning(const LearnLog& log, const SamplingCheck& check) {
  std::vector<std::string> labels;
  for (const Eigen::Index k : check.first) labels.push_back(std::to_string(log.rows[static_cast<std::size_t>(k)]));
  return check.Warning(check.irregular == 1 ? "row" : "rows", labels);
}

IntervalData LogIntervals(const LearnLog& log, const std::string& file, Eigen::Index per, SampleQuadrature quadrature) {
  IntervalData d;
  try {
    d = IntervalsFromSamples(log.t, log.X, log.U, per, quadrature);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(file + ": " + e.what());
  }
  // Finite samples can still have integrals that overflow (|x| above 1e154, or time steps near
  // the largest double); the learners would refuse them without naming the log.
  for (Eigen::Index i = 0; i < d.rows(); ++i)
    if (!d.S.col(i).allFinite() || !d.W.col(i).allFinite())
      throw std::invalid_argument(fmt::format(
          "{}: the integrals of x x' and x u' over interval {} (t = {} to {}) are not finite: the samples or the "
          "time steps are too large",
          file, i + 1, log.t(i * per), log.t((i + 1) * per)));
  return d;
}

namespace {

// The settings of one `sdre learn`: the TOML file first, flags override; checked against each
// other (sizes from K0) before the log is read.
struct LearnSettings {
  Eigen::MatrixXd Q, R, K0;
  std::optional<Eigen::MatrixXd> B;
  std::string method = "model_free", quadrature = "trapezoid";
  SampleQuadrature quad = SampleQuadrature::kTrapezoid;
  double interval = 0.01;
  bool known_b() const { return method == "known_b"; }
};

void ReadConfig(const std::string& file, std::optional<Eigen::MatrixXd> (&M)[4], LearnSettings& s) {
  toml::table t;
  try {
    t = toml::parse(ReadInputFile(file, "settings file"), file);
  } catch (const toml::parse_error& e) {
    throw std::invalid_argument(file + ": " + std::string(e.description()));
  }
  for (const auto& [key, node] : t) {
    const std::string k(key.str());
    const std::string where = file + ": " + k;
    if (k == "Q") M[0] = MatrixFromToml(node, where);
    else if (k == "R") M[1] = MatrixFromToml(node, where);
    else if (k == "K0") M[2] = MatrixFromToml(node, where);
    else if (k == "B") M[3] = MatrixFromToml(node, where);
    else if (k == "method" || k == "quadrature") {
      const auto v = node.value<std::string>();
      if (!v) throw std::invalid_argument(where + ": must be a string");
      (k == "method" ? s.method : s.quadrature) = *v;
    } else if (k == "interval") {
      const auto v = node.value<double>();
      if (!v) throw std::invalid_argument(where + ": must be a number (seconds)");
      s.interval = *v;
    } else {
      throw std::invalid_argument(where + ": unknown key (known: Q, R, K0, B, method, interval, quadrature)");
    }
  }
}

void CheckWeights(const LearnSettings& s) {
  const Eigen::Index n = s.K0.cols(), m = s.K0.rows();
  if (s.Q.rows() != n || s.Q.cols() != n)
    throw std::invalid_argument(fmt::format("--Q: must be {0} x {0} (K0 has {0} columns), got {1} x {2}", n, s.Q.rows(), s.Q.cols()));
  if (s.R.rows() != m || s.R.cols() != m)
    throw std::invalid_argument(fmt::format("--R: must be {0} x {0} (K0 has {0} rows), got {1} x {2}", m, s.R.rows(), s.R.cols()));
  if (s.B && (s.B->rows() != n || s.B->cols() != m))
    throw std::invalid_argument(fmt::format("--B: must be {} x {} (the sizes of K0 transposed), got {} x {}", n, m, s.B->rows(), s.B->cols()));
  const auto symmetric = [](const Eigen::MatrixXd& M) {
    return (M - M.transpose()).cwiseAbs().maxCoeff() <= 1e-12 * std::max(1.0, M.cwiseAbs().maxCoeff());
  };
  if (!symmetric(s.Q)) throw std::invalid_argument("--Q: must be symmetric");
  if (!symmetric(s.R)) throw std::invalid_argument("--R: must be symmetric");
  if (Eigen::LLT<Eigen::MatrixXd>(s.R).info() != Eigen::Success) throw std::invalid_argument("--R: must be positive definite");
  if (Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(s.Q).eigenvalues().minCoeff() < -1e-12 * std::max(1.0, s.Q.norm()))
    throw std::invalid_argument("--Q: must be positive semi-definite");
}

LearnSettings Settings(const LearnArgs& a) {
  LearnSettings s;
  std::optional<Eigen::MatrixXd> M[4];  // Q, R, K0, B
  if (!a.config.empty()) ReadConfig(a.config, M, s);
  if (!a.Q.empty()) M[0] = MatrixFromFlag(a.Q, "--Q");
  if (!a.R.empty()) M[1] = MatrixFromFlag(a.R, "--R");
  if (!a.K0.empty()) M[2] = MatrixFromFlag(a.K0, "--K0");
  if (!a.B.empty()) M[3] = MatrixFromFlag(a.B, "--B");
  if (!a.method.empty()) s.method = a.method;
  if (!a.quadrature.empty()) s.quadrature = a.quadrature;
  if (a.interval != 0.0) s.interval = a.interval;
  if (s.method != "model_free" && s.method != "known_b")
    throw std::invalid_argument("--method: unknown method \"" + s.method + "\"; known: model_free, known_b");
  const auto quad = EnumFromName<SampleQuadrature>(s.quadrature);
  if (!quad)
    throw std::invalid_argument("--quadrature: unknown quadrature \"" + s.quadrature + "\"; known: " +
                                EnumNameList<SampleQuadrature>());
  s.quad = *quad;
  if (!(s.interval > 0.0) || !std::isfinite(s.interval))
    throw std::invalid_argument(fmt::format("--interval: must be > 0 seconds, got {}", s.interval));
  if (!M[0]) throw std::invalid_argument("--Q: missing (give it as a flag or in --config)");
  if (!M[1]) throw std::invalid_argument("--R: missing (give it as a flag or in --config)");
  if (!M[2]) throw std::invalid_argument("--K0: missing (an initial stabilizing gain, m x n)");
  if (s.known_b() && !M[3]) throw std::invalid_argument("--B: --method known_b needs the input matrix B (n x m)");
  s.Q = *M[0];
  s.R = *M[1];
  s.K0 = *M[2];
  s.B = M[3];
  CheckWeights(s);
  return s;
}

// What one `sdre learn` found, for printing.
struct Learned {
  LearnResult r;
  std::optional<Check> check;
  SamplingCheck sampling;
  std::string sampling_warning;
  std::vector<std::size_t> irregular_rows;  ///< the file's rows that end the first irregular steps
  Eigen::Index samples = 0, intervals = 0, per = 0;
  double ts = 0.0;  ///< the mean sample step, by which --interval is rounded to whole samples
};

Learned LearnFromLog(const LearnArgs& a, const LearnSettings& s) {
  const Eigen::Index n = s.K0.cols(), m = s.K0.rows();
  std::istringstream in(ReadInputFile(a.log, "log file"));
  const LearnLog log = ReadLearnLog(in, a.log, n, m);
  Learned out;
  const Eigen::Index N = out.samples = log.t.size();
  if (N < 2) throw std::invalid_argument(a.log + ": needs at least 2 samples, got " + std::to_string(N));
  out.ts = (log.t(N - 1) - log.t(0)) / static_cast<double>(N - 1);
  // Samples per interval as a double first: an --interval of 1e300 s overflowed llround into
  // intervals of one sample.
  const double samples = std::max(1.0, std::round(s.interval / out.ts));
  const Eigen::Index unknowns = VechSize(n) + (s.known_b() ? 0 : n * m);
  out.intervals = samples > static_cast<double>(N - 1) ? 0 : (N - 1) / static_cast<Eigen::Index>(samples);
  if (out.intervals < unknowns)
    throw std::invalid_argument(fmt::format(
        "{}: {} rows give {} intervals of {:.6g} samples ({:.6g} s), fewer than the {} unknowns of {} for n = {}, "
        "m = {}; log longer or use a shorter --interval",
        a.log, N, out.intervals, samples, samples * out.ts, unknowns, s.method, n, m));
  out.per = static_cast<Eigen::Index>(samples);
  out.sampling = CheckSampling(log.t);
  out.sampling_warning = SamplingWarning(log, out.sampling);
  for (const Eigen::Index k : out.sampling.first) out.irregular_rows.push_back(log.rows[static_cast<std::size_t>(k)]);
  const IntervalData data = LogIntervals(log, a.log, out.per, s.quad);
  LearnOptions options;
  if (a.tolerance >= 0.0) options.tolerance = a.tolerance;
  if (a.max_iterations > 0) options.max_iterations = a.max_iterations;
  out.r = s.known_b() ? LearnKnownB(data, *s.B, s.Q, s.R, s.K0, options) : LearnModelFree(data, s.Q, s.R, s.K0, options);
  if (s.B && out.r.usable()) out.check = ClosedLoopCheck(log, out.per, s.quad, *s.B, s.Q, s.R, out.r.K);
  return out;
}

void PrintJson(const LearnSettings& s, const Learned& l) {
  const LearnResult& r = l.r;
  const bool ok = r.usable();
  nlohmann::json out;
  out["status"] = ToString(r.status);
  out["method"] = s.method;
  out["P"] = ok ? MatrixToJson(r.P) : nlohmann::json(nullptr);
  out["K"] = ok ? MatrixToJson(r.K) : nlohmann::json(nullptr);
  out["iterations"] = r.iterations;
  out["rank"] = r.rank;
  out["unknowns"] = r.unknowns;
  out["condition"] = std::isfinite(r.condition) ? nlohmann::json(r.condition) : nlohmann::json(nullptr);
  out["message"] = r.message;
  out["samples"] = l.samples;
  out["intervals"] = l.intervals;
  out["interval"] = static_cast<double>(l.per) * l.ts;
  out["quadrature"] = s.quadrature;
  // The rows named are the file's, as in the error messages; first: at most SamplingCheck::kFirst.
  out["sampling"] = {{"median_step", l.sampling.median_step},
                     {"max_relative_deviation", l.sampling.max_deviation},
                     {"bound", l.sampling.bound},
                     {"irregular_steps", l.sampling.irregular},
                     {"first_irregular_rows", l.irregular_rows}};
  out["warnings"] = l.sampling_warning.empty() ? nlohmann::json::array() : nlohmann::json::array({l.sampling_warning});
  nlohmann::json history = nlohmann::json::array();
  for (const auto& h : r.history) history.push_back({{"k", h.k}, {"change", h.change}, {"condition", h.condition}});
  out["history"] = history;
  if (l.check) {
    const Check& c = *l.check;
    out["check"] = {{"open_loop_abscissa", c.open_loop_abscissa},
                    {"closed_loop_abscissa", c.closed_loop_abscissa},
                    {"care_gain_distance", c.care_ok ? nlohmann::json(c.care_distance) : nlohmann::json(nullptr)}};
  }
  fmt::print("{}\n", out.dump(2));
}

void PrintText(const LearnArgs& a, const LearnSettings& s, const Learned& l) {
  const LearnResult& r = l.r;
  fmt::print("sdre learn {}: {} samples, {} intervals of {:.6g} s ({} quadrature), method {}\n", a.log, l.samples,
             l.intervals, static_cast<double>(l.per) * l.ts, s.quadrature, s.method);
  if (!l.sampling_warning.empty()) fmt::print("warning: {}\n", l.sampling_warning);
  fmt::print("status: {} ({})\n", ToString(r.status), r.message);
  fmt::print("rank {} of {} unknowns, condition {:.3g}, {} iterations\n", r.rank, r.unknowns, r.condition, r.iterations);
  if (r.usable()) {
    fmt::print("P =\n{}K =\n{}", ShowMatrix(r.P), ShowMatrix(r.K));
    if (r.status == LearnStatus::kStalled) {
      const double condition = r.history.empty() ? r.condition : r.history.back().condition;
      fmt::print("note: stalled at the data's floor; with condition {:.3g} expect a relative error of order {:.1g}\n",
                 condition, 1e-15 * condition);
    }
  }
  if (l.check) {
    fmt::print("closed-loop check (A identified from the same data with the given B): open-loop abscissa {:.6g}, "
               "closed-loop abscissa of A_id - B K {:.6g}",
               l.check->open_loop_abscissa, l.check->closed_loop_abscissa);
    if (l.check->care_ok) fmt::print(", ||K - K_care(A_id)|| / ||K_care|| = {:.3g}", l.check->care_distance);
    fmt::print("\n");
  }
}

}  // namespace

Command RegisterLearn(CLI::App& app) {
  auto a = std::make_shared<LearnArgs>();
  CLI::App* sub = app.add_subcommand(
      "learn", "Data-driven LQR from an experiment log: P and K = R^-1 B'P learned by off-policy policy iteration");
  sub->add_option("log", a->log, "CSV log: header t,x1..xn,u1..um; one sample per row, the input held to the next row")
      ->required();
  sub->add_option("--config", a->config, "TOML file with Q, R, K0 (arrays of rows), optional B, method, interval, quadrature");
  sub->add_option("--Q", a->Q, "state weight, a JSON array of rows, e.g. '[[1,0],[0,1]]'");
  sub->add_option("--R", a->R, "input weight (symmetric positive definite), e.g. '[[1]]'");
  sub->add_option("--K0", a->K0, "an initial stabilizing gain (m x n); its size fixes n and m");
  sub->add_option("--B", a->B, "the input matrix (n x m), needed by --method known_b");
  sub->add_option("--method", a->method, "model_free (neither A nor B; default) | known_b (B given)");
  sub->add_option("--interval", a->interval, "interval length in seconds (rounded to whole samples; default 0.01)");
  sub->add_option("--quadrature", a->quadrature, "integrals from samples: trapezoid (default) | rectangle");
  sub->add_option("--tolerance", a->tolerance, "convergence tolerance on ||dK||_F / max(1, ||K||_F) (default 1e-12)");
  sub->add_option("--max-iterations", a->max_iterations, "iteration cap (default 50)");
  sub->add_flag("--json", a->json, "print the result as JSON");
  return [a]() {
    const LearnSettings s = Settings(*a);
    const Learned l = LearnFromLog(*a, s);
    if (a->json) {
      PrintJson(s, l);
      // Irregular sampling is said on stderr too: a script reading only the gain would miss it.
      if (!l.sampling_warning.empty()) fmt::print(stderr, "sdre learn: warning: {}\n", l.sampling_warning);
    } else {
      PrintText(*a, s, l);
    }
    return l.r.usable() ? kExitOk : kExitNoAnswer;
  };
}

}  // namespace sdre::cli
