#pragma once
// Geometric detection of forbidden contacts (SPEC §1, §3): any link other than
// the foot touching an obstacle, or two legs intersecting.  No force model —
// such a contact is a failure of the motion (`collision`).
//
// Links are capsules: thigh (hip → knee, robot.thigh_radius) and shank
// (knee → tip minus robot.foot_length, robot.shank_radius); the last
// foot_length of the shank is the foot.  The body is its box grown by
// robot.body_margin.
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "core/kinematics/robot_points.hpp"
#include "core/model/obstacles.hpp"

namespace hexclimb {

struct CollisionHit {
  int leg = 0;           ///< 1..6 (0 for the body)
  std::string link;      ///< "thigh", "shank", "body"
  std::string other;     ///< obstacle name, or "leg N thigh|shank"
  double distance_m;     ///< signed clearance (negative: penetration)
};

/// "leg 5 thigh - body", "body - pole": the pair, as reports print it.
std::string describe(const CollisionHit& hit);

double segment_segment_distance(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& q0,
                                const Eigen::Vector3d& q1);

/// The first forbidden contact (clearance < 0), if any.
std::optional<CollisionHit> find_collision(const RobotModel& m, const BaseState& body,
                                           const std::array<LegPoints, kLegs>& legs,
                                           const std::vector<Obstacle>& obstacles);

/// The pair with the smallest clearance among those below `below_m` (for
/// programme design: how close a motion comes to a forbidden contact).
std::optional<CollisionHit> closest_approach(const RobotModel& m, const BaseState& body,
                                             const std::array<LegPoints, kLegs>& legs,
                                             const std::vector<Obstacle>& obstacles, double below_m);

/// As closest_approach, restricted to the pairs of one leg (1..6): its links against the
/// obstacles and the body, and — with `with_other_legs` — against the other legs' links.
std::optional<CollisionHit> leg_closest_approach(const RobotModel& m, const BaseState& body,
                                                 const std::array<LegPoints, kLegs>& legs,
                                                 const std::vector<Obstacle>& obstacles, int leg, bool with_other_legs,
                                                 double below_m);

}  // namespace hexclimb
