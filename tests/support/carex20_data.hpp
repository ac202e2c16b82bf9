// Reads tests/data/carex20.txt, CAREX example 20 (n = 421, m = 211) in the run format that
// tools/reference/carex20.py writes: per matrix a line "NAME rows cols runs", then `runs` lines
// "row col count value" (0-based; count equal entries along the row); '#' lines are comments.
// Shared by tests/linalg/carex20_test.cpp and benchmarks/care_benchmark.cpp.
#pragma once

#include <Eigen/Core>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>

namespace sdre::testdata {

struct Carex20 {
  Eigen::MatrixXd A, B, Q, R;
};

inline Carex20 ReadCarex20(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot be read");
  std::map<std::string, Eigen::MatrixXd> mats;
  std::string line;
  int line_no = 0;
  auto next = [&](std::string& out) {
    while (std::getline(in, out)) {
      ++line_no;
      if (!out.empty() && out[0] != '#') return true;
    }
    return false;
  };
  while (next(line)) {
    std::istringstream head(line);
    std::string name;
    Eigen::Index rows = 0, cols = 0, runs = 0;
    if (!(head >> name >> rows >> cols >> runs) || rows <= 0 || cols <= 0 || runs < 0)
      throw std::runtime_error(path + ":" + std::to_string(line_no) + ": expected 'NAME rows cols runs'");
    Eigen::MatrixXd M = Eigen::MatrixXd::Zero(rows, cols);
    for (Eigen::Index r = 0; r < runs; ++r) {
      Eigen::Index i = 0, j = 0, count = 0;
      double value = 0.0;
      if (!next(line)) throw std::runtime_error(path + ": ends inside matrix " + name);
      std::istringstream run(line);
      if (!(run >> i >> j >> count >> value) || i < 0 || i >= rows || j < 0 || count < 1 || j + count > cols)
        throw std::runtime_error(path + ":" + std::to_string(line_no) + ": expected 'row col count value' within " +
                                 name);
      M.row(i).segment(j, count).setConstant(value);
    }
    mats[name] = std::move(M);
  }
  for (const char* name : {"A", "B", "Q", "R"})
    if (!mats.count(name)) throw std::runtime_error(path + ": matrix " + name + " missing");
  return {mats["A"], mats["B"], mats["Q"], mats["R"]};
}

/// tests/data/carex20_reference.txt: "key value" lines (tools/reference/carex20.py reference).
inline std::map<std::string, double> ReadCarex20Reference(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot be read");
  std::map<std::string, double> out;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream kv(line);
    std::string key;
    double value = 0.0;
    if (kv >> key >> value) out[key] = value;
  }
  return out;
}

}  // namespace sdre::testdata
