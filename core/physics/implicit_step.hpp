#pragma once
// The linearly implicit step (sim.scheme = "implicit"): the drives' and the feet's velocity
// terms (the damping) are taken at the end of the step instead of its start; the springs stay
// explicit (as MuJoCo's implicitfast: D = ∂f/∂v only).
//
// The continuous model is the same as the explicit scheme's (core/control/drive.hpp,
// core/physics/contact.hpp); only its discretisation changes.  Over one step of length h,
//
//   M (v⁺ − v) = h f_o(v)  +  h f_d(v⁺)  +  h Σ_feet J_Cᵀ F_c(v⁺)
//
// Taking the springs implicitly too (Tan, Liu & Turk's stable PD; the contact spring at the
// predicted contact point) was tried: it adds a numerical damping h·χ1, h·c_n that took 20 % off
// a dropped robot's rebound at 2 ms and 12 % off the walk's slip; with the damping alone both
// stay within 5 % (tests/physics/implicit_step_test.cpp).
//
// f_o: gravity, Coriolis/gyroscopic terms and the push, explicit (Bullet's articulated-body
// algorithm gives v_free = v + h M⁻¹ f_o).  f_d, F_c: the drives and the foot contacts,
// linear in the end-of-step velocity within their current regime:
//
//   drive      U(v⁺) = U0 − s (φ̇⁺ − φ̇) − w·(v⁺ − v),  M = clamp(U, ±U_max) − c_e φ̇⁺
//              U0 = the law at the step's start, s = χ2 (the balance law: its own rate gains);
//              w = a law's dependence on other velocities (DriveRow: the beam's balance law on
//              β3 reads ξ̇_c, which moves with the body's rate and every joint's); a saturated
//              U contributes no derivative: only the back-EMF c_e stays implicit
//   contact    F'(v⁺) = c_n (r_T − r_C) − d_n δ v_C⁺  (the paper's law, its damping at the
//              step's end), then the unilateral release and the Coulomb cone:
//              sticking F = F', sliding F = N' + k_f |N'| t̂ (|F_τ| on the cone, exactly),
//              released F = 0
//
// Each regime (a drive saturated or not; a foot released, sticking or sliding) is chosen by
// an active-set iteration: solve with the regimes of the last iterate, re-evaluate them at the
// solution, repeat until none changes.  After kImplicitFreePasses passes a regime may only
// move towards its constraint (into saturation; sticking → sliding → released), so the passes
// end; a step that needed to hold a regime against its re-evaluation is reported unsettled.  The system matrix
// M + h B has M's arrow shape (base, six legs, no leg-leg coupling: a foot's Jacobian touches
// only the base and its own leg), so each solve is a 6 × 6 Schur complement and six 3 × 3
// blocks: no dense 24 × 24 factorisation.  A DriveRow (a drive reading velocities outside its
// joint) adds h e_j wᵀ to it, a rank-one term that breaks the arrow; it is solved by the
// Sherman–Morrison–Woodbury identity over the arrow's factorisation (one more arrow solve per
// row and a k × k system, k ≤ kMaxDriveRows).
#include <array>

#include <Eigen/Core>

#include "core/model/robot.hpp"
#include "core/physics/contact.hpp"
#include "core/physics/multibody.hpp"

namespace hexclimb {

constexpr int kImplicitFreePasses = 4;

/// One drive over the step: U(Δ) = u0 − slope·Δ, M = clamp(U, ±u_max) − c_e (φ̇ + Δ), Δ = φ̇⁺ − φ̇.
struct DriveLinear {
  double u0 = 0;     ///< [N·m]
  double slope = 0;  ///< [N·m·s/rad]
  double u_max = 0;  ///< [N·m]
  double c_e = 0;    ///< [N·m·s/rad]
};

/// A drive whose law reads velocities beyond its own joint's rate: over the step its U is
/// DriveLinear's u0 − slope·Δ_j minus w·Δ (Δ = v⁺ − v over all 6 + kJoints coordinates of
/// Multibody::velocity(): base v, base ω (world), the joint rates).  joint < 0: no row.
struct DriveRow {
  int joint = -1;
  Eigen::Matrix<double, 6 + kJoints, 1> w = Eigen::Matrix<double, 6 + kJoints, 1>::Zero();  ///< −∂U/∂v beyond slope
};
constexpr int kMaxDriveRows = 2;
using DriveRows = std::array<DriveRow, kMaxDriveRows>;

struct ImplicitOutcome {
  std::array<double, kJoints> u{}, torque{};     ///< U and the shaft torque M applied over the step [N·m]
  std::array<bool, kJoints> saturated{};
  std::array<Eigen::Vector3d, kLegs> force{};    ///< foot force applied over the step [N]
  std::array<FootRegime, kLegs> regime{};
  std::array<Eigen::Vector3d, kLegs> v_foot_end{};  ///< v_C⁺, the ball centre's velocity at the step's end [m/s]
  int iterations = 0;                            ///< active-set passes taken
  bool converged = true;                         ///< the regimes settled without holding one against its re-evaluation
};

/// Runs the step's velocity half: the free update (forces already added to `mb` — the push —
/// plus gravity), then the implicit drives and contacts; leaves v⁺ in `mb`.  The caller then
/// calls mb.advance_positions(h).  `rows` (optional): drives whose law reads other velocities.
void implicit_velocity_step(Multibody& mb, double h, const std::array<DriveLinear, kJoints>& drives,
                            const std::array<ContactLinear, kLegs>& feet, ImplicitOutcome* out,
                            const DriveRows* rows = nullptr);

}  // namespace hexclimb
