// pole_climb — climbing a vertical pole by friction alone (SPEC §6.2): a composition of
// the pole stage elements (core/stages/): from the ground, ground → pole and into the
// climbing stance (or starting in it on the pole); the gallop climb, `pole.cycles` cycles
// or as many as the pole allows (the rim rule); with pole.until = top, onto the top; a hold.
#include <algorithm>
#include <cmath>

#include "core/sim/model.hpp"
#include "core/sim/params.hpp"
#include "core/stages/gallop_climb.hpp"
#include "core/stages/ground_to_pole.hpp"
#include "core/stages/onto_top.hpp"

namespace hexclimb {

namespace {
// The keys of the manoeuvre, in the order its results list them (part of every stored
// result: keep it).  Each element's parameters are its own struct; the ground → pole and
// onto-top keys are declared by the elements (GroundToPoleParams, OntoTopParams).
struct PoleClimbParams {
  PoleGeometry pole;
  double height_ratio = 0;  ///< h / a; > 0 sets h = height_ratio · robot.a (the paper's axis) [-]
  double belly_clearance = 0;  ///< > 0 sets d = r + c/2 + belly_clearance, so that d follows the radius [m]
  GallopClimbParams gallop;
  PoleSwingParams swing;
  GroundToPoleParams transition;  ///< its stage_time: 0 = the gallop's
  std::string until = "cycles"; ///< "cycles": pole.cycles; "rim": climb until the front edge nears the rim; "top": then onto the top
  OntoTopParams top;
  std::string start = "pole"; ///< "pole": start in the gallop stance on the pole
  double start_height = 0.6;  ///< start = pole: body centre height [m]
  std::int64_t cycles = 2;    ///< start = pole: climbing cycles (0 = hold only)
  double settle_time = 0.5;   ///< [s]
  double hold_time = 1.0;     ///< final hold [s]
  double friction_ground = 1.0, friction_pole_side = 1.0, friction_pole_top = 1.0;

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
    v("pole.chord_window", swing.chord_window, "-", 0.0, 0.45, "fraction of a swing at each end that only lifts off / sets down");
    v("pole.press_fraction", swing.press_fraction, "-", 0.0, 0.3, "fraction of a swing spent releasing, and applying, the press");
    v("pole.middle_gap", gallop.middle_gap, "m", 0.0, 1.0, "middle feet land this far from the feet of the pair that moves next");
    transition.fields(v);
    v("pole.until", until,
      "how far to climb: 'cycles' (pole.cycles cycles), 'rim' (as many cycles as pole.height allows: the front edge "
      "ends within 2 x* + x*_top of the rim), 'top' (then the seven stages onto the top disc)",
      {"cycles", "rim", "top"});
    top.fields(v);
    v("pole.start", start, "where the robot starts", {"pole", "ground"});
    v("pole.start_height", start_height, "m", 0.0, 20, "start = pole: height of the body centre");
    v("pole.cycles", cycles, "-", 0, 1000, "until = cycles: climbing cycles before the hold");
    v("pole.settle_time", settle_time, "s", 0.0, 100, "standing still before the first stage");
    v("pole.hold_time", hold_time, "s", 0.0, 100, "standing still at the end (hold)");
    v("contact.friction_ground", friction_ground, "-", 0.0, 10, "Coulomb friction of the ground");
    v("contact.friction_pole_side", friction_pole_side, "-", 0.0, 10, "Coulomb friction of the pole's side");
    v("contact.friction_pole_top", friction_pole_top, "-", 0.0, 10, "Coulomb friction of the pole's top disc");
  }
};
}  // namespace

void declare_pole_climb(ParamSet& p) { declare_fields(p, PoleClimbParams{}); }

