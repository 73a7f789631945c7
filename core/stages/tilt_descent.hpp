#pragma once
// Down from a pole's top onto a lower ledge beside it: the tilt variant (SPEC §6.3, the paper's
// Fig. 8), as a law of the ledge's depth below the top, the robot and the keys below.
//
// It starts in the final stance on the top disc (the body horizontal over the axis, its long axis
// along world y, all six feet on the disc) and ends in the tripod stance on the ledge, heading
// away from the pole (+x).  Two parts:
//
//  turn    the body turns on the disc about the pole's axis until it faces the ledge: in cycles of
//          turn_step_deg, each foot first steps half a cycle's turn ahead round the axis (one at a
//          time), then the body turns by the cycle with six feet standing, so that every foot stays
//          within half a cycle's turn of its place in the top stance (the disc leaves the legs no
//          more: at 15 deg a front or middle alpha passes its stop);
//  descent the paper's tilt: the body pitches nose down by pitch_deg and moves shift_m towards the
//          ledge, six feet standing (the front edge beyond the rim goes down, the rear rises as the
//          rear legs straighten), as low as its underside clears the rim by rim_clear_m; then it
//          moves down a straight line towards the ledge, still pitched, until its rear edge clears
//          the rim (rim_clear_m) with its rear hips rear_h over the ledge top, then levels into
//          the goal pose.  The legs move one at a time (a wave, front first) with the body still,
//          the body advancing step_m / 6 between transfers.  Each transfer's foothold: of the
//          supported points (the disc, rim_m inside its rim; the ledge top, near_m in from its wall),
//          the one nearest the leg's place in the final tripod stance for the body half a cycle
//          ahead, which the leg reaches (reach_m inside l1 + l2, inside its stops, 2 cm off its
//          hip's alpha axis on the same side of it) from the body where it lands and a cycle
//          later, spacing_m from every other foot.  A foot that must change sides of its hip's
//          alpha axis crosses it in the air, beside the hip, 5 cm over its support.
//
// Nothing here is tuned for one ledge: every foothold and body pose follows from the geometry.
#include <string>
#include <vector>

#include "core/model/obstacles.hpp"
#include "core/motion/programme.hpp"
#include "core/stages/pole_frame.hpp"
#include "core/stages/tripod_walk.hpp"

namespace hexclimb {

struct TiltDescentParams {
  double turn_step_deg = 10;   ///< the turn on the disc per cycle [deg]
  double pitch_deg = 30;       ///< nose-down pitch of the descent [deg]
  double shift_m = -0.02;      ///< the pitching move's length towards the ledge [m]
  double rim_clear_m = 0.02;   ///< the body's underside clears the rim by this [m]
  double stage_time = 1.0;     ///< t* of each body move and each leg transfer [s]
  double step_m = 0.15;        ///< the body's advance per wave cycle [m]
  double spacing_m = 0.1;      ///< a landing foot keeps this far from every other foot [m]
  double reach_m = 0.03;       ///< every foothold this far inside the leg's reach [m]
  double near_m = 0.08;        ///< ledge footholds this far in from its wall [m]
  double rim_m = 0.03;         ///< disc footholds this far inside its rim [m]
  double rear_beyond_m = 0.15; ///< ... and beyond the rim by this (their thighs clear it as the rear feet reach back to the disc) [m]
  double rear_h = 0.40;        ///< the rear hips' height over the ledge top at the end of the pitched line [m]
  double hold_below_m = 0.12;  ///< the front feet are carried through the pitch this far below their hips [m]
  double hold_over_m = 0.08;   ///< ... and at least this far over the ledge top [m]
  double step_height = 0.05;   ///< apex of each transfer [m]
  double clear_m = 0.010;      ///< a foothold is chosen where the leg's links clear the obstacles, the body and the other legs by this [m]
  double support_margin_m = 0.03;  ///< a leg is lifted only where the centre of mass stays this far inside the other feet's support [m]
  double keep_clear_m = 0.007; ///< ... and the foot keeps standing there while they clear by this [m]
  int extra_cycles = 0;        ///< the descent in this many more wave cycles than step_m gives (the cut; not a key)
  /// The pole's face above the ledge is a support too, between the disc and the ledge (the paper's
  /// feet "resting against the pole" in Fig. 8; the law's second set of choices, not a key).
  bool face = false;
  bool face_bears = false;     ///< ... and a foot there counts in the support polygon (the third set of choices)
  double face_half_deg = 70;   ///< face footholds within this angle either side of the direction to the ledge [deg]
  double face_spacing_m = 0.07;///< with the face: a landing foot keeps this far from every other foot (for spacing_m) [m]
  double face_above_m = 0.06;  ///< face footholds at least this far above the ledge top ...
  double face_below_m = 0.05;  ///< ... and this far below the rim [m]
};

/// Appends the turn and the descent to `b` (which stands in the top stance), ending in `goal` (on
/// the ledge, heading +x) with the feet in `stance`.  Returns "" or, where the law finds no
/// foothold or pose, why (the programme is then incomplete and must not be run).
std::string append_tilt_descent(ProgrammeBuilder& b, const PoleFrame& f, const std::vector<Obstacle>& obstacles,
                                const TripodStance& stance, double h_ledge, const BodyPose& goal, const TiltDescentParams& p);

}  // namespace hexclimb
