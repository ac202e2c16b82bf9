#pragma once
// The input of `sdre care`: a JSON object {"A": [[...]], "B": [[...]], "Q": [[...]], "R": [[...]]}
// (its own header so that the fuzz target fuzz/care_json.cpp reads exactly what the tool reads).

#include <Eigen/Dense>
#include <istream>
#include <string>

namespace sdre::cli {

/// The four matrices of A'P + PA - PBR^-1B'P + Q = 0 as the file gives them; their sizes and
/// properties are SolveCare()'s to check.
struct CareProblem {
  Eigen::MatrixXd A, B, Q, R;
};

/// Reads the JSON of `in`; `file` names it in every message. Nothing nested deeper than a matrix
/// needs is read (a deeply nested input would otherwise exhaust the stack).
/// @throws std::invalid_argument "FILE: ..." naming the key and what was expected.
CareProblem ReadCareProblem(std::istream& in, const std::string& file);

}  // namespace sdre::cli
