#pragma once
// Can this robot stand on a pole's top disc at all?  A kinematic scan (no
// dynamics, no forces) of the final stance of the onto-top stages (SPEC §6.2):
// the body horizontal over the disc, its centre body_x ahead of the axis and
// body_z above the top; all six feet standing on the disc, the left and right
// sides mirror images; every leg on the knee-up IK branch (SPEC §4); link
// clearances from the same collision code the dynamics uses (links against the
// pole, against the body box, against each other).
//
// For every (body_x, body_z) on a grid each leg's foothold is searched over the
// whole disc on its own (its links against the pole and the body only): the
// smallest of the three legs' bests is an upper bound on the clearance of any
// stance with that body pose.  `bound_m` is the largest such bound over the
// grid — negative means no collision-free stance exists (to the grid's
// resolution).  At that body pose the footholds are then assembled into a
// full stance and, where legs meet legs, re-chosen pair by pair with every
// pair checked (`clearance_m`: a stance that exists, ≤ bound_m).
#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/model/robot.hpp"

namespace hexclimb {

struct TopStanceQuery {
  double radius = 0.24;        ///< disc radius [m]
  double edge_margin_m = 0;    ///< foot centres at least this far inside the rim (0: one foot radius) [m]
  bool within_stops = true;    ///< only joint angles inside the stops
  double body_x_range = 0.08;  ///< body centre scanned over ±this ahead of the axis [m]
  double step_m = 0.01;        ///< grid step of body_x, body_z and foothold radius [m]
  double polar_step_deg = 3;   ///< grid step of foothold polar angle [deg]
};

struct TopStance {
  bool found = false;          ///< some stance with every foot reachable (and inside the stops if asked)
  double bound_m = -1e9;       ///< upper bound on any stance's clearance (see above) [m]
  std::string bound_pair;      ///< the pair that sets it, e.g. "leg 6 thigh - body"
  double clearance_m = -1e9;   ///< the assembled best stance, every pair [m]
  std::string closest;         ///< its closest pair
  double body_x = 0, body_z = 0;  ///< body centre ahead of the axis, above the top [m]
  std::array<Eigen::Vector2d, 3> foot{};  ///< left rear, middle, front foot (x ahead of the axis, y left) [m]
  std::array<double, 3> alpha_deg{};      ///< their α [deg]
  double support_margin_m = 0; ///< distance of the body centre's projection inside the support hexagon [m]
};

TopStance best_top_stance(const RobotModel& robot, const TopStanceQuery& q);

}  // namespace hexclimb
