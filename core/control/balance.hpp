#pragma once
// The beam's balance pole (SPEC §6.4; the paper's stabilising law): while only two feet
// stand there is no static stability, and the two straightened middle legs, swung together
// as one rigid pole about the body's long axis, give the body the reaction torque that
// keeps the centre of mass over the support line.
//
// In hexclimb's angles (core/kinematics/leg.hpp) the straight sideways leg is β = 0 (the
// paper's π/2), and the convention is mirror-symmetric: β > 0 lifts the knee on both sides,
// about the axis (s cos α, −sin α, 0) of the body frame (s = −1 for leg 3 on the right,
// +1 for leg 4), so the two legs tilt as one rigid pole when β4 = −β3.  A drive torque τ3 on
// β3 turns leg 3 about −x and the body by the reaction about +x; with τ4 = −τ3 the body gets
// 2τ3 about its long axis.  So, with ξ_c the centre of mass's deviation from the support
// line towards the body's left (the world ξ = y on the beam):
//
//   two feet (BalanceMode::TwoFeet):  U3 = (c3 ξ_c + c4 ξ̇_c)/2 − c6 β3 − c7 β̇3 + G3
//     (over the middle of a pair's step; over lift_share of it at each end, the return law)
//   four feet (BalanceMode::Return):  U3 = −c5 (χ1 β3 + χ2 β̇3) − c2 β̇3 + G3
//   both:                             U4 = −c1 (χ1 (β4 + β3) + χ2 β̇4) − c2 β̇4 + G4
//
// G_i is the exact gravity moment of the straight leg (γ = 0) at its sensed α, β and the
// sensed attitude, as the drive torque that holds it (core/statics/stance.hpp leg_statics:
// Σ m g·∂p/∂β over thigh and shank — the paper's (m1 + m2) g (3 l1 + l2)/4 · sin β is this
// only for m1 = m2).  The paper prints the law with ξ̇_c and ξ̈_c and gains whose signs
// disagree with its drive law; this is its intent (a PD on the deviation; β4 tracking the
// mirror of β3 by a damped PD with the drive's own χ1, χ2 scaled by c1; the return a PD
// towards straight).  The two-foot gains c3, c4, c6, c7 are designed from a model of the
// two-foot stance by pole placement (core/control/balance_design.hpp: c6 and c7 drive the pole
// away from straight, which makes the body lean so that gravity brings it back; a damping of
// the pole there leaves an unstable root).  U replaces the drive law's U0 for β3 and β4 in
// those stages; the saturation at U_max and the back-EMF still apply (core/sim/simulate.cpp,
// drives).
//
// What the controller knows (SPEC §4): the encoders, the attitude sensor and the programme.
// ξ_c is estimated from those only:
//  - the standing feet are where the controller has them (the programme's stance targets,
//    re-latched where they were sensed at touch-down: ProgrammedState);
//  - the body position is leg odometry over them: p̂ = mean_i (f_i − R̃ (attach_i + FK(φ̃_i)));
//  - the centre of mass is the mass model's (body, hip housings, thighs, shanks) at p̂, R̃, φ̃;
//  - ξ_c is its horizontal distance from the line through the two standing feet, signed
//    towards the body's left;
//  - ξ̇_c is the derivative of that estimate along the sensed motion (φ̃ + h φ̃̇, R̃ turned
//    by h ω̃), a central difference of the kinematic estimate, not of its history.
//
// Under sim.scheme = "implicit" the law is a drive command over the step like the drive law
// (core/physics/implicit_step.hpp): its rate terms are taken at the step's end.  c7 β̇3, c2 β̇4
// and β4's χ2 are each drive's own rate (slope3, slope4); c4 ξ̇_c/2 is linear in the body's
// rate and every joint's rate (ξ̇_c = g·v, g = ∂ξ_c/∂(ω, φ) by forward differences of the same
// estimate), so U3 carries the whole row −(c4/2) g (row3, a DriveRow).  Left explicit (at the
// step's start), as every spring: c3 ξ_c, c6 β3, the return's χ1 β3 and β4's χ1 (β4 + β3).
#include <array>
#include <string>

#include <Eigen/Core>

#include "core/control/drive.hpp"
#include "core/control/sensors.hpp"
#include "core/model/robot.hpp"
#include "core/motion/programme.hpp"

namespace hexclimb {

struct BalanceParams {
  bool enabled = true;  ///< false: the middle legs hold their straight pose with the ordinary drive law
  double c1 = 1.0;      ///< β4's tracking of −β3, in units of the β drive's χ1, χ2 [-]
  double c2 = 6.0;      ///< extra damping of leg 4's β (both laws) and of β3 on four feet [N·m·s/rad]
  // The two-foot gains, placed at designed_balance_poles() on the shipped beam (balance_design.hpp).
  double c3 = 589.43;     ///< gain on ξ_c [N]
  double c4 = 123.82;     ///< gain on ξ̇_c [N·s]
  double c5 = 0.03;     ///< return towards straight on four feet, in units of χ1, χ2 [-]
  double c6 = -0.729;     ///< two feet: gain on β3 (< 0: drives the pole away from straight) [N·m/rad]
  double c7 = -1.3346;    ///< two feet: gain on β̇3 (< −c_e: the same for its rate) [N·m·s/rad]
  /// The two-foot law runs over the middle of a pair's step only: over this share of the stage at
  /// its start and at its end the swinging feet are still (or again) loaded, the body is held,
  /// and the pole, driven away from straight by c6, c7, would run away; the return law runs there [-].
  double lift_share = 0.12;

