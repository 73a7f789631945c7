#pragma once
// A kinematic dry run of a stage programme, for designing manoeuvres: at each
// sample time the programmed body pose and footholds go through the inverse
// kinematics (no dynamics, no contact forces), and the report says per stage
// how close the legs come to their reach and joint stops and how close any link
// comes to a forbidden contact.  It explains why a programme must fail before
// one runs it; it decides nothing about success (only `simulate` does).
#include <cmath>
#include <ostream>
#include <string>
#include <vector>

#include "core/sim/model.hpp"

namespace hexclimb {

struct StageCheck {
  std::string name;
  double t0 = 0, t1 = 0;                ///< [s]
  int samples = 0;
  int unreachable = 0;                  ///< samples with a target out of reach (not straighten)
  double min_reach_margin_m = 1e9;      ///< l1 + l2 − |target| at the worst sample [m]
  double max_abs_alpha_rad = 0;         ///< [rad]
  int joint_limit = 0;                  ///< samples with a programmed angle past a stop
  double min_clearance_m = 1e9;         ///< smallest link clearance (negative: a collision) [m]
  std::string closest;                  ///< which pair, e.g. "leg 3 shank – pole"
  double closest_t = 0;                 ///< when [s]
  double max_joint_jump_deg = 0;        ///< largest change of a programmed joint angle between samples [deg]
  std::string worst_stop;               ///< the joint furthest past a stop, e.g. "leg 5 alpha -1.52 rad", or empty
  /// Smallest distance of a standing foot's target (press included: where its drives aim) from
  /// its hip's α axis [m], and whose.  Near that axis α is undefined: the inverse kinematics
  /// swings α round as the body moves a millimetre, and the leg whips its thigh round with it.
  double min_axis_m = 1e9;
  int axis_leg = 0;                     ///< 1..6 (0: no standing foot)
  /// Largest gap between a standing foot's support point (its foothold without the press)
  /// and the nearest known surface [m], and whose: a foot meant to stand must touch its
  /// support (a foot programmed past a rim hangs in the air; the statics' 1 cm contact
  /// tolerance would still count it as standing).
  double max_support_gap_m = 0;
  int gap_leg = 0;                      ///< 1..6 (0: none)
  double min_friction = NAN;            ///< statics (SPEC §9): the largest μ* of the stage's stances, a lower
                                        ///< bound on the friction it needs (+inf: none is enough; NaN: no stance)
  std::string friction_binding;         ///< what binds at that stance (core/statics/programme_statics.hpp)
};

/// The statics columns come from programme_statics with the same sampling period.
/// `trace` (optional): one CSV row per sample — t, stage, each leg's (α, β, γ) in
/// degrees and reach margin, the closest forbidden pair and its clearance.
/// `from_s` > 0: only the samples from that time on (the stages before it keep 0 samples and NaN
/// statics): for a programme's design, checking the part it has just appended.
std::vector<StageCheck> check_programme(const Model& model, double sample_s, std::ostream* trace = nullptr,
                                        double from_s = 0);

}  // namespace hexclimb
