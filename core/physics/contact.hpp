#pragma once
// The paper's foot contact model (SPEC §3), for a ball foot (centre at the shank
// tip, radius ρ_f) against analytic obstacles; r_C is the ball's lowest point
// towards the surface, δ = ρ_f − (signed distance of the centre):
//
//   F' = c_n (r_T − r_C) − d_n δ v_C          r_T anchor (first touch), r_C foot, δ depth
//   N  = n (F'·n),  F'_τ = F' − N
//   F_τ = F'_τ                       if |F'_τ| < k_f |N|   (sticking)
//   F_τ = F'_τ k_f |N| / |F'_τ|      otherwise             (sliding: the anchor moves so
//                                                           that the tangential spring sits
//                                                           on the cone boundary)
//   F = F_τ + N.   Unilateral: δ ≤ 0 or F'·n ≤ 0 releases the contact and forgets r_T.
#include <vector>

#include <Eigen/Core>

#include "core/model/obstacles.hpp"

namespace hexclimb {

struct ContactParams {
  double stiffness = 3.0e4;  ///< c_n [N/m]
  double damping = 2.0e4;    ///< d_n [N·s/m²] (the damping coefficient is d_n·δ)

  template <class V>
  void fields(V& v) {
    v("contact.stiffness", stiffness, "N/m", 1.0, 1e8, "c_n, elastic coefficient of the foot contact");
    v("contact.damping", damping, "N*s/m^2", 0.0, 1e10, "d_n, depth-proportional damping of the foot contact");
  }
};

/// Per-foot contact memory (part of the run state).
struct FootContact {
  bool active = false;            ///< in contact this step
  int obstacle = -1;              ///< index into the obstacle list, −1 none
  SurfaceKind surface = SurfaceKind::Top;
  Eigen::Vector3d world_p_anchor = Eigen::Vector3d::Zero();  ///< r_T [m]
  bool sliding = false;           ///< force clipped to the cone this step
  double depth_m = 0;             ///< δ [m]
  double normal_n = 0;            ///< |N| [N]
  double tangential_n = 0;        ///< |F_τ| [N]
  double friction = 0;            ///< k_f of the surface in contact [-]
  double slip_step_m = 0;         ///< anchor displacement this step [m]
  Eigen::Vector3d world_f = Eigen::Vector3d::Zero();  ///< force on the foot [N]
  Eigen::Vector3d world_f_tangential = Eigen::Vector3d::Zero();  ///< its friction part F_τ [N]
  Eigen::Vector3d world_p_contact = Eigen::Vector3d::Zero();  ///< r_C, where the force acts [m]
};

/// Computes the contact force on one foot (ball of radius `foot_radius_m` centred
/// at `world_p_foot`) and updates its memory.
/// @pre obstacles non-empty, foot_radius_m ≥ 0.
void foot_contact(const ContactParams& p, const std::vector<Obstacle>& obstacles, const Eigen::Vector3d& world_p_foot,
                  const Eigen::Vector3d& world_v_foot, double foot_radius_m, FootContact* c);

/// One foot over the step: F'(Δ) = fp − b · (v_C⁺ − v_C), then the release and the cone.
struct ContactLinear {
  bool active = false;
  Eigen::Vector3d p_force = Eigen::Vector3d::Zero();  ///< r_C, where the force acts [m]
  Eigen::Vector3d p_vel = Eigen::Vector3d::Zero();    ///< the ball's centre, whose velocity the law uses [m]
  Eigen::Vector3d n = Eigen::Vector3d::UnitZ();       ///< surface normal
  Eigen::Vector3d fp = Eigen::Vector3d::Zero();       ///< F' at the step's start velocity [N]
  double b = 0;                                       ///< d_n δ [N·s/m]
  double k_f = 0;                                     ///< friction coefficient [-]
};

enum class FootRegime { Released, Sticking, Sliding };

/// The same law for the linearly implicit step (core/physics/implicit_step.hpp): the touch
/// and its anchor as in foot_contact, then F'(v_C⁺) = c_n (r_T − r_C) − d_n δ v_C⁺, linear in
/// the end-of-step velocity v_C⁺ (`lin`).  The release and
/// the cone are left to the step's solve; foot_contact_settle() then records what it applied.
void foot_contact_linearise(const ContactParams& p, const std::vector<Obstacle>& obstacles,
                            const Eigen::Vector3d& world_p_foot, const Eigen::Vector3d& world_v_foot,
                            double foot_radius_m, FootContact* c, ContactLinear* lin);

/// Records the force the implicit step applied (`f`, in `regime`) in the foot's memory: a
/// released foot forgets its anchor; a sliding one moves its anchor so that the tangential
/// spring alone sits on the cone at the step's contact point r_C, as foot_contact does (the
/// spring is explicit in both schemes: at the step's start).
void foot_contact_settle(const ContactParams& p, const Eigen::Vector3d& f, FootRegime regime, const Eigen::Vector3d& n,
                         FootContact* c);

}  // namespace hexclimb
