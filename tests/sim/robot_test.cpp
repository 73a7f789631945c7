// Whole-robot physics facts: Bullet's kinematics agree with ours, a standing
// robot carries its weight, a passive leg conserves energy, drives stay within U_max.
#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/kinematics/robot_points.hpp"
#include "core/physics/multibody.hpp"
#include "core/sim/simulate.hpp"
#include "experiments/scenario.hpp"
#include "tests/physics/test_robot.hpp"

using namespace hexclimb;

namespace {
const char* kWalk = "configs/scenarios/walk.toml";
}

TEST(Multibody, BulletFeetMatchLegForwardKinematics) {
  RobotModel model{RobotParams{}};
  Multibody mb(model);
  test::pose_generally(mb);
  const std::array<double, kJoints> q = test::general_joint_angles();
  for (int leg = 0; leg < kLegs; ++leg) {
    const Eigen::Vector3d ql(q[3 * leg], q[3 * leg + 1], q[3 * leg + 2]);
    const LegPoints lp = leg_points(model, mb.base(), leg, ql, Eigen::Vector3d::Zero());
    const Eigen::Vector3d tip = mb.link_point_world(3 * leg + 2, mb.shank_tip_local(leg));
    EXPECT_LT((tip - lp.world_p_foot).norm(), 1e-12) << "leg " << leg + 1;
    const Eigen::Vector3d knee = mb.link_point_world(3 * leg + 1, Eigen::Vector3d(0, model.side[leg] * model.p.l1 / 2, 0));
    EXPECT_LT((knee - lp.world_p_knee).norm(), 1e-12);
  }
}

TEST(Multibody, PassiveLegPendulumConservesEnergy) {
  RobotModel model{RobotParams{}};
  Multibody mb(model, /*fixed_base=*/true);
  BaseState b{Eigen::Vector3d(0, 0, 1.0), Eigen::Quaterniond::Identity(), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  std::array<double, kJoints> q{}, qd{};
  q[1] = 0.8;   // leg 1 thigh raised
  q[2] = 0.5;
  qd[0] = 1.0;  // and its plane swinging
  q[10] = -0.3;
  q[11] = 1.2;
  mb.set_state(b, q, qd);
  const double e0 = mb.energy();
  double lo = e0, hi = e0, swing = 0;
  // Bullet's integrator is semi-implicit Euler: its energy error is O(dt)
  // (about 13 % of m g l at 0.5 ms for this whipping double pendulum, 0.6 % at 20 µs).
  for (int k = 0; k < 250000; ++k) {  // 5 s at 20 µs
    mb.step(2e-5);
    const double e = mb.energy();
    lo = std::min(lo, e);
    hi = std::max(hi, e);
    swing = std::max(swing, std::fabs(mb.q(1) - 0.8));
  }
  EXPECT_GT(swing, 0.5);  // it really swung
  // Within 1 % of the energy exchanged between potential and kinetic (scale: m g l of the leg).
  const double scale = (model.p.thigh_mass + model.p.shank_mass) * kGravity * (model.p.l1 + model.p.l2);
  EXPECT_LT((hi - lo) / scale, 0.01);
}

TEST(Robot, StandingRobotCarriesItsWeight) {
  LoadedScenario sc = load_scenario(kWalk, {});
  Model& m = sc.model;
  ProgrammeBuilder pb(m.programme.initial_body, m.programme.initial_feet);
  pb.stage_path("hold", 3.0, hold_pose(m.programme.initial_body), m.programme.initial_body, {});
  m.programme = std::move(pb).build();
  m.goal = nullptr;
  const SimResult r = simulate(m, {});
  ASSERT_TRUE(r.success) << r.failure_mode << " " << r.failure_stage;
  double sum = 0;
  for (double n : r.final_normal_n) sum += n;
  const double weight = m.robot.total_mass * kGravity;
  EXPECT_NEAR(sum, weight, 0.01 * weight);
  // Standing needs a fraction of every U_max: no drive saturates, none reaches its clamp.
  double sat = 0;
  for (double x : r.saturation_s) sat += x;
  EXPECT_EQ(sat, 0.0);
  EXPECT_GT(r.max_abs_u_over_umax, 0.0);
  EXPECT_LT(r.max_abs_u_over_umax, 0.5);
}

TEST(Robot, DrivesNeverExceedUmaxAndPeaksAreFinite) {
  // Low U_max forces saturation: the clamp is reached (|U| = U_max exactly) in exactly the joints
  // that saturate.  The shaft torque M = U − c_e φ̇ then stays within U_max + c_e max|φ̇|, and a
  // back-driven joint (φ̇ against U) sees more than U_max.  φ̇ from the trace of every step (the
  // positions advance by the step's velocity, so their differences are the velocities the law used).
  LoadedScenario sc = load_scenario(kWalk, {"drive.beta.u_max=12", "drive.gamma.u_max=12", "walk.distance=0.5",
                                            "sim.trace_hz=100000"});
  const Model& m = sc.model;
  std::ostringstream trace;
  SimOptions opts;
  opts.trace = &trace;
  const SimResult r = simulate(m, opts);
  double sat = 0;
  for (double s : r.saturation_s) sat += s;
  EXPECT_GT(sat, 0.0);
  EXPECT_EQ(r.max_abs_u_over_umax, 1.0);
  std::istringstream in(trace.str());
  std::string line;
  std::getline(in, line);
  std::vector<std::string> head;
  for (std::stringstream hs(line); std::getline(hs, line, ',');) head.push_back(line);
  const int q0 = int(std::find(head.begin(), head.end(), "q0") - head.begin());
  std::array<double, kJoints> prev{}, max_rate{};
  int rows = 0;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    for (std::stringstream ls(line); std::getline(ls, line, ',');) cells.push_back(line);
    for (int j = 0; j < kJoints; ++j) {
      const double q = std::stod(cells[std::size_t(q0 + j)]);
      if (rows > 0) max_rate[j] = std::max(max_rate[j], std::fabs(q - prev[j]) / m.sim.dt_s);
      prev[j] = q;
    }
    ++rows;
  }
  EXPECT_GE(rows, r.steps);  // every step (and the last state)
  int back_driven = 0;
  for (int j = 0; j < kJoints; ++j) {
    const DriveParams& dp = m.drives.cls[j % 3];
    EXPECT_TRUE(std::isfinite(r.torque_peak_nm[j]));
    // (the trace's decimal digits: 1e-9 relative)
    EXPECT_LE(r.torque_peak_nm[j], (dp.u_max + dp.c_e * max_rate[j]) * (1 + 1e-9)) << "joint " << j;
    back_driven += r.torque_peak_nm[j] > dp.u_max;
    if (r.saturation_s[j] > 0) { EXPECT_GE(r.torque_peak_nm[j], dp.u_max - dp.c_e * max_rate[j]) << "joint " << j; }
  }
  EXPECT_GT(back_driven, 0);
}
