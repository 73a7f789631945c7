#include "experiments/manoeuvres/goal_rules.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

#include "core/sim/params.hpp"

namespace hexclimb {

std::string fmt_mm(double x) { return format_double(std::round(x * 1000) / 1000); }

std::string six_feet_standing(const GoalView& g, double stand_n, const std::string& obstacle, const std::string& where,
                              SurfaceKind surface) {
  for (int leg = 0; leg < kLegs; ++leg) {
    const FootContact& c = g.feet[leg];
    if (!c.active || c.normal_n <= stand_n) return "foot " + std::to_string(leg + 1) + " is not standing at the end";
    if (!obstacle.empty() && ((*g.obstacles)[c.obstacle].name != obstacle || c.surface != surface))
      return "foot " + std::to_string(leg + 1) + " is not on " + where;
  }
  return "";
}

std::string body_horizontal(const GoalView& g) {
  const Eigen::Vector3d body_z = g.body.world_q * Eigen::Vector3d::UnitZ();
  if (std::acos(std::clamp(body_z.z(), -1.0, 1.0)) > 10 * M_PI / 180) return "body not horizontal within 10 deg";
  return "";
}

std::string in_tripod_stance(const GoalView& g, const TripodStance& stance, double tol_m) {
  const Eigen::Matrix2d Rt = Eigen::Rotation2Dd(-heading_yaw(g.body.world_q)).toRotationMatrix();
  for (int leg = 0; leg < kLegs; ++leg) {
    const Eigen::Vector2d rel = Rt * (g.feet[leg].world_p_contact - g.body.world_p).head<2>();
    const double off = (rel - stance.body_p_foot[leg].head<2>()).norm();
    if (off > tol_m) return "foot " + std::to_string(leg + 1) + " is " + fmt_mm(off) + " m from its tripod-stance place";
  }
  return "";
}

}  // namespace hexclimb
