#pragma once
// Re-latching footholds (the paper's adaptive step cycles, SPEC §4): at each
// stage start the controller takes a foot that has just touched down to stand
// where it senses it, and lifts a foot off from where it senses it, so that
// the next stage moves the body over the feet as they stand, not as they were
// meant to.
//
// Which legs, at the start of stage k:
//  - a foot that touched down at the end of stage k−1 (or every foot at t = 0):
//    latched at its sensed foothold (stance: plus its press).  A landed foot sensed
//    farther than max_gap_m from every known surface stands where it is sensed
//    (p̃_foot below, unprojected: through the same odometry as the feet that stood
//    through, so no foot is strained against them), and its gap to the support of
//    its programmed foothold B, along that support's normal, is the odometry's error
//    (shift, as a search's; docs/physics.md, "Latching a landing the odometry puts
//    off every surface").  It kept its lift-off point before, and its servo strained
//    the stuck foot towards it;
//  - a foot that starts a swing: its release phase runs from the leg's last
//    target to the point where the leg's servo error vanishes,
//        p_body,prog + R_prog (attach + FK(φ̃))
//    (the programmed body pose, attitude included, and the encoder angles: its
//    inverse kinematics is φ̃ itself), and it lifts off from there.  The release
//    thus unloads the leg's whole servo deflection (the programmed press and
//    whatever load the leg carried, the body's sag and tilt included), so the
//    foot leaves without being dragged.  The shear is released before the
//    squeeze (control.release_shear_share), so the foot keeps its normal force
//    while its tangential load goes;
//  - a foot that stands through the boundary keeps its target.  Its sensed
//    foothold differs from that target only by the body's tracking error (no
//    sensor tells the body's position, so slip and body error cannot be told
//    apart), and re-latching it would drop the load its servo carries.
//
// The sensed foothold uses only what the controller knows: its estimate of the
// body position, the attitude reading, the forward kinematics of the encoder
// angles and the obstacles' known geometry (the robot knows its map):
//
//   p̃_foot = p̂_body + R̃ (attach + FK(φ̃))             sensed foot centre
//   stand  = p̃_foot − (d(p̃_foot) − ρ_f) n             onto the nearest known surface
//
// (d, n: signed distance and outward normal of the nearest obstacle, ρ_f the
// foot radius: the foot centre where its ball just touches).
//
// p̂_body is leg odometry: the feet that stood through the stage before (on their
// support at the boundary) are where the controller latched them (or where the
// programme put them), so
//   p̂_body = mean over those feet of (stand_i − R̃ (attach_i + FK(φ̃_i))),
// and the programmed body position when no foot stands through (t = 0).  With
// the programmed position alone, every landing would bake the body's current
// sag into the new foothold, and the next stage would add its sag to it: the
// body drifts stage after stage (measured on the pole climb: 3.8 cm, the body
// against the pole after 14 s).  Odometry keeps the world reference the stance
// feet give; what it cannot see is a stance foot's own slip.  The programme then
// adds the stance's press to it (Programme::eval), so the squeeze stays applied.
#include <array>
#include <optional>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "core/control/sensors.hpp"
#include "core/model/obstacles.hpp"
#include "core/model/robot.hpp"
#include "core/motion/programme.hpp"

namespace hexclimb {

/// The sensed foot position p̃_foot of `leg` (0..5), and its projection onto the
/// nearest known surface (`foothold`); none when no known surface lies within
/// `max_gap_m` of the sensed foot ball (the foot is not where any support is).
struct SensedFoot {
  Eigen::Vector3d foot;      ///< p̃_foot [m]
  Eigen::Vector3d foothold;  ///< its ball centre just touching the nearest surface [m]
  Eigen::Vector3d normal;    ///< that surface's outward normal
};
std::optional<SensedFoot> sensed_foot(const RobotModel& robot, const std::vector<Obstacle>& obstacles,
                                      const Eigen::Vector3d& world_p_body_estimate,
                                      const Eigen::Quaterniond& world_q_body_sensed, const Eigen::Vector3d& phi_sensed,
                                      int leg, double max_gap_m);

/// Whether the programme has `leg` standing on a support at the start of stage
/// `stage`: always at the first stage; later, if the previous stage held it in
/// stance or ended its swing on a support (not a *straighten* target, not an *airborne* one).
bool starts_on_support(const Programme& prog, int stage, int leg);

/// Where `leg`'s servo error vanishes: p_body,prog + R_prog (attach + FK(φ̃)) [m].
Eigen::Vector3d unloaded_foot(const RobotModel& robot, const BodyPose& programmed_body, const Eigen::Vector3d& phi_sensed,
                              int leg);

/// p̂_body at the start of stage `stage` (see above) [m].
Eigen::Vector3d estimate_body_position(const RobotModel& robot, const Programme& prog, int stage,
                                       const BodyPose& programmed_body, const SensorReadings& sensed,
                                       const FootLatch& previous);

struct LatchOptions {
  double max_gap_m = 0.01;   ///< control.relatch_max_gap_m
  double shear_share = 1.0;  ///< control.release_shear_share (StepCycle::shear_share)
  double ramp_s = 0.0;       ///< control.latch_ramp_s (FootLatch::landed_from)
};

/// The latch for the start of stage `stage`, by the rules above.  `previous`: the
/// latch of the stage before; `last_target`: each leg's programmed foot position
/// at the last step of the stage before [m].
FootLatch latch_footholds(const RobotModel& robot, const std::vector<Obstacle>& obstacles, const Programme& prog,
                          int stage, const BodyPose& programmed_body, const SensorReadings& sensed,
                          const LatchOptions& options, const FootLatch& previous,
                          const std::array<Eigen::Vector3d, kLegs>& last_target);

}  // namespace hexclimb
