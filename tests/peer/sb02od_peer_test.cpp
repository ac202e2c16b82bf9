// The second SLICOT peer, SB02OD (generalized Schur method on the extended (2n + m) pencil,
// B and R given, R^-1 never formed), checked against the first peer SB02MD and against closed
// forms, so that the two peers are known to agree before either is used to judge SolveCare.
//
// Needs SLICOT (Debian libslicot-dev): tests/CMakeLists.txt defines SDRE_HAVE_SLICOT when it
// links it; without it this file only registers a skipped test.
#include <gtest/gtest.h>

#include "support/test_support.hpp"

#ifdef SDRE_HAVE_SLICOT

#include <Eigen/Dense>
#include <cmath>
#include <stdexcept>

#include "peer/slicot.hpp"

namespace sdre::peer {
namespace {

using Eigen::MatrixXd;

void ExpectAgreesWithSb02md(int group, int number) {
  const CarexProblem p = GenerateCarex(group, number);
  SCOPED_TRACE("CAREX " + p.id + ": " + p.description);
  const PeerResult md = SolveWithSb02md(p.A, p.G, p.Q);
  const PeerResult od = SolveWithSb02od(p.A, p.B, p.Q, p.R);
  ASSERT_EQ(md.info, 0) << md.message;
  ASSERT_EQ(od.info, 0) << od.message;
  EXPECT_TRUE(od.stabilizing) << od.message;
  EXPECT_LT(od.closed_loop_abscissa, 0.0);
  EXPECT_LE((od.X - md.X).norm(), 1e-6 * md.X.norm())
      << "SB02OD X:\n" << od.X << "\nSB02MD X:\n" << md.X;
}

TEST(Sb02odPeer, AgreesWithSb02mdOnCarex11) { ExpectAgreesWithSb02md(1, 1); }

TEST(Sb02odPeer, AgreesWithSb02mdOnCarex22) { ExpectAgreesWithSb02md(2, 2); }  // eps = 1e-8

TEST(Sb02odPeer, ScalarClosedForm) {
  // 1 + 2x - x^2 = 0: x = 1 + sqrt(2), closed loop 1 - x = -sqrt(2).
  const MatrixXd one = MatrixXd::Ones(1, 1);
  const PeerResult od = SolveWithSb02od(one, one, one, one);
  ASSERT_EQ(od.info, 0) << od.message;
  ASSERT_EQ(od.X.rows(), 1);
  EXPECT_NEAR(od.X(0, 0), 1.0 + std::sqrt(2.0), 1e-12);
  EXPECT_TRUE(od.stabilizing);
  EXPECT_NEAR(od.closed_loop_abscissa, -std::sqrt(2.0), 1e-12);
}

TEST(Sb02odPeer, NotStabilizableHasNoStabilizingSolution) {
  // x2 is an uncontrollable mode at 0: no X makes A - B R^-1 B' X Hurwitz.
  MatrixXd A(2, 2), B(2, 1);
  A << 0, 1, 0, 0;
  B << 1, 0;
  const PeerResult od = SolveWithSb02od(A, B, MatrixXd::Identity(2, 2), MatrixXd::Identity(1, 1));
  EXPECT_TRUE(od.info != 0 || !od.stabilizing)
      << "info " << od.info << ", abscissa " << od.closed_loop_abscissa << ", X:\n" << od.X;
  EXPECT_FALSE(od.message.empty());
}

TEST(Sb02odPeer, RejectsWrongSizes) {
  EXPECT_THROW(SolveWithSb02od(MatrixXd::Ones(2, 2), MatrixXd::Ones(3, 1), MatrixXd::Ones(2, 2),
                               MatrixXd::Ones(1, 1)),
               std::invalid_argument);
}

}  // namespace
}  // namespace sdre::peer

#else  // SDRE_HAVE_SLICOT

TEST(Sb02odPeer, NeedsSlicot) {
  if (sdre::test::PeersRequired()) FAIL() << "built without SLICOT (libslicot-dev), which the SB02OD peer needs";
  GTEST_SKIP() << "built without SLICOT (libslicot-dev): the SB02OD peer is not checked";
}

#endif  // SDRE_HAVE_SLICOT
