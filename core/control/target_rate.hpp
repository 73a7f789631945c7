#pragma once
// The joint-rate limit on the programmed targets (control.target_rate_max_rads).
//
// A programmed foot path that passes near its hip's α axis asks α for a turn the drive cannot
// follow: α = atan2(x, y) of the foot's horizontal offset from the hip, so a swing whose foot
// crosses under the hip at a few millimetres turns α by 0.2 rad within a few milliseconds.  The
// measured case: the climb onto the pole's top, onto_top.129 (leg 3 onto the disc), where the
// target α moved at 111 rad/s and the drive followed at 49 rad/s with 55 N·m of shaft torque
// against its 50 N·m U_max.  Within a radius of the axis α keeps its last target, and outside it
// catches up at the limited rate.  Near the axis α hardly moves the foot, so this costs little:
// the target α moves at most `max_step` per control step, β and γ are solved in the leg plane of
// that α (the foot then lies at the target's projection onto the plane, off the target by
// |r_h| sin Δα, r_h the foot's horizontal offset from the hip: a few millimetres where α is fast),
// and β, γ are limited the same way.  The controller reads only its previous targets.
#include <Eigen/Core>

#include "core/kinematics/leg.hpp"

namespace hexclimb {

struct TargetLimits {
  double max_step = 0;       ///< the most a target moves in one control step (0: unlimited) [rad]
  double hold_radius_m = 0;  ///< within this horizontal distance of its hip's α axis the foot keeps α's last target [m]
};

/// The leg's targets for the foot target `r` (relative to the attachment, body frame) whose
/// unlimited inverse kinematics is `ik`, from the previous targets `prev`: α holds `prev` while the
/// target lies within `hold_radius_m` of the α axis (there α hardly moves the foot, and atan2 of
/// the foot's horizontal offset turns fast), and each joint moves at most `max_step`.  Both 0:
/// `ik` unchanged.  The status and reach are `ik`'s (the programme's, not the lagging target's).
IkResult rate_limited_targets(const LegGeometry& g, const Eigen::Vector3d& r, const IkResult& ik,
                              const Eigen::Vector3d& prev, const TargetLimits& lim, bool straighten);

}  // namespace hexclimb
