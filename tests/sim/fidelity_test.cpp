// What the controller knows, how slip/standing/collisions are judged, and the
// step-size guard (issue 10): tests that fail if the physics or the judging lies.
#include <gtest/gtest.h>

#include <cmath>

#include "core/control/drive.hpp"
#include "core/control/foothold_latch.hpp"
#include "core/kinematics/robot_points.hpp"
#include "core/physics/collision.hpp"
#include "core/physics/collision_watch.hpp"
#include "core/sim/contact_interval.hpp"
#include "core/sim/step_bound.hpp"
#include "experiments/run.hpp"
#include "experiments/scenario.hpp"
#include "tests/physics/drive_lag.hpp"
#include "tests/sim/pole_rim.hpp"

using namespace hexclimb;

namespace {
const char* kWalk = "configs/scenarios/walk.toml";
const char* kPole = "configs/scenarios/pole_climb.toml";

/// One joint of inertia I [kg m²] under the drive law and an external load torque,
/// integrated like the robot (semi-implicit Euler).  Returns the largest lag behind
/// a ramp φ0 = w t over the second half of the run, and checks M against U each step.
struct Joint1 {
  double I = 0.02, phi = 0, phid = 0;
  double max_lag = 0, max_abs_m = 0, max_abs_u = 0;
  void run(const DriveParams& dp, double w, bool feed_forward, double load_nm, double T, double dt) {
    for (double t = 0; t < T; t += dt) {
      const double phi0 = w * t, phi0d = feed_forward ? w : 0.0;
      const DriveOutput d = drive_law(dp, dp.u_max, phid, phi0, phi0d, phi, phid);
      // U computed here independently of drive_law, then the back-EMF.
      const double u = std::clamp(-dp.kp * (phi - phi0) - dp.kd * (phid - phi0d), -dp.u_max, dp.u_max);
      EXPECT_DOUBLE_EQ(d.u, u);
      EXPECT_DOUBLE_EQ(d.m, u - dp.c_e * phid);
      max_abs_m = std::max(max_abs_m, std::fabs(d.m));
      max_abs_u = std::max(max_abs_u, std::fabs(d.u));
      phid += dt * (d.m + load_nm) / I;
      phi += dt * phid;
      if (t > T / 2) max_lag = std::max(max_lag, std::fabs(phi0 - phi));
    }
  }
};
}  // namespace

TEST(DriveLaw, RateFeedForwardTracksARampWithLessLag) {
  expect_feed_forward_lags<Joint1>(1e-4);
}

TEST(DriveLaw, VoltageSaturatesAndABackDrivenJointSeesMoreThanUmax) {
  DriveParams dp;
  dp.u_max = 20;
  // A load of 60 N·m against a 20 N·m drive: U saturates at −U_max while the load drives
  // the joint backwards, and the back-EMF adds to the shaft torque: |M| = U_max + c_e |φ̇| > U_max.
  Joint1 j;
  j.run(dp, 0.0, true, 60.0, 0.5, 1e-4);
  EXPECT_DOUBLE_EQ(j.max_abs_u, dp.u_max);
  EXPECT_GT(j.phid, 1.0);  // driven by the load
  EXPECT_GT(j.max_abs_m, dp.u_max + 0.4 * dp.c_e * j.phid);
  const DriveOutput d = drive_law(dp, dp.u_max, 5.0, 0.0, 0.0, 1.0, 5.0);
  EXPECT_TRUE(d.saturated);
  EXPECT_DOUBLE_EQ(d.u, -dp.u_max);
  EXPECT_DOUBLE_EQ(d.m, -dp.u_max - dp.c_e * 5.0);
}

