// The final stance on a pole's top disc (experiments/manoeuvres/pole_top_stance):
// what the shipped robot can and cannot do on the default disc.
#include <gtest/gtest.h>

#include "experiments/manoeuvres/pole_top_stance.hpp"
#include "experiments/scenario.hpp"

namespace hexclimb {
namespace {

RobotModel shipped_robot(std::vector<std::string> sets = {}) {
  return load_scenario("configs/scenarios/pole_climb.toml", sets).model.robot;
}

TopStanceQuery on_axis(double radius) {
  TopStanceQuery q;
  q.radius = radius;
  q.body_x_range = 0;  // the body centred over the axis (the scan's optimum for symmetric stances)
  return q;
}

TEST(TopStance, ThighsOnTheSideFacesLeaveOnlyMillimetresOnTheDefaultDisc) {
  // The paper's robot: the attachments on the body's side faces (robot.hip_offset = 0).
  const RobotModel m = shipped_robot({"robot.hip_offset=0"});
  const TopStance s = best_top_stance(m, on_axis(0.24));
  ASSERT_TRUE(s.found);
  // The front and rear thighs pass the body box near the hips: a stance exists, by a few mm only.
  EXPECT_GT(s.bound_m, 0.0);
  EXPECT_LT(s.bound_m, 0.005);
  EXPECT_NE(s.bound_pair.find("thigh - body"), std::string::npos) << s.bound_pair;
  EXPECT_GE(s.clearance_m, 0.0) << s.closest;
  EXPECT_LE(s.clearance_m, s.bound_m + 1e-12);
  EXPECT_GT(s.support_margin_m, 0.05);
  for (int k = 0; k < 3; ++k) {
    EXPECT_LE(s.foot[k].norm(), 0.24 - m.p.foot_radius + 1e-9);
    EXPECT_LE(std::fabs(s.alpha_deg[k]) * M_PI / 180, m.p.alpha_max);
  }
  // The end feet stand under the body, inboard of their hips (the thighs leave over the body's end faces).
  EXPECT_LT(std::fabs(s.foot[2].y()), m.p.b / 2);
  EXPECT_LT(std::fabs(s.foot[0].y()), m.p.b / 2);
}

TEST(TopStance, ALargerDiscLeavesCentimetres) {
  const TopStance s = best_top_stance(shipped_robot(), on_axis(0.36));
  ASSERT_TRUE(s.found);
  EXPECT_GT(s.clearance_m, 0.015) << s.closest;
}

TEST(TopStance, ASmallerHipHousingLeavesNoStanceOnTheDefaultDisc) {
  // The thighs are checked against the body from the end of the hip housing on: with a
  // 2 cm housing a thigh leaving the hip upright already overlaps the body box.
  const TopStance s = best_top_stance(shipped_robot({"robot.hip_offset=0", "robot.hip_radius=0.02"}), on_axis(0.24));
  EXPECT_LT(s.bound_m, 0.0);
  EXPECT_LT(s.clearance_m, 0.0);
}

TEST(TopStance, TheDefaultRobotsOutboardHipsLeaveCentimetresOnTheDefaultDisc) {
  // The default robot has its hip housings 30 mm outboard of the side faces (SPEC §1).
  ASSERT_DOUBLE_EQ(shipped_robot().p.hip_offset, 0.03);
  const TopStance s = best_top_stance(shipped_robot(), on_axis(0.24));
  ASSERT_TRUE(s.found);
  EXPECT_GT(s.clearance_m, 0.015) << s.closest;
}

}  // namespace
}  // namespace hexclimb
