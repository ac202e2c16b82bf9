#pragma once
// Argument checks shared by the library: each throws std::invalid_argument with a message that
// names the argument and shows the offending value (house rule 3).

#include <Eigen/Dense>
#include <string>

namespace sdre::detail {

/// v as printf's %.*g (what an ostream with that precision prints), without a stream: cheap
/// enough for the messages of a failed run.
std::string FormatG(double v, int precision = 6);

/// Matrix as "[[a, b], [c, d]]" with up to 6 significant digits, truncated for large matrices.
std::string Show(const Eigen::MatrixXd& M);
/// Vector as "[a, b, c]".
std::string ShowVector(const Eigen::VectorXd& v);

void CheckFinite(const std::string& name, const Eigen::MatrixXd& M);
void CheckSize(const std::string& name, const Eigen::MatrixXd& M, Eigen::Index rows, Eigen::Index cols);
void CheckSquare(const std::string& name, const Eigen::MatrixXd& M, Eigen::Index n);
void CheckSymmetric(const std::string& name, const Eigen::MatrixXd& M);
/// A (n x n), B (n x m, m >= 1), Q (n x n symmetric), R (m x m symmetric); all finite.
void CheckCareArguments(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                        const Eigen::MatrixXd& R);

}  // namespace sdre::detail
