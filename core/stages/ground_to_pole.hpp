#pragma once
// Ground → pole (SPEC §6.2), and its time reversal, the descent: from the gallop start
// stance on the ground in front of the pole to the body vertical on the pole (stages
// ground_to_pole.1 … .4).  The feet not yet in the climbing stance then get there by
// append_gallop_stance (core/stages/gallop_climb.hpp).
#include <array>

#include "core/stages/gallop_climb.hpp"
#include "core/stages/pole_frame.hpp"

namespace hexclimb {

struct GroundToPoleParams {
  double stage_time = 1.2;            ///< t* of the ground → pole stages [s]
  double x_star_transition = 0.1;     ///< x* of the ground stance and of the rear pair's step on the ground (2x*) [m]
  double foot_span = 0.22;            ///< lateral distance foot–attachment in the ground stance [m]
  double ground_middle_ahead = 0.08;  ///< middle feet this far ahead of their attachments on the ground [m]
  double polar_deg = 20;              ///< front footholds of stage 1 round towards the robot [deg]
  double polar_middle_deg = 15;       ///< middle footholds round towards the robot [deg]
  double rise_1 = 0.3, rise_2 = 0.6, rise_3 = 1.0;  ///< share of the front edge's rise a done by the end of stages 1..3 [-]
  double front_dz = 0.3;     ///< front footholds above the front attachments at the end of stage 1 [m]
  double middle_dz = -0.16;  ///< middle footholds above the middle attachments at the end of stage 3 [m]
  double rear_dz = -0.03;    ///< rear footholds above the rear attachments at the end of stage 4 [m]
  double rear_lift_deg = 45; ///< the rear swing's step plane tilted from the pole normal towards up [deg]
  bool front_replace = true; ///< re-place the front feet onto the generatrices before the rear pair leaves the ground

  /// The keys of the element, in the order the pole manoeuvres list them (stage_time is
  /// the manoeuvre's pole.transition_stage_time, listed with the stage times).
  template <class V>
  void fields(V& v) {
    v("pole.x_star_transition", x_star_transition, "m", 0.005, 0.5,
      "ground-to-pole x*: front feet x* behind, rear x* ahead of their attachments on the ground; the rear pair steps 2x* in stage 2");
    v("pole.foot_span", foot_span, "m", 0.02, 1.0, "lateral distance of each foot from its attachment on the ground");
    v("pole.ground_middle_ahead", ground_middle_ahead, "m", -0.3, 0.3,
      "middle feet ahead of their attachments in the ground stance (static stability while the front pair moves)");
    v("pole.transition_polar_deg", polar_deg, "deg", -60, 80, "ground-to-pole: front footholds round towards the robot");
    v("pole.transition_polar_middle_deg", polar_middle_deg, "deg", -60, 80,
      "ground-to-pole: middle footholds round towards the robot");
    v("pole.rise_1", rise_1, "-", 0, 1, "ground-to-pole: share of the front edge's rise a done by the end of stage 1");
    v("pole.rise_2", rise_2, "-", 0, 1, "ground-to-pole: share of the front edge's rise done by the end of stage 2");
    v("pole.rise_3", rise_3, "-", 0, 1, "ground-to-pole: share of the front edge's rise done by the end of stage 3");
    v("pole.transition_front_replace", front_replace,
      "ground-to-pole: before the rear pair leaves the ground, re-place the front feet onto their climbing footholds");
    v("pole.transition_front_dz", front_dz, "m", -0.5, 0.5,
      "ground-to-pole: front footholds this far above the front attachments at the end of stage 1");
    v("pole.transition_middle_dz", middle_dz, "m", -0.5, 0.5,
      "ground-to-pole: middle footholds this far above the middle attachments at the end of stage 3");
    v("pole.transition_rear_lift_deg", rear_lift_deg, "deg", 0, 90,
      "ground -> pole: the rear pair's step plane (e_n) tilted from the pole normal towards up, so the feet leave the ground upwards");
    v("pole.transition_rear_dz", rear_dz, "m", -0.5, 0.5,
      "ground-to-pole: rear footholds this far above the rear attachments at the end of stage 4 (body vertical)");
  }
};

/// The gallop start stance on the ground: body horizontal at height h0 over the world
/// origin (its front edge then stands d from the pole axis), front feet x* behind, rear x*
/// ahead of their attachments, the foot centres one foot radius above the ground.
GroundStance ground_stance(const PoleFrame& f, const GroundToPoleParams& p);

/// Ground → pole body law (SPEC §6.2) at a share of the front edge's rise a.
BodyPose ground_to_pole_pose(const PoleFrame& f, double share);

/// Appends ground_to_pole.1 … .4 from the ground stance; the body ends vertical on the pole
/// at zc = h0 + a/2, the front and rear feet in the climbing stance of `g` (the front
/// ones only with front_replace), the middle ones where stage 3 put them.
void append_ground_to_pole(ProgrammeBuilder& b, const PoleFrame& f, const PoleSwingParams& sw, const GroundToPoleParams& p,
                           const GallopClimbParams& g);

/// append_ground_to_pole, then the transfers (`climb`) into the climbing stance of the body
/// vertical on the pole at zc = h0 + a/2 (append_gallop_stance).
void append_ground_to_climbing_stance(ProgrammeBuilder& b, const PoleFrame& f, const PoleSwingParams& sw,
                                      const GroundToPoleParams& p, const GallopClimbParams& g);

/// The transition as stages of its own: from the ground stance at t = 0, ground_to_pole.1 …
/// .4 and the transfers (`climb`) into the climbing stance of the body vertical on the pole at
/// zc = h0 + a/2 — what a pole manoeuvre starting on the ground appends after its settle.
std::vector<Stage> ground_to_pole_stages(const PoleFrame& f, const PoleSwingParams& sw, const GroundToPoleParams& p,
                                         const GallopClimbParams& g);

/// The descent: the stages of a ground → pole transition (recorded from `transition`, the
/// stages append_ground_to_pole appended) in reverse time from t0, named descent.1 … —
/// from the body vertical on the pole, rear first, down to the ground stance.
std::vector<Stage> descent_of(const std::vector<Stage>& transition, double t0);

}  // namespace hexclimb
