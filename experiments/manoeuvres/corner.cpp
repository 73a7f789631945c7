// corner — climbing a vertical convex corner (a house corner) by friction alone (SPEC §6.5):
// a composition of stage elements (core/stages/): the eight preparatory stages from the
// ground onto the two faces (ground_to_corner), the modified gallop climb on the faces
// (gallop_climb, through the corner's ClimbSurface) until the front edge reaches its goal
// height, a hold.
#include <algorithm>
#include <cmath>

#include "core/sim/model.hpp"
#include "core/sim/params.hpp"
#include "core/stages/corner_frame.hpp"
#include "core/stages/gallop_climb.hpp"
#include "core/stages/ground_to_corner.hpp"
#include "experiments/manoeuvres/goal_rules.hpp"

namespace hexclimb {

namespace {
// The keys of the manoeuvre, in the order its results list them (part of every stored
// result: keep it).  The preparatory stages' keys are their element's (GroundToCornerParams).
struct CornerParams {
  CornerGeometry corner;
  double climb_ratio = 2.0;      ///< the front edge's goal height / a [-]
  double rim_margin_m = 0.04;    ///< footholds stay this far below the corner's top [m]
  GroundToCornerParams transition;
  GallopClimbParams gallop;
  PoleSwingParams swing;
  double settle_time = 0.5;      ///< [s]
  double hold_time = 1.0;        ///< final hold [s]
  double friction_ground = 1.1, friction_corner = 1.1;

  template <class V>
  void fields(V& v) {
    v("corner.angle_deg", corner.angle_deg, "deg", 40, 150, "theta, interior angle of the corner's dihedral (90: a house corner)");
    v("corner.height", corner.height, "m", 0.2, 20, "height of the corner (too short for the programme: rejected with the minimum)");
    v("corner.climb_ratio", climb_ratio, "-", 0.5, 30, "the front edge's goal height / robot.a");
    v("corner.inset_m", corner.inset_m, "m", 0.0, 0.1, "footholds lie this far inside their face, along its normal (squeeze)");
    v("corner.foot_span", corner.foot_span, "m", 0.02, 1.0,
      "x_f at theta = 90 deg, half-span of the footholds across the bisector; the edge stands at eta = x_f / tan(theta/2)");
    v("corner.span_per_deg", corner.span_per_deg, "m/deg", -0.01, 0.01,
      "x_f = corner.foot_span + this x (theta - 90 deg): the footholds' half-span follows the corner's angle");
    v("corner.belly_clearance", corner.belly_clearance, "m", 0.0, 1.0, "the belly's distance from the edge while on the corner");
    v("corner.step_plane", corner.step_plane,
      "step plane e_n of the swings on the faces: 'lateral' (the paper's, along xi) or 'normal' (square to the face)",
      {"lateral", "normal"});
    v("corner.h0", corner.h0, "m", 0.05, 1.0, "height of the body's edges on the ground");
    v("corner.rim_margin_m", rim_margin_m, "m", 0.0, 1.0, "footholds stay this far below the corner's top");
    transition.fields(v);
    v("corner.climb_x_star", gallop.x_star, "m", 0.005, 0.5, "x* of the gallop climb: end pairs step 2x*, the body rises 2x* per cycle");
    v("corner.climb_stage_time", gallop.stage_time, "s", 0.05, 100, "t* of the gallop climb's stages");
    v("corner.middle_gap", gallop.middle_gap, "m", 0.0, 1.0, "middle feet land this far from the feet of the pair that moves next (0: x* twice)");
    v("corner.step_height", swing.step_height, "m", 0.0, 0.5, "apex of the step cycle away from the surface");
    v("corner.chord_window", swing.chord_window, "-", 0.0, 0.45, "fraction of a swing at each end that only lifts off / sets down");
    v("corner.press_fraction", swing.press_fraction, "-", 0.0, 0.3, "fraction of a swing spent releasing, and applying, the press");
    v("corner.settle_time", settle_time, "s", 0.0, 100, "standing still before the first stage");
    v("corner.hold_time", hold_time, "s", 0.0, 100, "standing still at the end (hold)");
    v("contact.friction_ground", friction_ground, "-", 0.0, 10, "Coulomb friction of the ground");
    v("contact.friction_corner", friction_corner, "-", 0.0, 10, "Coulomb friction of the corner's faces and top");
  }
};
}  // namespace

void declare_corner(ParamSet& p) { declare_fields(p, CornerParams{}); }

void build_corner(const ParamSet& ps, Model* m) {
  const CornerParams cp = read_fields<CornerParams>(ps);
  const RobotModel& r = m->robot;
  const double a = r.p.a;
  const CornerFrame f(r, cp.corner);
  if (f.x_f < 0.02)
    throw InputError("corner.span_per_deg = " + format_double(cp.corner.span_per_deg) + " with corner.foot_span = " +
                     format_double(cp.corner.foot_span) + " puts the footholds' half-span x_f at " + format_double(f.x_f) +
                     " m at corner.angle_deg = " + format_double(cp.corner.angle_deg) + "; it must be at least 0.02 m");
  m->obstacles.push_back({"ground", ShapeKind::Ground, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), 0, cp.friction_ground,
                          cp.friction_ground});
  m->obstacles.push_back(f.obstacle(cp.friction_corner, cp.friction_corner));

