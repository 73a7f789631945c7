#pragma once
// The robot's parameters (SPEC §1) and the immutable robot model built from them.
//
// Frames and numbering (SPEC §1): body frame origin at the body centre, x forward
// (towards legs 5, 6), y left, z up.  Legs 1, 2 rear, 3, 4 middle, 5, 6 front;
// even legs on the left (y = +b/2), odd legs on the right.  In code legs are
// indexed 0..5 (leg number − 1); joint index = 3·leg + k, k = 0 α, 1 β, 2 γ.
#include <array>
#include <cstdint>
#include <string>

#include <Eigen/Core>

#include "core/sim/params.hpp"

namespace hexclimb {

constexpr int kLegs = 6;
constexpr int kJoints = 18;
constexpr double kGravity = 9.81;  ///< m/s², along −z of the world

struct RobotParams {
  double a = 0.6;    ///< body length [m]
  double b = 0.3;    ///< body width [m]
  double c = 0.06;   ///< body height [m]
  double l1 = 0.3;   ///< thigh length [m]
  double l2 = 0.198; ///< shank length [m]
  double body_mass = 12.0;   ///< body incl. the six hip housings [kg]
  double hip_mass = 0.1;     ///< each hip housing (between α and β), part of body_mass [kg]
  double thigh_mass = 0.9;   ///< [kg]
  double shank_mass = 0.6;   ///< [kg]
  double hip_radius = 0.03;  ///< hip housing radius (inertia only) [m]
  double hip_offset = 0.03;  ///< attachments (α axes) this far outboard of the side faces: the hip housings; SPEC §1: 0.03 [m]
  double thigh_radius = 0.025; ///< thigh collision capsule radius [m]
  double shank_radius = 0.018; ///< shank collision capsule radius [m]
  double body_margin = 0.005;  ///< collision margin around the body box [m]
  double foot_length = 0.02;   ///< shank tip length that counts as foot [m]
  double foot_radius = 0.015;  ///< the foot is a ball of this radius centred at the shank tip [m]
  // Joint limits (a real leg's stops); passing one is recorded as an event.
  double alpha_min = -1.4, alpha_max = 1.4;  ///< [rad]
  double beta_min = -1.8, beta_max = 1.8;    ///< [rad]
  double gamma_min = -0.2, gamma_max = 3.0;  ///< [rad]

  template <class V>
  void fields(V& v) {
    v("robot.a", a, "m", 0.05, 10, "body length (along x)");
    v("robot.b", b, "m", 0.02, 10, "body width (along y)");
    v("robot.c", c, "m", 0.005, 5, "body height (along z)");
    v("robot.l1", l1, "m", 0.01, 10, "thigh length");
    v("robot.l2", l2, "m", 0.01, 10, "shank length");
    v("robot.body_mass", body_mass, "kg", 0.01, 1e4, "body mass including the six hip housings");
    v("robot.hip_mass", hip_mass, "kg", 1e-4, 1e3, "mass of each hip housing (part of body_mass)");
    v("robot.thigh_mass", thigh_mass, "kg", 1e-3, 1e3, "mass of each thigh");
    v("robot.shank_mass", shank_mass, "kg", 1e-3, 1e3, "mass of each shank");
    v("robot.hip_radius", hip_radius, "m", 1e-4, 1, "hip housing radius (inertia)");
    v("robot.hip_offset", hip_offset, "m", 0, 0.5,
      "attachments (alpha axes) this far outboard of the body's side faces (SPEC §1: 0, on the faces)");
    v("robot.thigh_radius", thigh_radius, "m", 1e-4, 1, "thigh collision radius");
    v("robot.shank_radius", shank_radius, "m", 1e-4, 1, "shank collision radius");
    v("robot.body_margin", body_margin, "m", 1e-4, 1, "collision margin around the body box");
    v("robot.foot_length", foot_length, "m", 1e-4, 1, "length of the shank tip that belongs to the foot");
    v("robot.foot_radius", foot_radius, "m", 1e-4, 0.2, "radius of the ball foot centred at the shank tip");
    v("limits.alpha_min", alpha_min, "rad", -3.2, 0, "α lower stop");
    v("limits.alpha_max", alpha_max, "rad", 0, 3.2, "α upper stop");
    v("limits.beta_min", beta_min, "rad", -3.2, 0, "β lower stop");
    v("limits.beta_max", beta_max, "rad", 0, 3.2, "β upper stop");
    v("limits.gamma_min", gamma_min, "rad", -3.2, 0, "γ lower stop");
    v("limits.gamma_max", gamma_max, "rad", 0, 3.2, "γ upper stop");
  }
};

/// Immutable geometry derived from RobotParams.
struct RobotModel {
  RobotParams p;
  std::array<Eigen::Vector3d, kLegs> body_p_attach;  ///< attachment points in the body frame [m]
  std::array<int, kLegs> side;                      ///< +1 left (even leg numbers), −1 right
  double total_mass;                                ///< [kg]
  double torque_norm_nm;                            ///< T_n = m g a/2 [N·m]
  std::array<double, kJoints> joint_min, joint_max; ///< [rad]

  explicit RobotModel(const RobotParams& params);
  RobotModel() : RobotModel(RobotParams{}) {}
  int leg_number(int leg) const { return leg + 1; }
};

}  // namespace hexclimb
