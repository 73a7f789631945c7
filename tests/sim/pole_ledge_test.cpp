// pole_ledge (SPEC §6.3): the ledge scenario, its variant rule and input errors, and the side
// variant in the dynamics.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <string>

#include "core/sim/params.hpp"
#include "experiments/run.hpp"
#include "experiments/runner/sweep_spec.hpp"
#include "experiments/scenario.hpp"
#include "tests/sim/friction_failure.hpp"

using namespace hexclimb;

namespace {
const char* kLedge = "configs/scenarios/pole_ledge.toml";

std::string input_error(const std::vector<std::string>& overrides) {
  try {
    load_scenario(kLedge, overrides);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }
}  // namespace

TEST(PoleLedge, TheLedgeStandsAgainstThePoleCentredOnItAndDeltaSetsItsHeight) {
  const LoadedScenario sc = load_scenario(kLedge, {"ledge.delta_a=1.5"});
  const Obstacle *pole = nullptr, *ledge = nullptr;
  for (const Obstacle& o : sc.model.obstacles) {
    if (o.name == "pole") pole = &o;
    if (o.name == "ledge") ledge = &o;
  }
  ASSERT_TRUE(pole && ledge);
  const double a = sc.model.robot.p.a;
  EXPECT_DOUBLE_EQ(pole->size.z(), 3 * a);                                    // the pole: 3a
  EXPECT_NEAR(ledge->size.z(), 3 * a - 1.5 * a, 1e-12);                       // h_ledge = h_pole - delta_a a
  EXPECT_NEAR(ledge->centre.x() - ledge->size.x() / 2, pole->centre.x() + pole->size.x(), 1e-12);  // near wall tangent to the pole
  EXPECT_DOUBLE_EQ(ledge->centre.y(), pole->centre.y());
  EXPECT_DOUBLE_EQ(ledge->size.x(), 2 * a);
  EXPECT_DOUBLE_EQ(ledge->size.y(), 2 * a);
  ASSERT_TRUE(sc.model.ledge.has_value());
  EXPECT_NEAR(sc.model.ledge->delta_a, 1.5, 1e-12);
  EXPECT_EQ(sc.model.ledge->variant, "side");
}

TEST(PoleLedge, InputErrorsNameTheKeyAndTheLimit) {
  // Too low: a ledge below a - 1 mm, by either key.
  std::string e = input_error({"ledge.height=0.5"});
  EXPECT_TRUE(contains(e, "ledge.height") && contains(e, "0.599")) << e;
  e = input_error({"ledge.delta_a=2.2"});
  EXPECT_TRUE(contains(e, "ledge.delta_a") && contains(e, "0.599")) << e;
  // delta/a = 2.0 with the default pole gives exactly a: accepted.
  EXPECT_EQ(input_error({"ledge.delta_a=2.0"}), "");
  // Both keys.
  e = input_error({"ledge.height=0.9", "ledge.delta_a=1.5"});
  EXPECT_TRUE(contains(e, "ledge.height") && contains(e, "ledge.delta_a") && contains(e, "both")) << e;
  // The variant rule: below the side limit (1.388) auto chooses tilt within its measured reach (0.48),
  // and no variant between that and 1.388 (not an input error: the outcome `unreachable` at `variant`).
  EXPECT_EQ(input_error({"ledge.delta_a=1.0"}), "");
  EXPECT_EQ(load_scenario(kLedge, {"ledge.delta_a=0.2"}).model.ledge->variant, "tilt");
  EXPECT_EQ(load_scenario(kLedge, {"ledge.delta_a=1.0"}).model.ledge->variant, "none");
  EXPECT_EQ(load_scenario(kLedge, {"ledge.delta_a=0.6", "pole.start=\"top\""}).model.ledge->variant, "none");
  EXPECT_EQ(load_scenario(kLedge, {"ledge.delta_a=0.6", "pole.start=\"top\"", "ledge.rule=\"bypass\""}).model.ledge->variant, "tilt");
  // The thresholds are keys, with their ranges.
  e = input_error({"ledge.rule=\"loose\""});
  EXPECT_TRUE(contains(e, "ledge.rule") && contains(e, "bypass")) << e;
  EXPECT_EQ(input_error({"ledge.delta_a=1.39", "ledge.variant=\"side\""}), "");
  // The side variant climbs from the ground: forced with a start on the top it is an input error naming
  // both keys; auto from the top does not pick it (no variant serves 1.5 from there).
  e = input_error({"ledge.delta_a=1.5", "pole.start=\"top\"", "ledge.variant=\"side\""});
  EXPECT_TRUE(contains(e, "ledge.variant = side") && contains(e, "pole.start = \"top\"")) << e;
  EXPECT_EQ(input_error({"ledge.delta_a=1.5", "pole.start=\"top\""}), "");
  EXPECT_EQ(load_scenario(kLedge, {"ledge.delta_a=1.5", "pole.start=\"top\""}).model.ledge->variant, "none");
  // No room on the ledge for the turn.
  e = input_error({"ledge.depth=0.8"});
  EXPECT_TRUE(contains(e, "ledge.depth")) << e;
}

TEST(PoleLedge, SideVariantAtDeltaOnePointFiveSucceedsAtFrictionOneWithoutTouchingThePolesTop) {
  const std::string trace = ::testing::TempDir() + "pole_ledge_side.csv";
  RunJson r = run_scenario({kLedge, {"ledge.delta_a=1.5", "contact.friction=1.0"}, 0, trace, 0});
  ASSERT_TRUE(r["success"].get<bool>()) << r["failure_mode"] << " " << r["failure_stage"] << " " << r["failure_time_s"];
  EXPECT_EQ(r["ledge"]["variant"].get<std::string>(), "side");
  EXPECT_NEAR(r["ledge"]["delta_a"].get<double>(), 1.5, 1e-12);
  for (const char* s : {"traverse.1", "traverse.12", "descent.1", "descent.hold", "descent.7", "back.1", "turn.1", "hold"})
    EXPECT_TRUE(r["stage_torque_peak_norm"].contains(s)) << s;
  // All the weight on the ledge at the end.
  EXPECT_NEAR(r["final_contact_force_z_n"].get<double>(), 21.0 * 9.81, 0.02 * 21.0 * 9.81);
  // No foot ever stands on the pole's top: the trace's surface columns.
  std::ifstream in(trace);
  std::string line;
  std::getline(in, line);
  int rows = 0;
  while (std::getline(in, line)) {
    ++rows;
    ASSERT_FALSE(contains(line, "pole.top")) << line.substr(0, 40);
  }
  EXPECT_GT(rows, 1000);
  std::remove(trace.c_str());
}

TEST(PoleLedge, SideVariantAtItsStaticBoundLessFiveHundredthsFailsBySlipOrFall) {
  // Every stance of the default side programme needs mu* <= 0.85 (the traverse binds: 0.577).
  RunJson first = run_scenario({kLedge, {"ledge.delta_a=1.5", "sim.max_steps=1"}, 0, "", 0});
  const double bound = first["statics"]["min_friction"].get<double>();
  EXPECT_LE(bound, 0.85);
  EXPECT_GT(bound, 0.3);
  // Below the bound the feet slide together in the climb's first cycle, and the body meets the pole
  // while they slide (tests/sim/friction_failure.hpp): a friction failure, recorded as the collision
  // it ends in.
  RunJson r = run_scenario({kLedge, {"ledge.delta_a=1.5", "contact.friction=" + std::to_string(bound - 0.05)}, 0, "", 0});
  EXPECT_EQ(test::friction_failure_why_not(r), "");
}

TEST(PoleLedge, WithoutTheTouchDownSearchTheLandingLatchStillPutsEveryFootOnTheLedge) {
  // Leg odometry drifts on the pole (stance feet creep; the body ends some centimetres above
  // its programme), so the first landings on the ledge search for it.  Without the search, a
  // rear foot landing on the ledge is sensed, through the drifted odometry, farther than
  // control.relatch_max_gap_m from every surface.  Under the old latch rule it kept its lift-off
  // point on the pole as its stand: the descent failed (measured: the front pair on the ledge,
  // legs 3-6 on the pole's side, a front foot sliding in descent.hold).  The landing latch of
  // issue 34 stands such a foot where it is sensed and takes its gap to the ledge along the
  // ledge's normal as the odometry's error (FootLatch::shift), as the search does: every foot
  // ends on the ledge top with the search or without it.
  auto surface_of = [](const RunJson& run, int leg) {
    for (const auto& c : run["final_contacts"])
      if (c["leg"].get<int>() == leg) return c["surface"].get<std::string>();
    return std::string("none");
  };
  for (const char* search : {"ledge.search_m=0", "ledge.search_m=0.06"}) {
    RunJson r = run_scenario({kLedge, {"ledge.delta_a=1.5", search}, 0, "", 0});
    ASSERT_TRUE(r["success"].get<bool>()) << search << ": " << r["failure_mode"] << " in " << r["failure_stage"];
    for (int leg = 1; leg <= kLegs; ++leg) EXPECT_EQ(surface_of(r, leg), "ledge.top") << search << ", leg " << leg;
  }
}

namespace {
RunJson ledge_run(const std::vector<std::string>& sets) { return run_scenario({kLedge, sets, 0, "", 0}); }
}  // namespace

// A variant forced outside its region is the outcome `unreachable` at stage `variant`, at time 0, with
// the rule in its detail (SPEC §7): side below 1.388, level with the ledge below the top or beyond its
// measured reach (0.08a above it), tilt with it above or beyond its reach (0.48a below).  auto picks
// side at 1.5, level from 0.08a above the top to level with it, and no variant in the gap between
// tilt's reach and side's rule, nor above level's reach.
TEST(PoleLedge, AForcedVariantOutsideItsRegionIsUnreachableAtStageVariantWithTheRule) {
  struct Case {
    const char* delta_a;
    const char* variant;
    const char* says;
  };
  for (const Case& c : {Case{"1.2", "side", "is too small"}, Case{"0.6", "level", "below the pole's top"},
                        Case{"-0.3", "tilt", "above the pole's top"}, Case{"0.6", "tilt", "beyond tilt's reach"},
                        Case{"-0.3", "level", "beyond level's reach"}, Case{"0.8", "auto", "no variant serves"},
                        Case{"-0.2", "auto", "no variant serves"}}) {
    const RunJson r = ledge_run({std::string("ledge.delta_a=") + c.delta_a, std::string("ledge.variant=\"") + c.variant + "\""});
    EXPECT_FALSE(r["success"].get<bool>()) << c.variant;
    EXPECT_EQ(r["failure_mode"], "unreachable") << c.variant;
    EXPECT_EQ(r["failure_stage"], "variant") << c.variant;
    EXPECT_EQ(r["failure_time_s"].get<double>(), 0.0) << c.variant;
    EXPECT_EQ(r["ledge"]["variant"].get<std::string>(), c.variant == std::string("auto") ? "none" : c.variant);
    const std::string detail = r["events"].back()["detail"].get<std::string>();
    EXPECT_TRUE(contains(detail, c.says) && contains(detail, "delta/a >= 1.388") && contains(detail, "ledge.tilt_reach_a = 0.48"))
        << detail;
  }
  EXPECT_EQ(load_scenario(kLedge, {"ledge.delta_a=1.5"}).model.ledge->variant, "side");
  EXPECT_EQ(load_scenario(kLedge, {"ledge.delta_a=-0.08", "pole.start=\"top\""}).model.ledge->variant, "level");
  EXPECT_EQ(load_scenario(kLedge, {"ledge.delta_a=0", "pole.start=\"top\""}).model.ledge->variant, "level");
  EXPECT_EQ(load_scenario(kLedge, {"ledge.delta_a=0.25", "pole.start=\"top\""}).model.ledge->variant, "tilt");
}

// Each variant runs at its own documented step, scheme and presses where the scenario and --set leave
// them unset, and the run's parameters hold the values it ran with; a --set still wins.
TEST(PoleLedge, EachVariantRunsAtItsOwnDefaultsAndTheRunStoresThem) {
  const LoadedScenario side = load_scenario(kLedge, {"ledge.delta_a=1.5"});
  EXPECT_EQ(side.params.string("sim.scheme"), "implicit");
  EXPECT_EQ(side.params.real("sim.dt_s"), 0.002);
  EXPECT_EQ(side.params.real("control.stance_press_share"), 0.7);
  EXPECT_EQ(side.model.sim.dt_s, 0.002);
  const LoadedScenario side_given = load_scenario(kLedge, {"ledge.delta_a=1.5", "sim.scheme=\"explicit\"", "sim.dt_s=0.001"});
  EXPECT_EQ(side_given.params.string("sim.scheme"), "explicit");
  EXPECT_EQ(side_given.model.sim.dt_s, 0.001);
  const LoadedScenario level = load_scenario(kLedge, {"ledge.delta_a=0", "pole.start=\"top\""});
  EXPECT_EQ(level.params.string("sim.scheme"), "implicit");
  EXPECT_EQ(level.params.real("sim.dt_s"), 0.002);
  EXPECT_EQ(level.params.real("control.stance_press_share"), 1.0);
  EXPECT_EQ(level.params.real("control.stance_press_min_n"), 15.0);
  EXPECT_EQ(level.model.sim.dt_s, 0.002);
  const LoadedScenario given = load_scenario(kLedge, {"ledge.delta_a=0", "pole.start=\"top\"", "sim.scheme=\"explicit\"", "sim.dt_s=0.0005"});
  EXPECT_EQ(given.params.string("sim.scheme"), "explicit");
  EXPECT_EQ(given.model.sim.dt_s, 0.0005);
}

// The level variant (the ledge top level with the pole's top, delta 0), from the top: the dry run of the
// crossing, the turn and the hold is clean (every pose reachable, no joint past a stop, every link 10 mm
// clear, no IK jump over 20 deg, standing feet on their supports), and in the dynamics it succeeds at the
// paper's k_f 1.0: six feet on the ledge top, the weight on them, heading away from the pole, by level.
TEST(PoleLedge, LevelVariantFromTheTopAtDeltaZeroIsCleanAndSucceedsAtFrictionOne) {
  const std::vector<std::string> sets = {"ledge.delta_a=0", "pole.start=\"top\"", "contact.friction=1.0"};
  int stages = 0;
  for (const auto& row : check_scenario(kLedge, sets, 0.01)) {
    ++stages;
    EXPECT_EQ(row.unreachable, 0) << row.stage;
    EXPECT_EQ(row.joint_limit, 0) << row.stage;
    EXPECT_GE(row.min_clearance_m, 0.01) << row.stage << " " << row.closest;
    EXPECT_LT(row.max_support_gap_m, 0.001) << row.stage << " leg " << row.gap_leg;
    EXPECT_LT(row.max_joint_jump_deg, 20.0) << row.stage;
  }
  EXPECT_GT(stages, 60);
  const RunJson r = ledge_run(sets);
  ASSERT_TRUE(r["success"].get<bool>()) << r["failure_mode"] << " in " << r["failure_stage"] << " at " << r["failure_time_s"];
  EXPECT_EQ(r["ledge"]["variant"].get<std::string>(), "level");
  EXPECT_NEAR(r["final_contact_force_z_n"].get<double>(), 21.0 * 9.81, 0.02 * 21.0 * 9.81);
  EXPECT_TRUE(r["stage_torque_peak_norm"].contains("level.1"));
  EXPECT_TRUE(r["stage_torque_peak_norm"].contains("turn.1"));
}

// The level variant from the ground: the whole climb onto the top of the 3a pole (pole_climb's plan,
// from its file), then the crossing, at the climb's threshold + 0.1.  The 3a climb reaches the top from
// k_f 1.25 as the 2a one does; its first step onto the top searches for the top (pole.top_search_m):
// before the implicit step's sliding anchor was corrected the body stood 12 mm below its programme
// at the rim after the longer climb (3 mm on 2a), and without the search a foot slipped in
// onto_top.17-25 up to k_f 1.7.
TEST(PoleLedge, LevelVariantFromTheGroundAtDeltaZeroClimbsOntoTheTopAndCrossesAtFriction1_35) {
  const RunJson r = ledge_run({"ledge.delta_a=0", "contact.friction=1.35"});
  ASSERT_TRUE(r["success"].get<bool>()) << r["failure_mode"] << " in " << r["failure_stage"] << " at " << r["failure_time_s"];
  // Without the search the 3a climb slipped onto the top while the implicit step's sliding anchor
  // followed the foot (docs/physics.md): most of the odometry's drift was that numerical creep.  Now
  // it reaches the ledge without the search too, as the explicit scheme at 0.25 ms does (measured
  // 2026-12-25, 301.24 s simulated); the search stays for the drift that remains.
  const RunJson without = ledge_run({"ledge.delta_a=0", "contact.friction=1.35", "pole.top_search_m=0"});
  EXPECT_TRUE(without["success"].get<bool>()) << without["failure_mode"] << " in " << without["failure_stage"];
  EXPECT_EQ(r["ledge"]["variant"].get<std::string>(), "level");
  EXPECT_TRUE(r["stage_torque_peak_norm"].contains("onto_top.145"));
  EXPECT_TRUE(r["stage_torque_peak_norm"].contains("level.1"));
  EXPECT_NEAR(r["final_contact_force_z_n"].get<double>(), 21.0 * 9.81, 0.02 * 21.0 * 9.81);
}

// How high above the top the level variant reaches from the shipped top stance: 0.08a (4.8 cm) succeeds;
// at 0.1a the top stance itself puts leg 4's shank into the ledge's wall (its foot stands 23 mm inside the
// rim), so the run ends in a collision at once.  The paper reaches 0.35a with its own top stance.
TEST(PoleLedge, LevelVariantReachesALedgeEightHundredthsOfABodyLengthAboveTheTopAndNoHigher) {
  const RunJson ok = ledge_run({"ledge.delta_a=-0.08", "pole.start=\"top\"", "contact.friction=1.0"});
  EXPECT_TRUE(ok["success"].get<bool>()) << ok["failure_mode"] << " in " << ok["failure_stage"];
  const RunJson high = ledge_run({"ledge.delta_a=-0.1", "pole.start=\"top\"", "contact.friction=1.0", "ledge.variant=\"level\"",
                                  "ledge.rule=\"bypass\""});
  EXPECT_EQ(high["failure_mode"], "collision");
  EXPECT_EQ(high["failure_stage"], "settle");
  const std::string detail = high["events"].back()["detail"].get<std::string>();
  EXPECT_EQ(high["events"].back()["leg"].get<int>(), 4) << detail;
  EXPECT_TRUE(contains(detail, "ledge")) << detail;
}

// The tilt variant from the top (core/stages/tilt_descent.hpp): the turn on the disc, the nose-down
// pitch, the wave down onto the ledge.  At delta/a 0.1 and 0.2 every stage is reachable, inside the
// stops and clear by 7 mm (the law places feet with 10 mm, keeps them while 7 mm remain), every stance is
// statically feasible, and the run succeeds at k_f 1.0 on the ledge top, heading away from the pole,
// in the tripod stance.
TEST(PoleLedge, TiltVariantFromTheTopAtShallowLedgesIsCleanAndSucceedsAtFrictionOne) {
  for (const char* delta : {"0.1", "0.2"}) {
    const std::vector<std::string> sets = {std::string("ledge.delta_a=") + delta, "pole.start=\"top\"", "contact.friction=1.0"};
    CheckStep step;
    int stages = 0;
    for (const auto& row : check_scenario(kLedge, sets, 0.01, "", &step)) {
      ++stages;
      EXPECT_EQ(row.unreachable, 0) << delta << " " << row.stage;
      EXPECT_EQ(row.joint_limit, 0) << delta << " " << row.stage;
      EXPECT_GE(row.min_clearance_m, 0.007) << delta << " " << row.stage << " " << row.closest;
      EXPECT_LT(row.max_joint_jump_deg, 20.0) << delta << " " << row.stage;
      if (!std::isnan(row.min_friction)) {
        EXPECT_LT(row.min_friction, 0.85) << delta << " " << row.stage;
      }
    }
    EXPECT_EQ(step.unbuildable, "") << delta;
    EXPECT_GT(stages, 120) << delta;
    const RunJson r = ledge_run(sets);
    ASSERT_TRUE(r["success"].get<bool>()) << delta << ": " << r["failure_mode"] << " in " << r["failure_stage"] << " at "
                                          << r["failure_time_s"];
    EXPECT_EQ(r["ledge"]["variant"].get<std::string>(), "tilt");
    EXPECT_NEAR(r["final_contact_force_z_n"].get<double>(), 21.0 * 9.81, 0.02 * 21.0 * 9.81) << delta;
    EXPECT_TRUE(r["stage_torque_peak_norm"].contains("tilt.turn.1")) << delta;
    EXPECT_TRUE(r["stage_torque_peak_norm"].contains("tilt.pitch")) << delta;
  }
}

// At the paper's Fig. 8 depth (delta/a 0.6) the disc leaves a rear foot no room before the ledge is
// in its reach; the law's second set of choices stands it on the pole's face above the ledge (the
// paper's feet "resting against the pole"), and the run succeeds from the top at k_f 1.0.  Without
// face footholds (none within 0 deg of the ledge's direction: the wall covers the face there) the
// programme cannot be built.
TEST(PoleLedge, TiltVariantAtThePapersSixTenthsStandsAFootOnThePolesFaceAndSucceedsAtFrictionOne) {
  const std::vector<std::string> sets = {"ledge.delta_a=0.6", "pole.start=\"top\"", "ledge.variant=\"tilt\"", "ledge.rule=\"bypass\""};
  std::vector<std::string> at_one = sets;
  at_one.push_back("contact.friction=1.0");
  const RunJson r = ledge_run(at_one);
  ASSERT_TRUE(r["success"].get<bool>()) << r["failure_mode"] << " in " << r["failure_stage"] << " at " << r["failure_time_s"];
  EXPECT_EQ(r["ledge"]["variant"].get<std::string>(), "tilt");
  EXPECT_NEAR(r["final_contact_force_z_n"].get<double>(), 21.0 * 9.81, 0.02 * 21.0 * 9.81);
  std::vector<std::string> no_face = sets;
  no_face.push_back("ledge.tilt_face_half_deg=0");
  CheckStep step;
  check_scenario(kLedge, no_face, 0.01, "", &step);
  EXPECT_TRUE(contains(step.unbuildable, "tilt")) << step.unbuildable;
}

// Where the law finds no way on, the programme is not built and the run is `unreachable` at stage
// `tilt`, at time 0, naming the constraint: at delta/a 0.7 a leg can stand neither on the disc, nor
// on the pole's face, nor on a ledge foothold it reaches, and the others cannot hold the body without it.
TEST(PoleLedge, TiltVariantBeyondItsReachIsUnreachableAtStageTiltNamingTheConstraint) {
  const RunJson r = ledge_run({"ledge.delta_a=0.7", "pole.start=\"top\"", "contact.friction=1.0", "ledge.variant=\"tilt\"",
                               "ledge.rule=\"bypass\""});
  EXPECT_FALSE(r["success"].get<bool>());
  EXPECT_EQ(r["failure_mode"], "unreachable");
  EXPECT_EQ(r["failure_stage"], "tilt");
  EXPECT_EQ(r["failure_time_s"].get<double>(), 0.0);
  EXPECT_EQ(r["ledge"]["variant"].get<std::string>(), "tilt");
  const std::string detail = r["events"].back()["detail"].get<std::string>();
  EXPECT_TRUE(contains(detail, "centre of mass") || contains(detail, "finds no foothold")) << detail;
  CheckStep step;
  check_scenario(kLedge, {"ledge.delta_a=0.7", "pole.start=\"top\"", "ledge.variant=\"tilt\"", "ledge.rule=\"bypass\""}, 0.01, "", &step);
  EXPECT_TRUE(contains(step.unbuildable, "tilt")) << step.unbuildable;
}

// Each variant's reach is measured past the rule (ledge.rule = "bypass", scripts/ledge_reach.py) and the
// rule's thresholds are those limits.  Just inside them a run succeeds with the rule bypassed (tilt at
// 0.40a below the top on the disc alone, 0.44a and 0.48a with rear feet on the pole's face; level at
// 0.08a above it: LevelVariantReaches... above); just outside, no friction up to 2.0 succeeds, and the
// run fails on the robot's own constraints, never by the rule: at 0.49a no choice of the law is clean
// and the first it builds collides; from 0.7a the tilt law finds no way on at any of its line ends and
// cuts, with or without the face; level from 0.1a above the top collides at once (the top stance's
// leg 4 shank).  Not every ledge beyond tilt's contiguous reach fails: 0.6a succeeds (the paper's
// Fig. 8, TiltVariantAtThePapersSixTenths... above), 0.5-0.58a and 0.62-0.65a do not.
TEST(PoleLedge, BeyondEachVariantsMeasuredReachNoFrictionUpToTwoSucceedsWithTheRuleBypassed) {
  const std::vector<std::string> top = {"pole.start=\"top\"", "ledge.rule=\"bypass\""};
  auto run = [&](const std::string& variant, const std::string& delta, const std::string& kf) {
    std::vector<std::string> sets = top;
    sets.push_back("ledge.variant=\"" + variant + "\"");
    sets.push_back("ledge.delta_a=" + delta);
    sets.push_back("contact.friction=" + kf);
    return ledge_run(sets);
  };
  const RunJson inside = run("tilt", "0.4", "1.0");
  EXPECT_TRUE(inside["success"].get<bool>()) << inside["failure_mode"] << " in " << inside["failure_stage"];
  for (const char* delta : {"0.44", "0.48"}) {
    const RunJson face = run("tilt", delta, "1.0");
    EXPECT_TRUE(face["success"].get<bool>()) << delta << ": " << face["failure_mode"] << " in " << face["failure_stage"];
  }
  for (const char* kf : {"0.6", "2.0"}) {
    const RunJson r = run("tilt", "0.49", kf);
    EXPECT_FALSE(r["success"].get<bool>()) << "tilt k_f " << kf;
    EXPECT_EQ(r["failure_mode"], "collision") << "tilt k_f " << kf;
    EXPECT_TRUE(r["failure_stage"].get<std::string>().rfind("tilt.", 0) == 0) << "tilt k_f " << kf << ": " << r["failure_stage"];
    const RunJson level = run("level", "-0.1", kf);
    EXPECT_FALSE(level["success"].get<bool>()) << "level k_f " << kf;
    EXPECT_EQ(level["failure_mode"], "collision") << "level k_f " << kf;
  }
  for (const char* delta : {"0.7", "1.0"}) {  // not built: the outcome does not depend on the friction
    const RunJson r = run("tilt", delta, "2.0");
    EXPECT_FALSE(r["success"].get<bool>()) << "tilt " << delta;
    EXPECT_EQ(r["failure_mode"], "unreachable") << "tilt " << delta;
    EXPECT_EQ(r["failure_stage"], "tilt") << "tilt " << delta;
  }
}

// The demo (`make demo`) is the pole -> ledge map: its sweep file covers delta/a from at most -0.2 to
// at least 1.5 with the rule in force (variant auto), so every variant's region is in it, and at one
// delta/a inside each region the rule picks that variant: level above the top, tilt below it, side
// from 1.388.
TEST(PoleLedge, TheDemoMapCoversEveryVariantsRegionAndTheRulePicksEachInside) {
  const runner::SweepSpec demo = runner::load_sweep_file("configs/sweeps/demo.toml");
  EXPECT_NE(demo.scenario.find("pole_ledge.toml"), std::string::npos) << demo.scenario;
  EXPECT_NE(std::find(demo.fixed_overrides.begin(), demo.fixed_overrides.end(), "ledge.variant=\"auto\""),
            demo.fixed_overrides.end());
  double lo = 1e9, hi = -1e9;
  std::vector<double> deltas;
  for (const auto& ax : demo.grid)
    if (ax.key == "ledge.delta_a")
      for (const auto& v : ax.values) deltas.push_back(std::get<double>(v));
  ASSERT_FALSE(deltas.empty());
  for (double d : deltas) lo = std::min(lo, d), hi = std::max(hi, d);
  EXPECT_LE(lo, -0.2);
  EXPECT_GE(hi, 1.5);
  std::map<std::string, int> picked;
  for (double d : deltas)
    ++picked[load_scenario(kLedge, {"ledge.delta_a=" + format_double(d)}).model.ledge->variant];
  EXPECT_GE(picked["level"], 2);
  EXPECT_GE(picked["tilt"], 2);
  EXPECT_GE(picked["side"], 2);
  EXPECT_EQ(load_scenario(kLedge, {"ledge.delta_a=-0.05"}).model.ledge->variant, "level");
  EXPECT_EQ(load_scenario(kLedge, {"ledge.delta_a=0.1"}).model.ledge->variant, "tilt");
  EXPECT_EQ(load_scenario(kLedge, {"ledge.delta_a=1.5"}).model.ledge->variant, "side");
}

// A run started on the top (pole.start = "top": the shipped final top stance, settled, its odometry
// at the programmed pose) is the same manoeuvre as the one climbed to it from the ground: at delta/a
// 0.2 and k_f 1.3 (the climb onto the 3a pole's top needs 1.3) both succeed by tilt, and their final
// body positions agree within 5 mm.  Measured 2026-12-26: the climb hands the tilt over 0.1/0.5/0.5 mm
// (x/y/z) off its programmed top pose, and the final positions differ by 1.1 mm (x), 0.7 mm (y),
// < 0.1 mm (z).  What it catches: a run whose sensed pose and true pose part (drift handed over, a
// latch gone wrong) ends off the other.  What it does not: a top start moved with its programme (body
// and feet 1 cm over, tried 2026-12-26) still ends within 5 mm, since the tilt's goal on the ledge is a
// law of the geometry, not of where the run started.
TEST(PoleLedge, TiltFromTheTopEndsWhereTheSameTiltClimbedFromTheGroundEnds) {
  auto run = [](const char* start) {
    return ledge_run({"ledge.delta_a=0.2", "ledge.variant=\"tilt\"", "contact.friction=1.3", std::string("pole.start=\"") + start + "\""});
  };
  const RunJson top = run("top"), ground = run("ground");
  ASSERT_TRUE(top["success"].get<bool>()) << top["failure_mode"] << " in " << top["failure_stage"];
  ASSERT_TRUE(ground["success"].get<bool>()) << ground["failure_mode"] << " in " << ground["failure_stage"];
  EXPECT_GT(ground["sim_time_s"].get<double>(), top["sim_time_s"].get<double>() + 200) << "the ground run climbs first";
  for (const char* k : {"x", "y", "z"})
    EXPECT_NEAR(top["body_final"][k].get<double>(), ground["body_final"][k].get<double>(), 0.005) << k;
}

// Every tilt transfer meets its support along the normal (a chord window of 0.15): at delta/a 0.36 a
// swing from one ledge point to the next otherwise touches down early, ahead of its foothold, and the
// rest of its chord drags the foot 5 cm back over the ledge (F_t 120-160 N): the run slipped in
// tilt.94/95 at every friction.  With the window it succeeds at k_f 0.7-1.0 (still not at 2.0, 3.0).
TEST(PoleLedge, TiltLandingsMeetTheirSupportAlongTheNormalSoTheLedgeAt036Succeeds) {
  const RunJson r = ledge_run({"ledge.delta_a=0.36", "pole.start=\"top\"", "ledge.variant=\"tilt\"", "contact.friction=1.0"});
  EXPECT_TRUE(r["success"].get<bool>()) << r["failure_mode"] << " in " << r["failure_stage"] << " at " << r["failure_time_s"];
}