TEST(FootholdLatch, UsesOnlySensorsProgrammeAndMapNotTheTrueBody) {
  // In a run, where the true state exists: the true body starts 3 mm to the side of its
  // programmed pose (perturb.init.offset_y_m), its joints set by IK to the same feet.  The feet
  // truly stand where they stand without the offset; the controller, which senses no body
  // position, senses them through the programmed body, 3 mm the other way, and latches them
  // there.  A latch that read the true body would latch the true feet.
  ViewRun plain, offset;
  run_scenario_with_frames({kWalk, {"walk.distance=0.1"}, 0, "", 0}, plain);
  run_scenario_with_frames({kWalk, {"walk.distance=0.1", "perturb.init.offset_y_m=0.003"}, 0, "", 0}, offset);
  ASSERT_FALSE(plain.frames.empty());
  ASSERT_FALSE(offset.frames.empty());
  const Frame &f0 = plain.frames.front(), &f1 = offset.frames.front();
  ASSERT_EQ(f0.t, 0.0);
  ASSERT_EQ(f1.t, 0.0);
  const Eigen::Vector3d shift = f1.body_q * Eigen::Vector3d(0, 0.003, 0);
  EXPECT_LT((f1.body_p - f0.body_p - shift).norm(), 1e-12);
  for (int leg = 0; leg < kLegs; ++leg) {
    EXPECT_LT((f1.feet[leg].p - f0.feet[leg].p).norm(), 1e-9) << "leg " << leg + 1 << ": the true feet coincide";
    EXPECT_LT((f1.feet[leg].target - (f0.feet[leg].target - shift)).norm(), 1e-9)
        << "leg " << leg + 1 << ": latched where sensed, the offset the other way";
  }

  const LoadedScenario sc = load_scenario(kWalk, {});
  const Model& m = sc.model;
  const Programme& prog = m.programme;
  // Readings held fixed: encoder angles of the initial stance plus small offsets, a tilted attitude.
  SensorReadings sensed;
  const BodyPose body0 = prog.stages[0].body(0.0);
  for (int leg = 0; leg < kLegs; ++leg) {
    const Eigen::Vector3d r = body0.q.conjugate() * (prog.start_feet[leg] - body0.p) - m.robot.body_p_attach[leg];
    const IkResult ik = leg_ik(leg_geometry(m.robot, leg), r, 0.0);
    for (int k = 0; k < 3; ++k) sensed.phi[3 * leg + k] = ik.q[k] + 0.003 * (k + 1);
  }
  sensed.world_q_body = Eigen::Quaterniond(Eigen::AngleAxisd(0.01, Eigen::Vector3d(1, 2, 0).normalized())) * body0.q;
  std::array<Eigen::Vector3d, kLegs> last{};
  const FootLatch a = latch_footholds(m.robot, m.obstacles, prog, 0, body0, sensed, {}, {}, last);
  for (int leg = 0; leg < kLegs; ++leg) {
    ASSERT_TRUE(a.stand[leg]);
    // The sensed foothold: programmed body position, sensed attitude, FK of φ̃, onto the
    // ground (foot ball touching: centre at the foot radius).
    const Eigen::Vector3d phi(sensed.phi[3 * leg], sensed.phi[3 * leg + 1], sensed.phi[3 * leg + 2]);
    const Eigen::Vector3d foot =
        body0.p + sensed.world_q_body * (m.robot.body_p_attach[leg] + leg_kinematics(leg_geometry(m.robot, leg), phi).foot);
    EXPECT_LT((*a.stand[leg] - Eigen::Vector3d(foot.x(), foot.y(), m.robot.p.foot_radius)).norm(), 1e-12) << leg;
  }
  // A foot landing later is placed by leg odometry over the feet that stand through.
  int stage = -1;
  for (int k = 1; k < int(prog.stages.size()) && stage < 0; ++k)
    if (prog.stages[k - 1].legs[0].mode == LegMode::Swing && prog.stages[k].legs[0].mode == LegMode::Stance) stage = k;
  ASSERT_GT(stage, 0);
  const BodyPose bk = prog.stages[stage].body(prog.stages[stage].t0);
  const FootLatch c = latch_footholds(m.robot, m.obstacles, prog, stage, bk, sensed, {0.5, 1.0}, a, last);
  const Eigen::Vector3d p_hat = estimate_body_position(m.robot, prog, stage, bk, sensed, a);
  EXPECT_GT((p_hat - bk.p).norm(), 1e-4);  // not the programmed position: odometry
  const Eigen::Vector3d phi0(sensed.phi[0], sensed.phi[1], sensed.phi[2]);
  const Eigen::Vector3d foot0 =
      p_hat + sensed.world_q_body * (m.robot.body_p_attach[0] + leg_kinematics(leg_geometry(m.robot, 0), phi0).foot);
  ASSERT_TRUE(c.stand[0]);
  EXPECT_LT((*c.stand[0] - Eigen::Vector3d(foot0.x(), foot0.y(), m.robot.p.foot_radius)).norm(), 1e-12);
}

