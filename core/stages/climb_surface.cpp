#include "core/stages/climb_surface.hpp"

namespace hexclimb {

GroundStance gallop_ground_stance(const RobotModel& r, double h0, double x_star, double foot_span, double middle_ahead) {
  GroundStance s;
  s.body.p = Eigen::Vector3d(0, 0, h0);
  for (int leg = 0; leg < kLegs; ++leg) {
    const double off = leg >= 4 ? -x_star : leg <= 1 ? x_star : middle_ahead;
    s.feet[leg] = Eigen::Vector3d(r.body_p_attach[leg].x() + off, r.body_p_attach[leg].y() + r.side[leg] * foot_span, r.p.foot_radius);
  }
  return s;
}

}  // namespace hexclimb
