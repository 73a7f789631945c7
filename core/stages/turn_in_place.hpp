#pragma once
// A turn in place on a horizontal support: the body turns about its vertical axis by a
// given angle while the tripods alternate (the tripod walk's progression, core/stages/
// tripod_walk.hpp, with the body's yaw in place of its advance): the first stage turns
// the body by a quarter of the largest swing, the others by at most half of it; each swing
// lands at the foot's nominal place for the body's yaw midway through its next stance; a
// closing stage brings the last tripod level.  Stages turn.1 … turn.K, turn.close.
#include "core/stages/tripod_walk.hpp"

namespace hexclimb {

struct TurnInPlaceParams {
  double angle_deg = 180;    ///< body yaw change, positive anticlockwise seen from above [deg]
  double max_step_deg = 30;  ///< largest rotation of a foot about the body's axis per swing (the body turns half of it per stage) [deg]
  TripodSwingParams swing;
};

/// Turns the builder's body by p.angle_deg about the world vertical through its centre;
/// returns the body pose at the end (at rest).
BodyPose append_turn_in_place(ProgrammeBuilder& b, const TripodStance& stance, const TurnInPlaceParams& p);

}  // namespace hexclimb
