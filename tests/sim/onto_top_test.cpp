// The shipped onto-top plan (configs/plans/onto_top.plan, named by configs/scenarios/pole_climb.toml)
// and its turn in place on the side (its stages 1-95): what their dry run and their dynamics are known
// to do, so that a change which breaks them shows.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "experiments/run.hpp"
#include "experiments/scenario.hpp"
#include "tests/sim/friction_failure.hpp"
#include "tests/sim/noisy_set.hpp"
#include "tests/sim/pole_rim.hpp"

namespace hexclimb {
namespace {

const char* kPole = "configs/scenarios/pole_climb.toml";

/// The plan's stages (comment lines dropped), the first `n` of them (0: all).
std::string plan_stages(std::size_t n = 0, const char* path = "configs/plans/onto_top.plan") {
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
  // As the turn was designed and measured: the explicit scheme at 0.5 ms, the least-friction presses.
  return {"pole.until=\"top\"", "pole.top_rearrange=false", "pole.top_plan=" + plan, "sim.scheme=\"explicit\"",
          "sim.dt_s=0.0005", "control.stance_press_share=1.0", "control.stance_press_min_n=0"};
}

/// The dry run and statics of the onto-top stages and the hold: every pose reachable and within the
/// stops, the links at least `clearance` apart, standing feet more than `axis` from their alpha axes and
/// on their supports, IK jumps under 16 deg, mu* at most `mu`.  Returns the stages checked.
int expect_clean_dry_run(const std::vector<std::string>& sets, double clearance, double axis, double mu) {
  int stages = 0;
  for (const auto& row : check_scenario(kPole, sets, 0.01)) {
    if (row.stage.rfind("onto_top.", 0) != 0 && row.stage != "hold") continue;
    ++stages;
    EXPECT_EQ(row.unreachable, 0) << row.stage;
    EXPECT_EQ(row.joint_limit, 0) << row.stage;
    EXPECT_GE(row.min_clearance_m, clearance) << row.stage << " " << row.closest;
    EXPECT_GT(row.min_axis_m, axis) << row.stage << " leg " << row.axis_leg;
    EXPECT_LT(row.max_support_gap_m, 0.001) << row.stage << " leg " << row.gap_leg;
    EXPECT_LT(row.max_joint_jump_deg, 16.0) << row.stage;
    EXPECT_LE(row.min_friction, mu) << row.stage;
  }
  return stages;
}

TEST(OntoTopDesign, TheTurnInPlaceIsReachableClearAndKeepsStandingFeetOffTheirAlphaAxesAndOnTheirSupports) {
  // The plan's stages 1-95 alone (then the hold, in the roll's key stance): the dry run as designed.
  const std::string plan = plan_stages(95);
  ASSERT_FALSE(plan.empty());
  EXPECT_EQ(expect_clean_dry_run(plan_sets(plan), 0.0095, 0.02, 0.8), 96);  // onto_top.1..95 and the hold
}

TEST(OntoTopDesign, TheTurnInPlaceOnTheSideHoldsInTheDynamicsAtFriction1) {
  // Stages 1-95: from the climbing stance at the rim, the body turned in place on the side to yaw
  // -90 deg, the feet in the log roll's key stance, leg 4 ready for the roll; the stance presses
  // designed with the whole U_max.  At k_f 1.0, with sensor noise (a 1 mrad attitude sensor: see
  // the whole climb's test below) and initial offsets (seed 1), no foot slips, nothing collides and
  // the body does not fall: the run ends in the hold because the body is not on the top yet (the
  // plan stops there).  At 0.8 leg 4 or 1 slips in onto_top.25, the top 6 step, whose presses the
  // drives' torque limits.
  auto at1 = with(plan_sets(plan_stages(95)), noisy_set("0.001"));
  at1.push_back("contact.friction=1.0");
  RunJson r = run_scenario({kPole, at1, 1, "", 0});
  EXPECT_EQ(r["failure_mode"], "timeout") << r["failure_stage"] << " " << r["failure_time_s"];
  EXPECT_EQ(r["failure_stage"], "hold");
  // ... standing: measured, the weight rests on leg 4 on the top disc (227 N) and leg 3 on the side
  // (67 N), the others nearly unloaded; the vertical load is the weight, and no stance slide came
  // near the 2 cm of a slip.
  EXPECT_NEAR(r["final_contact_force_z_n"].get<double>(), 21.0 * 9.81, 0.02 * 21.0 * 9.81);
  double slide = 0;
  for (const auto& [stage, v] : r["stage_stance_slip_max_m"].items()) slide = std::max(slide, v.get<double>());
  EXPECT_LT(slide, 0.02);
  // At 0.8 a foot slips in onto_top.25, whose static bound is 0.74: above its bound, so a dynamic
  // slip where the presses are torque-limited (the stage's binding names drive torques).
  auto low = plan_sets(plan_stages(95));
  low.push_back("contact.friction=0.8");
  RunJson s = run_scenario({kPole, low, 0, "", 0});
  EXPECT_EQ(s["failure_mode"], "slip");
  const std::string stage = s["failure_stage"].get<std::string>();
  const double mu = test::stage_static_bound(s, stage);
  EXPECT_GT(mu, 0.7) << stage;
  EXPECT_LT(mu, 0.8) << stage;
  bool torque = false;
  for (const auto& st : s["statics"]["per_stage"])
    torque |= st["stage"] == stage && st["binding"].get<std::string>().find("torque") != std::string::npos;
  EXPECT_TRUE(torque) << stage;
  EXPECT_NE(test::slip_surface(s), "") << s["events"].dump();
}

// The shipped pole climb (configs/scenarios/pole_climb.toml's defaults): the paper's whole manoeuvre,
// ground -> pole -> rim -> onto the top by pole.top_plan (issue 12).
RunJson default_at(double friction, int seed = 0, const std::vector<std::string>& noise = {}) {
  std::vector<std::string> sets = {"contact.friction=" + std::to_string(friction)};
  sets.insert(sets.end(), noise.begin(), noise.end());
  return run_scenario({kPole, sets, std::uint64_t(seed), "", 0});
}

TEST(OntoTop, TheDefaultGoesFromTheGroundOntoThePolesTopAtFriction1_35) {
  // Its lowest friction noise-free is 1.25 (below); the success test runs 0.1 above it.  Success: after
  // the 1 s hold, all six feet stand on the top disc, the body is level and still; it stands 0.415 m
  // over the top (h = 1.2 m), its weight on the feet.
  const RunJson r = default_at(1.35);
  ASSERT_TRUE(r["success"].get<bool>()) << r["failure_mode"] << " " << r["failure_stage"] << " " << r["failure_time_s"];
  EXPECT_NEAR(r["body_final"]["z"].get<double>(), 1.2 + 0.415, 0.01);
  EXPECT_NEAR(r["final_contact_force_z_n"].get<double>(), 21.0 * 9.81, 0.02 * 21.0 * 9.81);
}

// With the sweeps' attitude sensor (5 mrad, correlated over 1 s) the climb fails: seeds 1-3 at k_f 1.5,
// 2.0 and 3.0 succeed twice in nine (slips in onto_top.50 and 114, collisions in onto_top.117-126, where
// the thighs pass 3 mm from the disc), because each latch places the landing feet by the attitude
// reading (3 mm across the 0.6 m stance per 5 mrad).  With a 1 mrad sensor it holds: seeds 1-3 at
// 1.4 here, and at 1.5, 2.0 and 3.0 (9 of 9, measured).
TEST(OntoTop, TheDefaultSucceedsWithSensorNoiseOfAOneMilliradianAttitudeAndInitialOffsetsForSeeds1To3AtFriction1_4) {
  for (int seed : {1, 2, 3}) {
    const RunJson r = default_at(1.4, seed, noisy_set("0.001"));
    EXPECT_TRUE(r["success"].get<bool>()) << "seed " << seed << ": " << r["failure_mode"] << " " << r["failure_stage"];
  }
}

TEST(OntoTop, TheDefaultsStaticBoundIs1_034AndJustBelowItAFootSlipsInTheRollOverTheRim) {
  // The bound: onto_top.124, leg 3 lifted off the side with the body horizontal beside the rim.  At the
  // bound - 0.05 the first stance to run out of friction in the dynamics is onto_top.112 (the top 6 step
  // at 50 deg of roll, mu* 0.979): a slip, not a collision nor an unreachable pose.
  // The bound is a lower bound of the friction the dynamics need: no success below it (the sweep
  // below), and 0.05 below it a foot slips in a stance whose own mu* leaves under 0.05 of margin.
  const ProgrammeStatics st = statics_scenario(kPole, {}, 0.01);
  EXPECT_NEAR(st.min_friction, 1.034, 0.0005);  // the documented figure (README, scenario file)
  EXPECT_NE(st.reason.find("onto_top.124"), std::string::npos) << st.reason;
  const double f = st.min_friction - 0.05;
  const RunJson r = default_at(f);
  EXPECT_FALSE(r["success"].get<bool>());
  EXPECT_EQ(r["failure_mode"], "slip");
  const double mu = test::stage_static_bound(r, r["failure_stage"].get<std::string>());
  EXPECT_GT(mu, f - 0.05) << r["failure_stage"] << ": mu* " << mu << " at k_f " << f;
  EXPECT_NE(test::slip_surface(r), "") << r["events"].dump();
}

TEST(OntoTop, OverFrictions0_5To3NoSuccessLiesBelowTheStaticBoundTheLowestIs1_25AndMoreFrictionNeverFails) {
  // Monotone in friction: every k_f from the lowest success up succeeds.  Without the presses' reserve
  // (control.stance_press_min_n = 0) the climb slipped at 1.9, 2.0 (in the hold) and 3.0 (onto_top.128):
  // a foot the least-friction distribution left unloaded was sheared along the pole by its servo.
  const double bound = statics_scenario(kPole, {}, 0.01).min_friction;
  double lowest = INFINITY;
  std::vector<double> frictions;
  for (int k = 0; k <= 16; ++k) frictions.push_back(0.5 + 0.05 * k);
  for (double f : {1.5, 1.9, 2.0, 2.5, 3.0}) frictions.push_back(f);
  for (double f : frictions) {
    const RunJson r = default_at(f);
    const bool ok = r["success"].get<bool>();
    if (ok) lowest = std::min(lowest, f);
    if (!ok) {
      const std::string mode = r["failure_mode"].get<std::string>();
      EXPECT_TRUE(mode == "slip" || mode == "fall") << f << ": " << mode << " in " << r["failure_stage"];
    }
    if (f < bound) { EXPECT_FALSE(ok) << f; }
    if (f > lowest) { EXPECT_TRUE(ok) << f << ": " << r["failure_mode"] << " in " << r["failure_stage"]; }
  }
  EXPECT_NEAR(lowest, 1.25, 1e-9);
}

TEST(OntoTop, TheShippedClimbSucceedsAtFriction1_3_2_0And3_0) {
  // Issue 34, "more friction must never fail": the shipped scenario from the ground onto the top,
  // noise-free, at its success friction + 0.05 and well above it (about 2 s of wall time each).
  for (double f : {1.3, 2.0, 3.0}) {
    const RunJson r = default_at(f);
    EXPECT_TRUE(r["success"].get<bool>()) << "k_f " << f << ": " << r["failure_mode"] << " in " << r["failure_stage"]
                                          << " at " << r["failure_time_s"];
  }
}

/// The peak rate of the programmed joint targets (the trace's q0_* columns, differenced between
/// successive rows) per joint class, and where the largest was.
struct TargetRates {
  std::array<double, 3> peak{};
  std::string stage;
};
TargetRates target_rates(const std::string& csv) {
  std::ifstream in(csv);
  std::string line, cell;
  std::getline(in, line);
  std::vector<std::string> head;
  for (std::stringstream ss(line); std::getline(ss, cell, ',');) head.push_back(cell);
  const std::size_t q00 = std::size_t(std::find(head.begin(), head.end(), "q0_0") - head.begin());
  TargetRates out;
  double t_prev = 0;
  std::vector<double> prev;
  while (std::getline(in, line)) {
    std::vector<std::string> row;
    for (std::stringstream ss(line); std::getline(ss, cell, ',');) row.push_back(cell);
    if (row.size() < q00 + 18) continue;
    const double t = std::stod(row[0]);
    std::vector<double> q0(18);
    for (int j = 0; j < 18; ++j) q0[j] = std::stod(row[q00 + j]);
    if (!prev.empty() && t > t_prev)
      for (int j = 0; j < 18; ++j) {
        const double w = std::fabs(q0[j] - prev[j]) / (t - t_prev);
        if (w > out.peak[j % 3]) {
          out.peak[j % 3] = w;
          if (w >= *std::max_element(out.peak.begin(), out.peak.end())) out.stage = row[1];
        }
      }
    prev = q0;
    t_prev = t;
  }
  return out;
}

TEST(OntoTop, NoDriveIsAskedForMoreThan20RadPerSecondNorGivesMoreThan1_1UMaxOfShaftTorque) {
  // Leg 3's foot passes near its hip's alpha axis in onto_top.109, 129 and 144, where atan2 of the
  // foot's horizontal offset turned the target alpha at 111-243 rad/s and the drive answered with
  // up to 61.6 N*m against its 50 N*m U_max.  control.target_rate_max_rads (20) and
  // control.alpha_hold_radius_m (10 mm) keep every programmed target within 20 rad/s and the
  // shaft torques within 1.1 U_max of their class, noise-free at k_f 1.3, 2.0 and 3.0.  The
  // trace at every step (sim.dt_s 2 ms) gives the targets' rates.
  const std::string csv = ::testing::TempDir() + "onto_top_rates.csv";
  const std::array<double, 3> u_max = {50.0, 80.0, 50.0};
  for (double f : {1.3, 2.0, 3.0}) {
    std::vector<std::string> sets = {"contact.friction=" + std::to_string(f)};
    if (f == 2.0) sets.push_back("sim.trace_hz=500");
    const RunJson r = run_scenario({kPole, sets, 0, f == 2.0 ? csv : "", 0});
    ASSERT_TRUE(r["success"].get<bool>()) << f << ": " << r["failure_mode"] << " in " << r["failure_stage"];
    int k = 0;
    for (const char* c : {"alpha", "beta", "gamma"}) {
      EXPECT_LE(r["torque_peak_nm"][c].get<double>(), 1.1 * u_max[k]) << "k_f " << f << " " << c;
      ++k;
    }
    if (f != 2.0) continue;
    const TargetRates tr = target_rates(csv);
    for (int c = 0; c < 3; ++c) EXPECT_LE(tr.peak[c], 20.0 + 1e-6) << "class " << c << " (peak in " << tr.stage << ")";
    EXPECT_GT(tr.peak[0], 19.0) << tr.stage;  // the limit acts (alpha near its axis)
  }
}

TEST(OntoTop, TheDefaultIsReachableAndClearAndKeepsItsStandingFeetOnTheirSupports) {
  // The dry run of the whole manoeuvre: the onto-top stages and the hold.  Its tightest clearance is
  // 3 mm (onto_top.125-128: the thighs of legs 2/4/6 over the disc, with the body beside the rim).
  EXPECT_EQ(expect_clean_dry_run({}, 0.0025, 0.01, 1.0345), 146);  // onto_top.1..145 and the hold
}

}  // namespace
}  // namespace hexclimb

