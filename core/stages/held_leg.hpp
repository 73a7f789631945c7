#pragma once
// A leg held in the air: after a swing that ended off every support on purpose (a tuck), the leg
// stays at a point of the body frame, carried with the body and not supporting, until it steps
// again.  Used by the onto-top plan ('tuck') and the level crossing onto a ledge.
#include "core/motion/programme.hpp"

namespace hexclimb {

/// The stage's swing of leg `leg` held at `body_t` (body frame, relative to the body centre).  The
/// stage it goes into must also mark the leg non-supporting (Stage::non_supporting).
inline ProgrammeBuilder::Swing held_in_air(int leg, const Eigen::Vector3d& body_t) {
  ProgrammeBuilder::Swing s{leg, body_t, Eigen::Vector3d::UnitZ(), 0, false};
  s.carried = true;
  s.airborne = true;
  return s;
}

}  // namespace hexclimb
