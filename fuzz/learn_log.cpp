// Fuzz target "learn_log": the experiment-log reader of `sdre learn` (ReadLearnLog,
// apps/sdre/learn.cpp), then, for a small log, what the tool does with it next by default: the
// intervals of 0.01 s (LogIntervals, trapezoid) and the model-free learner from K0 = 0 with
// Q = I, R = I. The input is the CSV file itself; n and m come from its header's width
// (columns = 1 + n + m, m = max(1, (columns - 1) / 3)), so that a crash is a log that
// `sdre learn` reads with a K0 of that size.
#include <sdre/control/interval_data.hpp>
#include <sdre/control/learning.hpp>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <new>
#include <sstream>
#include <stdexcept>
#include <string>

#include "fuzz_contract.hpp"
#include "learn_log.hpp"

namespace {

// The learner only on logs it finishes with quickly.
constexpr Eigen::Index kMaxStates = 4, kMaxInputs = 2, kMaxSamples = 4000;

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const std::string header = text.substr(0, text.find('\n'));
  const Eigen::Index columns = 1 + static_cast<Eigen::Index>(std::count(header.begin(), header.end(), ','));
  const Eigen::Index m = std::max<Eigen::Index>(1, (columns - 1) / 3);
  const Eigen::Index n = std::max<Eigen::Index>(1, columns - 1 - m);
  std::istringstream in(text);
  sdre::cli::LearnLog log;
  try {
    log = sdre::cli::ReadLearnLog(in, "fuzz.csv", n, m);
  } catch (const std::invalid_argument&) {  // the tool's exit 2, with a message
    return 0;
  } catch (const std::bad_alloc&) {
    return 0;
  }
  const Eigen::Index N = log.t.size();
  sdre::fuzz::FuzzCheck(log.X.rows() == n && log.U.rows() == m && log.X.cols() == N && log.U.cols() == N,
                        "ReadLearnLog: X is n x N, U is m x N");
  sdre::fuzz::FuzzCheck(log.t.allFinite() && log.X.allFinite() && log.U.allFinite(), "ReadLearnLog: finite samples");
  for (Eigen::Index k = 1; k < N; ++k) sdre::fuzz::FuzzCheck(log.t(k) > log.t(k - 1), "ReadLearnLog: t increases");
  if (N < 2 || n > kMaxStates || m > kMaxInputs || N > kMaxSamples) return 0;

  // As `sdre learn` with its defaults (interval 0.01 s rounded to whole samples, model_free).
  const double ts = (log.t(N - 1) - log.t(0)) / static_cast<double>(N - 1);
  const double samples = std::max(1.0, std::round(0.01 / ts));
  const Eigen::Index unknowns = sdre::VechSize(n) + n * m;
  if (samples > static_cast<double>(N - 1) || (N - 1) / static_cast<Eigen::Index>(samples) < unknowns) return 0;
  sdre::IntervalData intervals;
  try {
    intervals = sdre::cli::LogIntervals(log, "fuzz.csv", static_cast<Eigen::Index>(samples),
                                        sdre::SampleQuadrature::kTrapezoid);
  } catch (const std::invalid_argument&) {
    return 0;
  }
  // The learner refuses only what the tool has already refused, naming the log: a refusal here
  // would reach the user without the file's name, so nothing is caught.
  const sdre::LearnResult r = sdre::LearnModelFree(intervals, Eigen::MatrixXd::Identity(n, n),
                                                   Eigen::MatrixXd::Identity(m, m), Eigen::MatrixXd::Zero(m, n));
  if (r.usable())
    sdre::fuzz::FuzzCheck(r.P.allFinite() && r.K.allFinite() && r.K.rows() == m && r.K.cols() == n,
                          "a usable learner result has a finite m x n K");
  else
    sdre::fuzz::FuzzCheck(!r.message.empty(), "a learner that fails says why (LearnResult::message)");
  return 0;
}
