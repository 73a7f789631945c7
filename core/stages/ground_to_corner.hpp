#pragma once
// Ground → corner (SPEC §6.5): from the gallop start stance on the ground in front of a
// vertical convex corner to the climbing stance on its two faces, the paper's eight
// preparatory stages ground_to_corner.1 … .8 (the gallop climb follows, gallop_climb.hpp).
//
// Body law (1.1) in stages 1–3 (its speed changes λ-blended, see corner_rise): the body's
// front point rises vertically at η = d,
// ζ_f = h0 + ζ_s, the rear point slides on the ground (η = d + η_s, η_s = sqrt(a² − ζ_s²)),
// with ζ_s = min(ζ'_s, a) and ζ'_s = v_s x*/t* · {τ (τ ≤ 1.5t*), 1.5t* (1.5t* < τ < 2t*),
// τ − 0.5t* (τ ≥ 2t*)}, τ = t − t0: the body stops in the second half of stage 2.  Stages 4
// and 5 hold it vertical; in stages 6–8 it rises by x* per stage (the paper's η alignment
// towards η_f is void here: the body already stands at η = d).
//
// Footholds (the paper's, ζ_f(t0) = h0; the multiples of x* and a are keys):
//  1. front pair onto the faces at ζ_2 = h0 + a − k_front1 x*                        (paper 5)
//  2. rear pair forward on the ground by k_rear2 x*                                  (paper 4.75)
//  3. middle pair onto the faces at ζ_1 = ζ_2 − k_middle3_a · a + x*                  (paper 0.7)
//  4. front pair up by k_front4 x* (the paper prints (r_ζ, r_η + 9x*, r_ζ): a misprint for
//     (r_ξ, r_η, r_ζ + 9x*), SPEC §6.5)                                               (paper 9)
//  5. rear pair onto the faces at ζ_0 = h0 − k_rear5 x*, step plane
//     e_n = ((−1)^i, 0, 0.9)/√1.81 (lateral outward and up)                          (paper 3)
//  6. middle pair to ζ_front(t5) − a/2 − k_middle6 x*                                 (paper 5)
//  7. front pair up by 2x*;   8. rear pair up by 2x*.
// Every other swing's step plane is lateral (the paper's "ordinates parallel to Oξ").
// Presses: footholds taken from stage 5 on are pressed across the bisector (CornerFrame::press);
// those of stages 1–4, while feet still stand on the ground, with a smaller tangential share
// (corner.ground_press_ratio): a foot squeezing a 90° face across the bisector needs μ ≥ 1 by
// itself, and while the ground carries there is no need for that; the rest of the push along
// the approach goes to the ground feet's friction.
#include <array>

#include "core/stages/corner_frame.hpp"

namespace hexclimb {

struct GroundToCornerParams {
  double stage_time = 1.8;         ///< t* of the preparatory stages [s]
  double x_star = 0.0546;          ///< x* of the preparatory stages [m]
  double v_s = 4.4;                ///< body speed in (1.1), in x*/t* [-]
  double ground_x_star = 0.1;      ///< ground stance: front feet this far behind, rear this far ahead of their attachments [m]
  double ground_foot_span = 0.21;  ///< ground stance: lateral distance foot–attachment [m]
  double ground_middle_ahead = 0.08;  ///< ground stance: middle feet this far ahead of their attachments [m]
  double k_front1 = 5, k_rear2 = 4.75, k_middle3_a = 0.7, k_front4 = 9, k_rear5 = 3, k_middle6 = 5;  ///< the paper's [-]
  double rear5_lift = 0.9;         ///< stage-5 step plane: e_n = (±1, 0, rear5_lift) normalised (paper 0.9) [-]
  double ground_press_ratio = 0.6;  ///< tangential share of the press of the footholds taken in stages 1–4 [-]

  template <class V>
  void fields(V& v) {
    v("corner.stage_time", stage_time, "s", 0.05, 100, "t* of the eight preparatory stages");
    v("corner.x_star", x_star, "m", 0.005, 0.5, "x* of the preparatory stages (the paper's footholds are in multiples of it)");
    v("corner.v_s", v_s, "-", 0.1, 100, "body law (1.1): the front edge rises at v_s x*/t* (paper 4.4)");
    v("corner.ground_x_star", ground_x_star, "m", 0.0, 0.5,
      "initial stance on the ground: front feet this far behind, rear feet this far ahead of their attachments");
    v("corner.ground_foot_span", ground_foot_span, "m", 0.02, 1.0, "initial stance: lateral distance of each foot from its attachment");
    v("corner.ground_middle_ahead", ground_middle_ahead, "m", -0.3, 0.3, "initial stance: middle feet ahead of their attachments");
    v("corner.k_front1", k_front1, "-", -20, 20, "stage 1: front footholds at h0 + a - k x* (paper 5)");
    v("corner.k_rear2", k_rear2, "-", -20, 20, "stage 2: the rear pair steps k x* forward on the ground (paper 4.75)");
    v("corner.k_middle3_a", k_middle3_a, "-", -2, 2, "stage 3: middle footholds k a below the front ones, plus x* (paper 0.7)");
    v("corner.k_front4", k_front4, "-", -20, 20, "stage 4: the front pair steps k x* up (paper 9)");
    v("corner.k_rear5", k_rear5, "-", -20, 20, "stage 5: rear footholds at h0 - k x* (paper 3)");
    v("corner.k_middle6", k_middle6, "-", -20, 20, "stage 6: middle footholds a/2 + k x* below the front ones (paper 5)");
    v("corner.rear5_lift", rear5_lift, "-", 0, 10, "stage 5: step plane e_n = (+-1, 0, this) normalised (paper 0.9)");
    v("corner.ground_press_ratio", ground_press_ratio, "-", 0, 10,
      "press of the face footholds taken in stages 1-4, while the ground still carries: the tangential share F_t/F_n of "
      "a blocked foot's reaction (0: along the face normal; tan(theta/2): across the bisector, as from stage 5 on)");
  }
};

/// The initial stance on the ground (the paper's formula is garbled; designed in the
/// gallop's spirit): body horizontal at height h0 over the world origin (its front edge
/// then stands at η = d), front feet ground_x_star behind, rear ground_x_star ahead,
/// middle ground_middle_ahead ahead of their attachments, ground_foot_span outboard, the
/// foot centres one foot radius above the ground.
GroundStance corner_ground_stance(const CornerFrame& f, const GroundToCornerParams& p);

/// ζ_s of the body law (1.1) as printed, at τ = t − t0 [m].
double corner_rise_paper(const CornerFrame& f, const GroundToCornerParams& p, double tau);
/// ζ_s of the body law (1.1) as run: (1.1)'s breakpoints (the front edge at 1.5 v_s x* from
/// τ = 1.5t* to 2t*, vertical from τ = 0.5t* + a t*/(v_s x*)), between them the body's pitch
/// λ-blended (SPEC §4: every change of regime blended), so that the body starts and stops at
/// rest and the rear edge's speed stays bounded [m].
double corner_rise(const CornerFrame& f, const GroundToCornerParams& p, double tau);
/// The body with its front point risen by s (0 ≤ s ≤ a), its rear point on the ground line.
BodyPose corner_rise_pose(const CornerFrame& f, double s);

/// Appends ground_to_corner.1 … .8 from the ground stance; returns the body centre height at
/// the end (the body vertical on the corner, at h0 + a/2 + 3x*).
double append_ground_to_corner(ProgrammeBuilder& b, const CornerFrame& f, const PoleSwingParams& sw,
                               const GroundToCornerParams& p);

}  // namespace hexclimb
