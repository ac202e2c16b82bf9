// The closed-form certificate of the lean n = 2, m = 1 CARE path (detail::ClearOfAxis2x1) against
// the general one it replaces on that path (detail::ClearOfAxisByBound on the Hamiltonian's four
// eigenvalues, computed here by Eigen from the closed loop) and against the full test on the
// Hamiltonian (detail::AxisMarginOf, eigenvector condition numbers): the same decisions on random
// problems, near the imaginary axis, with nearly double eigenvalues and on the known edge cases.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <complex>
#include <limits>
#include <random>

#include <sdre/linalg/care.hpp>

#include "linalg/axis_check.hpp"
#include "linalg/care_small.hpp"
#include "support/test_support.hpp"

namespace sdre {
namespace {

using Eigen::Matrix2d;
using Eigen::MatrixXd;
using Cplx = std::complex<double>;

// The general test, as src/linalg/care.cpp applied it to a lean result before: the closed loop's
// eigenvalues (here from Eigen's eigen solver) and their mirror images, Smith's bound.
bool GeneralBound(const Matrix2d& F, double norm_h2, double factor) {
  const Eigen::Vector2cd l = Eigen::EigenSolver<Matrix2d>(F, false).eigenvalues();
  const Cplx spectrum[4] = {l(0), l(1), -std::conj(l(0)), -std::conj(l(1))};
  return detail::ClearOfAxisByBound(spectrum, 4, std::sqrt(norm_h2), factor);
}

// The margin of the closed-form test, alpha^2 / (floor^2 t^3), in long double from the
// eigenvalues themselves: decisions may differ by rounding only where this is within 1e-9 of 1.
long double Margin(const Matrix2d& F, double norm_h2, double factor) {
  const Eigen::Vector2cd l = Eigen::EigenSolver<Matrix2d>(F, false).eigenvalues();
  const long double alpha = std::max(l(0).real(), l(1).real());
  const Cplx mu[4] = {l(0), l(1), -std::conj(l(0)), -std::conj(l(1))};
  long double sum = 0, delta2 = std::numeric_limits<long double>::infinity();
  for (int i = 0; i < 4; ++i) {
    sum += std::norm(mu[i]);
    for (int j = i + 1; j < 4; ++j) delta2 = std::min<long double>(delta2, std::norm(mu[i] - mu[j]));
  }
  const long double h2 = norm_h2;
  const long double dep2 = std::max<long double>(0, h2 - sum) + 1e-8L * h2;
  const long double t = 1 + dep2 / (3 * delta2);
  const long double eps = std::numeric_limits<double>::epsilon();
  return alpha * alpha / (factor * factor * eps * eps * h2 * t * t * t);
}

// A Hurwitz 2 x 2 matrix of one of several kinds: generic, nearly double eigenvalue, close to
// the axis relative to its norm (complex and real), strongly non-normal.
Matrix2d DrawHurwitz(test::NormalMatrices& draw, int kind, std::mt19937_64& gen) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double tiny = std::pow(10.0, -16.0 * u(gen));  // 1e-16 .. 1
  Matrix2d D;
  switch (kind % 5) {
    case 0: D << -1.0 - u(gen), 0.3, 0.0, -0.5 - u(gen); break;      // real, apart
    case 1: D << -1.0, 1.0, 0.0, -1.0 - tiny; break;                 // nearly double
    case 2: D << -tiny, 1.0, -1.0, -tiny; break;                     // -tiny +- i
    case 3: D << -tiny, 0.0, 0.0, -1.0; break;                       // real, one near 0
    default: D << -tiny, 1.0 / std::max(tiny, 1e-8), 0.0, -2.0 * tiny; break;  // non-normal
  }
  Matrix2d T = draw.Next(2, 2);
  if (std::abs(T.determinant()) < 1e-3) T += Matrix2d::Identity();
  Matrix2d F = T * D * T.inverse();
  return F;
}

TEST(LeanCertificate, DecidesAsSmithsBoundOnTheSpectrum) {
  test::NormalMatrices draw(24);
  std::mt19937_64 gen(9);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int passed = 0, failed = 0, boundary = 0;
  for (int k = 0; k < 200000; ++k) {
    const Matrix2d F = DrawHurwitz(draw, k, gen);
    if (!(F.trace() < 0.0 && F.determinant() > 0.0)) continue;
    // ||H||_F^2 >= sum |mu|^2 = 2 ||F||-ish: from below the spectrum's share to far above it.
    const double norm_h2 = 2.0 * F.squaredNorm() * (0.5 + std::pow(10.0, 6.0 * u(gen)));
    const double factor = k % 7 == 0 ? 1e3 : 1.0;
    const bool closed = detail::ClearOfAxis2x1(F.trace(), F.determinant(), norm_h2, factor);
    const bool general = GeneralBound(F, norm_h2, factor);
    const long double margin = Margin(F, norm_h2, factor);
    if (std::abs(margin - 1.0L) < 1e-9L) {
      ++boundary;
      continue;
    }
    EXPECT_EQ(closed, general) << "k = " << k << ": F = [" << F(0, 0) << ", " << F(0, 1) << "; " << F(1, 0) << ", "
                               << F(1, 1) << "], ||H||^2 = " << norm_h2 << ", margin " << static_cast<double>(margin);
    EXPECT_EQ(closed, margin > 1.0L) << "k = " << k;
    (closed ? passed : failed)++;
  }
  // Both outcomes are exercised, and the boundary is as thin as rounding makes it.
  EXPECT_GT(passed, 10000);
  EXPECT_GT(failed, 10000);
  EXPECT_LT(boundary, 10);
}

// The division-free form the lean solve tries first is sufficient: wherever it holds, the exact
// closed form and the margin computed in long double hold too; and it is not vacuous: it settles
// most of the cases the exact form passes with room (margin above 2).
TEST(LeanCertificate, QuickFormIsSufficientAndUsuallyDecides) {
  test::NormalMatrices draw(24);
  std::mt19937_64 gen(9);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int quick = 0, roomy = 0, roomy_quick = 0;
  for (int k = 0; k < 200000; ++k) {
    const Matrix2d F = DrawHurwitz(draw, k, gen);
    if (!(F.trace() < 0.0 && F.determinant() > 0.0)) continue;
    const double norm_h2 = 2.0 * F.squaredNorm() * (0.5 + std::pow(10.0, 6.0 * u(gen)));
    const double factor = k % 7 == 0 ? 1e3 : 1.0;
    const bool fast = detail::ClearOfAxis2x1Quick(F.trace(), F.determinant(), norm_h2, factor);
    const long double margin = Margin(F, norm_h2, factor);
    if (fast) {
      ++quick;
      EXPECT_TRUE(detail::ClearOfAxis2x1(F.trace(), F.determinant(), norm_h2, factor)) << "k = " << k;
      EXPECT_GT(margin, 1.0L) << "k = " << k;
    }
    if (margin > 2.0L) {
      ++roomy;
      roomy_quick += fast ? 1 : 0;
    }
  }
  EXPECT_GT(quick, 10000);
  EXPECT_GT(roomy_quick, roomy / 2) << roomy_quick << " of " << roomy;
  EXPECT_TRUE(detail::ClearOfAxis2x1Quick(-3.0, 2.0, 10.0, 1.0));
  EXPECT_TRUE(detail::ClearOfAxis2x1Quick(-3.0, 2.0, 10.0, 0.0));  // the rule off: clear, as the exact form says
  EXPECT_FALSE(detail::ClearOfAxis2x1Quick(-3.0, 2.0, std::numeric_limits<double>::infinity(), 1.0));
  EXPECT_FALSE(detail::ClearOfAxis2x1Quick(-3.0, 2.0, std::nan(""), 1.0));
  EXPECT_FALSE(detail::ClearOfAxis2x1Quick(-3.0, 2.0, 0.0, 1.0));
  EXPECT_FALSE(detail::ClearOfAxis2x1Quick(std::nan(""), 2.0, 10.0, 1.0));
}

// Sound: where the closed form settles it, the full test on the scaled Hamiltonian (eigenvector
// condition numbers of the balanced matrix) finds no eigenvalue within its rounding radius either.
TEST(LeanCertificate, ImpliesTheHamiltoniansTest) {
  test::NormalMatrices draw(2401);
  CareOptions options;
  int certified = 0;
  for (int k = 0; k < 3000; ++k) {
    const Matrix2d A = draw.Next(2, 2) * (k % 4 == 0 ? 20.0 : 1.0);
    const Eigen::Vector2d b = draw.Next(2, 1);
    const Matrix2d L = draw.Next(2, 2);
    Matrix2d Q = L * L.transpose();
    if (k % 3 == 0) Q(1, 1) -= 1.5 * std::abs(Q(1, 1));  // indefinite: eigenvalues towards the axis
    const double r = 0.05 + std::abs(draw.Next(1, 1)(0, 0));
    detail::Lean2x1 lean;
    if (!detail::SolveCare2x1Lean(A, b, Q, r, options, lean) || !lean.clear_of_axis) continue;
    ++certified;
    const Matrix2d G = b * b.transpose() / r;
    const double s = std::sqrt(Q.norm() / G.norm());
    MatrixXd H(4, 4);
    H << A, -s * G, -Q / s, -A.transpose();
    const detail::AxisMargin m = detail::AxisMarginOf(H, options.axis_rounding_factor);
    EXPECT_TRUE(m.decided && !m.within) << k << ": eigenvalue " << m.eigenvalue << " radius " << m.radius;
  }
  EXPECT_GT(certified, 1500);
}

// The lean path's certificate inputs are the closed loop of its own result, and SolveCare's
// verdict is the general path's on the same problems (the Schur method, certified by
// CertifyGeneral): random problems, Q indefinite, near loss of stabilizability, near the axis.
TEST(LeanCertificate, SolveCareDecidesAsTheGeneralPath) {
  test::NormalMatrices draw(77);
  CareOptions schur;
  schur.method = CareMethod::kSchur;
  int both_solved = 0, both_refused = 0;
  for (int k = 0; k < 3000; ++k) {
    MatrixXd A = draw.Next(2, 2), B = draw.Next(2, 1);
    const MatrixXd L = draw.Next(2, 2);
    MatrixXd Q = L * L.transpose();
    if (k % 3 == 0) Q(0, 0) -= 2.0 * std::abs(Q(0, 0));
    if (k % 5 == 0) {  // b nearly along an eigenvector of A: nearly uncontrollable
      Eigen::EigenSolver<MatrixXd> es(A);
      if (es.eigenvalues()(0).imag() == 0.0) B = es.eigenvectors().col(0).real() + 1e-9 * B;
    }
    const MatrixXd R = MatrixXd::Constant(1, 1, 0.1 + std::abs(draw.Next(1, 1)(0, 0)));
    const CareResult fast = SolveCare(A, B, Q, R);
    const CareResult general = SolveCare(A, B, Q, R, schur);
    if (fast.ok() != general.ok()) {
      // Only a problem the Schur method fails on for its own reasons (residual, conditioning of
      // its basis) may differ: never an existence verdict.
      EXPECT_NE(general.status, CareStatus::kImaginaryAxisEigenvalues) << k << ": " << general.message;
      EXPECT_TRUE(fast.ok()) << k << ": " << fast.message;
      continue;
    }
    (fast.ok() ? both_solved : both_refused)++;
  }
  EXPECT_GT(both_solved, 1000);
  EXPECT_GT(both_refused, 100);
}

// CAREX 2.5 (Laub 1992): Hamiltonian eigenvalues -+eps -+ i. docs/architecture.md: refused at
// eps <= 1e-8 (|Re mu| / radius 0.05 .. 0.25), solved at 1e-6 (2e2) and above, by every path.
TEST(LeanCertificate, Carex25FamilyAsDocumented) {
  for (double eps : {0.0, 1e-12, 1e-10, 1e-8, 1e-6, 1e-4, 1e-2, 1e-1}) {
    MatrixXd A(2, 2), B(2, 1), Q(2, 2);
    A << 3 - eps, 1, 4, 2 - eps;
    B << 1, 1;
    Q << 4 * eps - 11, 2 * eps - 5, 2 * eps - 5, 2 * eps - 2;
    const MatrixXd R = MatrixXd::Identity(1, 1);
    CareSolver solver(2, 1);
    const CareResult& r = solver.Solve(A, B, Q, R);
    SCOPED_TRACE(eps);
    EXPECT_EQ(r.ok(), eps >= 1e-6) << r.message;
  }
}

TEST(LeanCertificate, EdgeCases) {
  // The rule off: settled.
  EXPECT_TRUE(detail::ClearOfAxis2x1(-2.0, 1.0, 10.0, 0.0));
  // A double eigenvalue (-1, -1): Smith's bound is infinite, so not settled, as the general test.
  EXPECT_FALSE(detail::ClearOfAxis2x1(-2.0, 1.0, 10.0, 1.0));
  Matrix2d F;
  F << -1.0, 1.0, 0.0, -1.0;
  EXPECT_FALSE(GeneralBound(F, 10.0, 1.0));
  // Non-finite or NaN norms and data fail.
  EXPECT_FALSE(detail::ClearOfAxis2x1(-3.0, 2.0, std::numeric_limits<double>::infinity(), 1.0));
  EXPECT_FALSE(detail::ClearOfAxis2x1(-3.0, 2.0, std::nan(""), 1.0));
  EXPECT_FALSE(detail::ClearOfAxis2x1(std::nan(""), 2.0, 10.0, 1.0));
  // Well apart and far from the axis (-1, -2; ||H||^2 = 2 ||F||^2): settled.
  EXPECT_TRUE(detail::ClearOfAxis2x1(-3.0, 2.0, 10.0, 1.0));
  // The scaled Hamiltonian's norm: sqrt(||Q|| / ||G||) scaling, 1 when Q = 0.
  EXPECT_DOUBLE_EQ(detail::HamiltonianNorm2x1Squared(3.0, 2.0, 8.0), 6.0 + 32.0);
  EXPECT_DOUBLE_EQ(detail::HamiltonianNorm2x1Squared(3.0, 0.0, 8.0), 6.0 + 64.0);
}

}  // namespace
}  // namespace sdre
