#pragma once
// Stance presses designed against the statics (control.stance_press = "statics").
//
// A stance foot's press (LegPlan::press: its target lies that far from where it
// stands) is what makes its drives push: at rest U = χ1 (φ0 − φ).  The shipped
// manoeuvres press each foot a fixed inset into its surface, and the force
// distribution the servo then makes is whatever the insets, the sag and the leg
// stiffnesses give — not the one the statics finds (measured on the pole: ledge
// feet at |F_t|/|F_n| ≈ 0.93 where the LP needs 0.44, drives at U_max).
//
// Here, for every stage whose stance needs friction to squeeze (a standing foot on a
// surface that is not level), a sampled stance of the stage is solved as the LP of
// core/statics/least_friction.hpp with every U_max scaled by `torque_share` (the
// rest is left to the dynamics), and each standing foot in stance gets the target at
// which its drives produce that LP's force f at the programmed pose, exactly through
// the kinematics (a linear J K⁻¹ τ is off by a factor ~2 for a pole foot, which lies
// nearly on its α axis):
//
//   τ = g_leg(φ) − Jᵀ f       the drive torques of the LP's distribution (J: the contact point's)
//   φ = IK(stand − f / c_n)   the foot sits f/c_n inside its anchor (c_n the contact stiffness)
//   φ0 = φ + K⁻¹ τ            K = diag(χ1 of α, β, γ): the drives make τ there
//   press = FK(φ0) − stand
//
// The press changes from stage to stage: Programme::press_blend_s blends it across a
// boundary the foot stands through.  It uses the programme, the mass model and the map
// only (SPEC §4: what the controller may know).
#include "core/sim/model.hpp"

namespace hexclimb {

struct StancePressResult {
  int stages = 0;      ///< stages whose stance presses were designed
  int infeasible = 0;  ///< stages left with their presses: no distribution within the scaled drives
};

/// Replaces the stance presses of `m.programme` as above, designed at the stage's middle
/// stance; sets its press_blend_s.
/// `at_ends` (control.stance_press_at = "ends"): each stage is designed at two stances, a
/// quarter of it in from either end (the first no earlier than the end of the press blend
/// across its start), its stance presses λ-blended between them (LegPlan::press_end), and
/// each foot that lands in it gets the press of the stage's last stance (StepCycle::press_B).
/// The body moves within a stage (the pole's transition turns it by 30°, the traverse carries
/// it 15° round the axis): one design at the middle is off at both ends.
StancePressResult design_stance_presses(Model& m, double torque_share, double blend_s, bool at_ends = false);

}  // namespace hexclimb
