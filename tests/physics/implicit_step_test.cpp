// The linearly implicit step (core/physics/implicit_step.hpp): its mass matrix against
// Bullet's articulated-body algorithm, and the stability it buys.
#include <cmath>

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "core/control/drive.hpp"
#include "core/kinematics/robot_points.hpp"
#include "core/physics/contact.hpp"
#include "core/physics/implicit_step.hpp"
#include "core/physics/multibody.hpp"
#include "tests/physics/drive_lag.hpp"
#include "tests/physics/test_robot.hpp"

using namespace hexclimb;

namespace {
using test::flat_ground;
void posed(Multibody& mb) { test::pose_generally(mb); }
}  // namespace

TEST(MassMatrix, CompositeRigidBodyPassInvertsBulletsArticulatedBodyAlgorithm) {
  RobotModel model{RobotParams{}};
  Multibody mb(model);
  posed(mb);
  const Eigen::MatrixXd M = mb.mass_blocks().dense();
  const Eigen::MatrixXd Minv = mb.inverse_mass_matrix();
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(M.rows(), M.cols());
  EXPECT_LT((M * Minv - I).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((M - M.transpose()).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(MassMatrix, PointJacobianGivesTheFootVelocity) {
  RobotModel model{RobotParams{}};
  Multibody mb(model);
  posed(mb);
  Eigen::Matrix<double, 6 + kJoints, 1> v;
  for (int i = 0; i < v.size(); ++i) v[i] = 0.1 * std::sin(1.3 * i + 0.2);
  mb.set_velocity(v);
  const Multibody::MassBlocks mbk = mb.mass_blocks();
  for (int leg = 0; leg < kLegs; ++leg) {
    const Eigen::Vector3d tip = mb.link_point_world(3 * leg + 2, mb.shank_tip_local(leg));
    Eigen::Matrix<double, 9, 1> x;
    x.head<6>() = v.head<6>();
    x.tail<3>() = v.segment<3>(6 + 3 * leg);
    const Eigen::Vector3d vj = mbk.point_jacobian(leg, tip) * x;
    // Finite difference of Bullet's own kinematics.
    const double h = 1e-7;
    Multibody mb2(model);
    posed(mb2);
    mb2.set_velocity(v);
    mb2.advance_positions(h);
    const Eigen::Vector3d tip2 = mb2.link_point_world(3 * leg + 2, mb2.shank_tip_local(leg));
    EXPECT_LT((vj - (tip2 - tip) / h).norm(), 1e-5) << "leg " << leg + 1;
  }
}

TEST(ImplicitStep, AStiffDrivenJointOnASmallInertiaIsStableWhereTheExplicitStepDiverges) {
  // The robot's base welded, every joint under a PD with χ2 = 60 (ten times the default), leg 1's
  // γ driven to 0.6 rad: on the shank's small inertia the explicit damping alone needs h < 2 I / χ2.
  RobotModel model{RobotParams{}};
  const double kp = 1200, kd = 60, target = 0.6, h = 0.004;
  auto run = [&](bool implicit) -> double {
    Multibody mb(model, /*fixed_base=*/true);
    BaseState b{Eigen::Vector3d(0, 0, 1.0), Eigen::Quaterniond::Identity(), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
    std::array<double, kJoints> q{}, qd{};
    q[2] = 0.2;
    mb.set_state(b, q, qd);
    std::array<ContactLinear, kLegs> feet{};
    for (int k = 0; k < 500; ++k) {  // 2 s
      std::array<DriveLinear, kJoints> d{};
      for (int j = 0; j < kJoints; ++j) {
        const double gain_p = kp, gain_d = kd, goal = j == 2 ? target : 0;
        const double e = mb.q(j) - goal, ed = mb.qd(j);
        if (implicit) {
          d[j] = {-gain_p * e - gain_d * ed, gain_d, 1e6, 0};
        } else {
          mb.add_joint_torque(j, -gain_p * e - gain_d * ed);
        }
      }
      if (implicit) {
        ImplicitOutcome out;
        implicit_velocity_step(mb, h, d, feet, &out);
        mb.advance_positions(h);
      } else {
        mb.step(h);
      }
      if (!std::isfinite(mb.q(2)) || std::fabs(mb.q(2)) > 1e3) return NAN;
    }
    return mb.q(2);
  };
  const double expl = run(false), impl = run(true);
  EXPECT_TRUE(std::isnan(expl)) << "the explicit step should diverge at " << h << " s, settled at " << expl;
  ASSERT_TRUE(std::isfinite(impl));
  // Settled where the PD holds the shank against gravity: close to the target (a 1200 N·m/rad
  // spring under the shank's small gravity moment).
  EXPECT_NEAR(impl, target, 0.01);
  // The same settled angle as the explicit step at a small, stable step.
  Multibody mb(model, true);
  BaseState b{Eigen::Vector3d(0, 0, 1.0), Eigen::Quaterniond::Identity(), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  std::array<double, kJoints> q{}, qd{};
  q[2] = 0.2;
  mb.set_state(b, q, qd);
  for (int k = 0; k < 200000; ++k) {
    for (int j = 0; j < kJoints; ++j) mb.add_joint_torque(j, -kp * (mb.q(j) - (j == 2 ? target : 0)) - kd * mb.qd(j));
    mb.step(1e-5);
  }
  EXPECT_NEAR(impl, mb.q(2), 1e-6);
}

namespace {
/// The robot's base welded upright; every joint held at 0 by the drive law over the implicit
/// step (as core/sim/simulate.cpp builds it), leg 1's α (a vertical axis: no gravity moment)
/// following φ0 = w t.  `load` is added to α's shaft each step.  Checks the law on the applied
/// torque each step; returns the largest lag over the second half.
struct ImplicitJoint {
  double max_lag = 0, max_abs_m = 0, max_abs_u = 0, final_rate = 0;
  void run(const DriveParams& dp, double w, bool feed_forward, double load, double T, double h) {
    RobotModel model{RobotParams{}};
    Multibody mb(model, /*fixed_base=*/true);
    BaseState b{Eigen::Vector3d(0, 0, 1.0), Eigen::Quaterniond::Identity(), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
    std::array<double, kJoints> q{}, qd{};
    mb.set_state(b, q, qd);
    const std::array<ContactLinear, kLegs> feet{};
    for (int k = 0; k * h < T; ++k) {
      const double t = k * h;
      std::array<DriveLinear, kJoints> d{};
      for (int j = 0; j < kJoints; ++j) {
        const double phi0 = j == 0 ? w * t : 0.0, phi0d = j == 0 && feed_forward ? w : 0.0;
        const double rate_err = mb.qd(j) - phi0d;
        d[j] = {-dp.kp * (mb.q(j) - phi0) - dp.kd * rate_err, dp.kd, dp.u_max, dp.c_e};
      }
      const double rate0 = mb.qd(0);
      if (load != 0) mb.add_joint_torque(0, load);
      ImplicitOutcome out;
      implicit_velocity_step(mb, h, d, feet, &out);
      // The law holds on what was applied: |U| ≤ U_max, U linear in the rate below saturation,
      // M = U − c_e φ̇⁺ (the back-EMF of the end-of-step rate, outside the clamp).
      EXPECT_LE(std::fabs(out.u[0]), dp.u_max + 1e-9);
      if (!out.saturated[0]) EXPECT_NEAR(out.u[0], d[0].u0 - d[0].slope * (mb.qd(0) - rate0), 1e-9);
      else EXPECT_DOUBLE_EQ(std::fabs(out.u[0]), dp.u_max);
      EXPECT_NEAR(out.torque[0], out.u[0] - dp.c_e * mb.qd(0), 1e-9);
      max_abs_m = std::max(max_abs_m, std::fabs(out.torque[0]));
      max_abs_u = std::max(max_abs_u, std::fabs(out.u[0]));
      mb.advance_positions(h);
      if (t > T / 2) max_lag = std::max(max_lag, std::fabs(w * (t + h) - mb.q(0)));
    }
    final_rate = mb.qd(0);
  }
};
}  // namespace

TEST(ImplicitDrive, RateFeedForwardTracksARampWithTheExplicitLawsLag) {
  // The continuous law's lags (as the explicit DriveLaw test); the implicit step keeps them at 2 ms.
  expect_feed_forward_lags<ImplicitJoint>(0.002);
}

TEST(ImplicitDrive, VoltageSaturatesAndABackDrivenJointSeesMoreThanUmax) {
  DriveParams dp;
  dp.u_max = 20;
  ImplicitJoint j;
  j.run(dp, 0.0, true, 60.0, 0.5, 0.002);
  EXPECT_DOUBLE_EQ(j.max_abs_u, dp.u_max);
  EXPECT_GT(j.final_rate, 1.0);  // driven by the load
  EXPECT_GT(j.max_abs_m, dp.u_max + 0.4 * dp.c_e * j.final_rate);
}

namespace {
/// The whole robot, its drives holding a standing pose, dropped 1 cm onto flat ground: the
/// body's lowest point after the impact, its rebound, and the feet's settled depth.
struct Drop {
  double lowest_z = 1e9, rebound_z = -1e9, depth_m = 0;
};
Drop drop(bool implicit, double h, double contact_damping = ContactParams{}.damping) {
  RobotModel model{RobotParams{}};
  Multibody mb(model);
  ContactParams cp;
  cp.damping = contact_damping;
  const DriveParams dp;
  const std::vector<Obstacle> ground = flat_ground(1.0);
  // Standing pose: α 0, β 0.3, γ 1.6 on every leg; body so that the feet's balls are 1 cm up.
  std::array<double, kJoints> q{}, qd{};
  for (int leg = 0; leg < kLegs; ++leg) q[3 * leg + 1] = 0.3, q[3 * leg + 2] = 1.6;
  BaseState b{Eigen::Vector3d::Zero(), Eigen::Quaterniond::Identity(), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  const LegPoints lp0 = leg_points(model, b, 0, Eigen::Vector3d(q[0], q[1], q[2]), Eigen::Vector3d::Zero());
  b.world_p.z() = -lp0.world_p_foot.z() + model.p.foot_radius + 0.01;
  mb.set_state(b, q, qd);
  const std::array<double, kJoints> target = q;
  std::array<FootContact, kLegs> fc{};
  Drop out;
  bool hit = false;
  for (int k = 0; k * h < 1.5; ++k) {
    const BaseState s = mb.base();
    std::array<ContactLinear, kLegs> lin{};
    std::array<DriveLinear, kJoints> d{};
    for (int j = 0; j < kJoints; ++j) {
      const double e = mb.q(j) - target[j], ed = mb.qd(j);
      if (implicit) d[j] = {-dp.kp * e - dp.kd * ed, dp.kd, dp.u_max, dp.c_e};
      else mb.add_joint_torque(j, std::clamp(-dp.kp * e - dp.kd * ed, -dp.u_max, dp.u_max) - dp.c_e * ed);
    }
    for (int leg = 0; leg < kLegs; ++leg) {
      const LegPoints lp = leg_points(model, s, leg, Eigen::Vector3d(mb.q(3 * leg), mb.q(3 * leg + 1), mb.q(3 * leg + 2)),
                                      Eigen::Vector3d(mb.qd(3 * leg), mb.qd(3 * leg + 1), mb.qd(3 * leg + 2)));
      if (implicit) {
        foot_contact_linearise(cp, ground, lp.world_p_foot, lp.world_v_foot, model.p.foot_radius, &fc[leg], &lin[leg]);
      } else {
        foot_contact(cp, ground, lp.world_p_foot, lp.world_v_foot, model.p.foot_radius, &fc[leg]);
        if (fc[leg].active) mb.add_link_force_at(3 * leg + 2, fc[leg].world_f, fc[leg].world_p_contact, lp.world_p_shank_com);
      }
    }
    if (implicit) {
      ImplicitOutcome o;
      implicit_velocity_step(mb, h, d, lin, &o);
      for (int leg = 0; leg < kLegs; ++leg)
        foot_contact_settle(cp, o.force[leg], o.regime[leg], lin[leg].n, &fc[leg]);
      mb.advance_positions(h);
    } else {
      mb.step(h);
    }
    const double z = mb.base().world_p.z();
    if (!std::isfinite(z)) return Drop{NAN, NAN, NAN};
    hit |= fc[0].active;
    if (hit && k * h < 0.3) out.lowest_z = std::min(out.lowest_z, z);
    if (hit && k * h >= 0.3 && k * h < 0.6) out.rebound_z = std::max(out.rebound_z, z);
  }
  for (const FootContact& c : fc) out.depth_m += c.depth_m / kLegs;
  return out;
}
}  // namespace

TEST(ImplicitStep, ADroppedRobotLandsReboundsAndSettlesAsTheFineExplicitReference) {
  const Drop ref = drop(false, 1e-4), imp = drop(true, 0.002);
  ASSERT_GT(ref.depth_m, 0);
  // Settled depth within 5 % (the weight over six feet on c_n); the impact's lowest point and
  // the body's height after it within 5 % of the 1 cm drop and of the settled depth.
  EXPECT_NEAR(imp.depth_m, ref.depth_m, 0.05 * ref.depth_m);
  EXPECT_NEAR(imp.lowest_z, ref.lowest_z, 0.05 * 0.01);
  EXPECT_NEAR(imp.rebound_z, ref.rebound_z, 0.05 * ref.depth_m);
}

TEST(ImplicitStep, AHundredTimesTheFeetsDampingIsStableImplicitlyWhereTheExplicitStepFails) {
  // d_n × 100: the feet's depth-proportional damping on a shank's small effective mass needs the
  // explicit step below 2 / β; implicitly the same drop matches the fine explicit reference.
  const double dn = 100 * ContactParams{}.damping;
  const Drop ref = drop(false, 1e-4, dn), imp = drop(true, 0.002, dn), expl = drop(false, 0.002, dn);
  ASSERT_GT(ref.depth_m, 0);
  EXPECT_NEAR(imp.depth_m, ref.depth_m, 0.05 * ref.depth_m);
  EXPECT_NEAR(imp.lowest_z, ref.lowest_z, 0.05 * 0.01);
  EXPECT_FALSE(std::fabs(expl.depth_m - ref.depth_m) < 0.05 * ref.depth_m &&
               std::fabs(expl.lowest_z - ref.lowest_z) < 0.05 * 0.01)
      << "the explicit step should fail at 2 ms: depth " << expl.depth_m << ", lowest " << expl.lowest_z;
}

TEST(ImplicitStep, AFootDraggedAcrossTheGroundSlidesOnTheConeItself) {
  // The base welded, leg 1's foot 3 mm into ground of k_f 0.3, its α driven 0.3 rad away: the
  // drive's sideways pull (up to U_max / reach ≈ 150 N) is far above k_f N.  The force applied
  // over each step lies inside the cone, on it whenever the foot slides, and the foot slides.
  RobotModel model{RobotParams{}};
  Multibody mb(model, /*fixed_base=*/true);
  const ContactParams cp;
  const DriveParams dp;
  const std::vector<Obstacle> ground = flat_ground(0.3);
  std::array<double, kJoints> q{}, qd{};
  for (int leg = 0; leg < kLegs; ++leg) q[3 * leg + 1] = 0.3, q[3 * leg + 2] = 1.6;
  q[7] = q[10] = q[13] = q[16] = 1.0;  // the other feet lifted clear
  BaseState b{Eigen::Vector3d::Zero(), Eigen::Quaterniond::Identity(), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  const LegPoints lp0 = leg_points(model, b, 0, Eigen::Vector3d(q[0], q[1], q[2]), Eigen::Vector3d::Zero());
  b.world_p.z() = -lp0.world_p_foot.z() + model.p.foot_radius - 0.003;
  mb.set_state(b, q, qd);
  std::array<double, kJoints> target = q;
  target[0] = 0.3;
  const double h = 0.002;
  FootContact fc{};
  int sliding = 0, touching = 0;
  double slid = 0;
  for (int k = 0; k < 200; ++k) {
    std::array<DriveLinear, kJoints> d{};
    for (int j = 0; j < kJoints; ++j)
      d[j] = {-dp.kp * (mb.q(j) - target[j]) - dp.kd * mb.qd(j), dp.kd, dp.u_max, dp.c_e};
    const LegPoints lp = leg_points(model, mb.base(), 0, Eigen::Vector3d(mb.q(0), mb.q(1), mb.q(2)),
                                    Eigen::Vector3d(mb.qd(0), mb.qd(1), mb.qd(2)));
    std::array<ContactLinear, kLegs> lin{};
    foot_contact_linearise(cp, ground, lp.world_p_foot, lp.world_v_foot, model.p.foot_radius, &fc, &lin[0]);
    ImplicitOutcome o;
    implicit_velocity_step(mb, h, d, lin, &o);
    foot_contact_settle(cp, o.force[0], o.regime[0], lin[0].n, &fc);
    mb.advance_positions(h);
    if (o.regime[0] == FootRegime::Released) continue;
    ++touching;
    const double fn = o.force[0].z(), ft = o.force[0].head<2>().norm();
    EXPECT_GT(fn, 0) << k;
    EXPECT_LE(ft, 0.3 * fn + 1e-9) << k;
    if (o.regime[0] == FootRegime::Sliding) {
      ++sliding;
      EXPECT_NEAR(ft, 0.3 * fn, 1e-9) << k;
    }
    slid += fc.slip_step_m;
  }
  EXPECT_GT(touching, 150);
  EXPECT_GT(sliding, 20);
  EXPECT_GT(slid, 0.01);  // the foot really went across the ground
}

TEST(ImplicitStep, ADriveReadingOtherVelocitiesIsSolvedExactlyAsTheDenseSystem) {
  // A drive whose law reads the body's rate and other joints' rates (DriveRow: the beam's balance
  // law on β3 through ξ̇_c) breaks the arrow shape; the step solves it by Sherman–Morrison–Woodbury.
  // Its end velocity must satisfy the dense 24 × 24 step equation M (v⁺ − v − Δ_free) = h τ(v⁺)
  // with τ_j = U_j − c_e φ̇⁺_j, U_j = u0 − slope Δ_j − w·Δ, and the row must matter (a solve
  // without it misses the equation by far more than the tolerance).
  RobotModel model{RobotParams{}};
  Multibody mb(model);
  posed(mb);
  Eigen::Matrix<double, 6 + kJoints, 1> v0;
  for (int i = 0; i < v0.size(); ++i) v0[i] = 0.3 * std::sin(0.7 * i + 0.4);
  mb.set_velocity(v0);
  const double h = 0.002;
  const DriveParams dp;
  std::array<DriveLinear, kJoints> d{};
  for (int j = 0; j < kJoints; ++j) d[j] = {2.0 * std::cos(1.1 * j), dp.kd, 1e6, dp.c_e};
  DriveRows rows{};
  rows[0].joint = 7;   // leg 3's β, as the balance law
  rows[1].joint = 10;  // a second row (leg 4's β)
  for (int i = 0; i < 6 + kJoints; ++i) {
    rows[0].w[i] = 8.0 * std::sin(0.9 * i + 0.1);
    rows[1].w[i] = 5.0 * std::cos(0.5 * i + 0.3);
  }
  const std::array<ContactLinear, kLegs> feet{};
  Multibody ref(model);  // the free update alone, from the same state
  posed(ref);
  ref.set_velocity(v0);
  const Eigen::MatrixXd M = ref.mass_blocks().dense();
  ref.free_velocity_update(h);
  const Eigen::Matrix<double, 6 + kJoints, 1> dfree = ref.velocity() - v0;

  auto residual = [&](const DriveRows* r, Eigen::Matrix<double, 6 + kJoints, 1>* v_out) {
    Multibody m2(model);
    posed(m2);
    m2.set_velocity(v0);
    ImplicitOutcome out;
    implicit_velocity_step(m2, h, d, feet, &out, r);
    EXPECT_TRUE(out.converged);
    const Eigen::Matrix<double, 6 + kJoints, 1> v1 = m2.velocity(), delta = v1 - v0;
    Eigen::Matrix<double, 6 + kJoints, 1> tau = Eigen::Matrix<double, 6 + kJoints, 1>::Zero();
    for (int j = 0; j < kJoints; ++j) {
      double u = d[j].u0 - d[j].slope * delta[6 + j];
      for (const DriveRow& row : rows)
        if (row.joint == j) u -= row.w.dot(delta);
      tau[6 + j] = u - d[j].c_e * v1[6 + j];
      if (r) {
        EXPECT_NEAR(out.u[j], u, 1e-9 * (1 + std::fabs(u))) << j;
      }
    }
    if (v_out) *v_out = v1;
    return (M * (delta - dfree) - h * tau).cwiseAbs().maxCoeff();
  };
  Eigen::Matrix<double, 6 + kJoints, 1> with, without;
  const double r_with = residual(&rows, &with), r_without = residual(nullptr, &without);
  EXPECT_LT(r_with, 1e-10);
  EXPECT_GT(r_without, 1e-4) << "the rows should change the step";
  EXPECT_GT((with - without).cwiseAbs().maxCoeff(), 1e-4);
}
