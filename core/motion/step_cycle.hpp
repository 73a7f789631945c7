#pragma once
// The step cycle (paper Fig. 2, SPEC §4): a swing foot moves on a half-ellipse
// over the chord A → B, in the plane spanned by ρ = B − A and the part of e_n
// orthogonal to ρ:  x' = −|ρ|/2 · cos φ,  y' = d_y sin φ,  φ = π λ(t).
// It leaves and lands with zero velocity (λ̇ = 0 at both ends).
//
// Pressed stances (pole_climb): a stance foot may stand at its chord end plus a
// press vector (B + press_B), i.e. inside the surface, so that the servo error
// squeezes it.  The swing then runs in three sub-phases, each blended with λ:
// release (A + press_A → A, still on the surface), the half-ellipse A → B, and
// press (B → B + press_B, after touch-down).  The press is thus applied only to
// a foot already anchored at B, and comes out as the force the press vector was
// shaped for.  `chord_window` keeps the foot moving only along the step plane's
// normal over that fraction of the ellipse at each end, so a foot leaves and
// meets the surface without being dragged along it.  With no press and no
// window this is exactly the paper's half-ellipse.
#include <cmath>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "core/motion/blend.hpp"

namespace hexclimb {

struct StepCycle {
  Eigen::Vector3d A, B;   ///< lift-off and touch-down points on the support, world [m]
  Eigen::Vector3d e_n;    ///< orientation of the step plane (unit; up for walking)
  double height_m;        ///< apex height above the chord [m] (d_y)
  Eigen::Vector3d press_A = Eigen::Vector3d::Zero();  ///< the foot stood at A + press_A [m]
  Eigen::Vector3d press_B = Eigen::Vector3d::Zero();  ///< it will stand at B + press_B [m]
  double press_fraction = 0;  ///< share of the swing time for release and for press, each [-]
  double chord_window = 0;    ///< share of the ellipse at each end without chord motion [-]
  /// Outward normal of A's support (zero: none).  When set, the release unloads the
  /// shear first: press_A's tangential part over the first `shear_share` of the
  /// release, its normal part over the last `shear_share`, so the foot keeps its
  /// squeeze while its shear goes (shear_share 1: both together).
  Eigen::Vector3d normal_A = Eigen::Vector3d::Zero();
  double shear_share = 1.0;
  /// Touch-down search (the paper's adaptive step cycles; needs press_fraction > 0): over the press sub-phase the
  /// target goes on past B + press_B by up to search_m along search_dir (into the support),
  /// and the controller stops it where the leg meets the support (core/sim, the swing's
  /// servo lag along search_dir): a foot lands on a support whose height the robot knows
  /// only from its map, with its own position in the world known only from odometry.
  double search_m = 0;
  Eigen::Vector3d search_dir = Eigen::Vector3d::Zero();
  /// With a sensed lift-off (the controller's latch), the release ends this far off A's
  /// support along its normal, so that a foot whose chord leaves the surface at an angle is
  /// unloaded before the ellipse drags it along the surface [m].
  double release_lift_m = 0;
};

/// The cycle as the support lets the foot move: presses and a search past B are servo error
/// the surface stops, so the dry run and the statics place the foot on A and B themselves.
inline StepCycle stopped_by_support(StepCycle c) {
  c.press_A.setZero();
  c.press_B.setZero();
  c.search_m = 0;
  return c;
}

struct PointMotion {
  Eigen::Vector3d p;  ///< [m]
  Eigen::Vector3d v;  ///< [m/s]
};

inline PointMotion step_cycle(const StepCycle& c, double t, double t0, double duration) {
  const double wp = c.press_fraction;
  const double te0 = t0 + wp * duration, te = (1 - 2 * wp) * duration;  // the ellipse sub-phase
  PointMotion m;
  if (wp > 0 && t < te0) {  // release the press
    if (c.normal_A.squaredNorm() > 0) {
      const Eigen::Vector3d pn = c.normal_A * c.normal_A.dot(c.press_A), pt = c.press_A - pn;
      const double f = c.shear_share;
      const Blend rt = blend(t, t0, f * wp * duration), rn = blend(t, t0 + (1 - f) * wp * duration, f * wp * duration);
      m.p = c.A + pt * (1 - rt.lambda) + pn * (1 - rn.lambda);
      m.v = -pt * rt.lambda_dot - pn * rn.lambda_dot;
      return m;
    }
    const Blend r = blend(t, t0, wp * duration);
    m.p = c.A + c.press_A * (1 - r.lambda);
    m.v = -c.press_A * r.lambda_dot;
    return m;
  }
  if (wp > 0 && t >= te0 + te) {  // press after touch-down (and the search past it)
    const Blend r = blend(t, te0 + te, wp * duration);
    const Eigen::Vector3d press = c.search_m > 0 ? Eigen::Vector3d(c.press_B + c.search_m * c.search_dir) : c.press_B;
    m.p = c.B + press * r.lambda;
    m.v = press * r.lambda_dot;
    return m;
  }
  const Blend b = blend(t, te0, te);
  const Eigen::Vector3d rho = c.B - c.A;
  const double len = rho.norm();
  Eigen::Vector3d ex = len > 1e-12 ? Eigen::Vector3d(rho / len) : Eigen::Vector3d::Zero();
  Eigen::Vector3d ey = c.e_n - ex * ex.dot(c.e_n);  // ∥ ρ × (e_n × ρ)
  const double ny = ey.norm();
  ey = ny > 1e-12 ? Eigen::Vector3d(ey / ny) : Eigen::Vector3d::Zero();
  const double phi = M_PI * b.lambda, phi_dot = M_PI * b.lambda_dot;
  const Blend bx = c.chord_window > 0 ? blend(t, te0 + c.chord_window * te, (1 - 2 * c.chord_window) * te) : b;
  const double psi = M_PI * bx.lambda, psi_dot = M_PI * bx.lambda_dot;
  const Eigen::Vector3d centre = (c.A + c.B) / 2;
  const double dx = len / 2;
  m.p = centre - dx * std::cos(psi) * ex + c.height_m * std::sin(phi) * ey;
  m.v = dx * std::sin(psi) * psi_dot * ex + c.height_m * std::cos(phi) * phi_dot * ey;
  return m;
}

}  // namespace hexclimb
