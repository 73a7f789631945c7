// pole_climb — climbing a vertical pole by friction alone (SPEC §6.2): a composition of
// the pole stage elements (core/stages/): from the ground, ground → pole and into the
// climbing stance (or starting in it on the pole); the gallop climb, `pole.cycles` cycles
// or as many as the pole allows (the rim rule); with pole.until = top, onto the top; a hold.
#include <algorithm>
#include <cmath>

#include "core/sim/model.hpp"
#include "core/sim/params.hpp"
#include "core/stages/onto_top.hpp"
#include "experiments/manoeuvres/goal_rules.hpp"
#include "experiments/manoeuvres/pole_keys.hpp"

namespace hexclimb {

namespace {
// The keys of the manoeuvre, in the order its results list them (part of every stored
// result: keep it).  Each element's parameters are its own struct; the ground → pole and
// onto-top keys are declared by the elements (GroundToPoleParams, OntoTopParams).
struct PoleClimbParams : PoleBaseParams {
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
    PoleBaseParams::fields(v);
    v("pole.until", until,
      "how far to climb: 'cycles' (pole.cycles cycles), 'rim' (as many cycles as pole.height allows: the front edge "
      "ends within 2 x* + x*_top of the rim), 'top' (then the seven stages onto the top disc)",
      {"cycles", "rim", "top"});
    top.fields(v);
    v("pole.start", start,
      "where the robot starts: 'ground' (in front of the pole), 'pole' (in the climbing stance at pole.start_height), "
      "'top' (in the final stance on the top disc that the climb from the ground onto the top ends in, settled; "
      "needs pole.until = 'top')",
      {"pole", "ground", "top"});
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
  pp.resolve(r);
  const PoleGeometry& pole = pp.pole;
  const PoleFrame f = pp.frame(r);
  add_ground_and_pole(m, f, pp.friction_ground, pp.friction_pole_top, pp.friction_pole_side);
  const double xs = pp.gallop.x_star;
  const double a = r.p.a;
  const bool on_top = pp.start == "top";
  if (on_top && pp.until != "top")
    throw InputError("pole.start = \"top\" with pole.until = \"" + pp.until +
                     "\": a run started on the top has no climb left (expected pole.until = \"top\")");
  const bool from_ground = pp.start == "ground" || on_top;
  const double zc0 = from_ground ? pole.h0 + a / 2 : pp.start_height;
  std::array<Eigen::Vector3d, kLegs> press, start;
  BodyPose body;
  if (on_top) {
    const PoleStart t = top_start(f, pp, pp.top);
    body = t.body;
    start = t.feet;
    press = t.press;
  } else if (from_ground) {
    const PoleStart g = ground_start(f, pp.transition);
    body = g.body;
    start = g.feet;
    press = g.press;
  } else {
    const PoleClimbingStance c = pole_climbing_stance(f, pp.gallop, zc0);
    body = c.body;
    start = c.feet;
    press = c.press;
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
  double zc = body.p.z();
  if (!on_top) {
    if (from_ground) append_ground_to_climbing_stance(b, f, pp.swing, pp.transition, pp.gallop);
    // With the rim rule the climb ends where the front edge reaches h − x*_top (onto the top starts there).
    const std::int64_t cycles = to_rim ? rim_cycles(pp.gallop, zc0, onto_top_start_z(f, pp.top)) : pp.cycles;
    zc = append_gallop_climb(b, f, pp.swing, pp.gallop, zc0, cycles);
    if (onto_top) zc = append_onto_top(b, f, pp.swing, pp.top, pp.gallop.stage_time, zc);
  }
  if (pp.hold_time > 0) b.stage_path("hold", pp.hold_time, hold_pose(b.body()), b.body(), {});
  m->programme = std::move(b).build();

  const double stand_n = m->outcome.stand_force_n;
  const double goal_z = zc;
  const double top_z = pole.height;
  m->goal = [stand_n, goal_z, top = onto_top, top_z](const GoalView& g) -> std::string {
    if (std::fabs(g.body.world_p.z() - goal_z) > 0.05) return "body not at its final height";
    if (std::string why = six_feet_standing(g, stand_n, top ? "pole" : "", "the top of the pole"); !why.empty()) return why;
    if (top) {
      if (g.body.world_p.z() <= top_z) return "body not above the top";
      if (std::string why = body_horizontal(g); !why.empty()) return why;
    }
    return "";
  };
}

}  // namespace hexclimb
