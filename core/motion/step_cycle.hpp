#pragma once
// The step cycle (paper Fig. 2, SPEC §4): a swing foot moves on a half-ellipse
// over the chord A → B, in the plane spanned by ρ = B − A and the part of e_n
// orthogonal to ρ:  x' = −|ρ|/2 · cos φ,  y' = (d_y + y_s) sin φ − y_s,  φ = π λ(t).
// It leaves and lands with zero velocity (λ̇ = 0 at both ends).
//
// The paper's y_s presses the chord's end points into the support: the foot
// stands at A + press_A before and at B + press_B after the swing, with the
// press blended in and out as −y_s (1 − sin φ).  The press is a vector here
// (the paper's −y_s·e_y is the special case along the step plane), so that a
// manoeuvre can shape the servo error of a squeezing stance (pole_climb).
#include <cmath>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "core/motion/blend.hpp"

namespace hexclimb {

struct StepCycle {
  Eigen::Vector3d A, B;   ///< lift-off and touch-down points, world [m]
  Eigen::Vector3d e_n;    ///< orientation of the step plane (unit; up for walking)
  double height_m;        ///< apex height above the chord [m] (d_y)
  Eigen::Vector3d press_A = Eigen::Vector3d::Zero();  ///< foot at lift-off = A + press_A [m]
  Eigen::Vector3d press_B = Eigen::Vector3d::Zero();  ///< foot at touch-down = B + press_B [m]
};

struct PointMotion {
  Eigen::Vector3d p;  ///< [m]
  Eigen::Vector3d v;  ///< [m/s]
};

inline PointMotion step_cycle(const StepCycle& c, double t, double t0, double duration) {
  const Blend b = blend(t, t0, duration);
  const Eigen::Vector3d rho = c.B - c.A;
  const double len = rho.norm();
  Eigen::Vector3d ex = len > 1e-12 ? Eigen::Vector3d(rho / len) : Eigen::Vector3d::Zero();
  Eigen::Vector3d ey = c.e_n - ex * ex.dot(c.e_n);  // ∥ ρ × (e_n × ρ)
  const double ny = ey.norm();
  ey = ny > 1e-12 ? Eigen::Vector3d(ey / ny) : Eigen::Vector3d::Zero();
  const double phi = M_PI * b.lambda, phi_dot = M_PI * b.lambda_dot;
  const Eigen::Vector3d centre = (c.A + c.B) / 2;
  const double dx = len / 2;
  PointMotion m;
  m.p = centre - dx * std::cos(phi) * ex + c.height_m * std::sin(phi) * ey;
  m.v = (dx * std::sin(phi) * ex + c.height_m * std::cos(phi) * ey) * phi_dot;
  const Eigen::Vector3d& press = phi < M_PI / 2 ? c.press_A : c.press_B;
  m.p += press * (1 - std::sin(phi));
  m.v -= press * std::cos(phi) * phi_dot;
  return m;
}

}  // namespace hexclimb
