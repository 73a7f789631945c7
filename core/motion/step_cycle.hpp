#pragma once
// The step cycle (paper Fig. 2, SPEC §4): a swing foot moves on a half-ellipse
// over the chord A → B, in the plane spanned by ρ = B − A and the part of e_n
// orthogonal to ρ:  x' = −|ρ|/2 · cos φ,  y' = h · sin φ,  φ = π λ(t).
// It leaves A and lands on B with zero velocity (λ̇ = 0 at both ends).
#include <cmath>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "core/motion/blend.hpp"

namespace hexclimb {

struct StepCycle {
  Eigen::Vector3d A, B;   ///< lift-off and touch-down points, world [m]
  Eigen::Vector3d e_n;    ///< orientation of the step plane (unit; up for walking)
  double height_m;        ///< apex height above the chord [m]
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
  return m;
}

}  // namespace hexclimb
