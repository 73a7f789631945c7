#pragma once
// A tripod walk to a goal (SPEC §5, §6.1): stages in which one tripod swings while the
// body advances along its heading (λ-blended, at rest at every stage boundary, as the
// paper blends every change of regime); the first stage advances the body by a quarter
// step, the others by at most half a step; each swing lands so that the foot is at its
// nominal place under the body in the middle of its next stance phase; a closing stage
// brings the last tripod level.  Stages step.1 … step.K, close.
//
// The progression itself (append_tripod_progress) is shared with the turn in place
// (core/stages/turn_in_place.hpp): there the body turns instead of advancing.
#include <array>
#include <functional>
#include <string>
#include <vector>

#include "core/model/robot.hpp"
#include "core/motion/programme.hpp"

namespace hexclimb {

/// The tripod stance on a horizontal support.
struct TripodStance {
  std::array<Eigen::Vector3d, kLegs> body_p_foot;  ///< nominal foot relative to the body centre, body yaw frame, z unused [m]
  double world_z_foot = 0;                         ///< foot centres' height: the support plus a foot radius [m]
};
/// Feet `foot_span` out from their attachments; the support at height `support_z`.
TripodStance tripod_stance(const RobotModel& r, double foot_span, double support_z = 0);
/// The stance's footholds for the body at `body` (its yaw only).
std::array<Eigen::Vector3d, kLegs> tripod_feet(const TripodStance& s, const BodyPose& body);

struct TripodSwingParams {
  double stage_time = 0.5;    ///< t*: one tripod swing [s]
  double step_height = 0.05;  ///< apex of the step cycle [m]
  double chord_window = 0.0;  ///< share of each swing end that only lifts / sets down [-]
};

/// The stage schedule of a progression by `total` in swings of at most `step` (per foot):
/// s[k] at the end of stage k, s[0] = 0, s[K] = total, s[K+1] = s[K] (K = size − 2).
std::vector<double> tripod_schedule(double total, double step);

/// Stages `<prefix>1` … `<prefix>K` and `close_name` along a one-parameter family:
/// the body at pose(s[k]) at the end of stage k, a swinging foot landing at foot(leg, s)
/// for s midway between the body's stances (the closing stage: at s[K]).
void append_tripod_progress(ProgrammeBuilder& b, const TripodSwingParams& sw, const std::vector<double>& s,
                            const std::function<BodyPose(double)>& pose,
                            const std::function<Eigen::Vector3d(int leg, double s)>& foot, const std::string& prefix,
                            const std::string& close_name);

struct TripodWalkParams {
  double distance = 3.2;      ///< along the body's heading; negative: backwards [m]
  double step_length = 0.25;  ///< foot displacement per swing [m]
  TripodSwingParams swing;
  std::string prefix = "step.";      ///< stage names: prefix1 … prefixK
  std::string close_name = "close";  ///< the closing stage's name
};

/// Walks from the builder's body pose `p.distance` along its heading (body x, horizontal);
/// returns the body pose at the end (at rest).
BodyPose append_tripod_walk(ProgrammeBuilder& b, const TripodStance& stance, const TripodWalkParams& p);

}  // namespace hexclimb
