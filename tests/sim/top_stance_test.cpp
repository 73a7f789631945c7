// The final stance on a pole's top disc (experiments/manoeuvres/pole_top_stance):
// what the shipped robot can and cannot do on the default disc.
#include <gtest/gtest.h>

#include "experiments/manoeuvres/pole_top_stance.hpp"
#include "experiments/run.hpp"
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

// Checked outside the search: the shipped climb ends in the search's best stance (the plan's last steps
// put the feet there: pole.start = "top" starts in it), and the dry run of that start, by the programme
// checker's own IK and collision sampling, finds every foot reachable, every joint inside its stops and
// the same closest clearance (17.5 mm, a shank against the pole) within a millimetre.
TEST(TopStance, TheSearchsBestStanceIsTheShippedOneAndTheDryRunAgreesWithItsClearance) {
  const RobotModel robot = shipped_robot();
  const TopStance s = best_top_stance(robot, on_axis(0.24));
  ASSERT_TRUE(s.found);
  const LoadedScenario top = load_scenario("configs/scenarios/pole_climb.toml", {"pole.start=\"top\""});
  const Programme& prog = top.model.programme;
  const Eigen::Vector3d axis(top.model.obstacles[1].centre.x(), 0, top.model.obstacles[1].size.z());
  EXPECT_NEAR(prog.initial_body.p.z() - axis.z(), s.body_z, 1e-3);
  EXPECT_NEAR(prog.initial_body.p.x() - axis.x(), s.body_x, 1e-3);
  for (int leg = 0; leg < kLegs; ++leg) {
    const Eigen::Vector3d b = prog.initial_body.q.conjugate() * (prog.start_feet[std::size_t(leg)] - prog.initial_body.p);
    const Eigen::Vector2d& want = s.foot[std::size_t(leg / 2)];  // legs 1-2 rear, 3-4 middle, 5-6 front
    EXPECT_NEAR(b.x(), want.x(), 1e-3) << "leg " << leg + 1;
    EXPECT_NEAR(b.y(), robot.side[std::size_t(leg)] * want.y(), 1e-3) << "leg " << leg + 1;
  }
  bool settle = false;
  for (const auto& row : check_scenario("configs/scenarios/pole_climb.toml", {"pole.start=\"top\""}, 0.01)) {
    if (row.stage != "settle") continue;
    settle = true;
    EXPECT_EQ(row.unreachable, 0);
    EXPECT_EQ(row.joint_limit, 0);
    EXPECT_NEAR(row.min_clearance_m, s.clearance_m, 1e-3) << row.closest << " / " << s.closest;
  }
  EXPECT_TRUE(settle);
  EXPECT_GT(s.clearance_m, 0.015);
}

}  // namespace
}  // namespace hexclimb
