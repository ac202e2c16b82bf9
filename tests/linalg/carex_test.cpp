// SolveCare on the CAREX benchmark collection (Benner, Laub & Mehrmann 1995; Abels & Benner
// 1999), generated at test time by SLICOT's BB01AD, against SLICOT's SB02MD (Schur method,
// SCAL = 'G') as an independent peer on the same data. The cases, the runner and the verdict
// used by docs/carex.md are in tests/peer/carex_cases.hpp; the acceptance is spelled out here:
//
//  1. Wherever SB02MD returns a stabilizing X, ours is kSolved and its relative residual
//     (CareResidual, the same formula evaluated on both X) is at most 10 x max(SB02MD's, 1e-15).
//     The 1e-15 floor: below it both residuals are rounding noise of the residual evaluation,
//     and their ratio means nothing. Ours may decline only when SB02MD's own residual is above
//     our residual_tolerance (then neither has an X worth using).
//  2. Wherever SB02MD fails (INFO != 0) or returns a non-stabilizing X, ours is not kSolved,
//     unless its P is verified independently: A - BK Hurwitz (recomputed from P) by a margin of
//     1e-13 ||A - BK||_F, and residual within residual_tolerance.
//  3. Whatever the peer does, a kSolved P is stabilizing and its reported residual is
//     CareResidual's.
//
// Needs SLICOT (Debian libslicot-dev): tests/CMakeLists.txt defines SDRE_HAVE_SLICOT when it
// links it; without it this file only registers a skipped test.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <limits>

#include "support/test_support.hpp"

#ifdef SDRE_HAVE_SLICOT

#include <sdre/linalg/care.hpp>

#include <algorithm>
#include <cctype>
#include <ostream>
#include <string>
#include <vector>

#include "peer/carex_cases.hpp"

namespace sdre::peer {
// Shown by GoogleTest instead of the bytes of the case.
void PrintTo(const CarexCase& c, std::ostream* os) {
  *os << c.group << "." << c.number;
  if (c.params.IsDefault()) *os << " (defaults)";
  for (double d : c.params.dpar) *os << " " << ShortNumber(d);
  if (c.params.size > 0) *os << " size " << c.params.size;
}
}  // namespace sdre::peer

