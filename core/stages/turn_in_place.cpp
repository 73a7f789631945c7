#include "core/stages/turn_in_place.hpp"

#include <cmath>
#include <stdexcept>

namespace hexclimb {


BodyPose append_turn_in_place(ProgrammeBuilder& b, const TripodStance& stance, const TurnInPlaceParams& p) {
  if (!(p.max_step_deg > 0)) throw std::logic_error("turn in place: max_step_deg must be positive");
  const BodyPose start = b.body();
  const double sign = p.angle_deg < 0 ? -1.0 : 1.0;
  auto turned = [&](double s) {  // the start pose turned by sign·s [rad] about the vertical
    BodyPose to = start;
    to.q = Eigen::Quaterniond(Eigen::AngleAxisd(sign * s, Eigen::Vector3d::UnitZ())) * start.q;
    to.q.normalize();
    return to;
  };
  auto foot = [&](int leg, double s) { return tripod_feet(stance, turned(s))[leg]; };
  const std::vector<double> X = tripod_schedule(std::fabs(p.angle_deg) * M_PI / 180, p.max_step_deg * M_PI / 180);
  append_tripod_progress(b, p.swing, X, turned, foot, "turn.", "turn.close");
  return turned(X.back());
}

}  // namespace hexclimb
