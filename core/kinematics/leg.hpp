#pragma once
// Leg forward and inverse kinematics (SPEC §1, §4).
//
// Angle conventions (hexclimb's, chosen once, here): for a leg on side s
// (+1 left, −1 right), with the foot relative to the attachment in the body
// frame:
//   ŵ(α) = (sin α, s·cos α, 0)       horizontal direction of the leg plane;
//                                      α = 0: plane ⟂ body long axis,
//                                      α > 0 swings the leg forward (+x) on both sides
//   thigh  = l1 (cos β ŵ + sin β ẑ)    β > 0 lifts the knee
//   shank  = l2 (cos(β−γ) ŵ + sin(β−γ) ẑ)   γ > 0 bends the shank down; γ = 0 straight leg
// so ρ = l1 cos β + l2 cos(β−γ) (signed reach in the leg plane) and
// z = l1 sin β + l2 sin(β−γ).  The IK branch is fixed "knee up": γ ∈ [0, π].
// A foot under the body has ρ < 0 at the same α: α never jumps, β and γ are
// continuous (atan2(z, ρ) is continuous through ρ = 0 while z < 0).
//
// This convention is mirror-symmetric (the paper's turns α, β in the same sense
// on both sides).  Consequence for the beam law: two straightened middle legs
// (β_straight = 0, the paper's π/2) tilting together like one rigid pole about
// the body's long axis have β4 = −β3 (core/control/balance.hpp).
#include <Eigen/Core>

namespace hexclimb {

struct LegGeometry {
  double l1;  ///< thigh [m]
  double l2;  ///< shank [m]
  int side;   ///< +1 left, −1 right
};

/// Foot relative to the attachment, body frame [m].
Eigen::Vector3d leg_fk(const LegGeometry& g, const Eigen::Vector3d& q);
/// Knee relative to the attachment, body frame [m].
Eigen::Vector3d leg_knee(const LegGeometry& g, const Eigen::Vector3d& q);
/// ∂foot/∂q (columns α, β, γ), body frame [m/rad].
Eigen::Matrix3d leg_jacobian(const LegGeometry& g, const Eigen::Vector3d& q);

/// Foot, knee and Jacobian together (one set of sines and cosines), body frame.
struct LegKinematics {
  Eigen::Vector3d foot;  ///< [m], relative to the attachment
  Eigen::Vector3d knee;  ///< [m]
  Eigen::Matrix3d J;     ///< ∂foot/∂q [m/rad]
};
LegKinematics leg_kinematics(const LegGeometry& g, const Eigen::Vector3d& q);

enum class IkStatus { Ok, Unreachable };

struct IkResult {
  Eigen::Vector3d q;  ///< (α, β, γ) [rad]
  IkStatus status = IkStatus::Ok;
  double reach_m = 0; ///< distance attachment → target [m]
};

/// Inverse kinematics on the knee-up branch.  `alpha_hint` is used when the
/// target is (within 1 mm) straight above/below the attachment, where α is
/// undefined.  With `straighten`, a target beyond reach gives the straight leg
/// pointing at it (γ = 0) instead of Unreachable.
IkResult leg_ik(const LegGeometry& g, const Eigen::Vector3d& body_r_foot, double alpha_hint, bool straighten = false);

/// The knee-up solution with α given: β and γ place the foot at the target's projection onto the
/// leg plane of that α (the point of the plane nearest the target; the foot is off the target by
/// the target's distance from the plane).
IkResult leg_ik_at_alpha(const LegGeometry& g, const Eigen::Vector3d& body_r_foot, double alpha, bool straighten = false);

/// Joint rates that produce a foot velocity (damped least squares near singular poses).
Eigen::Vector3d leg_rates(const LegGeometry& g, const Eigen::Vector3d& q, const Eigen::Vector3d& body_v_foot);

}  // namespace hexclimb
