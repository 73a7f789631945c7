// The linearly implicit step (core/physics/implicit_step.hpp): its mass matrix against
// Bullet's articulated-body algorithm, and the stability it buys.
#include <cmath>

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "core/physics/implicit_step.hpp"
#include "core/physics/multibody.hpp"

using namespace hexclimb;

namespace {
void posed(Multibody& mb) {
  BaseState b{Eigen::Vector3d(0.3, -0.2, 0.5),
              Eigen::Quaterniond(Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized())),
              Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  std::array<double, kJoints> q{}, qd{};
  for (int j = 0; j < kJoints; ++j) q[j] = 0.1 * (j % 3 + 1) * (j % 2 ? 1 : -1) + (j % 3 == 2 ? 1.5 : 0);
  mb.set_state(b, q, qd);
}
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
          d[j] = {-gain_p * (e + h * ed) - gain_d * ed, gain_d + h * gain_p, 1e6, 0};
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
