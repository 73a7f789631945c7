#pragma once
// The beam's balance law designed from a model (issue 37; the law: core/control/balance.hpp).
//
// The model.  Two feet stand on the beam, the programme frozen in the middle of a pair's step
// (the swinging pair held at its mid-swing pose).  The feet are balls: the two of them hold the
// robot against every motion but one, a rotation θ of the whole robot about the support line
// (the line through the two ball centres, horizontal on the beam; the standing, swinging and pole
// legs' α, γ all held by their drives).  The middle legs, straight sideways, are one rigid pole
// (β4 = −β3): its angle ψ = −β3 = β4 about the body's long axis.  Two degrees of freedom
// (θ, ψ), their inertia from the robot's own mass matrix (Multibody::mass_blocks) along the two
// motions v_θ (the rigid rotation about the line) and v_ψ (β3 = −1, β4 = +1 rad/s):
//
//   I_O θ̈ + I_c ψ̈ − K θ = Q_push           K = −∂²V/∂θ² = m g h > 0: the stance tips
//   I_c θ̈ + I_p ψ̈       = Q_ψ = −M3 + M4    (M4 = −M3: leg 4 follows leg 3 as one pole)
//
// with I_O = v_θᵀ M v_θ, I_p = v_ψᵀ M v_ψ, I_c = v_θᵀ M v_ψ.  θ is signed so that ξ_c = g θ
// with g = ∂ξ_c/∂θ > 0 (≈ the centre of mass's height above the line).  The pole's centre of
// mass does not move in the body when β4 = −β3, so ψ is absent from ξ_c and from the gravity
// (the pole is a reaction wheel whose angle only the ledge below it limits).
//
// The law on two feet (BalanceMode::TwoFeet), the paper's structure — a torque on β3 against
// ξ_c and ξ̇_c — with the pole's own angle and rate added (the damping of the first design,
// −c2 β̇3, left the crossing unstable: below):
//   U3 = (c3 ξ_c + c4 ξ̇_c)/2 − c6 β3 − c7 β̇3 + G3,   M3 = U3 − c_e β̇3,
// so that Q_ψ = −2 M3 = −k1 θ − k2 θ̇ − k4 ψ − k3 ψ̇ with
//   k1 = c3 g,  k2 = c4 g,  k4 = 2 c6,  k3 = 2 (c7 + c_e)    (c_e: the drive's back-EMF).
// The closed loop's characteristic polynomial (Δ = I_O I_p − I_c²):
//   Δ s⁴ + (I_O k3 − I_c k2) s³ + (I_O k4 − K I_p − I_c k1) s² − K k3 s − K k4.
// Its last two coefficients are −K k3 and −K k4: a stable loop needs k3 < 0 and k4 < 0, i.e. the
// pole driven *away* from straight by its angle and rate (c6 < 0, c7 < −c_e), so that the body
// leans and gravity brings the pole back — the reaction-wheel pendulum's rule.  Any damping of
// the pole (the first design's c2 = 6 N·m·s/rad with c6 = 0: k3 = 13, k4 = 0) leaves a real
// unstable root, +3.37/s at the shipped beam (the pole's rate grows while two feet stand, the
// swing past 0.77 rad measured in issue 37).  The same signs make the pole run away wherever the
// body is held (three or four feet stand): the law runs only over the middle of a pair's step
// (BalanceParams::lift_share).  Every coefficient is linear in (k1 … k4), so the
// four poles are placed exactly: for the wanted s⁴ + a3 s³ + a2 s² + a1 s + a0,
//   k4 = −a0 Δ/K,  k3 = −a1 Δ/K,  k2 = (I_O k3 − a3 Δ)/I_c,  k1 = (I_O k4 − K I_p − a2 Δ)/I_c.
//
// The design: poles −2 ± 1i, −5 ± 2i /s (designed_balance_poles; faster ones swing the pole
// further within the 0.3 s that two feet stand).  docs/manoeuvres.md "The balance law from the
// model" gives the numbers at the shipped beam; tests/sim/beam_balance_test.cpp checks the
// shipped gains against this design, and the simulator's own finite-difference linearisation
// against these poles.
#include <array>
#include <cmath>
#include <complex>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/control/balance.hpp"
#include "core/control/drive.hpp"
#include "core/model/robot.hpp"
#include "core/statics/stance.hpp"

