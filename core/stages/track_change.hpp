#pragma once
// The change from the wide tripod track to a narrow track under the body (SPEC §6.4, the
// paper's stage 2.2, seven stages), for a body at rest on a horizontal support:
//   <prefix>1  the body comes to rest (no leg moves);
//   <prefix>2  the body rises by `raise_m` (the paper: 0.1a, so that the legs do not cross later);
//   <prefix>3, 4  the tripods (2,3,6) then (1,4,5) step so that their leg planes end
//              perpendicular to the body (α = 0): each foothold at its attachment's current
//              position along the body, on the same (wide) track;
//   <prefix>5, 6  the same tripods step onto the narrow track, ±`narrow_half_m` from the body's
//              centre line, the feet moving under the body in vertical planes (the leg's IK is
//              continuous under the hip: core/kinematics/leg.hpp);
//   <prefix>7  the middle legs straighten sideways, to the straight leg's tip at the attachment's
//              height (a *straighten* target exactly at reach, reached at rest: a target that
//              crosses the reach sphere while moving would snap the knee straight); from then on
//              (the crossing) the targets lie the paper's margin b/2 beyond reach in the same
//              direction (`straighten_margin_m`, straight_leg_target).
// Run in reverse time (time_reversed) it is the change back, ending in the stance it started
// from (the beam manoeuvre builds it for its final stance on the second ledge).
#include <string>

#include "core/model/robot.hpp"
#include "core/motion/programme.hpp"

namespace hexclimb {

struct TrackChangeParams {
  double stage_time = 0.6;          ///< t* of each of the seven stages [s]
  double raise_m = 0.06;            ///< the body's rise in stage 2 (the paper: 0.1a) [m]
  double narrow_half_m = 0.03;      ///< the narrow track: feet this far either side of the body's centre line [m]
  double step_height = 0.04;        ///< apex of the step cycle [m]
  double straighten_margin_m = 0.15;  ///< the straighten target lies this far beyond the straight leg's reach (the paper: b/2) [m]
  double straighten_time = 0;       ///< duration of stage 7 (0: stage_time) [s]
};

/// Body frame, relative to the body centre: where the straightened middle leg `leg` (2 or 3)
/// aims (its attachment + side · (l1 + l2 + margin) sideways, at the attachment's height) [m].
Eigen::Vector3d straight_leg_target(const RobotModel& r, int leg, double margin_m);

/// Appends the seven stages to the builder's stance (a tripod stance at rest on a horizontal
/// support, body horizontal).
void append_track_change(ProgrammeBuilder& b, const RobotModel& r, const TrackChangeParams& p,
                         const std::string& prefix = "track.");

/// The change back: the seven stages of append_track_change built from `stance_body` with the
/// feet at `stance_feet`, in reverse time from t0, named <prefix>1 … <prefix>7 in their new
/// order (the middle legs come down first, the body lowers last).  It starts with the body
/// raised over the narrow track and the middle legs straight, and ends in that stance.
std::vector<Stage> track_change_back(const RobotModel& r, const TrackChangeParams& p, const BodyPose& stance_body,
                                     const std::array<Eigen::Vector3d, kLegs>& stance_feet, double t0,
                                     const std::string& prefix = "untrack.");

}  // namespace hexclimb