namespace sdre {
namespace {

class Carex : public testing::TestWithParam<peer::CarexCase> {};

TEST_P(Carex, AcceptanceAgainstSb02md) {
  const peer::CaseOutcome o = peer::RunCase(GetParam());
  const peer::CarexProblem& p = o.problem;
  SCOPED_TRACE("CAREX " + p.id + ": " + p.description);
  ASSERT_FALSE(o.ours_threw) << "SolveCare threw on valid data: " << o.ours_exception;

  const bool solved = o.ours.status == CareStatus::kSolved;
  const bool peer_stabilizing = o.peer.info == 0 && o.peer.stabilizing;
  const std::string ours = std::string(ToString(o.ours.status)) + " (" + o.ours.message + ")";

  // No stabilizing solution exists where BB01AD's exact X is not stabilizing (CAREX 2.5 at
  // eps = 0): ours must say so, whatever SB02MD returns.
  if (o.exact_not_stabilizing) EXPECT_FALSE(solved) << "kSolved where no stabilizing solution exists";
  EXPECT_TRUE(peer::Judge(o).pass) << peer::Judge(o).text;
  if (solved) {  // 3.
    EXPECT_LT(o.ours_abscissa, 0.0) << "kSolved with A - BK not Hurwitz";
    // SolveCare forms G = B R^-1 B' when rcond(R) >= 1e-2; CareResidual never does (it refines
    // R^-1 B'P in twice the precision). They agree to 1%, or to the rounding of a residual, or
    // to G's own error, eps / rcond(R).
    const double recomputed = CareResidual(p.A, p.B, p.Q, p.R, o.ours.P);
    const Eigen::VectorXd r_eig = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(p.R).eigenvalues();
    const double g_error = 4.0 * std::numeric_limits<double>::epsilon() * r_eig.maxCoeff() / r_eig.minCoeff();
    EXPECT_NEAR(o.ours.residual, recomputed,
                std::max({1e-2 * recomputed, 1e-15 * static_cast<double>(p.A.rows()), g_error}));
  }
  // 4. The forward error against BB01AD's exact X, wherever it is known and both solved: ours at
  // most 10x SB02MD's, or 10x 1e-14 where SB02MD's is below that (the exact X itself is given to
  // about that many digits for the ill-conditioned examples).
  if (solved && peer_stabilizing && p.has_exact_x && std::isfinite(o.ours_error) && std::isfinite(o.peer_error))
    EXPECT_LE(o.ours_error, peer::kResidualFactor * std::max(o.peer_error, 1e-14))
        << "forward error " << o.ours_error << " vs SB02MD's " << o.peer_error;
  if (peer_stabilizing) {  // 1.
    const double bound =
        peer::kResidualFactor * std::max(o.peer_residual, peer::kResidualFloor);
    if (solved) {
      EXPECT_LE(o.ours.residual, bound)
          << "our residual " << o.ours.residual << " vs SB02MD's " << o.peer_residual;
    } else if (!(o.exact_within_sqrt_eps && (o.ours.status == CareStatus::kImaginaryAxisEigenvalues ||
                                              o.ours.status == CareStatus::kNotDetectable))) {
      // (A refusal is right where the exact closed loop is within sqrt(eps) of the axis: CAREX 2.5
      // at eps <= 1e-8, carex_cases.hpp.)
      EXPECT_GT(o.peer_residual, CareOptions{}.residual_tolerance)
          << "ours reports " << ours << " where SB02MD returns a stabilizing X with residual "
          << o.peer_residual << " (rcond " << o.peer.rcond << ")";
    }
  } else if (solved) {  // 2.
    EXPECT_TRUE(peer::OursVerified(o))
        << "SB02MD INFO = " << o.peer.info << " (" << o.peer.message
        << "), but ours is kSolved with max Re eig(A - BK) = " << o.ours_abscissa
        << ", ||A - BK||_F = " << o.ours_closed_loop_norm << ", residual " << o.ours.residual;
  }
}

std::string CaseName(const testing::TestParamInfo<peer::CarexCase>& info) {
  const peer::CarexCase& c = info.param;
  std::string name = "n" + std::to_string(info.index) + "_" + std::to_string(c.group) + "_" +
                     std::to_string(c.number);
  name += c.params.IsDefault() ? "_default" : "";
  for (double d : c.params.dpar) name += "_" + peer::ShortNumber(d);
  if (c.params.size > 0) name += "_size" + std::to_string(c.params.size);
  std::replace_if(name.begin(), name.end(), [](char ch) { return !std::isalnum(ch); }, '_');
  return name;
}

INSTANTIATE_TEST_SUITE_P(Benchmark, Carex, testing::ValuesIn(peer::CarexCases()), CaseName);

// The fast paths against the general solver on CAREX: the closed form (n = 2, m = 1: 1.1, 2.1,
// 2.3) and Newton-Kleinman from a nearby warm start (2.4 has m = 2, so no closed form), over the
// parameter ranges; each either agrees with the Schur solution or has fallen back to it.
TEST(CarexFastPath, AgreesWithTheSchurMethod) {
  CareOptions schur;
  schur.method = CareMethod::kSchur;
  struct Case {
    int group, number;
    std::vector<double> eps;
  };
  const std::vector<Case> cases = {{1, 1, {}},
                                   {2, 1, {1.0, 1e-2, 1e-4, 1e-6, 1e-8}},
                                   {2, 3, {1.0, 1e2, 1e4, 1e6, 1e8}},
                                   {2, 4, {1.0, 1e-2, 1e-4, 1e-6}}};
  int checked = 0, fast_used = 0;
  for (const Case& c : cases) {
    std::vector<peer::CarexParams> params;
    if (c.eps.empty()) params.push_back({});
    for (double e : c.eps) params.push_back(peer::CarexParams{{e}, 0});
    for (const peer::CarexParams& prm : params) {
      const peer::CarexProblem p = peer::GenerateCarex(c.group, c.number, prm);
      const CareResult ref = SolveCare(p.A, p.B, p.Q, p.R, schur);
      ASSERT_TRUE(ref.ok()) << p.id << ": " << ref.message;
      CareResult fast;
      if (p.B.cols() == 1) {
        fast = SolveCare(p.A, p.B, p.Q, p.R);  // kAuto: the closed form where its checks pass
      } else {
        const Eigen::MatrixXd P0 = ref.P * (1.0 + 1e-3);
        fast = SolveCareNewton(p.A, p.B, p.Q, p.R, P0);
      }
      ASSERT_TRUE(fast.ok()) << p.id << ": " << fast.message;
      fast_used += fast.method != CareMethod::kSchur;
      EXPECT_LT((fast.P - ref.P).norm(), 1e-8 * ref.P.norm()) << p.id << " via " << ToString(fast.method);
      ++checked;
    }
  }
  EXPECT_EQ(checked, 1 + 5 + 5 + 4);
  EXPECT_GE(fast_used, 10) << "the fast paths should carry most of these";
}

}  // namespace
}  // namespace sdre

#else  // SDRE_HAVE_SLICOT

TEST(Carex, NeedsSlicot) {
  if (sdre::test::PeersRequired()) FAIL() << "built without SLICOT (libslicot-dev), which the CAREX verification needs";
  GTEST_SKIP() << "built without SLICOT (libslicot-dev): the CAREX verification is not run";
}

#endif  // SDRE_HAVE_SLICOT
