#pragma once
// The experiment log of `sdre learn` (its own header so that the fuzz target fuzz/learn_log.cpp
// reads exactly what the tool reads).

#include <sdre/control/interval_data.hpp>
#include <sdre/control/learning.hpp>

#include <Eigen/Dense>
#include <istream>
#include <string>
#include <vector>

namespace sdre::cli {

/// N samples of a log: times t (N), states X (n x N), inputs U (m x N, each held to the next row).
struct LearnLog {
  Eigen::VectorXd t;
  Eigen::MatrixXd X, U;
  std::vector<std::size_t> rows;  ///< the file's row number of each sample (the header is row 1)
};

/// Reads a CSV log (a header row t,x1..xn,u1..um, then one sample per row; blank lines skipped)
/// of n states and m inputs from `in`; `file` names it in every message.
/// @throws std::invalid_argument "FILE: row R, column C (...): ..." for a wrong column count, a
/// cell that is not a finite number, or a time that does not increase.
LearnLog ReadLearnLog(std::istream& in, const std::string& file, Eigen::Index n, Eigen::Index m);

/// The log cut into intervals of `per` samples (IntervalsFromSamples), whose integrals are all
/// finite. @throws std::invalid_argument "FILE: ..." when the samples make no intervals or the
/// integrals over one overflow (naming the interval and its times).
/// The log's sampling against its median step (CheckSampling), and the warning naming the file's
/// rows that end an irregular step ("" when the sampling is regular).
std::string SamplingWarning(const LearnLog& log, const SamplingCheck& check);

IntervalData LogIntervals(const LearnLog& log, const std::string& file, Eigen::Index per, SampleQuadrature quadrature);

}  // namespace sdre::cli