namespace hexclimb {

/// The linear two-foot model (θ about the support line, ψ the pole), from the mass model.
struct BalancePlant {
  Eigen::Vector3d world_p_line = Eigen::Vector3d::Zero();  ///< a point of the support line (ball centre of the first foot) [m]
  Eigen::Vector3d world_u_line = Eigen::Vector3d::UnitX(); ///< its direction, signed so that ξ_c = g θ, g > 0 [-]
  double inertia_theta = 0;   ///< I_O: the whole robot about the line, the pole frozen [kg·m²]
  double inertia_pole = 0;    ///< I_p: the pole's two legs about their β axes [kg·m²]
  double inertia_cross = 0;   ///< I_c: v_θᵀ M v_ψ [kg·m²]
  double gravity_k = 0;       ///< K = −∂²V/∂θ² = m g h [N·m/rad]
  double xi_per_rad = 0;      ///< g = ∂ξ_c/∂θ [m/rad]
  double xi_stance_m = 0;     ///< ξ_c of the stance itself: the programme's own deviation from the line [m]
  double push_arm_m = 0;      ///< ∂(body centre)/∂θ · y: a force F along world y at the body centre gives Q_θ = F · this [m]
  double c_e = 0;             ///< the β drive's back-EMF [N·m·s/rad]
  double u_max = 0;           ///< the β drive's U_max [N·m]
  double beta_kp = 0, beta_kd = 0;  ///< the β drive's χ1 [N·m/rad], χ2 [N·m·s/rad] (the four-foot return's units)
  // Four feet on the narrow track (four_foot_roll): the body's roll about the line through the
  // four feet's middle, held by the standing legs' drives (χ1, χ2 through each leg's Jacobian,
  // the foot contact's c_n in series with the spring); zero until set.
  double roll_k_four = 0;     ///< roll stiffness, gravity's K subtracted [N·m/rad]
  double roll_c_four = 0;     ///< roll damping [N·m·s/rad]
};

/// The four-foot roll of `p` from a four-foot stance of the narrow track (e.g. the middle of a
/// body move): per standing leg, the foot's stiffness (J χ1⁻¹ Jᵀ + 1/c_n)⁻¹ and damping
/// (J χ2⁻¹ Jᵀ)⁻¹ against the body's rotation about p's line moved to the four feet's middle.
void four_foot_roll(const RobotModel& robot, const Stance& four_feet, const std::array<DriveParams, 3>& drives,
                    double contact_stiffness, BalancePlant* p);

/// The plant at a two-foot stance (exactly two standing legs; legs 3, 4 the pole).
/// @throws std::invalid_argument unless exactly two legs stand.
BalancePlant balance_plant(const RobotModel& robot, const Stance& two_feet, const DriveParams& beta);

/// The two-foot gains that place the closed loop's poles at `poles` (four; complex ones in
/// conjugate pairs).  Returns (c3, c4, c6, c7) in a copy of `base` (c1, c2, c5 kept).
BalanceParams place_balance_poles(const BalancePlant& plant, const std::array<std::complex<double>, 4>& poles,
                                  const BalanceParams& base);

/// The closed loop's four poles with the law's two-foot gains [1/s].
std::array<std::complex<double>, 4> balance_poles(const BalancePlant& plant, const BalanceParams& law);

/// The closed-loop figures of the law on this plant.
struct BalanceFigures {
  std::array<std::complex<double>, 4> poles;  ///< [1/s]
  double damping_min = 0;       ///< the smallest damping ratio −Re/|s| over the poles [-]
  double bandwidth_rads = 0;    ///< the largest |s| [rad/s]
  double slowest_rate = 0;      ///< the smallest −Re s: the envelope's decay rate [1/s]
  double linear_xi_m = 0;       ///< the largest initial ξ_c (at rest) recovered with |U3 − G3| ≤ U_max [m]
  double psi_peak_per_mm = 0;   ///< linear response from ξ_c = 1 mm at rest: peak |ψ| [rad]
  double xi_peak_per_ns = 0;    ///< linear response to an impulse of 1 N·s along y: peak |ξ_c| [m]
  double psi_peak_per_ns = 0;   ///< ... peak |ψ| [rad]
  double u_peak_per_ns = 0;     ///< ... peak |U3 − G3| [N·m]
};
/// The linear model from ξ_c = `xi0_m` at rest: the last time |ξ_c| exceeds `band_m` [s].
double balance_settling_time(const BalancePlant& plant, const BalanceParams& law, double xi0_m, double band_m);
BalanceFigures balance_figures(const BalancePlant& plant, const BalanceParams& law, double push_duration_s);

/// The reduced model (θ, ψ) with β3's saturation at U_max and gravity K sin θ, from rest, with a
/// force along y of impulse `impulse_ns` over `duration_s`, for `horizon_s`.  `two_feet_s`: the
/// time from the push's start until four feet stand again (the crossing: the two-foot law's end
/// in the pushed step); from then on the pole returns by the four-foot law (c5, c2) and the body
/// rolls on four feet (roll_k_four, roll_c_four; if those are zero it is held) for `four_feet_s`,
/// then the next pair's step runs the two-foot law again for `next_two_feet_s`, then four feet.
/// Recovered when the pole stays within `swing_limit_rad`, the body within 1 rad, and, if two
/// feet stand throughout, |ξ_c| ends below 1 mm.
struct BalancePushResult {
  bool recovered = false;
  double psi_peak_rad = 0, xi_peak_m = 0, saturated_s = 0;
  const char* limit = "";  ///< "", "swing" (the pole beyond the limit), "fall" (not back within the horizon)
};
BalancePushResult balance_push(const BalancePlant& plant, const BalanceParams& law, double impulse_ns, double duration_s,
                               double swing_limit_rad, double two_feet_s = INFINITY, double four_feet_s = INFINITY,
                               double next_two_feet_s = 0, double horizon_s = 4.0);
/// The largest impulse `balance_push` recovers (bisected to 0.01 N·s) [N·s], and what stops the next.
struct BalancePushLimit {
  double impulse_ns = 0;
  const char* limit = "";
  double psi_peak_rad = 0;  ///< at the limit
  double saturated_s = 0;   ///< at the limit
};
BalancePushLimit balance_push_limit(const BalancePlant& plant, const BalanceParams& law, double duration_s,
                                    double swing_limit_rad, double two_feet_s = INFINITY, double four_feet_s = INFINITY,
                                    double next_two_feet_s = 0);

struct Model;
/// The programme's stance nearest the middle of stage `stage` (a pair's step: two feet stand,
/// the swinging pair at mid-swing), from programme_stances at 10 ms.
/// @throws std::invalid_argument when no stage has that name.
Stance mid_stage_stance(const Model& m, const std::string& stage);

/// The crossing's phases around a push from the middle of the pair's step `stage` (the two-foot
/// law over the middle of each step only: BalanceParams::lift_share).
struct BalanceTimeline {
  double two_feet_s = 0;       ///< from the push's start to the end of the two-foot law in that step [s]
  double four_feet_s = 0;      ///< then the return law: the step's end, the body move, the next step's start [s]
  double next_two_feet_s = 0;  ///< the next step's two-foot law [s]
  std::string body_stage;      ///< the four-foot stage after `stage`
};
/// @throws std::invalid_argument unless `stage` is followed by two more stages.
BalanceTimeline crossing_timeline(const Model& m, const std::string& stage);

/// The design of issue 37: the poles wanted at the shipped beam [1/s].
std::array<std::complex<double>, 4> designed_balance_poles();

}  // namespace hexclimb