TEST(FootholdLatch, ALandedFootsTargetRampsFromItsSwingEndToTheLatchedFoothold) {
  const LoadedScenario sc = load_scenario(kWalk, {});
  const Model& m = sc.model;
  const Programme& prog = m.programme;
  // The first stage in which leg 1 stands after a swing: it landed at the boundary.
  int stage = -1;
  for (int k = 1; k < int(prog.stages.size()) && stage < 0; ++k)
    if (prog.stages[k - 1].legs[0].mode == LegMode::Swing && prog.stages[k].legs[0].mode == LegMode::Stance) stage = k;
  ASSERT_GT(stage, 0);
  const Stage& st = prog.stages[stage];
  const BodyPose bk = st.body(st.t0);
  // Readings: the programmed stance's encoder angles, leg 1 sensed 8 mm off where its swing ended.
  SensorReadings sensed;
  sensed.world_q_body = bk.q;
  std::array<Eigen::Vector3d, kLegs> last{};
  const ProgrammedState before = prog.eval(st.t0 - 1e-9);
  for (int leg = 0; leg < kLegs; ++leg) {
    last[leg] = before.legs[leg].world_p;
    const Eigen::Vector3d off = leg == 0 ? Eigen::Vector3d(0.008, 0, 0) : Eigen::Vector3d::Zero();
    const Eigen::Vector3d r = bk.q.conjugate() * (last[leg] + off - bk.p) - m.robot.body_p_attach[leg];
    const IkResult ik = leg_ik(leg_geometry(m.robot, leg), r, 0.0);
    for (int k = 0; k < 3; ++k) sensed.phi[3 * leg + k] = ik.q[k];
  }
  const double ramp = 0.1;
  const FootLatch jump = latch_footholds(m.robot, m.obstacles, prog, stage, bk, sensed, {0.01, 1.0, 0.0}, {}, last);
  const FootLatch ramped = latch_footholds(m.robot, m.obstacles, prog, stage, bk, sensed, {0.01, 1.0, ramp}, {}, last);
  ASSERT_TRUE(jump.stand[0] && ramped.stand[0]);
  EXPECT_FALSE(jump.landed_from[0]);
  ASSERT_TRUE(ramped.landed_from[0]);
  const Eigen::Vector3d latched = prog.eval(st.t0 + 0.5 * ramp, &jump).legs[0].world_p;
  EXPECT_GT((latched - last[0]).norm(), 0.005);  // without the ramp the target jumps at the stage start
  // With it: at the start the target is where the swing ended, at rest; after the ramp the latched one.
  const ProgrammedLeg at0 = prog.eval(st.t0, &ramped).legs[0];
  EXPECT_LT((at0.world_p - last[0]).norm(), 1e-12);
  EXPECT_LT(at0.world_v.norm(), 1e-12);
  const ProgrammedLeg mid = prog.eval(st.t0 + 0.5 * ramp, &ramped).legs[0];
  EXPECT_GT((mid.world_p - last[0]).norm(), 1e-4);
  EXPECT_GT((mid.world_p - latched).norm(), 1e-4);
  EXPECT_GT(mid.world_v.norm(), 0.0);
  const ProgrammedLeg after = prog.eval(st.t0 + ramp + 1e-3, &ramped).legs[0];
  EXPECT_LT((after.world_p - latched).norm(), 1e-12);
  EXPECT_LT(after.world_v.norm(), 1e-12);
  // Never faster than the λ profile allows: peak λ̇ = 1/(0.98 T − T/4) (core/motion/blend.hpp).
  double peak = 0;
  for (int k = 0; k <= 200; ++k) peak = std::max(peak, prog.eval(st.t0 + k * ramp / 200, &ramped).legs[0].world_v.norm());
  EXPECT_LT(peak, (latched - last[0]).norm() / (0.73 * ramp) * 1.0001);
}

