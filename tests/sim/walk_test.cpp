// The walk manoeuvre and the run contract (determinism, bad input).
#include <cstdio>
#include <fstream>
#include <memory>

#include <gtest/gtest.h>

#include "tests/sim/pole_rim.hpp"

#include "experiments/run.hpp"
#include "core/sim/params.hpp"

using namespace hexclimb;

namespace {
const char* kWalk = "configs/scenarios/walk.toml";

std::string run_binary(const std::string& args) {
  const std::string cmd = std::string(HEXCLIMB_BINARY) + " " + args + " 2>&1";
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(cmd.c_str(), "r"), pclose);
  std::string out;
  char buf[4096];
  while (std::size_t n = fread(buf, 1, sizeof buf, pipe.get())) out.append(buf, n);
  return out;
}

std::string physical(const std::string& json_line) { return physical_part(RunJson::parse(json_line)).dump(); }

// A scenario file outside configs/: it names the robot file by absolute path.
std::string write_temp(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + name;
  std::string body = text;
  const auto nl = body.find('\n');
  body.insert(nl + 1, "robot_file = \"" HEXCLIMB_SOURCE_DIR "/configs/robot.toml\"\n");
  std::ofstream(path) << body;
  return path;
}
}  // namespace

TEST(Walk, DefaultScenarioWalksThreeMetres) {
  RunJson r = run_scenario({kWalk, {}, 0, "", 0});
  EXPECT_TRUE(r["success"].get<bool>()) << r["failure_mode"] << " " << r["failure_stage"];
  EXPECT_GE(r["body_final"]["x"].get<double>(), 3.0);
  EXPECT_TRUE(r["failure_mode"].is_null());
  for (const auto& e : r["events"]) EXPECT_NE(e["kind"], "collision");
}

TEST(Walk, SlipperyGroundMakesItFailBySlipOrFall) {
  RunJson r = run_scenario({kWalk, {"contact.friction=0.05"}, 0, "", 0});
  EXPECT_FALSE(r["success"].get<bool>());
  const std::string mode = r["failure_mode"].get<std::string>();
  EXPECT_TRUE(mode == "slip" || mode == "fall") << mode;
  EXPECT_GT(r["slip"]["total_m"].get<double>(), 0.02);
  EXPECT_EQ(r["params"]["contact.friction_ground"].get<double>(), 0.05);
}

TEST(Determinism, SameSeedSameBytesInProcessAndAcrossProcesses) {
  const std::vector<std::string> perturbed = {"walk.distance=1.0", "perturb.push.force_n=40", "perturb.push.duration_s=0.3",
                                              "perturb.push.dir=[0,0,0]", "perturb.noise.angle_rad=0.002", "perturb.noise.attitude_rad=0.005",
                                              "perturb.noise.rate_rads=0.02", "perturb.noise.attitude_rate_rads=0.01"};
  const std::string a = physical_part(run_scenario({kWalk, perturbed, 7, "", 0})).dump();
  const std::string b = physical_part(run_scenario({kWalk, perturbed, 7, "", 0})).dump();
  EXPECT_EQ(a, b);
  std::string sets;
  for (const auto& s : perturbed) sets += " --set " + s;
  const std::string c = physical(run_binary(std::string("sim ") + kWalk + sets + " --seed 7 --json"));
  const std::string d = physical(run_binary(std::string("sim ") + kWalk + sets + " --seed 7 --json"));
  EXPECT_EQ(c, d);
  EXPECT_EQ(a, c);
  // A different seed gives a physically different run.
  RunJson r7 = RunJson::parse(a), r8 = physical_part(run_scenario({kWalk, perturbed, 8, "", 0}));
  EXPECT_NE(r7["body_final"].dump(), r8["body_final"].dump());
  EXPECT_NE(r7["slip"].dump(), r8["slip"].dump());
  EXPECT_NE(r7["torque_peak_nm"].dump(), r8["torque_peak_nm"].dump());
}

