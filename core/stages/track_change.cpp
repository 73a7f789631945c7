#include "core/stages/track_change.hpp"

#include <cmath>

namespace hexclimb {

namespace {
/// The body's yaw frame (its heading, horizontal).
Eigen::Matrix3d yaw_frame(const BodyPose& body) {
  return Eigen::AngleAxisd(heading_yaw(body.q), Eigen::Vector3d::UnitZ()).toRotationMatrix();
}
}  // namespace

Eigen::Vector3d straight_leg_target(const RobotModel& r, int leg, double margin_m) {
  return r.body_p_attach[leg] + Eigen::Vector3d(0, r.side[leg] * (r.p.l1 + r.p.l2 + margin_m), 0);
}

void append_track_change(ProgrammeBuilder& b, const RobotModel& r, const TrackChangeParams& p, const std::string& prefix) {
  const double T = p.stage_time;
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  BodyPose body = b.body();
  b.stage_path(prefix + "1", T, hold_pose(body), body, {});
  body.p.z() += p.raise_m;
  b.stage(prefix + "2", T, body, {});
  const Eigen::Matrix3d R = yaw_frame(body);
  // A foothold in the body's yaw frame: along the body at its attachment, across at `lateral`.
  auto at_attachment = [&](int leg, double lateral) {
    const Eigen::Vector3d f = b.foot(leg);
    Eigen::Vector3d rel(r.body_p_attach[leg].x(), lateral, 0);
    Eigen::Vector3d w = body.p + R * rel;
    w.z() = f.z();
    return w;
  };
  auto lateral_of = [&](int leg) { return (R.transpose() * (b.foot(leg) - body.p)).y(); };
  const GaitSchedule tripods = tripod_gait();
  const std::vector<int> first = tripods.groups[1], second = tripods.groups[0];  // (2,3,6), then (1,4,5)
  int n = 3;
  for (const auto* group : {&first, &second}) {
    std::vector<ProgrammeBuilder::Swing> sw;
    for (int leg : *group) sw.push_back({leg, at_attachment(leg, lateral_of(leg)), up, p.step_height});
    b.stage(prefix + std::to_string(n++), T, body, sw);
  }
  for (const auto* group : {&first, &second}) {
    std::vector<ProgrammeBuilder::Swing> sw;
    for (int leg : *group) sw.push_back({leg, at_attachment(leg, r.side[leg] * p.narrow_half_m), up, p.step_height});
    b.stage(prefix + std::to_string(n++), T, body, sw);
  }
  std::vector<ProgrammeBuilder::Swing> sw;
  for (int leg : {2, 3}) {
    // A straight chord (no apex) to the straight leg's tip, exactly at reach: the leg rises to
    // the straight pose without passing it, and reaches it at rest (a target that crosses the
    // reach sphere while moving snaps the knee straight: γ ∝ sqrt(reach − distance)).  The
    // crossing's targets then lie the paper's margin beyond reach, in the same direction.
    ProgrammeBuilder::Swing s{leg, body.p + body.q * straight_leg_target(r, leg, 0.0), up, 0.0};
    s.straighten = true;
    sw.push_back(s);
  }
  b.stage(prefix + "7", p.straighten_time > 0 ? p.straighten_time : T, body, sw);
}

std::vector<Stage> track_change_back(const RobotModel& r, const TrackChangeParams& p, const BodyPose& stance_body,
                                     const std::array<Eigen::Vector3d, kLegs>& stance_feet, double t0,
                                     const std::string& prefix) {
  ProgrammeBuilder scratch(stance_body, stance_feet);
  append_track_change(scratch, r, p, "forward.");
  std::vector<Stage> back = time_reversed(scratch.stages(), t0);
  for (std::size_t k = 0; k < back.size(); ++k) back[k].name = prefix + std::to_string(k + 1);
  return back;
}

}  // namespace hexclimb