TEST(FootholdLatch, ALandingSensedOffEverySurfaceThroughDriftedOdometryStrainsNoStandingFoot) {
  // Issue 34: after a long climb the leg odometry is centimetres off.  The pole climb's onto_top.125
  // starts with leg 3 just landed on the pole's side (its swing in onto_top.124), the body horizontal
  // beside the rim, the other feet on the disc and the side.  Every foot truly stands on its programmed
  // foothold, but the controller's stands of the feet that stood through carry a 2 cm drift along the
  // landing support's outward normal: their servos hold the true body 2 cm off its programmed pose
  // (towards the pole), and the encoders read that.  Leg 3's swing, programmed in the map, met the side
  // 2 cm early, and through the odometry it is sensed 2 cm off every known surface (beyond
  // control.relatch_max_gap_m).  The latch must strain no standing foot beyond the press a drift-free
  // controller gives it: once the landing's ramp is done, every foot's servo deflection differs from the
  // drift-free one by one common offset only (the body's), and the ramp only ever unloads the landing
  // foot's deflection from its swing end.
  const LoadedScenario sc = load_scenario(kPole, {});
  const Model& m = sc.model;
  const Programme& prog = m.programme;
  int k = -1;
  for (int i = 0; i < int(prog.stages.size()); ++i)
    if (prog.stages[i].name == "onto_top.125") k = i;
  ASSERT_GT(k, 0);
  const int landing = 2;  // leg 3
  const Stage &st = prog.stages[k], &before = prog.stages[k - 1];
  ASSERT_EQ(before.legs[landing].mode, LegMode::Swing);
  ASSERT_EQ(st.legs[landing].mode, LegMode::Stance);
  const BodyPose bk = st.body(st.t0);
  std::array<Eigen::Vector3d, kLegs> feet, last;
  const ProgrammedState end_before = prog.eval(st.t0 - 1e-9);
  int stood_through = 0;
  for (int leg = 0; leg < kLegs; ++leg) {
    last[leg] = end_before.legs[leg].world_p;
    const bool stood = before.legs[leg].mode == LegMode::Stance;
    feet[leg] = stood ? Eigen::Vector3d(before.legs[leg].foothold - before.legs[leg].press) : before.legs[leg].swing.B;
    stood_through += stood;
  }
  ASSERT_GE(stood_through, 4);
  const NearestSurface support = nearest_surface(m.obstacles, feet[landing]);
  ASSERT_GE(support.index, 0);
  const Eigen::Vector3d drift = 0.02 * support.q.normal;  // the odometry's error
  // The readings with the true body at `body` (attitude on its programme, as read).
  auto readings = [&](const Eigen::Vector3d& body) {
    SensorReadings s;
    s.world_q_body = bk.q;
    for (int leg = 0; leg < kLegs; ++leg) {
      const Eigen::Vector3d r = bk.q.conjugate() * (feet[leg] - body) - m.robot.body_p_attach[leg];
      const IkResult ik = leg_ik(leg_geometry(m.robot, leg), r, 0.0);
      EXPECT_EQ(ik.status, IkStatus::Ok) << leg;
      for (int j = 0; j < 3; ++j) s.phi[3 * leg + j] = ik.q[j];
    }
    return s;
  };
  const Eigen::Vector3d p_true = bk.p - drift;  // 2 cm off its programme
  const SensorReadings exact_reading = readings(bk.p), drifted_reading = readings(p_true);
  FootLatch exact, drifted;  // the stage before's: leg 3's stand is where it lifted off
  for (int leg = 0; leg < kLegs; ++leg) {
    const Eigen::Vector3d stand = before.legs[leg].mode == LegMode::Stance ? feet[leg] : before.legs[leg].swing.A;
    exact.stand[leg] = stand;
    drifted.stand[leg] = stand + drift;
  }
  const LatchOptions opt{m.sim.relatch_max_gap_m, m.sim.release_shear_share, m.sim.latch_ramp_s};
  ASSERT_LT(opt.max_gap_m, 0.015);
  const FootLatch ref = latch_footholds(m.robot, m.obstacles, prog, k, bk, exact_reading, opt, exact, last);
  const FootLatch got = latch_footholds(m.robot, m.obstacles, prog, k, bk, drifted_reading, opt, drifted, last);
  // The odometry puts the body on its programme, 2 cm from the truth; through it, leg 3 is beyond the gap.
  const Eigen::Vector3d p_hat = estimate_body_position(m.robot, prog, k, bk, drifted_reading, drifted);
  EXPECT_LT((p_hat - bk.p).norm(), 1e-9);
  const Eigen::Vector3d phi3(drifted_reading.phi[3 * landing], drifted_reading.phi[3 * landing + 1],
                             drifted_reading.phi[3 * landing + 2]);
  EXPECT_FALSE(sensed_foot(m.robot, m.obstacles, p_hat, bk.q, phi3, landing, opt.max_gap_m));
  // Servo deflection of a standing foot (world frame; attitude as programmed): its target from the
  // programmed body minus where it truly is from the true body.
  auto strains = [&](double t) {
    const ProgrammedState a = prog.eval(t, &ref), b = prog.eval(t, &got);
    std::array<Eigen::Vector3d, kLegs> d;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    int standing = 0;
    for (int leg = 0; leg < kLegs; ++leg) {
      if (st.legs[leg].mode != LegMode::Stance) continue;
      const Eigen::Vector3d with_drift = b.legs[leg].world_p - bk.p - (feet[leg] - p_true);
      const Eigen::Vector3d drift_free = a.legs[leg].world_p - feet[leg];  // the press
      d[leg] = with_drift - drift_free;
      mean += d[leg];
      ++standing;
    }
    mean /= standing;
    std::array<double, kLegs> out{};
    for (int leg = 0; leg < kLegs; ++leg)
      if (st.legs[leg].mode == LegMode::Stance) out[leg] = (d[leg] - mean).norm();
    return out;
  };
  const double ramp_end = st.t0 + opt.ramp_s;
  ASSERT_LT(ramp_end, st.t1);
  const std::array<double, kLegs> at0 = strains(st.t0);
  for (int n = 0; n <= 40; ++n) {
    const double t = st.t0 + (st.t1 - 1e-9 - st.t0) * n / 40.0;  // within the stage (the next one re-latches)
    const std::array<double, kLegs> s = strains(t);
    for (int leg = 0; leg < kLegs; ++leg) {
      if (st.legs[leg].mode != LegMode::Stance) continue;
      if (t >= ramp_end) EXPECT_LT(s[leg], 0.001) << "leg " << leg + 1 << " strained at t - t0 = " << t - st.t0;
      else EXPECT_LE(s[leg], at0[leg] + 1e-9) << "leg " << leg + 1 << " strained more during the ramp";
    }
  }
  // The gap re-localises the odometry: the shift takes the drift out (the next latch carries it into the
  // stands), and by the stage's end every target is the drift-free one.
  EXPECT_LT((got.shift + drift).norm(), 1e-9);
  const ProgrammedState a1 = prog.eval(st.t1 - 1e-9, &ref), b1 = prog.eval(st.t1 - 1e-9, &got);
  for (int leg = 0; leg < kLegs; ++leg) {
    if (st.legs[leg].mode != LegMode::Stance) continue;
    EXPECT_LT((b1.legs[leg].world_p - a1.legs[leg].world_p).norm(), 1e-6) << "leg " << leg + 1;
  }
}

