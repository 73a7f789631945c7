// The onto-top design records docs/onto-top/logroll-v2.plan and logroll-v3.plan (issue 12, not yet a success):
// what its dry run and its dynamics are known to do, so that a change which breaks them shows.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <sstream>

#include "experiments/run.hpp"
#include "experiments/scenario.hpp"

namespace hexclimb {
namespace {

const char* kPole = "configs/scenarios/pole_climb.toml";

/// The record's stages (comment lines dropped), the first `n` of them (0: all).
std::string record_stages(std::size_t n = 0, const char* path = "docs/onto-top/logroll-v2.plan") {
  std::ifstream in(path);
  std::string line, all;
  while (std::getline(in, line))
    if (line.rfind('#', 0) != 0) all += line + " ";
  if (n == 0) return all;
  std::stringstream ss(all);
  std::string item, out;
  for (std::size_t k = 0; k < n && std::getline(ss, item, ';'); ++k) out += item + ";";
  return out;
}

std::vector<std::string> plan_sets(const std::string& plan) {
  return {"pole.until=\"top\"", "pole.top_rearrange=false", "pole.top_plan=" + plan, "sim.dt_s=0.0005",
          "control.stance_press_share=1.0"};
}

TEST(OntoTopDesign, TheRecordIsReachableClearAndKeepsStandingFeetOffTheirAlphaAxesAndOnTheirSupports) {
  const std::string plan = record_stages();
  ASSERT_FALSE(plan.empty());
  int stages = 0;
  for (const auto& row : check_scenario(kPole, plan_sets(plan), 0.01)) {
    if (row.stage.rfind("onto_top.", 0) != 0 && row.stage != "hold") continue;
    ++stages;
    EXPECT_EQ(row.unreachable, 0) << row.stage;
    EXPECT_EQ(row.joint_limit, 0) << row.stage;
    EXPECT_GE(row.min_clearance_m, 0.0095) << row.stage << " " << row.closest;
    EXPECT_GT(row.min_axis_m, 0.02) << row.stage << " leg " << row.axis_leg;
    EXPECT_LT(row.max_support_gap_m, 0.001) << row.stage << " leg " << row.gap_leg;
    EXPECT_LT(row.max_joint_jump_deg, 16.0) << row.stage;
    EXPECT_LE(row.min_friction, 0.8) << row.stage;
  }
  EXPECT_EQ(stages, 136);  // onto_top.1..135 and the hold
}

TEST(OntoTopDesign, TheTurnInPlaceOnTheSideHoldsInTheDynamicsAtFriction1) {
  // Stages 1-95: from the climbing stance at the rim, the body turned in place on the side to yaw
  // -90 deg, the feet in the log roll's key stance, leg 4 ready for the roll; the stance presses
  // designed with the whole U_max.  At k_f 1.0, with sensor noise and initial offsets (seed 1), no
  // foot slips, nothing collides and the body does not fall: the run ends in the hold because the
  // body is not on the top yet (the plan stops there).  At 0.8 leg 4 or 1 slips in onto_top.25,
  // the top 6 step, whose presses the drives' torque limits.
  auto at1 = plan_sets(record_stages(95));
  for (const char* s : {"contact.friction=1.0", "perturb.noise.angle_rad=0.0005", "perturb.noise.rate_rads=0.005",
                        "perturb.init.pos_sigma_m=0.002", "perturb.init.yaw_sigma_rad=0.01"})
    at1.push_back(s);
  RunJson r = run_scenario({kPole, at1, 1, "", 0});
  EXPECT_EQ(r["failure_mode"], "timeout") << r["failure_stage"] << " " << r["failure_time_s"];
  EXPECT_EQ(r["failure_stage"], "hold");
  auto low = plan_sets(record_stages(95));
  low.push_back("contact.friction=0.8");
  RunJson s = run_scenario({kPole, low, 0, "", 0});
  EXPECT_EQ(s["failure_mode"], "slip");
  EXPECT_EQ(s["failure_stage"], "onto_top.25");
}

const char* kV3 = "docs/onto-top/logroll-v3.plan";

TEST(OntoTopDesign, V3TheRollWithTheRightLegsUnderTheBodyIsReachableAndClear) {
  // Stages 1-124 of v3: the right legs cross their alpha axes in the air and stand on the side under
  // the body, and the body rolls to horizontal with no foot on the rim's edge.
  const std::string plan = record_stages(124, kV3);
  ASSERT_FALSE(plan.empty());
  int stages = 0;
  double worst = 0;
  for (const auto& row : check_scenario(kPole, plan_sets(plan), 0.01)) {
    if (row.stage.rfind("onto_top.", 0) != 0 && row.stage != "hold") continue;
    ++stages;
    EXPECT_EQ(row.unreachable, 0) << row.stage;
    EXPECT_EQ(row.joint_limit, 0) << row.stage;
    EXPECT_GE(row.min_clearance_m, 0.0085) << row.stage << " " << row.closest;
    EXPECT_LT(row.max_support_gap_m, 0.001) << row.stage << " leg " << row.gap_leg;
    EXPECT_LT(row.max_joint_jump_deg, 16.0) << row.stage;
    worst = std::max(worst, row.min_friction);
  }
  EXPECT_EQ(stages, 125);
  EXPECT_LE(worst, 1.04);  // onto_top.124 (the side 3 step, 1.034); v2's roll on the disc needed 1.14
}

TEST(OntoTopDesign, V3HoldsInTheDynamicsToStage128AtFriction1_3AndSlipsAt1_2) {
  // Stages 1-128 of v3 at k_f 1.3 with sensor noise and initial offsets (seed 1): no slip, collision
  // or fall; the run ends in the hold because the body is not on the top yet.  At 1.2 a foot slips
  // in onto_top.124 (the side 3 step, the stance of the largest mu*, 1.034).
  auto at = plan_sets(record_stages(128, kV3));
  for (const char* s : {"contact.friction=1.3", "perturb.noise.angle_rad=0.0005", "perturb.noise.rate_rads=0.005",
                        "perturb.init.pos_sigma_m=0.002", "perturb.init.yaw_sigma_rad=0.01"})
    at.push_back(s);
  RunJson r = run_scenario({kPole, at, 1, "", 0});
  EXPECT_EQ(r["failure_mode"], "timeout") << r["failure_stage"] << " " << r["failure_time_s"];
  EXPECT_EQ(r["failure_stage"], "hold");
  auto low = plan_sets(record_stages(128, kV3));
  low.push_back("contact.friction=1.2");
  RunJson s = run_scenario({kPole, low, 0, "", 0});
  EXPECT_EQ(s["failure_mode"], "slip");
  EXPECT_EQ(s["failure_stage"], "onto_top.124");
}

}  // namespace
}  // namespace hexclimb
