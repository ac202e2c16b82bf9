// The policy-iteration core (sdre/control/policy_iteration.hpp): its stopping rule and rank test
// on hand-made cases, its least squares at every instantiated size against the dynamic size,
// and the real-time known_b fast path at all four of its fixed sizes against the general path
// (LinearDataSource + KnownBLearner) on P, K, iterations, rank and status, with the CARE
// solution computed here independently (Kleinman's iteration on Kronecker-product Lyapunov
// solves: no library solver).
#include <sdre/control/interval_data.hpp>
#include <sdre/control/learning.hpp>
#include <sdre/control/policy_iteration.hpp>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "control/irl_realtime.hpp"
#include "support/test_support.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <iostream>
#include <limits>

namespace sdre {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using detail::PiEnd;
using detail::StopRule;

TEST(StopRule, RelativeScalesTheToleranceByTheGainAndAbsoluteDoesNot) {
  StopRule rule;
  rule.tolerance = 1e-3;
  rule.max_iterations = 10;
  EXPECT_EQ(rule.Decide(0, 5e-3, 10.0, std::numeric_limits<double>::infinity()), PiEnd::kConverged);  // 5e-3 <= 1e-2
  EXPECT_EQ(rule.Decide(0, 5e-3, 0.5, std::numeric_limits<double>::infinity()), PiEnd::kContinue);    // scale max(1, .)
  rule.scale = StopRule::Scale::kAbsolute;
  EXPECT_EQ(rule.Decide(0, 5e-3, 10.0, std::numeric_limits<double>::infinity()), PiEnd::kContinue);
  EXPECT_EQ(rule.Decide(0, 1e-3, 10.0, std::numeric_limits<double>::infinity()), PiEnd::kConverged);  // <= tolerance
}

TEST(StopRule, StallsOnlyWhenTheChangeNoLongerHalvesBelowTheStallLevel) {
  StopRule rule;
  rule.tolerance = 1e-12;
  rule.stall = 1e-6;
  rule.max_iterations = 10;
  EXPECT_EQ(rule.Decide(1, 1e-7, 1.0, 1.5e-7), PiEnd::kStalled);   // 1e-7 > 0.75e-7: not halving
  EXPECT_EQ(rule.Decide(1, 1e-7, 1.0, 3e-7), PiEnd::kContinue);    // halved
  EXPECT_EQ(rule.Decide(1, 1e-5, 1.0, 1.5e-5), PiEnd::kContinue);  // above the stall level
  EXPECT_EQ(rule.Decide(0, 1e-7, 1.0, 1e-7), PiEnd::kContinue);    // never at the first iteration
  rule.stall = 0.0;
  EXPECT_EQ(rule.Decide(1, 1e-7, 1.0, 1.5e-7), PiEnd::kContinue);  // stall 0: off
  rule.iterations = 2;
  EXPECT_EQ(rule.Decide(1, 1e-7, 1.0, 1.5e-7), PiEnd::kCompleted);
  EXPECT_EQ(rule.Cap(), 2);
}

TEST(NumericalRank, CountsMagnitudesAboveTheToleranceOfTheLargest) {
  const detail::RankReport r = detail::NumericalRank(Eigen::Vector4d(4.0, 1.0, 5e-10, 1e-12), 1e-10);
  EXPECT_EQ(r.rank, 3);  // 1e-12 <= 1e-10 * 4
  EXPECT_DOUBLE_EQ(r.condition, 4.0 / 1e-12);
  EXPECT_EQ(detail::NumericalRank(Eigen::Vector3d(0.0, 0.0, 0.0), 1e-10).rank, 0);
  EXPECT_TRUE(std::isinf(detail::NumericalRank(Eigen::Vector3d(1.0, 0.0, 2.0), 1e-10).condition));
}

// theta w = xi with a known w, at a fixed size against the dynamic size, by every method; and a
// matrix of known rank r < cols (a product of cols x r and r x cols factors) reported as rank r.
template <int S>
void CheckLeastSquaresAtSize() {
  test::NormalMatrices rnd(100 + S);
  const MatrixXd theta = rnd.Next(S, S) + static_cast<double>(S) * MatrixXd::Identity(S, S);
  const VectorXd w = rnd.Next(S, 1);
  const VectorXd xi = theta * w;
  for (const detail::LsMethod method : {detail::LsMethod::kSvd, detail::LsMethod::kPivotedQr, detail::LsMethod::kSquareLu})
    for (const detail::LsScaling scaling :
         {detail::LsScaling::kNone, detail::LsScaling::kUnitRowsAndColumns, detail::LsScaling::kPowerOfTwoColumns}) {
      detail::LeastSquares<S, S> fixed;
      detail::LeastSquares<Eigen::Dynamic, Eigen::Dynamic> dynamic;
      Eigen::Matrix<double, S, S> tf = theta;
      Eigen::Matrix<double, S, 1> xf = xi, sf;
      MatrixXd td = theta;
      VectorXd xd = xi, sd;
      const detail::RankReport rf = fixed.Solve(tf, xf, method, scaling, 1e-10, sf);
      const detail::RankReport rd = dynamic.Solve(td, xd, method, scaling, 1e-10, sd);
      EXPECT_EQ(rf.rank, S);
      EXPECT_EQ(rd.rank, S);
      EXPECT_LT((sf - w).norm(), 1e-10 * w.norm()) << "size " << S << " method " << static_cast<int>(method);
      EXPECT_LT((sf - sd).norm(), 1e-12 * w.norm()) << "size " << S << " method " << static_cast<int>(method);
    }
  const int r = S - 2;
  const MatrixXd low = rnd.Next(S, r) * rnd.Next(r, S);
  for (const detail::LsMethod method : {detail::LsMethod::kSvd, detail::LsMethod::kPivotedQr, detail::LsMethod::kSquareLu}) {
    detail::LeastSquares<S, S> fixed;
    Eigen::Matrix<double, S, S> tf = low;
    Eigen::Matrix<double, S, 1> xf = low * w, sf;
    EXPECT_EQ(fixed.Solve(tf, xf, method, detail::LsScaling::kNone, 1e-10, sf).rank, r)
        << "size " << S << " method " << static_cast<int>(method);
  }
}

TEST(LeastSquares, EveryInstantiatedSizeSolvesAsTheDynamicSizeAndFindsTheRank) {
  CheckLeastSquaresAtSize<3>();
  CheckLeastSquaresAtSize<6>();
  CheckLeastSquaresAtSize<10>();
}

// ---- the fast path against the general path ----

// The stabilizing CARE solution, independently: Kleinman's iteration from a stabilizing K0 with
// each Lyapunov equation solved as (I (x) Ak' + Ak' (x) I) vec P = -vec Qk.
MatrixXd CareByKleinman(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q, const MatrixXd& R, MatrixXd K) {
  const Eigen::Index n = A.rows();
  MatrixXd P = MatrixXd::Zero(n, n);
  for (int k = 0; k < 60; ++k) {
    const MatrixXd Ak = A - B * K, Qk = Q + K.transpose() * R * K;
    // vec(Ak' P + P Ak) = (I (x) Ak' + Ak' (x) I) vec P, column-major vec
    MatrixXd Kron = MatrixXd::Zero(n * n, n * n);
    for (Eigen::Index c = 0; c < n; ++c) Kron.block(c * n, c * n, n, n) += Ak.transpose();  // I (x) Ak'
    for (Eigen::Index i = 0; i < n; ++i)
      for (Eigen::Index j = 0; j < n; ++j) Kron.block(i * n, j * n, n, n) += Ak(j, i) * MatrixXd::Identity(n, n);
    const VectorXd vecP = Kron.fullPivLu().solve(-Eigen::Map<const VectorXd>(Qk.data(), n * n));
    P = Eigen::Map<const MatrixXd>(vecP.data(), n, n);
    P = (0.5 * (P + P.transpose())).eval();
    K = R.llt().solve(B.transpose() * P);
  }
  return P;
}

struct SizeCase {
  int n, m;
  MatrixXd A, B, Q, R;
};

// A Hurwitz A (abscissa -0.5), so K0 = 0 stabilizes; R != I for two inputs.
SizeCase MakeCase(int n, int m) {
  test::NormalMatrices rnd(static_cast<std::uint64_t>(10 * n + m));
  SizeCase c{n, m, rnd.Next(n, n), rnd.Next(n, m), MatrixXd::Identity(n, n), MatrixXd::Identity(m, m)};
  c.A += (-0.5 - c.A.eigenvalues().real().maxCoeff()) * MatrixXd::Identity(n, n);
  const MatrixXd L = rnd.Next(n, n);
  c.Q += 0.5 * L * L.transpose();
  if (m == 2) c.R = test::M({{2.0, 0.3}, {0.3, 0.5}});
  return c;
}

struct Learned {
  LearnResult fast, general;
};

// One request on both paths with the same data options, starts and learner options (cold).
Learned LearnOnBothPaths(const SizeCase& c, const MatrixXd& K0, const LearnOptions& o) {
  const Eigen::Index n1 = VechSize(c.n);
  const MatrixXd starts = RolloutStarts(c.n, n1);
  DataOptions data;  // window 0.01, 2 RK4 steps: the real-time path's
  auto fast = detail::MakeFastKnownB(c.n, c.m, starts, data, false, DataWindowRule{}, o, o);
  EXPECT_NE(fast, nullptr) << c.n << " x " << c.m;
  Learned out;
  if (!fast) return out;
  SdcMatrices s{c.A, c.B, c.Q, c.R};
  EXPECT_TRUE(fast->Load(s));
  const LearnResult* f = fast->Learn(K0, true);
  EXPECT_NE(f, nullptr);
  if (f != nullptr) out.fast = *f;
  LinearDataSource source(c.A, c.B);
  IntervalData d;
  EXPECT_TRUE(source.Rollouts(K0, starts, Exploration{}, data, d));
  KnownBLearner general(c.n, c.m, o);
  out.general = general.Learn(d, c.B, c.Q, c.R, K0);
  return out;
}

const int kSizes[][2] = {{2, 1}, {3, 1}, {4, 1}, {4, 2}};

TEST(FastKnownB, AllFourFixedSizesGiveTheGeneralPathsPKIterationsAndStatusAndTheCareSolution) {
  for (const auto& size : kSizes) {
    const SizeCase c = MakeCase(size[0], size[1]);
    const MatrixXd K0 = MatrixXd::Zero(c.m, c.n);
    const MatrixXd P_care = CareByKleinman(c.A, c.B, c.Q, c.R, K0);
    const MatrixXd K_care = c.R.llt().solve(c.B.transpose() * P_care);
    // the CARE residual of the reference itself: it is a solution
    const MatrixXd res = c.A.transpose() * P_care + P_care * c.A + c.Q -
                         P_care * c.B * c.R.llt().solve(c.B.transpose()) * P_care;
    ASSERT_LT(res.norm(), 1e-10 * P_care.norm());
    LearnOptions to_tolerance;  // converged well above the data's floor, so both paths stop alike
    to_tolerance.tolerance = 1e-7;
    to_tolerance.stall = 0.0;
    to_tolerance.condition_per_iteration = false;
    LearnOptions three = to_tolerance;  // the warm requests' mode
    three.tolerance = 0.0;
    three.iterations = 3;
    for (const LearnOptions& o : {to_tolerance, three}) {
      const Learned l = LearnOnBothPaths(c, K0, o);
      const std::string what = std::to_string(c.n) + " x " + std::to_string(c.m) +
                               (o.iterations > 0 ? ", 3 iterations" : ", to tolerance");
      ASSERT_EQ(l.fast.status, l.general.status) << what << ": " << l.fast.message << " / " << l.general.message;
      EXPECT_TRUE(l.fast.usable()) << what << ": " << l.fast.message;
      EXPECT_EQ(l.fast.iterations, l.general.iterations) << what;
      EXPECT_EQ(l.fast.rank, l.general.rank) << what;
      EXPECT_EQ(l.fast.rank, VechSize(c.n)) << what;
      EXPECT_LT((l.fast.P - l.general.P).norm(), 1e-9 * l.general.P.norm()) << what;
      EXPECT_LT((l.fast.K - l.general.K).norm(), 1e-9 * std::max(1.0, l.general.K.norm())) << what;
      if (o.iterations == 0) {  // converged: the CARE solution, to the accuracy of the RK4 data
        EXPECT_EQ(l.fast.status, LearnStatus::kConverged) << what;
        EXPECT_LT((l.fast.P - P_care).norm(), 1e-6 * P_care.norm()) << what;
        EXPECT_LT((l.fast.K - K_care).norm(), 1e-6 * std::max(1.0, K_care.norm())) << what;
      } else {
        EXPECT_EQ(l.fast.status, LearnStatus::kCompleted) << what;
      }
      std::cout << what << ": " << l.fast.iterations << " iterations, |P_fast - P_general| / |P| = "
                << (l.fast.P - l.general.P).norm() / l.general.P.norm() << ", |P - P_care| / |P| = "
                << (l.fast.P - P_care).norm() / P_care.norm() << "\n";
    }
  }
}

// A frozen loop that does not move the state (A = 0, K0 = 0): the first iteration's least-squares
// matrix is zero. Both paths report the same rank (0, computed) and status; main's fast path
// made its rank up (n(n+1)/2 - 1) and stopped before counting the iteration.
TEST(FastKnownB, DataThatDoNotMoveGiveTheGeneralPathsRankAndStatusAtEverySize) {
  for (const auto& size : kSizes) {
    SizeCase c = MakeCase(size[0], size[1]);
    c.A.setZero();
    const Learned l = LearnOnBothPaths(c, MatrixXd::Zero(c.m, c.n), LearnOptions{});
    const std::string what = std::to_string(c.n) + " x " + std::to_string(c.m);
    EXPECT_EQ(l.fast.status, LearnStatus::kRankDeficient) << what << ": " << l.fast.message;
    EXPECT_EQ(l.general.status, LearnStatus::kRankDeficient) << what << ": " << l.general.message;
    EXPECT_EQ(l.fast.rank, 0) << what;
    EXPECT_EQ(l.fast.rank, l.general.rank) << what;
    EXPECT_EQ(l.fast.iterations, l.general.iterations) << what;
    EXPECT_EQ(l.fast.message, l.general.message) << what;
  }
}

// rank_tolerance is the fast path's too: a tolerance no data can meet (0.999 of the largest
// pivot or singular value) is rank_deficient on both paths (main's fast path ignored it and
// converged).
TEST(FastKnownB, HonoursRankToleranceAsTheGeneralPath) {
  for (const auto& size : kSizes) {
    const SizeCase c = MakeCase(size[0], size[1]);
    LearnOptions o;
    o.rank_tolerance = 0.999;
    const Learned l = LearnOnBothPaths(c, MatrixXd::Zero(c.m, c.n), o);
    const std::string what = std::to_string(c.n) + " x " + std::to_string(c.m);
    EXPECT_EQ(l.fast.status, LearnStatus::kRankDeficient) << what << ": " << l.fast.message;
    EXPECT_EQ(l.general.status, LearnStatus::kRankDeficient) << what << ": " << l.general.message;
    EXPECT_LT(l.fast.rank, VechSize(c.n)) << what;
    EXPECT_LT(l.general.rank, VechSize(c.n)) << what;
  }
}

}  // namespace
}  // namespace sdre
