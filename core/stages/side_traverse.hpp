#pragma once
// The side traverse (SPEC §6.3, the paper's laws): the robot, vertical on the pole in the
// climbing stance, moves sideways round the pole, across its generatrices.  The body is
// carried rigidly round the pole axis: its centre advances by the polar angle σ per 2t*
// (σ/2 per stage), its attachments follow p_i(τ) = (−d sin τ + p_yi cos τ, d cos τ +
// p_yi sin τ, p_ζi(t0)) at their own heights.  The feet move in tripods, (1,4,5) in odd
// stages and (2,3,6) in even ones: each swing foot turns by σ about the pole axis at its
// own height, from σ/2 behind the body's polar angle to σ/2 ahead of it, while the other
// tripod stands pressed into the pole.  Every second stage the six feet stand in the
// climbing stance again, turned by σ.  Stages traverse.1 … traverse.2N.
//
// Deviations from the paper, both explained in configs/scenarios/pole_ledge.toml:
//  * the body's polar angle is λ-blended per stage (at rest at each boundary, as every
//    other hexclimb stage) instead of advancing at a constant rate;
//  * the step plane of a swing (e_n) is the pole's outward normal midway along the swing
//    (the paper's table picks the nearest of the frame's axes by sector of τ; the exact
//    normal lifts the foot straight off the surface in every sector);
//  * stance feet are pressed along their leg's compliance (PoleFrame::side_press), as on
//    the climb, rather than at radius r − ε.
#include "core/stages/gallop_climb.hpp"
#include "core/stages/pole_frame.hpp"

namespace hexclimb {

struct SideTraverseParams {
  double angle_deg = 180;  ///< polar angle the body centre travels round the pole, positive anticlockwise seen from above [deg]
  double sigma_deg = 30;   ///< σ: the body's polar advance per 2t* (the paper's π/6); the last cycles share the angle evenly [deg]
  double stage_time = 0;   ///< t* of a traverse stage (0: the climb's) [s]
  double release_lift_m = 0;  ///< each release ends this far off the pole (StepCycle::release_lift_m) [m]
  double extra_wrap_deg = 0;  ///< front and rear feet wrap this much further round the pole while traversing [deg]
  /// "tripod": the paper's (above); "pairs": per σ the front, middle and rear pairs each turn by
  /// σ while four feet stand, and the body turns by σ with all six standing (the gallop climb's
  /// cycle, round the pole instead of up it; the body leads by σ/2): 4 stages per σ instead of 2.
  std::string gait = "tripod";
};

/// Number of cycles (σ each) (cycles) a traverse of p.angle_deg takes with steps of at most σ.
int side_traverse_cycles(const SideTraverseParams& p);

/// Appends the traverse from the climbing stance of the body vertical on the pole at height
/// zc and polar angle tau0 [rad]; returns the body's polar angle at the end.
double append_side_traverse(ProgrammeBuilder& b, const PoleFrame& f, const PoleSwingParams& sw,
                            const SideTraverseParams& p, double stage_time, double zc, double tau0);

}  // namespace hexclimb