TEST(ContactInterval, SlideDuringAPressPhaseCountsAndADipKeepsTheInterval) {
  // The interval knows nothing of the programme's phase: a foot on the surface sliding
  // 1 mm per step for 30 steps (as in a swing's press phase) has slid 3 cm > 2 cm.
  ContactInterval iv;
  FootContact c;
  c.active = true;
  c.normal_n = 50;
  c.slip_step_m = 0.001;
  for (int k = 0; k < 30; ++k) iv.update(c, 5.0);
  EXPECT_TRUE(iv.open);
  EXPECT_NEAR(iv.slide_m, 0.030, 1e-12);
  // Dipping under 5 N and back within one contact keeps one interval (no reset).
  c.normal_n = 1.0;
  iv.update(c, 5.0);
  c.normal_n = 60;
  iv.update(c, 5.0);
  EXPECT_NEAR(iv.slide_m, 0.032, 1e-12);
  // Release ends it.
  iv.update(FootContact{}, 5.0);
  EXPECT_FALSE(iv.open);
  EXPECT_EQ(iv.slide_m, 0.0);
  // A foot grazing at 1 N neither opens an interval nor stands.
  c.normal_n = 1.0;
  iv.update(c, 5.0);
  EXPECT_FALSE(iv.open);
  EXPECT_FALSE(stands(c, 5.0));
  c.normal_n = 6.0;
  EXPECT_TRUE(stands(c, 5.0));
}

TEST(ContactInterval, TheSimulationJudgesSlideOutsideStancePhases) {
  // The default pole climb's swings have release and press phases on the surface; their
  // slide is in the per-stage figures (stage ground_to_pole.4: the rear pair's release).  At k_f
  // 1.0, under the explicit scheme at 0.5 ms and under the implicit one at 2 ms (the scenario's
  // default).  While the implicit step placed a sliding foot's anchor at its predicted contact
  // point r_C + h v_C+ (its spring implicit), the judged anchor path was 1.33-1.42x the ball's
  // travel there: every slid step carried the anchor along with the foot's motion over the step.
  for (const char* scheme : {"explicit", "implicit"}) {
    SCOPED_TRACE(scheme);
    const bool expl = std::string(scheme) == "explicit";
    ViewRun v;
    RunJson r = run_scenario_with_frames({kPole, {"pole.until=\"cycles\"", "pole.cycles=0", "pole.hold_time=0.5",
                                                 std::string("sim.scheme=\"") + scheme + "\"",
                                                 expl ? "sim.dt_s=0.0005" : "sim.dt_s=0.002",
                                                 "contact.friction=1.0"}, 0, "", 0}, v);
    const Programme& prog = v.scenario.model.programme;
    int slid = 0;
    for (std::size_t k = 0; k < prog.stages.size(); ++k)
      for (int leg = 0; leg < kLegs; ++leg) {
        if (prog.stages[k].legs[leg].mode != LegMode::Swing) continue;
        // The foot's own travel along its support while it slides in this stage, from every step's frame.
        double travel = 0;
        for (std::size_t f = 1; f < v.frames.size(); ++f) {
          const Frame::Foot &a = v.frames[f - 1].feet[leg], &b = v.frames[f].feet[leg];
          if (v.frames[f].stage != int(k) || !b.contact || !b.sliding) continue;
          travel += (b.p - a.p).norm();
        }
        const double judged = v.result.stage_stance_slip_m[k][std::size_t(leg)];
        const std::string what = prog.stages[k].name + " leg " + std::to_string(leg + 1);
        if (travel == 0) { EXPECT_LT(judged, 1e-5) << what; }
        if (judged < 1e-3) continue;
        // The judged slide is the contact anchor's path; the ball's differs by the change of the
        // contact's elastic offset while the release unloads the foot (measured: -9 % to +14 %).
        EXPECT_NEAR(judged, travel, 0.2 * travel) << what;
        ++slid;
      }
    // Measured: 1.3-3.6 mm in the swings of ground_to_pole.1 (legs 5, 6) and .3 (legs 3, 4), on the surface.
    EXPECT_GE(slid, 3);
    EXPECT_GT(r["stage_stance_slip_max_m"]["ground_to_pole.3"].get<double>(), 0.003);
  }
}

