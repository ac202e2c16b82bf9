#pragma once
/// @file
/// Reports of a set of runs: the extended Table I on a terminal, summary.json (with the
/// provenance of the runs), one CSV per controller (t, the states, the inputs, the gain entries)
/// and the figures, written into a folder that holds one run's files at a time.

#include <sdre/io/output.hpp>  // WriteError, WriteFileAtomically, OutputFolder
#include <sdre/io/plot.hpp>
#include <sdre/io/scenario.hpp>
#include <sdre/sim/simulate.hpp>

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace sdre {

/// Everything a set of runs was made from, so that it can be made again and checked against its
/// input: summary.json's "provenance" object.
struct Provenance {
  std::string program_version;   ///< sdre::kVersion of the program that made the runs
  std::string scenario_path;     ///< Scenario::source ("paper.toml (built in)" for `sdre paper`)
  std::string scenario_sha256;   ///< SHA-256 of Scenario::source_text, 64 lower-case hex digits ("" without a text)
  SimOptions sim;                ///< x0, t_final, the integrator and its tolerances, the control mode, output_times
  Eigen::MatrixXd Q, R;          ///< Q(x0) and R(x0) at t0 (n x n, m x m)
  Eigen::VectorXd u_min, u_max;  ///< the model's actuator limits (Model::u_min, u_max; empty: none)
  std::vector<ControllerSpec> controllers;  ///< as run, every option (SpecOptions()) in the JSON
  std::string date;              ///< when the runs were made, ISO 8601 in UTC ("2025-01-31T09:05:00Z")
};

/// The provenance of running `scenario` (after the caller's overrides) at time `when`.
/// @throws std::invalid_argument when Q or R cannot be evaluated at x0 (Model::Evaluate).
Provenance MakeProvenance(const Scenario& scenario,
                          std::chrono::system_clock::time_point when = std::chrono::system_clock::now());

/// The SHA-256 digest (FIPS 180-4) of bytes as 64 lower-case hex digits (OpenSSL's EVP API).
std::string Sha256Hex(std::string_view bytes);

/// A time as ISO 8601 in UTC to the second: "2025-01-31T09:05:00Z".
std::string IsoDateUtc(std::chrono::system_clock::time_point when);

/// What a report says about how the runs were made.
struct ReportHeader {
  std::string scenario;
  std::uint64_t seed = 1;
  double rel_tol = 1e-3;
  double abs_tol = 1e-6;
  int repeats = 1;
  /// summary.json's "provenance" (null when not given).
  std::optional<Provenance> provenance;
};

/// The extended Table I as fixed-width text, one row per run, with a legend. Runs of a model with
/// actuator limits (RunStats::input_saturation_time not empty) get a column with the time any
/// input was at a limit.
std::string FormatTable(const ReportHeader& header, const std::vector<Run>& runs);

/// summary.json as text (infinite or unavailable costs are null): the header's fields,
/// "provenance", and per run its status, costs, work, saturation times and diagnostics.
std::string SummaryJson(const ReportHeader& header, const std::vector<Run>& runs);

/// The CSV of one run: t, state names, input names, then K1, K2, ... (one input) or
/// K1_1, K1_2, ... (row-major, several inputs); 17 significant digits.
std::string RunCsv(const Model& model, const Run& run);

/// What WriteReport() writes besides summary.json and the CSVs.
struct ReportOptions {
  /// Also the figures (WriteFigures() with these options); none when empty.
  std::optional<PlotOptions> figures;
};

/// What WriteReport() did.
struct ReportResult {
  std::vector<std::string> files;    ///< the file names written into the folder, sorted (summary.json too)
  std::vector<std::string> removed;  ///< files of an earlier report that this one did not write again
  PlotResult plots;                  ///< the figures' result (paths in the folder); not drawn without figures
};

/// Writes DIR/<controller>.csv, the figures (if asked) and DIR/summary.json, whose "files" lists
/// the others, through an OutputFolder (sdre/io/output.hpp), summary.json last: it replaces an
/// earlier report in DIR without mixing the two (the files of the earlier report, its manifest
/// DIR/.sdre-manifest, that this one does not write are removed; every other file in DIR is left
/// alone), keeps DIR consistent when the process dies at any point (a summary.json in DIR always
/// describes exactly the files there, and a later report cleans up after an interrupted one),
/// and reports into one folder from several processes at once take turns.
/// @throws WriteError naming the path when a file cannot be written or removed (before
/// summary.json is removed, DIR is as it was);
/// std::invalid_argument as WriteFigures() (nothing written).
ReportResult WriteReport(const std::filesystem::path& dir, const ReportHeader& header, const Model& model,
                         const std::vector<Run>& runs, const ReportOptions& options = {});

}  // namespace sdre