  template <class V>
  void fields(V& v) {
    v("balance.enabled", enabled,
      "the middle legs as a balance pole while two feet stand (false: they hold their straight pose with the ordinary drive law)");
    v("balance.c1", c1, "-", 0, 100, "leg 4 tracks the mirror of leg 3 (one rigid pole) with c1 times the beta drive's chi1, chi2");
    v("balance.c2", c2, "N*m*s/rad", 0, 1e4, "extra damping of leg 4's beta (both laws) and of beta3 in the four-foot return");
    v("balance.c3", c3, "N", 0, 1e6, "stabilising law: gain on the centre of mass's deviation from the support line");
    v("balance.c4", c4, "N*s", 0, 1e6, "stabilising law: gain on the deviation's rate");
    v("balance.c5", c5, "-", 0, 100, "on four feet the middle legs return towards straight with c5 times the beta drive's chi1, chi2");
    v("balance.c6", c6, "N*m/rad", -1e4, 1e4, "stabilising law on two feet: gain on beta3 (negative: the pole is driven away from straight and the body's lean brings it back)");
    v("balance.c7", c7, "N*m*s/rad", -1e4, 1e4, "stabilising law on two feet: gain on beta3's rate (replaces c2 there; below -c_e: see balance_design.hpp)");
    v("balance.lift_share", lift_share, "-", 0, 0.45,
      "the two-foot law runs over the middle of a pair's step only; the return law over this share of the stage at each end (the swinging feet still or again loaded)");
  }
};

/// The estimate the law uses (for metrics and tests).
struct BalanceEstimate {
  double xi_c_m = 0;        ///< centre of mass from the support line, towards the body's left [m]
  double xi_dot_mps = 0;    ///< its rate [m/s]
  Eigen::Vector3d com = Eigen::Vector3d::Zero();  ///< estimated centre of mass, world [m]
  int standing = 0;         ///< feet the estimate stands on
};

/// ξ_c and ξ̇_c from the sensed state, the standing feet `feet` (world, where the controller
/// has them) and `standing` (which legs stand).  With fewer than two standing feet, zero.
BalanceEstimate estimate_balance(const RobotModel& robot, const SensorReadings& sensed,
                                 const std::array<Eigen::Vector3d, kLegs>& feet, const std::array<bool, kLegs>& standing);

/// ∂ξ̇_c/∂v: ξ̇_c of estimate_balance as g·v over Multibody::velocity()'s coordinates (base ω
/// from the attitude reading, the joint rates from the encoders; base v: 0) [m/s per unit].
/// With fewer than two standing feet, zero.
Eigen::Matrix<double, 6 + kJoints, 1> xi_rate_gradient(const RobotModel& robot, const SensorReadings& sensed,
                                                        const std::array<Eigen::Vector3d, kLegs>& feet,
                                                        const std::array<bool, kLegs>& standing);

/// Drive voltages U0 (before saturation) of β3 and β4 [N·m].
struct BalanceCommand {
  double u3 = 0, u4 = 0;
  /// −∂U/∂β̇ of each on its own joint's rate beyond row3 (the implicit step's slope) [N·m·s/rad]
  double slope3 = 0, slope4 = 0;
  /// two feet: −∂U3/∂v through ξ̇_c, −(c4/2) ∂ξ̇_c/∂v over the coordinates of
  /// Multibody::velocity() (base v, base ω world, joint rates; base v does not enter); zero otherwise
  Eigen::Matrix<double, 6 + kJoints, 1> row3 = Eigen::Matrix<double, 6 + kJoints, 1>::Zero();
  BalanceEstimate est;
};
/// `rate_row`: also row3 (the implicit scheme's; the explicit one takes U as it is).
BalanceCommand balance_law(const RobotModel& robot, const BalanceParams& p, const DriveParams& beta, BalanceMode mode,
                           const SensorReadings& sensed, const std::array<Eigen::Vector3d, kLegs>& feet,
                           const std::array<bool, kLegs>& standing, bool rate_row = false);

/// The gravity moment of `leg` held straight (γ = 0) at the sensed α, β and attitude, as the
/// β drive torque that holds it [N·m].
double straight_leg_gravity_moment(const RobotModel& robot, int leg, const SensorReadings& sensed);

/// The joint indices the law drives: β of legs 3 and 4.
constexpr int kBalanceJoint3 = 3 * 2 + 1, kBalanceJoint4 = 3 * 3 + 1;

}  // namespace hexclimb