  const GroundStance g = corner_ground_stance(f, cp.transition);
  std::array<Eigen::Vector3d, kLegs> press;
  for (auto& p : press) p.setZero();
  ProgrammeBuilder b(g.body, g.feet, press);
  if (cp.settle_time > 0) b.stage_path("settle", cp.settle_time, hold_pose(g.body), g.body, {});
  double zc = append_ground_to_corner(b, f, cp.swing, cp.transition);
  // The gallop climb: as many cycles as bring the front edge to its goal height.
  const double goal_front = cp.climb_ratio * a;
  const double front8 = zc + a / 2;
  if (goal_front < front8 - 1e-9)
    throw InputError("corner.climb_ratio = " + format_double(cp.climb_ratio) +
                     ": the preparatory stages already bring the front edge to " + format_double(front8) +
                     " m; the goal height needs corner.climb_ratio >= " + format_double(std::ceil(front8 / a * 1000) / 1000));
  const std::int64_t cycles = std::int64_t(std::ceil((goal_front - front8) / (2 * cp.gallop.x_star) - 1e-9));
  // The paper: "after the eighth stage the motion goes on upwards by the modified gallop" from
  // the stance the preparatory stages leave (front feet high, middle and rear low: a long
  // lever for the couple of the weight), so no re-arrangement into the pole's climbing stance.
  zc = append_gallop_climb(b, f, cp.swing, cp.gallop, zc, cycles);
  if (cp.hold_time > 0) b.stage_path("hold", cp.hold_time, hold_pose(b.body()), b.body(), {});
  m->programme = std::move(b).build();

  // The corner must be tall enough for every foothold on it, rim_margin below its top.
  double top_foot = 0;
  for (const Stage& st : m->programme.stages)
    for (const LegPlan& lp : st.legs) top_foot = std::max({top_foot, lp.foothold.z(), lp.swing.B.z()});
  const double needed = top_foot + cp.rim_margin_m;
  if (needed > cp.corner.height)
    throw InputError("corner.height = " + format_double(cp.corner.height) + " m is too short for the programme (corner.climb_ratio = " +
                     format_double(cp.climb_ratio) + "): its highest foothold and corner.rim_margin_m need at least " +
                     format_double(std::ceil(needed * 1000) / 1000) + " m");

  const double stand_n = m->outcome.stand_force_n;
  const double front_end = zc + a / 2;
  m->goal = [stand_n, front_end, goal_front, a](const GoalView& gv) -> std::string {
    const double front = (gv.body.world_p + gv.body.world_q * Eigen::Vector3d(a / 2, 0, 0)).z();
    if (front < goal_front - 0.05 || std::fabs(front - front_end) > 0.05) return "front edge not at its goal height";
    return six_feet_standing(gv, stand_n, "corner", "a face of the corner", SurfaceKind::Side);
  };
}

}  // namespace hexclimb
