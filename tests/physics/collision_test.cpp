// Link clearance checks (core/physics/collision): legs against the body box.
#include <gtest/gtest.h>

#include "core/kinematics/robot_points.hpp"
#include "core/physics/collision.hpp"

namespace hexclimb {
namespace {

// Every leg straight out sideways from its attachment, level: clear of everything.
std::array<LegPoints, kLegs> legs_out(const RobotModel& m, const BaseState& body) {
  std::array<LegPoints, kLegs> legs;
  for (int leg = 0; leg < kLegs; ++leg) {
    const Eigen::Vector3d hip = body.world_p + body.world_q * m.body_p_attach[leg];
    const Eigen::Vector3d out(0, m.side[leg], 0);
    legs[leg].world_p_hip = hip;
    legs[leg].world_p_knee = hip + m.p.l1 * out;
    legs[leg].world_p_foot = hip + (m.p.l1 + m.p.l2) * out;
    legs[leg].world_v_foot.setZero();
    legs[leg].world_p_shank_com = hip + (m.p.l1 + m.p.l2 / 2) * out;
  }
  return legs;
}

TEST(Collision, LegsSpreadOutAreClearOfTheBody) {
  const RobotModel m;
  const BaseState body{Eigen::Vector3d(0, 0, 1), Eigen::Quaterniond::Identity(), {}, {}};
  EXPECT_FALSE(find_collision(m, body, legs_out(m, body), {}).has_value());
}

TEST(Collision, AShankThroughTheBodyIsACollisionWithTheBody) {
  const RobotModel m;
  const BaseState body{Eigen::Vector3d(0, 0, 1), Eigen::Quaterniond::Identity(), {}, {}};
  auto legs = legs_out(m, body);
  // Leg 4 (middle left): knee up and out, foot folded back across the body's top to the right side.
  LegPoints& l = legs[3];
  l.world_p_knee = l.world_p_hip + Eigen::Vector3d(0, 0.05, 0.15);
  l.world_p_foot = l.world_p_knee + Eigen::Vector3d(0, -0.19, -0.16);
  const auto hit = find_collision(m, body, legs, {});
  ASSERT_TRUE(hit.has_value());
  EXPECT_EQ(hit->leg, 4);
  EXPECT_EQ(hit->link, "shank");
  EXPECT_EQ(hit->other, "body");
  EXPECT_LT(hit->distance_m, 0.0);
}

TEST(Collision, AThighAlongTheBodySideIsACollisionPastTheHipHousing) {
  RobotParams p;
  p.hip_offset = 0;  // the attachments on the side faces: a thigh along the face lies on it
  const RobotModel m(p);
  const BaseState body{Eigen::Vector3d(0, 0, 1), Eigen::Quaterniond::Identity(), {}, {}};
  auto legs = legs_out(m, body);
  // Leg 6 (front left) turned to point straight back along the body's side face (alpha = 90 deg, level).
  LegPoints& l = legs[5];
  l.world_p_knee = l.world_p_hip + Eigen::Vector3d(-m.p.l1, 0, 0);
  l.world_p_foot = l.world_p_knee + Eigen::Vector3d(0, 0.1, -0.17);
  const auto hit = find_collision(m, body, legs, {});
  ASSERT_TRUE(hit.has_value());
  EXPECT_EQ(hit->leg, 6);
  EXPECT_EQ(hit->link, "thigh");
  EXPECT_EQ(hit->other, "body");
}

}  // namespace
}  // namespace hexclimb