TEST(CollisionWatch, FindsATwoMillisecondThighContactThatAFiveMillisecondCheckMisses) {
  const RobotModel m;
  // Legs straight out sideways; a pole just ahead of leg 6's thigh (front left).
  auto legs_at = [&](const BaseState& b) {
    std::array<LegPoints, kLegs> legs;
    for (int leg = 0; leg < kLegs; ++leg) {
      const Eigen::Vector3d hip = b.world_p + b.world_q * m.body_p_attach[leg], out(0, m.side[leg], 0);
      legs[leg] = {hip, hip + m.p.l1 * out, hip + (m.p.l1 + m.p.l2) * out, b.world_v, hip + (m.p.l1 + m.p.l2 / 2) * out};
    }
    return legs;
  };
  BaseState b{Eigen::Vector3d(0, 0, 1), Eigen::Quaterniond::Identity(), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  Obstacle pole{"pole", ShapeKind::Cylinder, Eigen::Vector3d(m.p.a / 2 + 0.09, m.body_p_attach[5].y() + m.p.l1 / 2, 0),
                Eigen::Vector3d(0.04, 0, 2.0), 0, 1, 1};
  const std::vector<Obstacle> obstacles{pole};
  const auto rest = closest_approach(m, b, legs_at(b), obstacles, 1.0);
  ASSERT_TRUE(rest && rest->leg == 6 && rest->link == "thigh") << (rest ? describe(*rest) + " " + std::to_string(rest->distance_m) : std::string("none"));
  // The body surges forward and back: x(t) = A (1 − cos 2πt/P)/2, the thigh inside the pole
  // by at most 5 µm for about 2 ms around t = P/2 = 0.1025 s.
  const double P = 0.205, dt = 1e-3, A = rest->distance_m + 5e-6;
  CollisionWatch watch(m, false);
  std::array<double, kJoints> qd{};
  std::vector<int> hits, negative;
  int checks = 0;
  for (int k = 0; k <= 300; ++k) {
    const double t = k * dt;
    b.world_p.x() = A * (1 - std::cos(2 * M_PI * t / P)) / 2;
    b.world_v.x() = A * M_PI / P * std::sin(2 * M_PI * t / P);
    const auto legs = legs_at(b);
    const auto truth = closest_approach(m, b, legs, obstacles, 1.0);
    if (truth->distance_m < 0) negative.push_back(k);
    if (!watch.due(watch.speed_bound(b, qd), dt)) continue;
    ++checks;
    const auto hit = closest_approach(m, b, legs, obstacles, 0.05);
    watch.checked(hit ? hit->distance_m : 0.05);
    if (hit && hit->distance_m < 0) hits.push_back(k);
  }
  ASSERT_EQ(negative.size(), 2u);  // the contact lasts 2 steps (2 ms)
  for (int k : negative) EXPECT_NE(k % 5, 0) << "a 5 ms periodic check would see it at step " << k;
  EXPECT_EQ(hits, negative);       // the broad phase checks exactly there …
  EXPECT_LT(checks, 301);          // … and skipped steps elsewhere
}

TEST(CollisionWatch, ConservativeBroadPhaseGivesTheSameRunAsAnEveryStepCheck) {
  RunJson a = physical_part(run_scenario({kWalk, {"walk.distance=0.6"}, 3, "", 0}));
  RunJson b = physical_part(run_scenario({kWalk, {"walk.distance=0.6", "sim.collision_check=\"every_step\""}, 3, "", 0}));
  EXPECT_LT(a["collision_checks"].get<int>(), b["collision_checks"].get<int>());
  EXPECT_EQ(b["collision_checks"].get<int>(), b["steps"].get<int>() + 1);
  for (RunJson* j : {&a, &b}) {
    j->erase("collision_checks");
    j->erase("params");
  }
  EXPECT_EQ(a.dump(), b.dump());
}

TEST(Outcome, UnreachableInitialStanceIsAnOutcomeNotAnError) {
  RunJson r = run_scenario({kWalk, {"walk.body_height=0.6"}, 0, "", 0});
  EXPECT_FALSE(r["success"].get<bool>());
  EXPECT_EQ(r["failure_mode"], "unreachable");
  EXPECT_EQ(r["failure_stage"], "initial");
  EXPECT_EQ(r["failure_time_s"].get<double>(), 0.0);
  EXPECT_EQ(r["steps"].get<int>(), 0);
}

TEST(StepGuard, AcceptsTheStableRangeAndRefusesTenMilliseconds) {
  // The explicit reference scheme: h* = 1.19 ms for the default walk.
  EXPECT_NO_THROW(load_scenario(kWalk, {"sim.scheme=\"explicit\"", "sim.dt_s=0.001"}));
  EXPECT_NO_THROW(load_scenario(kWalk, {"sim.scheme=\"explicit\"", "sim.dt_s=0.00115"}));
  try {
    load_scenario(kWalk, {"sim.scheme=\"explicit\"", "sim.dt_s=0.01"});
    FAIL() << "10 ms accepted";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("sim.dt_s"), std::string::npos) << msg;
    EXPECT_NE(msg.find("bound"), std::string::npos) << msg;
  }
  const StepBound b = step_bound(load_scenario(kWalk, {"sim.scheme=\"explicit\"", "sim.dt_s=0.001"}).model);
  EXPECT_GT(b.allowed_s, 0.00115);
  EXPECT_LT(b.allowed_s, 0.0014);  // below the measured chatter onset
  EXPECT_LT(b.h_star_s, b.drives_only_s);  // the contacts stiffen the fastest mode
}

TEST(StepGuard, TheImplicitBoundSitsBelowTheWalksOnset) {
  // sim.scheme = implicit (the default): 2 / omega_max = 2.42 ms for the default walk.  At 2 and
  // 3 ms the walk matches the explicit reference at 0.25 ms (slip -3.8 % and -1.3 %, torque
  // peaks within 0.5 %; the feet's slide onsets 325 and 302 against 279); at 4 ms a foot slips.
  // While the implicit step put a sliding foot's anchor at its predicted contact point (its
  // spring implicit for sliding feet only) the feet chattered stick-slip: 767 onsets at 2 ms
  // (1885 at 0.5 ms), slip +5.4 % and +10.0 %.
  const StepBound b = step_bound(load_scenario(kWalk, {}).model);
  EXPECT_TRUE(b.implicit);
  EXPECT_GT(b.allowed_s, 0.002);  // the walk's default step
  EXPECT_LT(b.allowed_s, 0.003);
  const RunJson ref = run_scenario({kWalk, {"sim.scheme=\"explicit\"", "sim.dt_s=0.00025"}, 0, "", 0});
  for (const char* dt : {"sim.dt_s=0.002", "sim.dt_s=0.003"}) {
    const RunJson r = run_scenario({kWalk, {dt, "sim.dt_guard=false"}, 0, "", 0});
    ASSERT_TRUE(r["success"].get<bool>()) << dt;
    EXPECT_NEAR(r["slip"]["total_m"].get<double>(), ref["slip"]["total_m"].get<double>(),
                0.05 * ref["slip"]["total_m"].get<double>()) << dt;
    EXPECT_NEAR(r["slip"]["events"].get<double>(), ref["slip"]["events"].get<double>(),
                0.3 * ref["slip"]["events"].get<double>()) << dt;
    EXPECT_NEAR(r["torque_peak_nm"]["beta"].get<double>(), ref["torque_peak_nm"]["beta"].get<double>(),
                0.01 * ref["torque_peak_nm"]["beta"].get<double>()) << dt;
  }
  const RunJson over = run_scenario({kWalk, {"sim.dt_s=0.004", "sim.dt_guard=false"}, 0, "", 0});
  EXPECT_FALSE(over["success"].get<bool>());
}