void build_pole_climb(const ParamSet& ps, Model* m) {
  PoleClimbParams pp = read_fields<PoleClimbParams>(ps);
  const RobotModel& r = m->robot;
  if (pp.height_ratio > 0) pp.pole.height = pp.height_ratio * r.p.a;
  if (pp.belly_clearance > 0) pp.pole.d = pp.pole.radius + r.p.c / 2 + pp.belly_clearance;
  if (!(pp.transition.stage_time > 0)) pp.transition.stage_time = pp.gallop.stage_time;
  const PoleGeometry& pole = pp.pole;
  const PoleFrame f{r, pole, pole.d + r.p.a / 2};
  if (pole.inset_m >= pole.radius) throw InputError("pole.inset_m must be smaller than pole.radius");
  if (pole.d - r.p.c / 2 <= pole.radius)
    throw InputError("pole.d = " + format_double(pole.d) + " m puts the body inside the pole (needs > pole.radius + robot.c/2 = " +
                     format_double(pole.radius + r.p.c / 2) + " m)");
  m->obstacles.push_back({"ground", ShapeKind::Ground, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), 0,
                          pp.friction_ground, pp.friction_ground});
  m->obstacles.push_back({"pole", ShapeKind::Cylinder, Eigen::Vector3d(f.D, 0, 0), Eigen::Vector3d(pole.radius, 0, pole.height),
                          0, pp.friction_pole_top, pp.friction_pole_side});
  const double xs = pp.gallop.x_star;
  const double a = r.p.a;
  const bool from_ground = pp.start == "ground";
  const double zc0 = from_ground ? pole.h0 + a / 2 : pp.start_height;
  std::array<Eigen::Vector3d, kLegs> press, start;
  BodyPose body;
  if (from_ground) {
    const GroundStance g = ground_stance(f, pp.transition);
    body = g.body;
    start = g.feet;
    for (auto& p : press) p.setZero();
  } else {
    body = f.on_pole(zc0);
    for (int leg = 0; leg < kLegs; ++leg) {
      const double z = gallop_foot_z(f, pp.gallop, leg, zc0);
      press[leg] = f.side_press(leg, z, body);
      start[leg] = f.side_point(leg, z);
    }
    const double lowest = gallop_foot_z(f, pp.gallop, 0, zc0);
    if (lowest < 0.05) throw InputError("pole.start_height: the rear feet would stand below the ground");
  }
  const bool onto_top = pp.until == "top", to_rim = pp.until != "cycles";
  const double top_needed = to_rim ? zc0 + a / 2 + pp.top.x_star_top + 2 * xs
                                   : gallop_foot_z(f, pp.gallop, 4, zc0) + pp.cycles * 2 * xs + 2 * xs + pole.rim_margin_m;
  if (top_needed > pole.height)
    throw InputError("pole.height = " + format_double(pole.height) + " m (h/a = " + format_double(pole.height / a) +
                     ") is too short for the programme (pole.start, pole.until, pole.cycles): it needs at least " +
                     format_double(std::ceil(top_needed * 1000) / 1000) + " m (h/a = " +
                     format_double(std::ceil(top_needed / a * 1000) / 1000) + ")");

  ProgrammeBuilder b(body, start, press);
  if (pp.settle_time > 0) b.stage_path("settle", pp.settle_time, hold_pose(body), body, {});
  if (from_ground) {
    append_ground_to_pole(b, f, pp.swing, pp.transition, pp.gallop);
    append_gallop_stance(b, f, pp.swing, pp.gallop, zc0);
  }
  // With the rim rule the climb ends where the front edge reaches h − x*_top (onto the top starts there).
  const std::int64_t cycles = to_rim ? rim_cycles(pp.gallop, zc0, onto_top_start_z(f, pp.top)) : pp.cycles;
  double zc = append_gallop_climb(b, f, pp.swing, pp.gallop, zc0, cycles);
  if (onto_top) zc = append_onto_top(b, f, pp.swing, pp.top, pp.gallop.stage_time, zc);
  if (pp.hold_time > 0) b.stage_path("hold", pp.hold_time, hold_pose(b.body()), b.body(), {});
  m->programme = std::move(b).build();

  const double stand_n = m->outcome.stand_force_n;
  const double goal_z = zc;
  const double top_z = pole.height;
  m->goal = [stand_n, goal_z, top = onto_top, top_z](const GoalView& g) -> std::string {
    if (std::fabs(g.body.world_p.z() - goal_z) > 0.05) return "body not at its final height";
    for (int leg = 0; leg < kLegs; ++leg) {
      const FootContact& c = g.feet[leg];
      if (!c.active || c.normal_n <= stand_n) return "foot " + std::to_string(leg + 1) + " is not standing at the end";
      if (top && ((*g.obstacles)[c.obstacle].name != "pole" || c.surface != SurfaceKind::Top))
        return "foot " + std::to_string(leg + 1) + " is not on the top of the pole";
    }
    if (top) {
      if (g.body.world_p.z() <= top_z) return "body not above the top";
      const Eigen::Vector3d body_z = g.body.world_q * Eigen::Vector3d::UnitZ();
      if (std::acos(std::clamp(body_z.z(), -1.0, 1.0)) > 10 * M_PI / 180) return "body not horizontal within 10 deg";
    }
    return "";
  };
}

}  // namespace hexclimb
