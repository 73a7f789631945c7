// walk — tripod walking on flat ground (SPEC §6.1): the baseline and calibration.
//
// Programme: settle; then stages in which one tripod swings while the body
// advances (λ-blended, at rest at every stage boundary, as the paper blends
// every change of regime); the first stage advances the body by a quarter
// step, the others by at most half a step; each swing lands so that the foot
// is at its nominal place under the body in the middle of its next stance
// phase; a closing stage brings the last tripod level; then `hold`.
#include <cmath>

#include "core/sim/model.hpp"
#include "core/sim/params.hpp"

namespace hexclimb {

namespace {
struct WalkParams {
  double distance = 3.2;      ///< [m]
  double step_length = 0.25;  ///< foot displacement per swing [m]
  double step_height = 0.05;  ///< apex of the step cycle [m]
  double stage_time = 0.5;    ///< t* [s]
  double body_height = 0.18;  ///< [m]
  double foot_span = 0.24;    ///< lateral distance foot–attachment in the stance [m]
  double settle_time = 0.5;   ///< [s]
  double hold_time = 1.0;     ///< [s]
  double chord_window = 0.0;  ///< share of each swing end that only lifts / sets down [-]
  double friction_ground = 1.0;

  template <class V>
  void fields(V& v) {
    v("walk.distance", distance, "m", 0.01, 1000, "distance to walk forward");
    v("walk.step_length", step_length, "m", 0.01, 1.0, "foot displacement per swing");
    v("walk.step_height", step_height, "m", 0.0, 0.5, "apex height of the step cycle");
    v("walk.stage_time", stage_time, "s", 0.05, 100, "t*, duration of one stage (one tripod swing)");
    v("walk.body_height", body_height, "m", 0.02, 1.0, "programmed height of the body centre");
    v("walk.foot_span", foot_span, "m", 0.02, 1.0, "lateral distance of each foot from its attachment");
    v("walk.settle_time", settle_time, "s", 0.0, 100, "standing still before the first step");
    v("walk.hold_time", hold_time, "s", 0.0, 100, "standing still after the last step (hold)");
    v("walk.chord_window", chord_window, "-", 0.0, 0.45, "share of each swing end that only lifts off / sets down (0: the paper's half-ellipse)");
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
  std::array<Eigen::Vector3d, kLegs> nominal;  // foot relative to the body centre, horizontal
  for (int leg = 0; leg < kLegs; ++leg)
    nominal[leg] = r.body_p_attach[leg] + Eigen::Vector3d(0, r.side[leg] * w.foot_span, 0);
  // Foot centres stand one foot radius above the ground.
  const double zf = r.p.foot_radius;
  std::array<Eigen::Vector3d, kLegs> feet;
  for (int leg = 0; leg < kLegs; ++leg) feet[leg] = Eigen::Vector3d(nominal[leg].x(), nominal[leg].y(), zf);

  ProgrammeBuilder b(body, feet);
  const double dur = w.stage_time;
  if (w.settle_time > 0) b.stage_path("settle", w.settle_time, hold_pose(body), body, {});

  const double S = w.step_length;
  const double first = std::min(S / 4, w.distance);
  const int K = 1 + int(std::ceil(std::max(0.0, w.distance - first) / (S / 2) - 1e-9));
  std::vector<double> X(K + 2);  // body x at the end of stage k (X[0] = 0, X[K+1] = X[K])
  X[0] = 0;
  X[1] = first;
  for (int k = 2; k <= K; ++k) X[k] = first + (w.distance - first) * (k - 1) / (K - 1);
  X[K + 1] = X[K];
  const GaitSchedule gait = tripod_gait();
  const Eigen::Vector3d up(0, 0, 1);
  for (int k = 1; k <= K; ++k) {
    const auto& group = gait.groups[(k - 1) % gait.groups.size()];
    std::vector<ProgrammeBuilder::Swing> swings;
    const double land_x = (X[k] + X[k + 1]) / 2;
    for (int leg : group)
      swings.push_back({leg, Eigen::Vector3d(nominal[leg].x() + land_x, nominal[leg].y(), zf), up, w.step_height, false,
                        Eigen::Vector3d::Zero(), w.chord_window});
    BodyPose to = body;
    to.p.x() = X[k];
    b.stage("step." + std::to_string(k), dur, to, swings);
  }
  {  // closing stage: the tripod that stood last comes level under the body
    const auto& group = gait.groups[K % gait.groups.size()];
    std::vector<ProgrammeBuilder::Swing> swings;
    for (int leg : group)
      swings.push_back({leg, Eigen::Vector3d(nominal[leg].x() + X[K], nominal[leg].y(), zf), up, w.step_height, false,
                        Eigen::Vector3d::Zero(), w.chord_window});
    BodyPose to = body;
    to.p.x() = X[K];
    b.stage("close", dur, to, swings);
  }
  BodyPose end = body;
  end.p.x() = X[K];
  if (w.hold_time > 0) b.stage_path("hold", w.hold_time, hold_pose(end), end, {});
  m->programme = std::move(b).build();

  const double goal_x = w.distance;
  const double stand_n = m->outcome.stand_force_n;
  m->goal = [goal_x, stand_n](const GoalView& g) -> std::string {
    if (g.body.world_p.x() < goal_x - 0.05)
      return "body at x = " + std::to_string(g.body.world_p.x()) + " m, short of walk.distance";
    for (int leg = 0; leg < kLegs; ++leg)
      if (!g.feet[leg].active || g.feet[leg].normal_n <= stand_n)
        return "foot " + std::to_string(leg + 1) + " is not standing at the end";
    return "";
  };
}

}  // namespace hexclimb
