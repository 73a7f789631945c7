// The joint-rate limit on the programmed targets (core/control/target_rate.hpp).
#include <gtest/gtest.h>

#include <cmath>

#include "core/control/target_rate.hpp"

namespace hexclimb {
namespace {

LegGeometry geom(int side) { return {0.3, 0.198, side}; }

// A swing whose foot passes 0.5 mm before the hip's alpha axis, from 20 mm outboard to 20 mm
// inboard at 0.5 m/s (2 ms control steps): as in onto_top.129, where leg 3's foot crossed under
// its hip.
struct Crossing {
  int side;
  Eigen::Vector3d at(int k) const { return {0.0005, side * (0.02 - 0.001 * k), -0.35}; }
  static constexpr int kSteps = 40;
};

TEST(TargetRate, AFootPathThroughTheAlphaAxisTurnsTheUnlimitedAlphaFasterThanTheDrive) {
  // The unlimited targets: alpha turns by more than 0.4 rad in one 2 ms step (over 200 rad/s).
  for (int side : {-1, +1}) {
    const LegGeometry g = geom(side);
    const Crossing c{side};
    double alpha = 0, worst = 0;
    for (int k = 0; k <= Crossing::kSteps; ++k) {
      const IkResult ik = leg_ik(g, c.at(k), alpha);
      if (k > 0) worst = std::max(worst, std::fabs(ik.q[0] - alpha));
      alpha = ik.q[0];
    }
    EXPECT_GT(worst / 0.002, 200.0) << side;
  }
}

TEST(TargetRate, LimitedTargetsTurnNoJointFasterThanTheLimitAndKeepTheFootOnItsPathNearTheAxis) {
  const double w_max = 20, dt = 0.002;
  for (int side : {-1, +1}) {
    const LegGeometry g = geom(side);
    const Crossing c{side};
    IkResult prev = leg_ik(g, c.at(0), 0.0);
    double worst_rate = 0, worst_off = 0, limited = 0;
    for (int k = 1; k <= Crossing::kSteps; ++k) {
      const IkResult ik = leg_ik(g, c.at(k), prev.q[0]);
      const IkResult lim = rate_limited_targets(g, c.at(k), ik, prev.q, {w_max * dt, 0.0}, false);
      EXPECT_EQ(lim.status, ik.status);
      for (int j = 0; j < 3; ++j) worst_rate = std::max(worst_rate, std::fabs(lim.q[j] - prev.q[j]) / dt);
      // The foot the limited targets place: at the target's projection onto the limited alpha's
      // leg plane, off the target by the target's distance from that plane (at most its
      // horizontal offset from the hip).
      const Eigen::Vector3d r = c.at(k);
      const double off = (leg_fk(g, lim.q) - r).norm();
      const double a = lim.q[0], to_plane = std::fabs(r.x() * std::cos(a) - side * r.y() * std::sin(a));
      EXPECT_NEAR(off, to_plane, 1e-9) << side << " step " << k;
      EXPECT_LE(to_plane, std::hypot(r.x(), r.y()) + 1e-12) << side << " step " << k;
      worst_off = std::max(worst_off, off);
      if (lim.q[0] != ik.q[0]) ++limited;
      prev = lim;
    }
    EXPECT_LE(worst_rate, w_max + 1e-9) << side;
    EXPECT_GT(limited, 0) << side;      // the limit acted ...
    EXPECT_LT(worst_off, 0.02) << side; // ... and the foot stayed within 2 cm of its path (20 mm from the axis at most)
    // Past the crossing the limited alpha catches up with the programme's: the foot is on its target again.
    const IkResult end = leg_ik(g, c.at(Crossing::kSteps), prev.q[0]);
    IkResult last = prev;
    for (int k = 0; k < 200; ++k) last = rate_limited_targets(g, c.at(Crossing::kSteps), end, last.q, {w_max * dt, 0.0}, false);
    EXPECT_LT((leg_fk(g, last.q) - c.at(Crossing::kSteps)).norm(), 1e-9) << side;
  }
}

TEST(TargetRate, FarFromTheAxisOrWithoutALimitTheTargetsAreTheInverseKinematics) {
  const LegGeometry g = geom(+1);
  const Eigen::Vector3d r(0.1, 0.3, -0.25), r2(0.1005, 0.3, -0.2495);
  const IkResult a = leg_ik(g, r, 0.0), b = leg_ik(g, r2, a.q[0]);
  const IkResult lim = rate_limited_targets(g, r2, b, a.q, {20 * 0.002, 0.01}, false);
  for (int j = 0; j < 3; ++j) EXPECT_EQ(lim.q[j], b.q[j]) << j;  // a slow path: the limit does not act
  const IkResult off = rate_limited_targets(g, r2, b, Eigen::Vector3d(1, 1, 1), {}, false);
  for (int j = 0; j < 3; ++j) EXPECT_EQ(off.q[j], b.q[j]) << j;  // no limits: unlimited
}

TEST(TargetRate, WithinTheHoldRadiusAlphaKeepsItsLastTargetAndTheFootStaysInItsPlane) {
  // The crossing above with a 10 mm hold radius and the 20 rad/s limit: alpha never leaves its
  // target from before the radius by more than the IK's alpha at the radius (atan(0.5 / 10) there),
  // and the foot lies off its path by at most the radius.
  const double dt = 0.002;
  for (int side : {-1, +1}) {
    const LegGeometry g = geom(side);
    const Crossing c{side};
    IkResult prev = leg_ik(g, c.at(0), 0.0);
    double alpha_range = 0;
    for (int k = 1; k <= Crossing::kSteps; ++k) {
      const IkResult ik = leg_ik(g, c.at(k), prev.q[0]);
      const IkResult lim = rate_limited_targets(g, c.at(k), ik, prev.q, {20 * dt, 0.01}, false);
      alpha_range = std::max(alpha_range, std::fabs(lim.q[0]));
      EXPECT_LE((leg_fk(g, lim.q) - c.at(k)).norm(), 0.02 + 1e-9) << side << " step " << k;
      prev = lim;
    }
    EXPECT_LT(alpha_range, std::atan(0.5 / 10.0) + 1e-9) << side;
  }
}

}  // namespace
}  // namespace hexclimb
