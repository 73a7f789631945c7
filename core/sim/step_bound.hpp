#pragma once
// The step-size guard (sim.dt_s): the largest step at which the explicit parts
// of the integration stay stable, from the model's own numbers.
//
// The integrator is semi-implicit Euler with every force explicit, the drives'
// damping included.  For one mode q̈ = −ω² q − β q̇ (β = damping / inertia) its
// update matrix is stable iff  h² ω² + 2 h β < 4  and  h β < 2, i.e.
//
//   h < h*(ω, β) = (−β + sqrt(β² + 4 ω²)) / ω².
//
// The stiffest modes are taken from the generalised inverse mass matrix M⁻¹
// (24 × 24, core/physics/multibody.hpp) at the programme's initial pose (the
// guard), or — `over_programme`, for `hexclimb check` — also at every stage's
// middle and end (the programmed pose, the standing feet in contact; the worst sets
// the bound: a leg's inertia about its joints and its foot's Jacobian change with the
// pose.  Measured 2026-12-16 on a turn on the pole's side: the stances of
// onto_top.13-15 allow 0.90-0.94 ms, and at sim.dt_s = 1 ms leg 2's knee chattered
// period-2 there (γ rate ±6.3 rad/s alternating every step, the foot at its cone every
// other step) until it slipped; at 0.5 and 0.25 ms the same run went on to the same
// physical slip in onto_top.26), with
//   K = diag(χ1) on the joints  +  Σ_feet J_fᵀ c_n J_f     (all six feet in contact)
//   C = diag(χ2 + c_e)          +  Σ_feet J_fᵀ d_n δ_w J_f  (δ_w = m g / c_n: one foot under the whole weight)
// ω²_max = λ_max(M⁻¹K), β_max = λ_max(M⁻¹C), both taken at their worst together
// (a bound: the stiffest and the most damped mode need not be the same one).
// The allowed step is h* times the safety factor kStepSafety = 1.0: the bound is
// already conservative — it combines the stiffest and the most damped mode, all
// six feet in contact, and the damping of one foot carrying the whole weight.
// Measured on the default walk: h* = 1.20 ms, while the feet start to chatter
// at 1.4 ms (stable and unchanged up to 1.2 ms), so the guard sits 14 % below
// the measured onset.  A model whose initial stance is out of reach is not
// guarded (its run ends at t = 0 as `unreachable`).
//
// sim.scheme = "implicit" (core/physics/implicit_step.hpp) takes the drives' and the feet's
// damping at the step's end; the springs stay explicit.  For one mode the update is then stable
// iff h² ω² < 4 + 2 h β: the damping only widens the range, so the implicit guard asks
// h < kImplicitResolution / ω_max = 2 / ω_max (the undamped limit, β ignored), ω_max² =
// λ_max(M⁻¹K) over the same poses as above.  Measured on the default walk: the bound is
// 2.42 ms (ω_max 825 rad/s); at 2 and 3 ms the walk's slip and torque peaks are within 5 % and
// 0.5 % of the explicit scheme at 0.25 ms, at 4 ms it slips in step.7 (tests/sim/fidelity_test.cpp,
// StepGuard.TheImplicitBoundSitsBelowTheWalksOnset).
#include <string>

#include "core/sim/model.hpp"

namespace hexclimb {

constexpr double kStepSafety = 1.0;  ///< explicit: allowed step = kStepSafety × h*
/// implicit: allowed step = kImplicitResolution / ω_max (the stiffest spring, explicit).
constexpr double kImplicitResolution = 2.0;

struct StepBound {
  double omega2_max = 0;   ///< largest ω² of M⁻¹K [1/s²]
  double beta_max = 0;     ///< largest β of M⁻¹C [1/s]
  double drives_only_s = 0;  ///< h* with the drives alone (no contact terms) [s]
  double h_star_s = 0;     ///< h*(ω_max, β_max) [s]
  double resolution_s = 0; ///< kImplicitResolution / ω_max [s]
  bool implicit = false;   ///< the bound is the implicit scheme's
  double allowed_s = 0;    ///< explicit: kStepSafety × h*; implicit: resolution_s [s]
  bool reachable = true;   ///< the initial stance is within reach (else the bound is not meaningful)
  std::string worst_stage; ///< the stage whose stance sets the bound (empty: the initial pose)
};

/// @pre the model is built (programme, robot, drives, contact).
/// `over_programme`: the worst of the initial pose and the programme's stances (above).
StepBound step_bound(const Model& m, bool over_programme = false);

/// Throws InputError naming sim.dt_s and the bound when m.sim.dt_s exceeds it
/// (unless sim.dt_guard is off).
void check_step_size(const Model& m);

}  // namespace hexclimb