TEST(StepGuard, AnUnguardedBlowUpIsNumericalNotASlip) {
  for (const char* dt : {"sim.dt_s=0.005", "sim.dt_s=0.01"}) {
    RunJson r = run_scenario({kWalk, {"sim.scheme=\"explicit\"", dt, "sim.dt_guard=false"}, 0, "", 0});
    EXPECT_EQ(r["failure_mode"], "numerical") << dt << " " << r["failure_stage"] << " " << r["failure_time_s"];
  }
}

TEST(Sensors, AttitudeNoiseKeysAreDrawnFromTheRunsSeed) {
  const std::vector<std::string> noisy = {"walk.distance=0.3", "perturb.noise.attitude_rad=0.002",
                                          "perturb.noise.attitude_rate_rads=0.01"};
  RunJson a = run_scenario({kWalk, noisy, 5, "", 0});
  RunJson b = run_scenario({kWalk, noisy, 5, "", 0});
  RunJson c = run_scenario({kWalk, {"walk.distance=0.3"}, 5, "", 0});
  RunJson d = run_scenario({kWalk, noisy, 6, "", 0});
  EXPECT_EQ(physical_part(a).dump(), physical_part(b).dump());
  EXPECT_NE(a["body_final"].dump(), c["body_final"].dump());  // the attitude reading enters the latch
  EXPECT_NE(a["body_final"].dump(), d["body_final"].dump());  // another seed, another error sequence
  // The readings themselves: two seeds draw two sequences, one seed the same one.
  const std::array<double, kJoints> q{}, qd{};
  const SensorNoise n{0, 0, 0.002, 0.01, 0};
  Rng r5(5), r5b(5), r6(6);
  for (int k = 0; k < 3; ++k) {
    const SensorReadings x = read_sensors(n, q, qd, Eigen::Quaterniond::Identity(), Eigen::Vector3d::Zero(), r5);
    const SensorReadings y = read_sensors(n, q, qd, Eigen::Quaterniond::Identity(), Eigen::Vector3d::Zero(), r5b);
    const SensorReadings z = read_sensors(n, q, qd, Eigen::Quaterniond::Identity(), Eigen::Vector3d::Zero(), r6);
    EXPECT_EQ(x.world_q_body.coeffs(), y.world_q_body.coeffs());
    EXPECT_EQ(x.world_w_body, y.world_w_body);
    EXPECT_NE(x.world_q_body.coeffs(), z.world_q_body.coeffs());
    EXPECT_NE(x.world_w_body, z.world_w_body);
    EXPECT_GT(x.world_w_body.norm(), 0.0);
  }
}

// perturb.noise.attitude_tau_s: the attitude error is a first-order Gauss-Markov process, stationary
// at sigma with lag-one correlation a = exp(-dt/tau); tau = 0 is the white error, draw for draw.
TEST(Sensors, ACorrelatedAttitudeErrorKeepsItsSigmaAndCorrelatesAsExpMinusDtOverTau) {
  const std::array<double, kJoints> q{}, qd{};
  auto error_of = [](const SensorReadings& r) {
    const Eigen::AngleAxisd aa(r.world_q_body);
    return Eigen::Vector3d(aa.angle() * aa.axis());
  };
  SensorNoise white{0, 0, 0.005, 0, 0};
  SensorNoise kept = white;
  kept.attitude_keep = 0.9;
  Rng r1(11), r2(11), r3(11);
  SensorState st_white, st_kept;
  double sum2 = 0, lag = 0, n = 0;
  Eigen::Vector3d prev = Eigen::Vector3d::Zero();
  for (int k = 0; k < 200000; ++k) {
    const SensorReadings w = read_sensors(white, q, qd, Eigen::Quaterniond::Identity(), Eigen::Vector3d::Zero(), r1);
    const SensorReadings ws = read_sensors(white, q, qd, Eigen::Quaterniond::Identity(), Eigen::Vector3d::Zero(), r2, &st_white);
    ASSERT_EQ(w.world_q_body.coeffs(), ws.world_q_body.coeffs()) << "tau 0: the white error, with or without a state";
    const Eigen::Vector3d e = error_of(read_sensors(kept, q, qd, Eigen::Quaterniond::Identity(), Eigen::Vector3d::Zero(), r3, &st_kept));
    sum2 += e.squaredNorm();
    if (k > 0) lag += e.dot(prev);
    prev = e;
    n += 1;
  }
  const double var = sum2 / (3 * n);
  EXPECT_NEAR(std::sqrt(var), 0.005, 0.005 * 0.03);
  EXPECT_NEAR(lag / (3 * (n - 1)) / var, 0.9, 0.01);
  // In a run: reproducible from the seed, and not the white run.
  const std::vector<std::string> sets = {"walk.distance=0.3", "perturb.noise.attitude_rad=0.005"};
  RunJson a = run_scenario({kWalk, with(sets, {"perturb.noise.attitude_tau_s=1.0"}), 5, "", 0});
  RunJson b = run_scenario({kWalk, with(sets, {"perturb.noise.attitude_tau_s=1.0"}), 5, "", 0});
  RunJson c = run_scenario({kWalk, sets, 5, "", 0});
  EXPECT_EQ(physical_part(a).dump(), physical_part(b).dump());
  EXPECT_NE(a["body_final"].dump(), c["body_final"].dump());
}