TEST(BadInput, UnknownKeyIsAnErrorNamingTheKey) {
  try {
    run_scenario({kWalk, {"walk.stepp_length=0.2"}, 0, "", 0});
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("walk.stepp_length"), std::string::npos) << e.what();
  }
  const std::string path = write_temp("unknown_key.toml", "manoeuvre = \"walk\"\n[walk]\nspeed = 3\n");
  try {
    run_scenario({path, {}, 0, "", 0});
    FAIL() << "no error";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(path), std::string::npos) << msg;
    EXPECT_NE(msg.find("walk.speed"), std::string::npos) << msg;
  }
}

TEST(BadInput, NegativeFrictionIsAnErrorNamingKeyAndRange) {
  const std::string out = run_binary(std::string("sim ") + kWalk + " --set contact.friction=-0.3");
  EXPECT_NE(out.find("contact.friction"), std::string::npos) << out;
  EXPECT_NE(out.find("[0.0, 10.0]"), std::string::npos) << out;
  const std::string path = write_temp("neg_friction.toml", "manoeuvre = \"walk\"\n[contact]\nfriction_ground = -1.0\n");
  try {
    run_scenario({path, {}, 0, "", 0});
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("contact.friction_ground"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
}

TEST(BadInput, MalformedTomlNamesTheFileAndLine) {
  const std::string path = write_temp("malformed.toml", "manoeuvre = \"walk\"\n[walk\ndistance = 1\n");
  try {
    run_scenario({path, {}, 0, "", 0});
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(path + ":3"), std::string::npos) << e.what();
  }
  // The command line exits non-zero with the message on stderr.
  const std::string out = run_binary("sim " + path + "; echo rc=$?");
  EXPECT_NE(out.find("rc=2"), std::string::npos) << out;
}

TEST(BadInput, WrongTypeIsAnError) {
  try {
    run_scenario({kWalk, {"sim.max_steps=1.5"}, 0, "", 0});
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("sim.max_steps"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("integer"), std::string::npos) << e.what();
  }
}

TEST(Walk, BodyOnTheGroundIsACollisionNamingLinkAndObstacle) {
  // A body programmed 2 cm above the ground: its thighs (and box) touch it.
  RunJson r = run_scenario({kWalk, {"walk.body_height=0.02", "walk.foot_span=0.2"}, 0, "", 0});
  EXPECT_FALSE(r["success"].get<bool>());
  EXPECT_EQ(r["failure_mode"], "collision");
  const auto& e = r["events"].back();
  EXPECT_EQ(e["kind"], "collision");
  EXPECT_TRUE(e["link"] == "thigh" || e["link"] == "body") << e.dump();
  EXPECT_NE(e["detail"].get<std::string>().find("ground"), std::string::npos) << e["detail"];
}

TEST(Walk, LegsCrossingIsACollisionBetweenLegs) {
  // Steps too long for the leg spacing: a rear leg swings into the middle leg.
  RunJson r = run_scenario({kWalk, {"walk.step_length=0.6", "walk.distance=1.0"}, 0, "", 0});
  EXPECT_EQ(r["failure_mode"], "collision");
  EXPECT_FALSE(r["success"].get<bool>());
  bool legs = false;
  for (const auto& e : r["events"])
    if (e["kind"] == "collision" && e["detail"].get<std::string>().find("leg ") != std::string::npos) legs = true;
  EXPECT_TRUE(legs) << r["events"].dump();
}

TEST(ProgrammeCheck, DryRunAgreesWithTheDynamicsOnReachAndClearance) {
  // The default walk is reachable and clear everywhere ...
  for (const auto& row : check_scenario(kWalk, {}, 0.01)) {
    EXPECT_EQ(row.unreachable, 0) << row.stage;
    EXPECT_GT(row.min_clearance_m, 0.0) << row.stage << " " << row.closest;
  }
  // ... and too long a step is a leg-against-leg intersection already in the programme
  // (the simulation fails by the same collision, see LegsCrossingIsACollisionBetweenLegs).
  double worst = 1e9;
  std::string closest;
  for (const auto& row : check_scenario(kWalk, {"walk.step_length=0.6", "walk.distance=1.0"}, 0.01))
    if (row.min_clearance_m < worst) {
      worst = row.min_clearance_m;
      closest = row.closest;
    }
  EXPECT_LT(worst, 0.0);
  EXPECT_NE(closest.find("leg "), std::string::npos) << closest;
  // An unreachable programme is counted.
  int unreachable = 0;
  for (const auto& row : check_scenario(kWalk, {"walk.body_height=0.6"}, 0.01)) unreachable += row.unreachable;
  EXPECT_GT(unreachable, 0);
}

TEST(ProgrammeCheck, ReportsJointJumpsStopsAndATrace) {
  // The default walk moves every joint smoothly: at 10 ms samples no programmed angle
  // changes by more than a few degrees.
  for (const auto& row : check_scenario(kWalk, {}, 0.01)) EXPECT_LT(row.max_joint_jump_deg, 10.0) << row.stage;
  // A front foot stepping from outside the hip line onto the pole top under the body
  // flips the knee-up IK branch: the dry run reports it as a jump.
  const char* pole = "configs/scenarios/pole_climb.toml";
  const std::vector<std::string> top = seven_stages({"pole.until=\"top\"", "pole.start=\"pole\"", "pole.start_height=0.77",
                                                     "pole.top_front_x=0.15", "pole.top_front_y=0.05"});
  const std::string csv = ::testing::TempDir() + "check_trace.csv";
  double jump = 0;
  for (const auto& row : check_scenario(pole, top, 0.01, csv))
    if (row.stage == "onto_top.4") jump = row.max_joint_jump_deg;
  EXPECT_GT(jump, 90.0);
  std::ifstream in(csv);
  std::string header, line;
  ASSERT_TRUE(std::getline(in, header));
  EXPECT_EQ(header.rfind("t_s,stage,alpha1_deg", 0), 0u) << header;
  int rows = 0;
  while (std::getline(in, line)) ++rows;
  EXPECT_GT(rows, 1000);
}

TEST(ProgrammeCheck, FlagsStandingFeetOnTheirAlphaAxisAndFeetOffTheirSupport) {
  const char* pole = "configs/scenarios/pole_climb.toml";
  // The shipped programmes keep every standing foot's target clear of its hip's α axis and
  // every standing foot on its support.
  for (const char* sc : {kWalk, pole})
    for (const auto& row : check_scenario(sc, {}, 0.01)) {
      EXPECT_GT(row.min_axis_m, 0.01) << sc << " " << row.stage << " leg " << row.axis_leg;
      EXPECT_LT(row.max_support_gap_m, 0.001) << sc << " " << row.stage << " leg " << row.gap_leg;
    }
  // The first nine stages of an earlier design of the turn in place on the pole's side (a removed record):
  // the body's yaw carries leg 5's hip over its foot, whose pressed target passes within a
  // millimetre of the α axis in onto_top.9; the dynamics then swing α5 round and its thigh
  // hits the pole (measured 2026-12-16).
  const std::string turn =
      "pole.top_plan=side 6 -0.040 15.0; side 4 -0.240 10.0; side 2 -0.600 5.0; body -0.3150 -0.3445 0 yaw -5.000; "
      "body -0.3150 -0.3567 0 yaw -10.000; body -0.3150 -0.3618 0 yaw -12.500; side 1 -0.720 30.0; side 2 -0.260 10.0; "
      "body -0.3150 -0.3664 0 yaw -15.000";
  bool seen = false;
  for (const auto& row : check_scenario(pole, seven_stages({"pole.until=\"top\"", "pole.top_rearrange=false", turn}), 0.01))
    if (row.stage == "onto_top.9") {
      seen = true;
      EXPECT_LT(row.min_axis_m, 0.002);
      EXPECT_EQ(row.axis_leg, 5);
    }
  EXPECT_TRUE(seen);
  // Front feet programmed onto the top beyond its rim stand on nothing.
  double gap = 0;
  int leg = 0;
  for (const auto& row : check_scenario(pole, seven_stages({"pole.until=\"top\"", "pole.start=\"pole\"", "pole.start_height=0.77",
                                                            "pole.top_front_y=0.235"}), 0.01))
    if (row.stage == "hold") {
      gap = row.max_support_gap_m;
      leg = row.gap_leg;
    }
  // The ball's centre is ρ = 15 mm above the top's plane, nearest to the rim's edge.
  EXPECT_NEAR(gap, std::hypot(std::hypot(0.147, 0.235) - 0.24, 0.015) - 0.015, 1e-4);
  EXPECT_EQ(leg, 5);
}
