#pragma once
// The robot as a floating-base Bullet btMultiBody: body + 6 legs × (hip housing,
// thigh, shank), 18 revolute joints, 24 DOF.  Link index = joint index =
// 3·leg + k (k = 0 α, 1 β, 2 γ).  Joint axes follow the convention of
// core/kinematics/leg.hpp, so that Bullet's joint angles are exactly (α, β, γ).
//
// Stepping uses Bullet's lower-level pair (articulated-body accelerations with
// velocity update, then position update: semi-implicit Euler) with gravity and
// all forces added explicitly each step; there is no Bullet collision world —
// contacts are the analytic model of core/physics/contact.hpp.
#include <array>
#include <memory>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "core/model/robot.hpp"

class btMultiBody;

namespace hexclimb {

struct BaseState {
  Eigen::Vector3d world_p;    ///< body centre [m]
  Eigen::Quaterniond world_q; ///< body → world rotation
  Eigen::Vector3d world_v;    ///< [m/s]
  Eigen::Vector3d world_w;    ///< angular velocity [rad/s]
};

class Multibody {
 public:
  /// `fixed_base`: the body is welded to the world (tests: a leg as a pendulum).
  explicit Multibody(const RobotModel& model, bool fixed_base = false);
  ~Multibody();
  Multibody(const Multibody&) = delete;
  Multibody& operator=(const Multibody&) = delete;

  void set_state(const BaseState& base, const std::array<double, kJoints>& q, const std::array<double, kJoints>& qd);
  BaseState base() const;
  double q(int j) const;
  double qd(int j) const;

  /// Forces for the next step (cleared after each step).
  void add_body_force(const Eigen::Vector3d& world_f);
  /// A force at a world point of a link (adds the torque about the link's centre of mass).
  void add_link_force_at(int link, const Eigen::Vector3d& world_f, const Eigen::Vector3d& world_p,
                         const Eigen::Vector3d& world_p_com);
  void add_joint_torque(int j, double tau_nm);

  /// Adds gravity, integrates one step of length dt, clears forces.
  void step(double dt);

  /// The generalised inverse mass matrix M⁻¹ at the current configuration (24 × 24;
  /// coordinates: base linear velocity (world), base angular velocity (world), the 18
  /// joint rates; forces conjugate to them).  Column i is the velocity that a unit
  /// generalised impulse i gives the robot at rest (one velocity update of Bullet's
  /// articulated-body algorithm, no gravity).  Leaves the state as it found it.
  Eigen::MatrixXd inverse_mass_matrix();

  /// Bullet's own world position of a point given in a link's frame (for cross-checks).
  Eigen::Vector3d link_point_world(int link, const Eigen::Vector3d& local) const;
  /// Local position of the foot tip in the shank frame.
  Eigen::Vector3d shank_tip_local(int leg) const;
  /// Kinetic + gravitational potential energy [J] (for conservation tests).
  double energy() const;
  /// Joint-space accelerations for zero velocity and the current forces (dt = 0 ABA), for tests.
  btMultiBody* raw() { return mb_.get(); }

 private:
  const RobotModel& model_;
  struct Deleter { void operator()(btMultiBody*) const; };
  std::unique_ptr<btMultiBody, Deleter> mb_;
  struct Scratch;
  std::unique_ptr<Scratch> scratch_;
};

}  // namespace hexclimb
