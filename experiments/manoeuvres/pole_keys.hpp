#pragma once
// The keys every pole manoeuvre shares (pole_climb, pole_ledge): the pole, the robot's
// distance from it, the gallop climb, the pole swings and the ground → pole transition, in
// the order the pole manoeuvres list them (part of every stored result: keep it), and what
// the manoeuvres build from them alike (the ground and the pole, the start on the ground).
#include <array>

#include "core/sim/model.hpp"
#include "core/sim/params.hpp"
#include "core/stages/gallop_climb.hpp"
#include "core/stages/ground_to_pole.hpp"
#include "core/stages/onto_top.hpp"

namespace hexclimb {

struct PoleBaseParams {
  PoleGeometry pole;
  double height_ratio = 0;     ///< h / a; > 0 sets h = height_ratio · robot.a (the paper's axis) [-]
  double belly_clearance = 0;  ///< > 0 sets d = r + c/2 + belly_clearance, so that d follows the radius [m]
  GallopClimbParams gallop;
  PoleSwingParams swing;
  GroundToPoleParams transition;  ///< its stage_time: 0 = the gallop's

  template <class V>
  void fields(V& v) {
    v("pole.radius", pole.radius, "m", 0.05, 2.0, "r, pole radius");
    v("pole.height", pole.height, "m", 0.2, 20, "h, pole height");
    v("pole.height_ratio", height_ratio, "-", 0, 40, "h / a: > 0 sets the pole height to height_ratio * robot.a (overrides pole.height)");
    v("pole.inset_m", pole.inset_m, "m", 0.0, 0.2, "footholds lie this far inside the pole surface (squeeze)");
    v("pole.rim_margin_m", pole.rim_margin_m, "m", 0.0, 0.5, "front feet stop this far below the top rim");
    v("pole.d", pole.d, "m", 0.05, 2.0, "distance of the body centre from the pole axis on the pole");
    v("pole.belly_clearance", belly_clearance, "m", 0, 1.0,
      "> 0: the belly's distance from the pole surface, setting pole.d = pole.radius + robot.c/2 + this (d follows the radius in a sweep)");
    v("pole.h0", pole.h0, "m", 0.05, 1.0, "height of the body's edges before the transition");
    v("pole.x_star", gallop.x_star, "m", 0.005, 0.5, "x*, half the nominal step");
    v("pole.stage_time", gallop.stage_time, "s", 0.05, 100, "t*, duration of a stage");
    v("pole.transition_stage_time", transition.stage_time, "s", 0, 100, "t* of the ground-to-pole stages (0: pole.stage_time)");
    v("pole.step_height", swing.step_height, "m", 0.0, 0.5, "apex of the step cycle away from the surface");
    v("pole.wrap_front_deg", pole.wrap_front_deg, "deg", -45, 45, "front footholds wrap this far round to the pole's far side");
    v("pole.wrap_rear_deg", pole.wrap_rear_deg, "deg", -45, 45, "rear footholds wrap this far round to the pole's near side");
    v("pole.wrap_middle_deg", pole.wrap_middle_deg, "deg", -45, 45,
      "middle footholds wrap this far round to the pole's near side (0: the lateral generatrices); on a thick pole the "
      "middle shanks clear the pole better with their feet round towards the robot");
    v("pole.chord_window", swing.chord_window, "-", 0.0, 0.45, "fraction of a swing at each end that only lifts off / sets down");
    v("pole.press_fraction", swing.press_fraction, "-", 0.0, 0.3, "fraction of a swing spent releasing, and applying, the press");
    v("pole.middle_gap", gallop.middle_gap, "m", 0.0, 1.0, "middle feet land this far from the feet of the pair that moves next");
    transition.fields(v);
  }

  /// Applies the derived keys (height_ratio, belly_clearance, the transition's stage time)
  /// and rejects a robot placed inside the pole.  @throws InputError
  void resolve(const RobotModel& r);
  /// The pole frame: the axis at D = d + a/2, so that the ground stance stands at the origin.
  PoleFrame frame(const RobotModel& r) const { return PoleFrame{r, pole, pole.d + r.p.a / 2}; }
};

/// The ground (z = 0) and the pole, appended to the model's obstacles.
void add_ground_and_pole(Model* m, const PoleFrame& f, double friction_ground, double friction_pole_top,
                         double friction_pole_side);

/// Where a pole manoeuvre starting on the ground starts: the ground stance, no press.
struct PoleStart {
  BodyPose body;
  std::array<Eigen::Vector3d, kLegs> feet, press;
};
PoleStart ground_start(const PoleFrame& f, const GroundToPoleParams& p);

/// Where the climb from the ground onto the top ends (SPEC §6.3's start on the top): the body,
/// the feet where they stand on the top disc (chord ends) and their presses, at the end of the
/// programme ground → pole → the gallop to the rim → onto the top (`top`'s stages), as built, so
/// that a run starting there starts where the shipped climb ends, with none of its drift.
PoleStart top_start(const PoleFrame& f, const PoleBaseParams& base, const OntoTopParams& top);

}  // namespace hexclimb
