// sdre care FILE.json: one CARE solve, as JSON.
#include <sdre/io/input_file.hpp>
#include <sdre/linalg/care.hpp>
#include <sdre/util/did_you_mean.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <istream>
#include <sstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "care_input.hpp"
#include "commands.hpp"
#include "json_matrix.hpp"

namespace sdre::cli {
namespace {

struct CareArgs {
  std::string file;
  std::string method = "auto";
  int repeat = 1;
};

Eigen::MatrixXd ReadMatrix(const nlohmann::json& j, const std::string& file, const char* name) {
  const std::string where = file + ": \"" + name + "\"";
  if (!j.contains(name)) throw std::invalid_argument(where + " is missing (expected an array of rows)");
  return MatrixFromJson(j.at(name), where);
}

constexpr int kMaxJsonDepth = 8;

int Solve(const CareArgs& args);

CareMethod ParseMethod(const std::string& s) {
  if (const auto m = EnumFromName<CareMethod>(s)) return *m;
  std::vector<std::string> known;
  for (const auto& entry : EnumNames<CareMethod>::kNames) known.emplace_back(entry.second);
  throw std::invalid_argument("--method: unknown CARE method '" + s + "'; " + DidYouMean(s, known) +
                              "known: " + EnumNameList<CareMethod>());
}

}  // namespace

CareProblem ReadCareProblem(std::istream& in, const std::string& file) {
  nlohmann::json j;
  try {
    // A matrix is an object of arrays of rows: nothing deeper is read (a deeply nested input
    // would otherwise exhaust the stack).
    j = nlohmann::json::parse(in, [&](int depth, nlohmann::json::parse_event_t, nlohmann::json&) {
      if (depth > kMaxJsonDepth)
        throw std::invalid_argument(file + ": nested deeper than " + std::to_string(kMaxJsonDepth) +
                                    " levels (expected {\"A\": [[...], ...], ...})");
      return true;
    });
  } catch (const nlohmann::json::exception& e) {  // syntax, or a number out of range (1e999)
    throw std::invalid_argument(file + ": malformed JSON: " + e.what());
  }
  if (!j.is_object()) throw std::invalid_argument(file + ": expected an object with A, B, Q, R");
  for (const auto& item : j.items())
    if (item.key() != "A" && item.key() != "B" && item.key() != "Q" && item.key() != "R")
      throw std::invalid_argument(file + ": unknown key \"" + item.key() + "\" (expected A, B, Q, R)");
  return {ReadMatrix(j, file, "A"), ReadMatrix(j, file, "B"), ReadMatrix(j, file, "Q"), ReadMatrix(j, file, "R")};
}

Command RegisterCare(CLI::App& app) {
  auto a = std::make_shared<CareArgs>();
  CLI::App* sub = app.add_subcommand("care", "Solve A'P + PA - PBR^-1B'P + Q = 0 for the stabilizing P; JSON out");
  sub->add_option("file", a->file, "JSON file {\"A\": [[...]], \"B\": [[...]], \"Q\": [[...]], \"R\": [[...]]}")->required();
  sub->add_option("--method", a->method, EnumNameList<CareMethod>(" | "))->capture_default_str();
  sub->add_option("--repeat", a->repeat, "Report the median time of N solves")->capture_default_str()->check(CLI::Range(1, 100000000));
  return [a]() {
    try {
      return Solve(*a);
    } catch (const std::invalid_argument& e) {  // every message names the file
      const std::string what = e.what();
      if (what.rfind(a->file + ":", 0) == 0) throw;
      throw std::invalid_argument(a->file + ": " + what);
    }
  };
}

namespace {

int Solve(const CareArgs& args) {
  const CareArgs* a = &args;
  CareOptions options;
  options.method = ParseMethod(a->method);  // flags first: a bad flag is named before the file is read
  std::istringstream in(ReadInputFile(a->file, "CARE problem file"));
  const CareProblem p = ReadCareProblem(in, a->file);
  const Eigen::MatrixXd &A = p.A, &B = p.B, &Q = p.Q, &R = p.R;
  // Newton-Kleinman needs a warm start; from the command line it starts from the Schur solution
  // of the problem with Q doubled (stabilizing and nearby), so the time is Newton's own.
  Eigen::MatrixXd warm;
  if (options.method == CareMethod::kNewton) {
    CareOptions schur = options;
    schur.method = CareMethod::kSchur;
    const CareResult w = SolveCare(A, B, 2.0 * Q, R, schur);
    warm = w.ok() ? w.P : Eigen::MatrixXd::Zero(A.rows(), A.cols());
  }
  auto solve = [&]() {
    return options.method == CareMethod::kNewton ? SolveCareNewton(A, B, Q, R, warm, options)
                                                 : SolveCare(A, B, Q, R, options);
  };
  // A warm-up solve only when the median of several is asked for: for one, the timed solve is
  // the result (a large problem took twice its time for nothing).
  CareResult r;
  if (a->repeat > 1) r = solve();
  std::vector<double> ns;
  for (int i = 0; i < a->repeat; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    CareResult again = solve();
    ns.push_back(std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count());
    if (i == 0) r = std::move(again);
  }
  std::sort(ns.begin(), ns.end());
  const double median = ns.size() % 2 ? ns[ns.size() / 2] : 0.5 * (ns[ns.size() / 2 - 1] + ns[ns.size() / 2]);
  nlohmann::json out;
  out["status"] = ToString(r.status);
  out["message"] = r.message;
  if (!r.warning.empty()) out["warning"] = r.warning;
  out["P"] = r.P.size() ? MatrixToJson(r.P) : nlohmann::json(nullptr);
  out["K"] = r.K.size() ? MatrixToJson(r.K) : nlohmann::json(nullptr);
  out["residual"] = r.P.size() ? nlohmann::json(r.residual) : nlohmann::json(nullptr);
  out["closed_loop_abscissa"] = r.P.size() ? nlohmann::json(r.closed_loop_abscissa) : nlohmann::json(nullptr);
  out["method"] = ToString(r.method);  // the one that produced the result
  out["method_requested"] = ToString(options.method);
  // A method that cannot serve this problem falls back (closed_form beyond n = 2, newton without
  // convergence): said on stderr and in the JSON, never silently.
  const std::string note = CareMethodNote(options.method, r, B.rows(), B.cols());
  if (!note.empty()) {
    out["note"] = note;
    fmt::print(stderr, "sdre care: note: {}\n", OneLine(note));
  }
  out["time_ns"] = median;
  if (!r.ok()) {  // a P that is not the answer is not printed as if it were one
    out["P"] = nullptr;
    out["K"] = nullptr;
  }
  fmt::print("{}\n", out.dump(2));
  return r.ok() ? kExitOk : kExitNoAnswer;
}

}  // namespace
}  // namespace sdre::cli
