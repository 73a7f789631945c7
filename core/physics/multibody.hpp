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

  /// Adds gravity, integrates one step of length dt, clears forces (every force explicit).
  void step(double dt);

  /// The two halves of a step for a linearly implicit scheme (core/physics/implicit_step.hpp):
  /// `free_velocity_update` adds gravity and updates the velocities by dt·M⁻¹(forces added so
  /// far − bias) (Bullet's articulated-body algorithm), then clears forces; the scheme then
  /// sets the velocities it solved for (`set_velocity`), and `advance_positions` moves the
  /// positions by dt with them.
  void free_velocity_update(double dt);
  void advance_positions(double dt);
  /// Generalised velocity in the coordinates of inverse_mass_matrix(): base v, base ω (world), joint rates.
  Eigen::Matrix<double, 6 + kJoints, 1> velocity() const;
  void set_velocity(const Eigen::Matrix<double, 6 + kJoints, 1>& v);

  /// The joint-space mass matrix M at the current configuration, in the coordinates of
  /// inverse_mass_matrix(), from one composite-rigid-body pass over Bullet's links.  A tree of
  /// a floating base and six 3-link legs gives it an arrow shape: the base block, each leg's
  /// coupling to the base, each leg's own 3 × 3 block (legs do not couple to each other).
  /// It also keeps each joint's world axis and pivot, for point Jacobians.
  struct MassBlocks {
    Eigen::Matrix<double, 6, 6> base;                     ///< base × base
    std::array<Eigen::Matrix<double, 6, 3>, kLegs> coupling;  ///< base × leg joints
    std::array<Eigen::Matrix3d, kLegs> legs;              ///< leg joints × leg joints
    Eigen::Vector3d base_p;                               ///< base centre of mass [m]
    bool fixed_base = false;                              ///< the base is welded: its 6 rows do not move
    std::array<Eigen::Vector3d, kJoints> axis, pivot;     ///< world joint axes and pivots
    /// Velocity of a world point x moving with the leg's shank: J · (v, ω, φ̇_leg) (3 × 9).
    Eigen::Matrix<double, 3, 9> point_jacobian(int leg, const Eigen::Vector3d& x) const;
    /// The whole M (24 × 24), for tests.
    Eigen::MatrixXd dense() const;
  };
  MassBlocks mass_blocks() const;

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
