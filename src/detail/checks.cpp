#include "detail/checks.hpp"

#include <charconv>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace sdre::detail {

std::string FormatG(double v, int precision) {
  char buffer[64];
  const auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, v, std::chars_format::general, precision);
  if (ec != std::errc()) return "?";
  std::string out(buffer, end);
  return out;
}

std::string Show(const Eigen::MatrixXd& M) {
  std::ostringstream os;
  os.precision(6);
  const Eigen::Index max_show = 6;
  os << "[";
  for (Eigen::Index i = 0; i < M.rows() && i < max_show; ++i) {
    os << (i ? ", [" : "[");
    for (Eigen::Index j = 0; j < M.cols() && j < max_show; ++j) os << (j ? ", " : "") << M(i, j);
    if (M.cols() > max_show) os << ", ...";
    os << "]";
  }
  if (M.rows() > max_show) os << ", ...";
  os << "] (" << M.rows() << " x " << M.cols() << ")";
  return os.str();
}

std::string ShowVector(const Eigen::VectorXd& v) {
  std::string out = "[";
  for (Eigen::Index i = 0; i < v.size() && i < 10; ++i) {
    if (i > 0) out += ", ";
    out += FormatG(v(i));
  }
  if (v.size() > 10) out += ", ...";
  return out + "]";
}

void CheckFinite(const std::string& name, const Eigen::MatrixXd& M) {
  for (Eigen::Index j = 0; j < M.cols(); ++j)
    for (Eigen::Index i = 0; i < M.rows(); ++i)
      if (!std::isfinite(M(i, j))) {
        std::ostringstream os;
        os << name << " must be finite, but " << name << "(" << i << ", " << j << ") = " << M(i, j);
        throw std::invalid_argument(os.str());
      }
}

void CheckSize(const std::string& name, const Eigen::MatrixXd& M, Eigen::Index rows, Eigen::Index cols) {
  if (M.rows() != rows || M.cols() != cols) {
    std::ostringstream os;
    os << name << " must be " << rows << " x " << cols << ", got " << M.rows() << " x " << M.cols();
    throw std::invalid_argument(os.str());
  }
}

void CheckSquare(const std::string& name, const Eigen::MatrixXd& M, Eigen::Index n) {
  CheckSize(name, M, n, n);
}

void CheckSymmetric(const std::string& name, const Eigen::MatrixXd& M) {
  const double tol = 1e-12 * std::max(1.0, M.cwiseAbs().maxCoeff());
  if ((M - M.transpose()).cwiseAbs().maxCoeff() > tol)
    throw std::invalid_argument(name + " must be symmetric, got " + name + " = " + Show(M));
}

void CheckCareArguments(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                        const Eigen::MatrixXd& R) {
  if (A.rows() == 0 || A.rows() != A.cols())
    throw std::invalid_argument("A must be square and non-empty, got " + std::to_string(A.rows()) +
                                " x " + std::to_string(A.cols()));
  const Eigen::Index n = A.rows();
  if (B.rows() != n || B.cols() == 0)
    throw std::invalid_argument("B must be " + std::to_string(n) + " x m with m >= 1, got " +
                                std::to_string(B.rows()) + " x " + std::to_string(B.cols()));
  CheckSquare("Q", Q, n);
  CheckSquare("R", R, B.cols());
  CheckFinite("A", A);
  CheckFinite("B", B);
  CheckFinite("Q", Q);
  CheckFinite("R", R);
  CheckSymmetric("Q", Q);
  CheckSymmetric("R", R);
}

}  // namespace sdre::detail