namespace hexclimb {
namespace {

// pole.start = "top": the run starts in the final stance the climb from the ground onto the top ends
// in (its body, its feet on the disc, their presses), settled.  The same scenario from the ground ends
// within the drift the climb hands over: measured 2.0 mm of the body (xy) and 3.7 mm of a foot at k_f
// 1.35; the bound here is 5 mm.  The joints start on the branch the climb ends on (within 0.008 rad).
TEST(OntoTop, AStartOnTheTopStandsWhereTheClimbFromTheGroundEndsWithinItsDrift) {
  const RunJson ground = run_scenario({kPole, {}, 0, "", 0});
  const RunJson top = run_scenario({kPole, {"pole.start=\"top\""}, 0, "", 0});
  ASSERT_TRUE(ground["success"].get<bool>()) << ground["failure_mode"] << " in " << ground["failure_stage"];
  ASSERT_TRUE(top["success"].get<bool>()) << top["failure_mode"] << " in " << top["failure_stage"];
  for (const char* k : {"x", "y", "z"})
    EXPECT_NEAR(top["body_final"][k].get<double>(), ground["body_final"][k].get<double>(), 0.005) << k;
  EXPECT_LT(top["sim_time_s"].get<double>(), 2.0);  // the settle and the hold only
  EXPECT_NEAR(top["final_contact_force_z_n"].get<double>(), 21.0 * 9.81, 0.02 * 21.0 * 9.81);
  // Also at the paper's k_f 1.0, which the climb itself does not reach: the top stance holds.
  EXPECT_TRUE(run_scenario({kPole, {"pole.start=\"top\"", "contact.friction=1.0"}, 0, "", 0})["success"].get<bool>());
}

TEST(OntoTop, AStartOnTheTopWithAGoalOnThePoleIsAnInputErrorNamingBothKeys) {
  for (const char* until : {"rim", "cycles"}) {
    std::string e;
    try {
      load_scenario(kPole, {"pole.start=\"top\"", std::string("pole.until=\"") + until + "\""});
    } catch (const InputError& x) {
      e = x.what();
    }
    EXPECT_NE(e.find("pole.start = \"top\""), std::string::npos) << e;
    EXPECT_NE(e.find(std::string("pole.until = \"") + until + "\""), std::string::npos) << e;
  }
}

}  // namespace
}  // namespace hexclimb
