#include <cmath>

#include <gtest/gtest.h>

#include "core/kinematics/leg.hpp"

using namespace hexclimb;

namespace {
LegGeometry geom(int side) { return {0.3, 0.198, side}; }
}  // namespace

TEST(LegKinematics, FkIkRoundTripOverWorkspace) {
  int checked = 0;
  for (int side : {-1, +1})
    for (double a = -1.2; a <= 1.2; a += 0.3)
      for (double b = -1.2; b <= 1.4; b += 0.2)
        for (double c = 0.15; c <= 2.9; c += 0.25) {
          const LegGeometry g = geom(side);
          const Eigen::Vector3d q(a, b, c);
          const Eigen::Vector3d r = leg_fk(g, q);
          IkResult ik = leg_ik(g, r, a);
          ASSERT_EQ(ik.status, IkStatus::Ok);
          EXPECT_LT((leg_fk(g, ik.q) - r).norm(), 1e-9) << "side " << side << " q " << q.transpose();
          ++checked;
        }
  EXPECT_GT(checked, 1000);
}

TEST(LegKinematics, FootUnderBodyIsContinuousAtFixedAlpha) {
  // Lateral sweep of the foot under the hip at α = 0: from outboard to inboard.
  for (int side : {-1, +1}) {
    const LegGeometry g = geom(side);
    Eigen::Vector3d prev;
    bool first = true;
    for (double lat_mm = 150; lat_mm >= -150; lat_mm -= 1.0) {
      const Eigen::Vector3d target(0.0, side * lat_mm * 1e-3, -0.3);
      IkResult ik = leg_ik(g, target, 0.0);
      ASSERT_EQ(ik.status, IkStatus::Ok);
      EXPECT_EQ(ik.q[0], 0.0);
      EXPECT_LT((leg_fk(g, ik.q) - target).norm(), 1e-9);
      if (!first) {
        for (int k = 0; k < 3; ++k) EXPECT_LT(std::fabs(ik.q[k] - prev[k]), 0.01) << "joint " << k << " at " << lat_mm << " mm";
      }
      prev = ik.q;
      first = false;
    }
  }
}

TEST(LegKinematics, JacobianMatchesFiniteDifferences) {
  const LegGeometry g = geom(+1);
  const Eigen::Vector3d q(0.3, 0.5, 1.7);
  const Eigen::Matrix3d J = leg_jacobian(g, q);
  const double h = 1e-6;
  for (int k = 0; k < 3; ++k) {
    Eigen::Vector3d dq = Eigen::Vector3d::Zero();
    dq[k] = h;
    const Eigen::Vector3d fd = (leg_fk(g, q + dq) - leg_fk(g, q - dq)) / (2 * h);
    EXPECT_LT((fd - J.col(k)).norm(), 1e-7);
  }
}

TEST(LegKinematics, OutOfReachIsUnreachableUnlessStraighten) {
  const LegGeometry g = geom(-1);
  const Eigen::Vector3d far(0.0, -0.6, -0.1);
  EXPECT_EQ(leg_ik(g, far, 0.0).status, IkStatus::Unreachable);
  IkResult s = leg_ik(g, far, 0.0, /*straighten=*/true);
  EXPECT_EQ(s.status, IkStatus::Ok);
  EXPECT_NEAR(s.q[2], 0.0, 1e-12);
  EXPECT_NEAR(leg_fk(g, s.q).normalized().dot(far.normalized()), 1.0, 1e-12);
}

TEST(LegKinematics, CombinedKinematicsEqualsTheSeparateFunctions) {
  for (int side : {-1, +1}) {
    const LegGeometry g = geom(side);
    const Eigen::Vector3d q(0.4, -0.3, 1.9);
    const LegKinematics k = leg_kinematics(g, q);
    EXPECT_LT((k.foot - leg_fk(g, q)).norm(), 1e-15);
    EXPECT_LT((k.knee - leg_knee(g, q)).norm(), 1e-15);
    EXPECT_LT((k.J - leg_jacobian(g, q)).norm(), 1e-15);
    // Rates reproduce a foot velocity through the Jacobian.
    const Eigen::Vector3d v(0.1, -0.2, 0.05);
    EXPECT_LT((k.J * leg_rates(g, q, v) - v).norm(), 1e-12);
  }
}
