// The onto-top design record docs/onto-top/logroll-v2.plan (issue 12, not yet a success):
// what its dry run and its dynamics are known to do, so that a change which breaks them shows.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "experiments/run.hpp"
#include "experiments/scenario.hpp"

namespace hexclimb {
namespace {

const char* kPole = "configs/scenarios/pole_climb.toml";

/// The record's stages (comment lines dropped), the first `n` of them (0: all).
std::string record_stages(std::size_t n = 0) {
  std::ifstream in("docs/onto-top/logroll-v2.plan");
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

}  // namespace
}  // namespace hexclimb
