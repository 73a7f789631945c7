#pragma once
// The crossing of a narrow beam on diagonal pairs (SPEC §6.4, the paper's stage 2.3), from the
// stance the track change leaves (core/stages/track_change.hpp: feet on the narrow track at
// their attachments, α = 0, the middle legs straight sideways):
//   cross.<k>.a     the pair (1,6) steps 4 d_x forward; two feet stand (no static stability):
//                   the middle legs balance the body (BalanceMode::TwoFeet);
//   cross.<k>.body  on four feet the body moves 4 d_x, its centre to where the segment
//                   between the newly placed pair crosses the track's centre line; the middle
//                   legs return towards straight (BalanceMode::Return);
//   cross.<k>.b     the pair (2,5) steps 4 d_x, to the points symmetric to (1,6)'s: two feet
//                   stand again (TwoFeet);
// for k = 1 … cycles, then cross.end: a four-foot rest in which the middle legs come back
// straight (Return).  The body moves only while four feet stand.  The straightened middle legs
// are carried with the body (LegPlan::carried) and are non-supporting throughout: any contact
// of their feet is a collision.
#include <string>

#include "core/model/robot.hpp"
#include "core/motion/programme.hpp"

namespace hexclimb {

struct BeamCrossingParams {
  double step = 0.025;         ///< d_x: each pair steps 4 d_x, the body advances 4 d_x per cycle [m]
  double stage_time = 0.4;     ///< t* of a pair's step [s]
  double body_time = 1.0;      ///< duration of each four-foot body move [s]
  double end_time = 0.6;       ///< the four-foot rest after the last step [s]
  double rest_time = 0.6;      ///< cross.0: a four-foot rest before the first step (0: none) [s]
  double step_height = 0.04;   ///< apex of the step cycle [m]
  double straighten_margin_m = 0.15;  ///< the middle legs' straighten target beyond reach (track_change.hpp) [m]
};

/// Cycles that advance the body at least `distance` (each 4 d_x).
int crossing_cycles(const BeamCrossingParams& p, double distance);

/// Appends the crossing: `cycles` cycles along the body's heading.  Returns the body at the end.
BodyPose append_beam_crossing(ProgrammeBuilder& b, const RobotModel& r, const BeamCrossingParams& p, int cycles,
                              const std::string& prefix = "cross.");

}  // namespace hexclimb
