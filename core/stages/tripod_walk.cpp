#include "core/stages/tripod_walk.hpp"

#include <algorithm>
#include <cmath>

namespace hexclimb {

namespace {
/// Yaw of a body pose: its x axis projected on the horizontal plane.
Eigen::Matrix3d yaw_of(const BodyPose& body) {
  return Eigen::AngleAxisd(heading_yaw(body.q), Eigen::Vector3d::UnitZ()).toRotationMatrix();
}
}  // namespace

TripodStance tripod_stance(const RobotModel& r, double foot_span, double support_z) {
  TripodStance s;
  for (int leg = 0; leg < kLegs; ++leg) {
    s.body_p_foot[leg] = r.body_p_attach[leg] + Eigen::Vector3d(0, r.side[leg] * foot_span, 0);
    s.body_p_foot[leg].z() = 0;
  }
  // Foot centres stand one foot radius above the support.
  s.world_z_foot = support_z + r.p.foot_radius;
  return s;
}

std::array<Eigen::Vector3d, kLegs> tripod_feet(const TripodStance& s, const BodyPose& body) {
  const Eigen::Matrix3d R = yaw_of(body);
  std::array<Eigen::Vector3d, kLegs> feet;
  for (int leg = 0; leg < kLegs; ++leg) {
    feet[leg] = body.p + R * s.body_p_foot[leg];
    feet[leg].z() = s.world_z_foot;
  }
  return feet;
}

std::vector<double> tripod_schedule(double total, double step) {
  const double first = std::min(step / 4, total);
  const int K = 1 + int(std::ceil(std::max(0.0, total - first) / (step / 2) - 1e-9));
  std::vector<double> X(K + 2);
  X[0] = 0;
  X[1] = first;
  for (int k = 2; k <= K; ++k) X[k] = first + (total - first) * (k - 1) / (K - 1);
  X[K + 1] = X[K];
  return X;
}

void append_tripod_progress(ProgrammeBuilder& b, const TripodSwingParams& sw, const std::vector<double>& X,
                            const std::function<BodyPose(double)>& pose,
                            const std::function<Eigen::Vector3d(int leg, double s)>& foot, const std::string& prefix,
                            const std::string& close_name) {
  const int K = int(X.size()) - 2;
  const GaitSchedule gait = tripod_gait();
  const Eigen::Vector3d up(0, 0, 1);
  auto swings_of = [&](const std::vector<int>& group, double land) {
    std::vector<ProgrammeBuilder::Swing> swings;
    for (int leg : group)
      swings.push_back({leg, foot(leg, land), up, sw.step_height, false, Eigen::Vector3d::Zero(), sw.chord_window});
    return swings;
  };
  for (int k = 1; k <= K; ++k)
    b.stage(prefix + std::to_string(k), sw.stage_time, pose(X[k]),
            swings_of(gait.groups[(k - 1) % gait.groups.size()], (X[k] + X[k + 1]) / 2));
  // closing stage: the tripod that stood last comes level under the body
  b.stage(close_name, sw.stage_time, pose(X[K]), swings_of(gait.groups[K % gait.groups.size()], X[K]));
}

BodyPose append_tripod_walk(ProgrammeBuilder& b, const TripodStance& stance, const TripodWalkParams& p) {
  const BodyPose start = b.body();
  const Eigen::Matrix3d R = yaw_of(start);
  // A negative distance walks backwards (the body keeps its yaw).
  const Eigen::Vector3d heading = p.distance < 0 ? Eigen::Vector3d(-R.col(0)) : Eigen::Vector3d(R.col(0));
  auto pose = [&](double s) {
    BodyPose to = start;
    to.p = start.p + s * heading;
    return to;
  };
  auto foot = [&](int leg, double s) {
    Eigen::Vector3d f = start.p + R * stance.body_p_foot[leg] + s * heading;
    f.z() = stance.world_z_foot;
    return f;
  };
  const std::vector<double> X = tripod_schedule(std::fabs(p.distance), p.step_length);
  append_tripod_progress(b, p.swing, X, pose, foot, p.prefix, p.close_name);
  return pose(X.back());
}

}  // namespace hexclimb
