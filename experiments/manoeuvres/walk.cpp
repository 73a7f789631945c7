// walk — tripod walking on flat ground (SPEC §6.1): the baseline and calibration.
//
// Programme: settle; a tripod walk forward by walk.distance (core/stages/tripod_walk.hpp);
// then `hold`.
#include <cmath>

#include "core/sim/model.hpp"
#include "core/sim/params.hpp"
#include "core/stages/tripod_walk.hpp"
#include "experiments/manoeuvres/goal_rules.hpp"

namespace hexclimb {

namespace {
struct WalkParams {
  TripodWalkParams walk;      ///< distance, step length, and the swings
  double body_height = 0.18;  ///< [m]
  double foot_span = 0.24;    ///< lateral distance foot–attachment in the stance [m]
  double settle_time = 0.5;   ///< [s]
  double hold_time = 1.0;     ///< [s]
  double friction_ground = 1.0;

  template <class V>
  void fields(V& v) {
    v("walk.distance", walk.distance, "m", 0.01, 1000, "distance to walk forward");
    v("walk.step_length", walk.step_length, "m", 0.01, 1.0, "foot displacement per swing");
    v("walk.step_height", walk.swing.step_height, "m", 0.0, 0.5, "apex height of the step cycle");
    v("walk.stage_time", walk.swing.stage_time, "s", 0.05, 100, "t*, duration of one stage (one tripod swing)");
    v("walk.body_height", body_height, "m", 0.02, 1.0, "programmed height of the body centre");
    v("walk.foot_span", foot_span, "m", 0.02, 1.0, "lateral distance of each foot from its attachment");
    v("walk.settle_time", settle_time, "s", 0.0, 100, "standing still before the first step");
    v("walk.hold_time", hold_time, "s", 0.0, 100, "standing still after the last step (hold)");
    v("walk.chord_window", walk.swing.chord_window, "-", 0.0, 0.45, "share of each swing end that only lifts off / sets down (0: the paper's half-ellipse)");
    v("contact.friction_ground", friction_ground, "-", 0.0, 10, "Coulomb friction of the ground");
  }
};
}  // namespace

void declare_walk(ParamSet& p) { declare_fields(p, WalkParams{}); }

void build_walk(const ParamSet& ps, Model* m) {
  const WalkParams w = read_fields<WalkParams>(ps);
  const RobotModel& r = m->robot;
  m->obstacles.push_back({"ground", ShapeKind::Ground, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), 0,
                          w.friction_ground, w.friction_ground});

  BodyPose body;
  body.p = Eigen::Vector3d(0, 0, w.body_height);
  const TripodStance stance = tripod_stance(r, w.foot_span);
  ProgrammeBuilder b(body, tripod_feet(stance, body));
  if (w.settle_time > 0) b.stage_path("settle", w.settle_time, hold_pose(body), body, {});
  const BodyPose end = append_tripod_walk(b, stance, w.walk);
  if (w.hold_time > 0) b.stage_path("hold", w.hold_time, hold_pose(end), end, {});
  m->programme = std::move(b).build();

  const double goal_x = w.walk.distance;
  const double stand_n = m->outcome.stand_force_n;
  m->goal = [goal_x, stand_n](const GoalView& g) -> std::string {
    if (g.body.world_p.x() < goal_x - 0.05)
      return "body at x = " + std::to_string(g.body.world_p.x()) + " m, short of walk.distance";
    return six_feet_standing(g, stand_n);
  };
}

}  // namespace hexclimb