// control.attitude_sensor = false (SPEC §4: "or the programmed one without an attitude sensor"):
// the controller reads the programme's attitude, so the attitude noise keys draw nothing and
// change nothing, and the run differs from one whose controller reads the true attitude.
TEST(Sensors, WithoutAnAttitudeSensorTheProgrammedAttitudeStandsIn) {
  const std::vector<std::string> base = {"walk.distance=0.3", "control.attitude_sensor=false"};
  RunJson quiet = run_scenario({kWalk, base, 5, "", 0});
  std::vector<std::string> loud = base;
  loud.insert(loud.end(), {"perturb.noise.attitude_rad=0.2", "perturb.noise.attitude_rate_rads=2.0"});
  RunJson noisy = run_scenario({kWalk, loud, 5, "", 0});
  RunJson q = physical_part(quiet), n = physical_part(noisy);
  q.erase("params");
  n.erase("params");
  EXPECT_EQ(q.dump(), n.dump()) << "no sensor, no noise drawn or read";
  EXPECT_TRUE(quiet["success"].get<bool>()) << quiet["failure_mode"];
  RunJson sensed = run_scenario({kWalk, {"walk.distance=0.3"}, 5, "", 0});
  // The true attitude (sagging, rocking with each swing) enters the latch; the programmed one is level.
  EXPECT_NE(quiet["body_final"].dump(), sensed["body_final"].dump());
}

TEST(StepGuard, AStanceAlongTheProgrammeCanNeedASmallerStepThanTheStartAndChattersAboveIt) {
  // The first 16 stages of a turn in place on the pole's side (the onto-top design's start):
  // the initial pose allows more than 1 ms, but from onto_top.12 on the stances allow less
  // (0.90-0.94 ms in onto_top.13-15).  At 1 ms leg 2's knee chatters period-2 there (its
  // foot at the cone every other step) and the foot ratchets 2 cm down the pole; at 0.5 ms
  // the same programme stands (slip below 2 mm) and reaches its hold.
  const std::vector<std::string> sets = {
      "sim.scheme=\"explicit\"", "pole.until=\"top\"", "pole.top_rearrange=false", "sim.dt_guard=false",
      "pole.top_plan=side 6 -0.040 15.0; side 4 -0.240 10.0; side 2 -0.600 5.0; body -0.3150 -0.3445 0 yaw -5.000; "
      "side 2 -0.580 5.0; side 5 -0.140 0.0; body -0.3150 -0.3567 0 yaw -10.000; side 2 -0.320 10.0; side 1 -0.840 40.0; "
      "side 5 -0.160 0.0; body -0.3150 -0.3618 0 yaw -12.500; side 2 -0.260 10.0; side 3 -0.600 20.0; side 4 -0.220 10.0; "
      "side 2 -0.220 15.0; top 6 -0.100 0.140"};
  const Model m = load_scenario(kPole, sets).model;
  EXPECT_GT(step_bound(m).allowed_s, 0.001);
  const StepBound along = step_bound(m, true);
  EXPECT_LT(along.allowed_s, 0.001);
  EXPECT_EQ(along.worst_stage.rfind("onto_top.", 0), 0u) << along.worst_stage;
  std::vector<std::string> at1 = sets, at05 = sets;
  at1.push_back("sim.dt_s=0.001");
  at05.push_back("sim.dt_s=0.0005");
  RunJson coarse = run_scenario({kPole, at1, 0, "", 0});
  EXPECT_EQ(coarse["failure_mode"], "slip");
  EXPECT_EQ(coarse["failure_stage"], "onto_top.15");
  RunJson fine = run_scenario({kPole, at05, 0, "", 0});
  EXPECT_EQ(fine["failure_stage"], "hold") << fine["failure_mode"];  // not on the top yet: the plan stops at 16 stages
  EXPECT_LT(fine["stage_stance_slip_max_m"]["onto_top.15"].get<double>(), 0.002);
}
