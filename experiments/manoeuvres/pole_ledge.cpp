// pole_ledge — from the ground onto a high ledge with the help of a pole standing against
// it (SPEC §6.3).  The ledge is a box beyond the pole: its near wall is the plane tangent to
// the pole's far side, it is centred on the pole in y, and too high to climb from the ground.
// The way depends on Δ = h_pole − h_ledge (ledge.variant, `auto` by the paper's geometric
// rule, below); this part builds the side variant, for a pole much higher than the ledge:
//
//   settle; ground → pole and into the climbing stance (core/stages/ground_to_pole.hpp);
//   the gallop climb by exactly h_ledge (core/stages/gallop_climb.hpp), so that the body's
//   lower edge stands pole.h0 above the ledge top — where a ground → pole transition on the
//   ledge would have put it; the side traverse half round the pole, till the body hangs over
//   the ledge (core/stages/side_traverse.hpp); the descent: the ground → pole transition
//   run in reverse time, carried round the pole and up onto the ledge top (rear first, it
//   ends facing the pole); a tripod walk backwards to the middle of the ledge's depth (the
//   turn's foot circle then clears the pole and both edges); a 180° turn in place
//   (core/stages/turn_in_place.hpp), heading away from the pole; a hold.
//
// The variant rule (auto): side when the climb that brings the body's lower edge pole.h0
// above the ledge top keeps the front feet pole.rim_margin_m below the rim, i.e.
//   Δ ≥ Δ_side = h0 + a/2 + p_x5 − x* + rim_margin
// (p_x5 = a/2: the front attachments' offset along the body; 0.833 m = 1.388a with the
// defaults); below that, tilt where the pole is higher (Δ > 0), level where the ledge is
// higher or equal.  A variant forced outside its region (side below Δ_side, level with the
// ledge below the top, tilt with it above) is the outcome `unreachable` at stage `variant`,
// time 0, with the rule in its detail (SPEC §7).  The tilt variant (core/stages/tilt_descent.hpp)
// turns on the top to face the ledge, pitches nose down and walks down onto it; where its law finds
// no way on, the run is `unreachable` at stage `tilt` with the reason.
//
// The level variant climbs onto the top first (pole_climb's programme, its plan file; or starts
// there, pole.start = "top"), then crosses onto the ledge along the body's own y axis, one leg at
// a time (append_level_crossing below), into the tripod stance as near the wall as the turn
// allows, turns in place to head away from the pole, and holds.
#include <algorithm>
#include <cmath>
#include <optional>

#include "core/sim/model.hpp"
#include "core/sim/programme_check.hpp"
#include "core/sim/params.hpp"
#include "core/stages/held_leg.hpp"
#include "core/stages/onto_top.hpp"
#include "core/stages/side_traverse.hpp"
#include "core/stages/tilt_descent.hpp"
#include "core/stages/turn_in_place.hpp"
#include "experiments/manoeuvres/goal_rules.hpp"
#include "experiments/manoeuvres/pole_keys.hpp"

namespace hexclimb {

namespace {
// The keys, in the order its results list them (part of every stored result: keep it).
struct PoleLedgeParams : PoleBaseParams {
  std::optional<double> ledge_height;   ///< h_ledge [m] (or ledge_delta_a; not both)
  std::optional<double> ledge_delta_a;  ///< Δ/a: h_ledge = h_pole − Δ/a · a [-]
  double ledge_width = 1.2;  ///< along y [m]
  double ledge_depth = 1.2;  ///< along x, away from the pole [m]
  std::string variant = "auto";
  SideTraverseParams traverse;
  std::string replace = "all";   ///< re-place pairs where they stand before the traverse: none | front | all
  double traverse_release_lift_m = 0;  ///< the traverse's releases end this far off the pole [m]
  double traverse_d = 0;        ///< body centre to pole axis in the traverse (0: pole.d) [m]
  double traverse_inset_m = 0;  ///< the traverse's footholds this far inside the pole (0: pole.inset_m) [m]
  TripodWalkParams walk;       ///< the walk back on the ledge (its distance: derived)
  TurnInPlaceParams turn;
  double foot_span = 0.24;     ///< the tripod stance on the ledge [m]
  double search_m = 0.06;      ///< touch-down search depth of the first landings on the ledge [m]
  double landing_height_m = 0;  ///< apex of the swings that land on the ledge (0: pole.step_height) [m]
  double landing_window = 0;    ///< their chord window (0: pole.chord_window) [-]
  double release_lift_m = 0.02;  ///< the descent's releases end this far off the pole [m]
  double touchdown_hold_s = 1.0;  ///< six-foot hold after the first landings on the ledge [s]
  double descent_stage_time = 0;  ///< t* of the descent's stages (0: pole.transition_stage_time) [s]
  double turn_x = 0;           ///< the turn's centre from the ledge's near wall (0: as far from the pole as the turn allows) [m]
  double settle_time = 0.5;    ///< [s]
  double hold_time = 1.0;      ///< [s]
  double friction_ground = 1.0, friction_pole_side = 1.0, friction_pole_top = 1.0;
  double friction_ledge_top = 1.0, friction_ledge_side = 1.0;
  OntoTopParams top;             ///< tilt and level: the climb onto the top (pole_climb's plan)
  std::string start = "ground";  ///< "ground", or "top": tilt and level start on the top
  double level_near_m = 0.08;    ///< level: the first ledge footholds, this far in from its near wall [m]
  double level_rim_m = 0.03;     ///< level: disc footholds at least this far inside the rim [m]
  double level_body_h = 0.18;    ///< level: the body centre's height over the ledge top in the tripod stance [m]
  double level_stage_time = 1.0; ///< level: t* of each body move and each leg transfer [s]
  double level_step_m = 0.2;     ///< level: the longest leg transfer [m]
  double level_spacing_m = 0.1;  ///< level: a landing foot keeps this far from every other foot [m]
  std::string rule = "enforce";  ///< "enforce" the variants' regions, or "bypass" them (to measure a variant's reach)
  double tilt_reach_a = 0.48;    ///< tilt serves 0 < delta/a <= this (its measured reach) [-]
  double level_reach_a = 0.08;   ///< level serves -this <= delta/a <= 0 (its measured reach) [-]
  TiltDescentParams tilt;        ///< tilt: the turn on the disc and the descent (core/stages/tilt_descent.hpp)
  // Each variant's step, scheme and presses (resolve_pole_ledge): the side's, and those from the top.
  std::string side_scheme = "implicit", top_scheme = "implicit";
  double side_dt_s = 0.002, top_dt_s = 0.002;
  double side_press_share = 0.7, top_press_share = 1.0;
  double side_press_min_n = 0, top_press_min_n = 15;
  double side_press_mu_margin = 0.1, top_press_mu_margin = 0.2;

  template <class V>
  void fields(V& v) {
    PoleBaseParams::fields(v);
    v("ledge.height", ledge_height, "m", 0.0, 20,
      "h_ledge, height of the ledge top (give this or ledge.delta_a; neither: delta_a = 1.5)");
    v("ledge.delta_a", ledge_delta_a, "-", -5, 20,
      "(pole.height - ledge.height) / robot.a with the pole height held: the feasibility map's axis (default 1.5)");
    v("ledge.width", ledge_width, "m", 0.1, 20, "ledge size along y (across the approach), centred on the pole");
    v("ledge.depth", ledge_depth, "m", 0.1, 20, "ledge size along x, from its near wall (tangent to the pole's far side)");
    v("ledge.variant", variant,
      "how the robot moves onto the ledge: auto (the geometric rule), side (traverse round the pole, then down), level "
      "(the ledge at or above the pole's top: from the top, across onto it) or tilt (the pole higher: from the top, turned to "
      "face the ledge, pitched nose down and down onto it)",
      {"auto", "tilt", "level", "side"});
    v("ledge.traverse_sigma_deg", traverse.sigma_deg, "deg", 1, 90,
      "side traverse: polar angle the body centre advances round the pole per two stages (the paper's pi/6 = 30)");
    v("ledge.traverse_d", traverse_d, "m", 0, 2.0,
      "side traverse: the body centre's distance from the pole axis while it traverses (0: pole.d; six-foot moves in and out)");
    v("ledge.traverse_inset_m", traverse_inset_m, "m", 0, 0.2,
      "side traverse: its footholds lie this far inside the pole (three feet squeeze it: 0 = pole.inset_m)");
    v("ledge.traverse_gait", traverse.gait,
      "side traverse: 'tripod' (the paper's: three feet squeeze the pole while three swing) or 'pairs' (four feet stand while a pair "
      "turns by sigma, then the body turns with six)",
      {"tripod", "pairs"});
    v("ledge.traverse_wrap_deg", traverse.extra_wrap_deg, "deg", -30, 30,
      "side traverse: the front and rear feet wrap this much further round the pole while traversing (front to the far side, "
      "rear to the near side: more of the hanging couple from normal forces); their first swing adds it, their last takes it back");
    v("ledge.traverse_replace", replace,
      "side traverse: before it, re-place pairs where they stand (traverse.0), so that their contacts start afresh: none, "
      "front (the pair that has stood longest) or all (front, middle, rear)",
      {"none", "front", "all"});
    v("ledge.traverse_release_lift_m", traverse_release_lift_m, "m", 0, 0.05,
      "side traverse: each release ends this far off the pole's surface");
    v("ledge.traverse_stage_time", traverse.stage_time, "s", 0, 100, "side traverse: t* of its stages (0: pole.stage_time)");
    v("ledge.walk_step_length", walk.step_length, "m", 0.01, 1.0, "on the ledge: foot displacement per swing of the walk back");
    v("ledge.stage_time", walk.swing.stage_time, "s", 0.05, 100, "on the ledge: t* of the walk back and the turn");
    v("ledge.step_height", walk.swing.step_height, "m", 0.0, 0.5, "on the ledge: apex of the step cycle");
    v("ledge.turn_step_deg", turn.max_step_deg, "deg", 1, 90, "on the ledge: largest turn of a foot about the body's axis per swing");
    v("ledge.turn_x", turn_x, "m", 0, 20,
      "on the ledge: where the robot walks back to and turns, from the ledge's near wall (0: as far from the pole as the "
      "turn's foot circle allows, its feet 2 cm inside the far edge)");
    v("ledge.foot_span", foot_span, "m", 0.02, 1.0, "on the ledge: the tripod stance's lateral foot distance from its attachment");
    v("ledge.descent_stage_time", descent_stage_time, "s", 0, 100,
      "t* of the descent onto the ledge (the reversed transition; 0: pole.transition_stage_time)");
    v("ledge.release_lift_m", release_lift_m, "m", 0, 0.05,
      "descent: each release from the pole ends this far off its surface (the chords leave the pole at an angle)");
    v("ledge.touchdown_hold_s", touchdown_hold_s, "s", 0, 100,
      "descent: six-foot hold after the rear pair's landing on the ledge, in which the odometry's correction comes in");
    v("ledge.search_m", search_m, "m", 0, 0.3,
      "descent: each foot's first landing on the ledge top searches for it up to this far below (odometry drifts on the pole)");
    v("ledge.landing_height_m", landing_height_m, "m", 0, 0.3,
      "descent: apex of each swing that lands on the ledge top (0: pole.step_height); with ledge.landing_window it sets how "
      "far above its foothold the foot stops moving along the chord and comes straight down");
    v("ledge.landing_window", landing_window, "-", 0, 0.45,
      "descent: chord window of each swing that lands on the ledge top (0: pole.chord_window)");
    v("pole.settle_time", settle_time, "s", 0.0, 100, "standing still before the first stage");
    v("pole.hold_time", hold_time, "s", 0.0, 100, "standing still at the end (hold)");
    v("contact.friction_ground", friction_ground, "-", 0.0, 10, "Coulomb friction of the ground");
    v("contact.friction_pole_side", friction_pole_side, "-", 0.0, 10, "Coulomb friction of the pole's side");
    v("contact.friction_pole_top", friction_pole_top, "-", 0.0, 10, "Coulomb friction of the pole's top disc");
    v("contact.friction_ledge_top", friction_ledge_top, "-", 0.0, 10, "Coulomb friction of the ledge's top");
    v("contact.friction_ledge_side", friction_ledge_side, "-", 0.0, 10, "Coulomb friction of the ledge's walls");
    top.fields(v);
    v("pole.start", start,
      "where the robot starts: 'ground' (in front of the pole), or 'top' (tilt and level: in the final stance on the top disc "
      "that the climb from the ground onto the top ends in, settled; pole_climb's pole.start = 'top')",
      {"ground", "top"});
    v("ledge.level_near_m", level_near_m, "m", 0.02, 1.0,
      "level: the left legs' first footholds on the ledge lie this far in from its near wall");
    v("ledge.level_rim_m", level_rim_m, "m", 0.0, 0.2,
      "level: every foothold on the disc stays this far inside its rim");
    v("ledge.level_body_h", level_body_h, "m", 0.1, 0.5,
      "level: the body centre's height over the ledge top in the tripod stance the crossing ends in (the walk's)");
    v("ledge.level_stage_time", level_stage_time, "s", 0.1, 100, "level: duration of each body move and each leg transfer");
    v("ledge.level_spacing_m", level_spacing_m, "m", 0.0, 0.5, "level: a landing foot keeps at least this far from every other foot (its shank from theirs)");
    v("ledge.side_scheme", side_scheme, "side variant: sim.scheme where neither the scenario's [sim] nor --set gives it", {"explicit", "implicit"});
    v("ledge.side_dt_s", side_dt_s, "s", 1e-5, 0.01, "side variant: sim.dt_s where not given");
    v("ledge.side_press_share", side_press_share, "-", 0.05, 1.0, "side variant: control.stance_press_share where not given");
    v("ledge.side_press_min_n", side_press_min_n, "N", 0, 1000, "side variant: control.stance_press_min_n where not given");
    v("ledge.side_press_mu_margin", side_press_mu_margin, "-", 0, 5, "side variant: control.stance_press_mu_margin where not given");
    v("ledge.top_scheme", top_scheme, "level and tilt (from the top): sim.scheme where not given", {"explicit", "implicit"});
    v("ledge.top_dt_s", top_dt_s, "s", 1e-5, 0.01, "level and tilt: sim.dt_s where not given");
    v("ledge.top_press_share", top_press_share, "-", 0.05, 1.0, "level and tilt: control.stance_press_share where not given");
    v("ledge.top_press_min_n", top_press_min_n, "N", 0, 1000, "level and tilt: control.stance_press_min_n where not given");
    v("ledge.top_press_mu_margin", top_press_mu_margin, "-", 0, 5, "level and tilt: control.stance_press_mu_margin where not given");
    v("ledge.tilt_turn_step_deg", tilt.turn_step_deg, "deg", 1, 45, "tilt: the turn on the disc per cycle (each foot steps half of it ahead of the body)");
    v("ledge.tilt_pitch_deg", tilt.pitch_deg, "deg", 0, 60, "tilt: the body's nose-down pitch while it moves down towards the ledge");
    v("ledge.tilt_shift_m", tilt.shift_m, "m", -0.2, 0.3, "tilt: the pitching move's length towards the ledge (negative: back, the paper's), four feet on the disc");
    v("ledge.tilt_rim_clear_m", tilt.rim_clear_m, "m", 0, 0.2, "tilt: the body's underside clears the pole's rim by this");
    v("ledge.tilt_stage_time", tilt.stage_time, "s", 0.1, 100, "tilt: duration of each body move and each leg transfer");
    v("ledge.tilt_step_m", tilt.step_m, "m", 0.02, 1.0, "tilt: the body's advance per wave cycle of the descent");
    v("ledge.tilt_spacing_m", tilt.spacing_m, "m", 0, 0.5, "tilt: a landing foot keeps at least this far from every other foot");
    v("ledge.tilt_face_spacing_m", tilt.face_spacing_m, "m", 0, 0.5,
      "tilt, where the law also stands feet on the pole's face (its second set of choices): a landing foot keeps at least this far from every other foot");
    v("ledge.tilt_face_half_deg", tilt.face_half_deg, "deg", 0, 90,
      "tilt: footholds on the pole's face lie within this angle either side of the direction to the ledge (those the ledge's wall leaves clear)");
    v("ledge.tilt_reach_m", tilt.reach_m, "m", 0, 0.2, "tilt: every foothold lies at least this far inside its leg's reach (l1 + l2)");
    v("ledge.tilt_near_m", tilt.near_m, "m", 0.02, 1.0, "tilt: footholds on the ledge lie at least this far in from its near wall");
    v("ledge.tilt_rim_m", tilt.rim_m, "m", 0, 0.2, "tilt: footholds on the disc lie at least this far inside its rim");
    v("ledge.tilt_rear_h", tilt.rear_h, "m", 0.05, 0.8, "tilt: the rear hips' height over the ledge top where the pitched line ends (the rear feet reach it)");
    v("ledge.tilt_rear_beyond_m", tilt.rear_beyond_m, "m", 0.0, 0.5, "tilt: ... and this far beyond the rim (their thighs clear it while the rear feet reach back to the disc)");
    v("ledge.tilt_hold_over_m", tilt.hold_over_m, "m", 0.0, 0.4, "tilt: ... and at least this far over the ledge top");
    v("ledge.tilt_hold_below_m", tilt.hold_below_m, "m", 0.0, 0.4, "tilt: the front feet are carried through the pitch this far below their hips");
    v("ledge.tilt_clear_m", tilt.clear_m, "m", 0.0, 0.1, "tilt: a foothold is chosen where the leg's links clear the obstacles, the body and the other legs by this");
    v("ledge.tilt_keep_clear_m", tilt.keep_clear_m, "m", 0.0, 0.1, "tilt: ... and the foot keeps standing there while they clear by this (else it steps or is lifted)");
    v("ledge.tilt_support_margin_m", tilt.support_margin_m, "m", 0.0, 0.2, "tilt: a leg is lifted only where the centre of mass stays this far inside the other standing feet's support polygon");
    v("ledge.tilt_step_height", tilt.step_height, "m", 0.0, 0.3, "tilt: apex of each leg transfer");
    v("ledge.level_step_m", level_step_m, "m", 0.02, 1.0, "level: the longest leg transfer (a step over the gap to the ledge may be half as long again)");
    v("ledge.rule", rule,
      "the variant rule: 'enforce' (auto picks the variant whose region holds delta, a forced variant outside its region is "
      "`unreachable` at stage `variant`, and so is a delta no variant serves) or 'bypass' (for measuring a variant's reach: a "
      "forced variant is built at any delta and fails, if it does, on its own constraints; auto picks by the geometric rule alone)",
      {"enforce", "bypass"});
    v("ledge.tilt_reach_a", tilt_reach_a, "-", 0, 20,
      "the rule: tilt serves 0 < delta/a <= this, its reach as measured past the rule (scripts/ledge_reach.py, docs/manoeuvres.md)");
    v("ledge.level_reach_a", level_reach_a, "-", 0, 20,
      "the rule: level serves -this <= delta/a <= 0, its reach as measured past the rule (scripts/ledge_reach.py)");
  }
};

/// The level variant's crossing (SPEC §6.3: the ledge at or above the pole's top), from the stance
/// on the top disc, where the body's long axis lies along world y and its left legs (2, 4, 6) face
/// the ledge (+x).  The body moves over along its own y axis, the direction the legs reach best (a
/// turn on the 0.48 m disc would need the feet inside the rim where they stand now), in a wave gait:
/// one leg at a time (left middle, rear, front, then the right ones), the body advancing
/// ledge.level_step_m / 6 with six feet standing before each transfer, then the leg stepping with
/// the body still, the body's height blended from the top stance's to ledge.level_body_h over the
/// ledge.  A foot's place, for the body half a cycle ahead: its place in the tripod stance `stance`
/// if a support holds it (the disc, ledge.level_rim_m inside the rim; the ledge top,
/// ledge.level_near_m in from its wall), else the supported point nearest it on the hip's outboard
/// side with the leg's alpha within 60 deg and ledge.level_spacing_m from every other foot (slid
/// along the body from the hip's plane as little as it can, then the lateral reach as long as it
/// can, down to 6 cm), else none: the foot stands where it is this cycle.
/// It starts so: the left feet step out onto the ledge and leg 3 to its place, the body still; the
/// right end legs (1, 5), which stand inboard of their hips on the small disc, cross their hips'
/// alpha axes in the air (as onto the top) and are carried while the body moves over by a first
/// step, then land on their places; a foot with no place yet (leg 3, its hip over the rim) steps
/// after that move too.  A swing whose foot rises does so by that rise plus the step
/// height, lifting straight up first.  Every foothold and body pose is a law of the ledge's height
/// over the top, the robot and these keys, none tuned for one ledge.
/// Returns "" or, where a leg finds no foothold, why (the programme is then incomplete and must not be run).
std::string append_level_crossing(ProgrammeBuilder& b, const PoleFrame& f, const RobotModel& r, const BodyPose& goal,
                                  const TripodStance& stance, double h_ledge, const PoleLedgeParams& pp) {
  const double rho = r.p.foot_radius, R = f.p.radius, top = f.p.height;
  const double wall_x = f.D + R, ledge_x = wall_x + pp.level_near_m, disc_r = R - pp.level_rim_m;
  const BodyPose start = b.body();
  const Eigen::Matrix3d Rq = start.q.toRotationMatrix();
  const Eigen::Vector3d way = goal.p - start.p;
  const double total = way.head<2>().norm();
  const int cycles = std::max(1, int(std::ceil(total / pp.level_step_m - 1e-9)));
  auto body_at = [&](double lam) {
    BodyPose p = start;
    p.p = start.p + std::clamp(lam, 0.0, 1.0) * way;  // its height too
    return p;
  };
  auto supported = [&](Eigen::Vector3d p) -> std::optional<Eigen::Vector3d> {
    if (p.x() >= ledge_x) p.z() = h_ledge + rho;
    else if (std::hypot(p.x() - f.D, p.y()) <= disc_r) p.z() = top + rho;
    else return std::nullopt;
    return p;
  };
  auto place = [&](int leg, double lam) -> std::optional<Eigen::Vector3d> {
    const BodyPose body = body_at(lam);
    const Eigen::Vector3d attach = r.body_p_attach[std::size_t(leg)], nominal = stance.body_p_foot[std::size_t(leg)];
    const double side = r.side[std::size_t(leg)], span = std::fabs(nominal.y() - attach.y());
    const double max_tan = std::tan(60 * M_PI / 180);
    auto clear = [&](const Eigen::Vector3d& p) {
      for (int other = 0; other < kLegs; ++other)
        if (other != leg && (b.chord_end(other) - p).head<2>().norm() < pp.level_spacing_m) return false;
      return true;
    };
    for (double along = 0; along <= std::fabs(attach.x()) + 1e-9; along += 0.01) {
      for (double lateral = span; lateral >= 0.06 - 1e-9; lateral -= 0.01) {
        if (along > lateral * max_tan) break;
        const double x = attach.x() - (attach.x() > 0 ? along : attach.x() < 0 ? -along : 0);
        if (auto p = supported(body.p + Rq * Eigen::Vector3d(x, attach.y() + side * lateral, 0)); p && clear(*p)) return p;
      }
      if (attach.x() == 0) break;
    }
    return std::nullopt;
  };
  int n = 0;
  // Legs crossed over in the air and carried (held in the body frame, not supporting) until they land.
  std::vector<std::pair<int, Eigen::Vector3d>> carried;
  auto add_stage = [&](const BodyPose& body, std::vector<ProgrammeBuilder::Swing> swings) {
    for (const auto& [leg, body_t] : carried) swings.push_back(held_in_air(leg, body_t));
    b.stage("level." + std::to_string(++n), pp.level_stage_time, body, swings);
    for (const auto& c : carried) b.last_stage().non_supporting[std::size_t(c.first)] = true;
  };
  auto step = [&](int leg, const Eigen::Vector3d& to, const BodyPose& body) {
    const double rise = std::max(0.0, to.z() - b.chord_end(leg).z());
    add_stage(body, {{leg, to, Eigen::Vector3d::UnitZ(), rise + pp.walk.swing.step_height, false, Eigen::Vector3d::Zero(),
                      rise > 0 ? 0.15 : 0.0}});
  };
  const int order[kLegs] = {3, 1, 5, 2, 0, 4};  // left (2, 4, 6 face the ledge) middle, rear, front; then the right
  // The start: each foot inboard of its hip crosses the hip's alpha axis in the air (30 mm inboard,
  // 5 cm over the support, then a straight chord 30 mm outboard): the left ones then step out to
  // their places, the right ones are carried through the body's first move and land after it.
  std::vector<int> waiting;  // feet with no place yet for the body where it stands: they step after its first move
  for (int leg : order) {
    const Eigen::Vector3d attach = r.body_p_attach[std::size_t(leg)];
    const double side = r.side[std::size_t(leg)];
    const Eigen::Vector3d foot_b = Rq.transpose() * (b.chord_end(leg) - start.p);
    std::optional<Eigen::Vector3d> to = place(leg, 0.0);
    if (side * (foot_b.y() - attach.y()) < 0) {
      const double below = attach.z() + start.p.z() - b.chord_end(leg).z() - 0.05;
      Eigen::Vector3d body_t;
      for (double v : {-0.03, 0.03}) {
        body_t = attach + Eigen::Vector3d(0, side * v, -below);
        ProgrammeBuilder::Swing sw{leg, start.p + Rq * body_t, Eigen::Vector3d::UnitZ(), v < 0 ? pp.walk.swing.step_height : 0.0,
                                   false, Eigen::Vector3d::Zero(), 0.0};
        sw.airborne = true;
        add_stage(start, {sw});
      }
      if (!to) {
        carried.push_back({leg, body_t});
        continue;
      }
    }
    if (to) step(leg, *to, start);
    else waiting.push_back(leg);
  }
  double lam = 0;
  if (!carried.empty() || !waiting.empty()) {
    lam = 1.0 / cycles;
    add_stage(body_at(lam), {});
    const auto landing = carried;
    for (const auto& [leg, body_t] : landing) {
      const std::optional<Eigen::Vector3d> to = place(leg, lam);
      if (!to) return "leg " + std::to_string(leg + 1) + " finds no foothold on the disc after the first move";
      carried.erase(std::find_if(carried.begin(), carried.end(), [l = leg](const auto& c) { return c.first == l; }));
      step(leg, *to, body_at(lam));
    }
    for (int leg : waiting)
      if (const std::optional<Eigen::Vector3d> to = place(leg, lam)) step(leg, *to, body_at(lam));
  }
  for (int c = 0; c < cycles; ++c)
    for (int k = 0; k < kLegs; ++k) {
      const double l = std::max(lam, double(6 * c + k + 1) / (6.0 * cycles));
      const BodyPose over = body_at(l);
      add_stage(over, {});
      const int leg = order[k];
      const std::optional<Eigen::Vector3d> to = place(leg, std::min(1.0, l + 0.5 / cycles));
      if (to && (*to - b.chord_end(leg)).norm() > 1e-4) step(leg, *to, over);
    }
  // The last places: every foot to its tripod foothold for the goal, one at a time.
  for (int leg : order) {
    const std::optional<Eigen::Vector3d> to = place(leg, 1.0);
    if (!to) return "leg " + std::to_string(leg + 1) + " finds no tripod foothold on the ledge";
    if ((*to - b.chord_end(leg)).norm() > 1e-4) step(leg, *to, goal);
  }
  add_stage(goal, {});
  return "";
}

constexpr double kDefaultDeltaA = 1.5;

}  // namespace

void declare_pole_ledge(ParamSet& p) { declare_fields(p, PoleLedgeParams{}); }

namespace {
/// The ledge's height and the variant rule (both the model's build and the variant's defaults read it).
struct VariantChoice {
  double h_ledge = 0, delta = 0, delta_side = 0;
  std::string variant, rule;
  std::string misfit;  ///< why the variant cannot apply at this delta (enforced rule), or ""
};
VariantChoice choose_variant(const PoleLedgeParams& pp, const RobotModel& r) {
  const double a = r.p.a, h_pole = pp.pole.height, xs = pp.gallop.x_star;
  // The ledge's height: one of ledge.height, ledge.delta_a.
  if (pp.ledge_height && pp.ledge_delta_a)
    throw InputError("ledge.height and ledge.delta_a are both given: give one (ledge.delta_a = (pole.height - ledge.height) / robot.a)");
  const std::string height_key = pp.ledge_height ? "ledge.height" : "ledge.delta_a";
  VariantChoice c;
  c.h_ledge = pp.ledge_height ? *pp.ledge_height : h_pole - pp.ledge_delta_a.value_or(kDefaultDeltaA) * a;
  const double lowest = a - 0.001;
  if (c.h_ledge < lowest) {
    const std::string given = pp.ledge_height ? fmt_mm(*pp.ledge_height) : fmt_mm(pp.ledge_delta_a.value_or(kDefaultDeltaA));
    throw InputError(height_key + " = " + given + " puts the ledge top at " + fmt_mm(c.h_ledge) +
                     " m, lower than robot.a - 1 mm = " + fmt_mm(lowest) + " m (a ledge the robot could nearly step onto from the ground; " +
                     "with pole.height = " + fmt_mm(h_pole) + " m, ledge.delta_a must be at most " + fmt_mm((h_pole - lowest) / a) + ")");
  }
  c.delta = h_pole - c.h_ledge;
  const double zc0 = pp.pole.h0 + a / 2;  // the body centre once on the pole
  c.delta_side = zc0 + r.body_p_attach[4].x() - xs + pp.pole.rim_margin_m;
  c.rule = "side needs delta >= " + fmt_mm(c.delta_side) + " m (delta/a >= " + fmt_mm(c.delta_side / a) +
           "): the climb that puts the body's lower edge pole.h0 = " + fmt_mm(pp.pole.h0) +
           " m above the ledge top must keep the front feet pole.rim_margin_m below the rim; else tilt (pole higher) "
           "or level (ledge higher or equal)";
  const double d = c.delta / a;
  const bool enforce = pp.rule == "enforce";
  c.rule += enforce ? "; tilt serves 0 < delta/a <= ledge.tilt_reach_a = " + fmt_mm(pp.tilt_reach_a) +
                          ", level -ledge.level_reach_a = " + fmt_mm(-pp.level_reach_a) +
                          " <= delta/a <= 0 (their reaches, measured past the rule)"
                    : "; ledge.rule = bypass: the variants' measured reaches not enforced";
  const bool side_fits = c.delta >= c.delta_side;
  const bool tilt_fits = c.delta > 0 && (!enforce || d <= pp.tilt_reach_a + 1e-9);
  const bool level_fits = c.delta <= 0 && (!enforce || d >= -pp.level_reach_a - 1e-9);
  if (pp.variant == "auto") {
    // From the top (pole.start = "top") only tilt and level can start: side climbs from the ground.
    const bool side_here = side_fits && pp.start != "top";
    c.variant = side_here ? "side" : tilt_fits ? "tilt" : level_fits ? "level" : "none";
    if (c.variant == "none")
      c.misfit = "no variant serves delta/a = " + fmt_mm(d) +
                 (side_fits ? " from the top: side climbs from the ground (pole.start = \"ground\"), tilt's reach is shorter"
                  : c.delta > 0 ? ": beyond tilt's reach, short of side's rule"
                                : ": beyond level's reach");
    return c;
  }
  c.variant = pp.variant;
  if (!enforce) return c;
  if (c.variant == "side" && !side_fits) c.misfit = "side: delta/a = " + fmt_mm(d) + " is too small";
  if (c.variant == "level" && c.delta > 0) c.misfit = "level: the ledge top lies " + fmt_mm(c.delta) + " m below the pole's top (level needs it at or above)";
  else if (c.variant == "level" && !level_fits) c.misfit = "level: delta/a = " + fmt_mm(d) + " lies beyond level's reach";
  if (c.variant == "tilt" && c.delta <= 0) c.misfit = "tilt: the ledge top lies " + fmt_mm(-c.delta) + " m above the pole's top (tilt needs the pole higher)";
  else if (c.variant == "tilt" && !tilt_fits) c.misfit = "tilt: delta/a = " + fmt_mm(d) + " lies beyond tilt's reach";
  return c;
}
}  // namespace

// Each variant runs at its own step, scheme and stance presses (documented in the scenario), where
// neither the scenario's [sim]/[control] nor an override gives them: the side variant at the figures
// of its map, those from the top (level, tilt) at the climb onto the top's.
void resolve_pole_ledge(ParamSet& p) {
  PoleLedgeParams pp = read_fields<PoleLedgeParams>(p);
  const RobotModel r(read_fields<RobotParams>(p));
  pp.resolve(r);
  const VariantChoice c = choose_variant(pp, r);
  const bool side = c.variant == "side";
  const std::string from = "ledge." + std::string(side ? "side" : "top") + "_* (the " + c.variant + " variant's defaults)";
  const std::vector<std::pair<std::string, ParamValue>> defaults = {
      {"sim.scheme", side ? pp.side_scheme : pp.top_scheme},
      {"sim.dt_s", side ? pp.side_dt_s : pp.top_dt_s},
      {"control.stance_press_share", side ? pp.side_press_share : pp.top_press_share},
      {"control.stance_press_min_n", side ? pp.side_press_min_n : pp.top_press_min_n},
      {"control.stance_press_mu_margin", side ? pp.side_press_mu_margin : pp.top_press_mu_margin},
  };
  for (const auto& [key, value] : defaults)
    if (!p.decl(key).given) p.set(key, value, from);
}

void build_pole_ledge(const ParamSet& ps, Model* m) {
  PoleLedgeParams pp = read_fields<PoleLedgeParams>(ps);
  const RobotModel& r = m->robot;
  pp.resolve(r);
  const double a = r.p.a;
  const VariantChoice choice = choose_variant(pp, r);
  const double h_ledge = choice.h_ledge, delta = choice.delta;
  const std::string& rule = choice.rule;
  const std::string& variant = choice.variant;
  const PoleFrame f = pp.frame(r);
  const double zc0 = pp.pole.h0 + a / 2;  // the body centre once on the pole
  m->ledge = LedgeFacts{delta / a, variant};
  // A variant outside its region (forced) is the outcome `unreachable` at stage `variant` (SPEC §7).
  const std::string& misfit = choice.misfit;
  if (misfit.empty() && variant == "side" && pp.start == "top")
    throw InputError("ledge.variant = side with pole.start = \"top\": the side variant climbs from the ground and leaves the pole "
                     "from its side (expected pole.start = \"ground\", or ledge.variant = level or tilt)");

  // The ledge box, and room on it for the descent's end and the turn.
  const double near_x = f.D + pp.pole.radius;
  add_ground_and_pole(m, f, pp.friction_ground, pp.friction_pole_top, pp.friction_pole_side);
  m->obstacles.push_back({"ledge", ShapeKind::Box, Eigen::Vector3d(near_x + pp.ledge_depth / 2, 0, h_ledge / 2),
                          Eigen::Vector3d(pp.ledge_depth, pp.ledge_width, h_ledge), 0, pp.friction_ledge_top,
                          pp.friction_ledge_side});
  if (!misfit.empty()) {
    m->unbuildable = Unbuildable{"variant", misfit + " (" + rule + ")"};
    const PoleStart g0 = ground_start(f, pp.transition);
    ProgrammeBuilder b(g0.body, g0.feet, g0.press);
    b.stage_path("settle", std::max(pp.settle_time, 0.1), hold_pose(g0.body), g0.body, {});
    m->programme = std::move(b).build();
    m->goal = [](const GoalView&) -> std::string { return "the variant cannot apply"; };
    return;
  }
  const TripodStance stance = tripod_stance(r, pp.foot_span, h_ledge);
  double foot_circle = 0;  // the feet's largest distance from the body centre in the stance
  for (const auto& p : stance.body_p_foot) foot_circle = std::max(foot_circle, std::hypot(p.x(), p.y()));
  const double room = foot_circle + r.p.foot_radius + 0.02;
  // The descent ends with the body centre d + a/2 beyond the axis (the ground stance); the
  // walk back brings it to where it turns (ledge.turn_x from the near wall).  The level crossing
  // ends where it turns, as near the wall as the turn allows.
  const double end_x = f.D + pp.pole.d + a / 2;
  const double turn_from_wall = pp.turn_x > 0 ? pp.turn_x : variant != "side" ? room : pp.ledge_depth - room;
  const double mid_x = near_x + turn_from_wall;
  if (turn_from_wall < room || pp.ledge_depth - turn_from_wall < room)
    throw InputError("ledge.depth = " + fmt_mm(pp.ledge_depth) + " m, ledge.turn_x = " + fmt_mm(pp.turn_x) +
                     " m: no room for the turn: the feet circle " + fmt_mm(foot_circle) + " m round the body centre, so its centre needs " +
                     fmt_mm(room) + " m to both the near wall and the far edge");
  if (pp.ledge_width / 2 < room)
    throw InputError("ledge.width = " + fmt_mm(pp.ledge_width) + " m leaves no room for the turn: it needs at least " +
                     fmt_mm(2 * room) + " m");
  if (variant == "side" && mid_x < end_x)
    throw InputError("ledge.turn_x = " + fmt_mm(turn_from_wall) + " m lies nearer the pole than where the descent ends (" +
                     fmt_mm(end_x - near_x) + " m from the near wall)");

  // Success: on the ledge top, level, heading away from the pole, in the tripod stance.
  const double stand_n = m->outcome.stand_force_n;
  const Eigen::Vector3d box_c(near_x + pp.ledge_depth / 2, 0, h_ledge);
  const double half_x = pp.ledge_depth / 2, half_y = pp.ledge_width / 2;
  m->goal = [stand_n, box_c, half_x, half_y, a, stance](const GoalView& g) -> std::string {
    if (std::string why = six_feet_standing(g, stand_n, "ledge", "the ledge top"); !why.empty()) return why;
    const Eigen::Vector3d p = g.body.world_p;
    const double edge = std::min(half_x - std::fabs(p.x() - box_c.x()), half_y - std::fabs(p.y() - box_c.y()));
    if (edge < a / 2) return "body centre " + fmt_mm(edge) + " m from the ledge edge (needs a/2)";
    if (std::string why = body_horizontal(g); !why.empty()) return why;
    const double yaw = heading_yaw(g.body.world_q);
    if (std::fabs(yaw) > 10 * M_PI / 180) return "heading " + fmt_mm(yaw * 180 / M_PI) + " deg, not away from the pole within 10 deg";
    return in_tripod_stance(g, stance);
  };

  if (variant == "level" || variant == "tilt") {
    // From the top (pole.start = "top"), or the whole climb from the ground onto it first.
    const PoleStart t0 = pp.start == "top" ? top_start(f, pp, pp.top) : ground_start(f, pp.transition);
    ProgrammeBuilder b(t0.body, t0.feet, t0.press);
    if (pp.settle_time > 0) b.stage_path("settle", pp.settle_time, hold_pose(t0.body), t0.body, {});
    if (pp.start != "top") {
      append_ground_to_climbing_stance(b, f, pp.swing, pp.transition, pp.gallop);
      const std::int64_t cycles = rim_cycles(pp.gallop, zc0, onto_top_start_z(f, pp.top));
      const double zc = append_gallop_climb(b, f, pp.swing, pp.gallop, zc0, cycles);
      append_onto_top(b, f, pp.swing, pp.top, pp.gallop.stage_time, zc);
    }
    BodyPose goal = b.body();
    goal.p = Eigen::Vector3d(mid_x, 0, h_ledge + pp.level_body_h);
    goal.v.setZero();
    goal.w.setZero();
    if (variant == "tilt") {
      goal.q = Eigen::Quaterniond::Identity();  // heading away from the pole: no turn on the ledge
      // The law's free choices, tried in order: the line's end (the rear hips ledge.tilt_rear_h over the
      // ledge top, then 0.1, 0.2, 0.3 m higher: a deeper ledge needs the rear end higher for the rear
      // feet to stand on the disc while the body moves on; ledge.tilt_rear_beyond_m beyond the rim,
      // then 0.05 and 0.1 m) and the cut of the descent into whole wave cycles (as many as
      // ledge.tilt_step_m gives, then 1, 2, 3, 4 more or 1, 2 fewer at the keys' end; 0, 1, 2 more at
      // the others): the cut decides where each foot can stand as the body moves on.  It takes the
      // first whose programme it can build and whose dry run (core/sim/programme_check.hpp, its own
      // stages) is clean: every pose within reach and the stops, every link clear by half
      // ledge.tilt_clear_m, and the statics (mu*) below 2.0 in every stage.  Then the same choices
      // again with the pole's face above the ledge as a support too (a foot resting against the
      // pole, the paper's Fig. 8; footholds ledge.tilt_face_spacing_m apart): a ledge deeper than
      // about 0.4a leaves a rear foot no room on the disc before the ledge is in its reach.  First
      // with a foot on the face left out of the support the others must hold the body in (it holds
      // it by friction alone, on its press), then counted in it.  Where
      // no dry run is clean, the first it can build (its dry run shows why it fails); where it can
      // build none, the first one's reason.
      std::vector<TiltDescentParams> choices;
      for (int face : {0, 1, 2})
      for (double up : {0.0, 0.1, 0.2, 0.3}) {
        std::vector<double> beyond = {pp.tilt.rear_beyond_m};
        for (double v : {0.05, 0.1})
          if (std::fabs(v - pp.tilt.rear_beyond_m) > 1e-9) beyond.push_back(v);
        for (double rb : beyond) {
          const bool keys = up == 0.0 && rb == pp.tilt.rear_beyond_m;
          for (int extra : keys ? std::vector<int>{0, 1, 2, 3, 4, -1, -2} : std::vector<int>{0, 1, 2}) {
            TiltDescentParams t = pp.tilt;
            t.rear_h = pp.tilt.rear_h + up;
            t.rear_beyond_m = rb;
            t.extra_cycles = extra;
            t.face = face > 0;
            t.face_bears = face == 2;
            choices.push_back(t);
          }
        }
      }
      const ProgrammeBuilder from = b;
      std::optional<ProgrammeBuilder> first_built, first_stop;  // the first it builds; the first that stops
      std::string why;
      bool clean = false;
      for (const TiltDescentParams& t : choices) {
        b = from;
        const std::string w = append_tilt_descent(b, f, m->obstacles, stance, h_ledge, goal, t);
        if (!w.empty()) {
          if (!first_stop) {
            first_stop = b;
            why = w + " (and with each other line end and cut of the descent)";
          }
          continue;
        }
        if (pp.hold_time > 0) b.stage_path("hold", pp.hold_time, hold_pose(b.body()), b.body(), {});
        if (!first_built) first_built = b;
        m->programme = ProgrammeBuilder(b).build();
        clean = true;
        for (const StageCheck& c : check_programme(*m, 0.05, nullptr, from.now()))
          if (c.unreachable > 0 || c.joint_limit > 0 || c.min_clearance_m < pp.tilt.clear_m / 2 || c.min_friction >= 2.0)
            clean = false;
        if (clean) break;
      }
      if (first_built) {
        if (!clean) m->programme = std::move(*first_built).build();
        return;
      }
      b = std::move(*first_stop);  // the keys' own choice, up to its stop: the stages `check` lists
      m->unbuildable = Unbuildable{"tilt", "the tilt law: " + why};
      m->goal = [](const GoalView&) -> std::string { return "the tilt programme cannot be built"; };
      if (pp.hold_time > 0) b.stage_path("hold", pp.hold_time, hold_pose(b.body()), b.body(), {});
      m->programme = std::move(b).build();
      return;
    }
    if (const std::string why = append_level_crossing(b, f, r, goal, stance, h_ledge, pp); !why.empty()) {
      m->unbuildable = Unbuildable{"level", "the level law: " + why};
      m->goal = [](const GoalView&) -> std::string { return "the level programme cannot be built"; };
      m->programme = std::move(b).build();
      return;
    }
    pp.turn.angle_deg = -heading_yaw(goal.q) * 180 / M_PI;
    pp.turn.swing = pp.walk.swing;
    const BodyPose end = append_turn_in_place(b, stance, pp.turn);
    if (pp.hold_time > 0) b.stage_path("hold", pp.hold_time, hold_pose(end), end, {});
    m->programme = std::move(b).build();
    return;
  }

  // The programme.
  const PoleStart g0 = ground_start(f, pp.transition);
  ProgrammeBuilder b(g0.body, g0.feet, g0.press);
  if (pp.settle_time > 0) b.stage_path("settle", pp.settle_time, hold_pose(g0.body), g0.body, {});
  append_ground_to_climbing_stance(b, f, pp.swing, pp.transition, pp.gallop);
  const double zc = append_gallop_climb_by(b, f, pp.swing, pp.gallop, zc0, h_ledge);
  pp.traverse.angle_deg = 180;
  // Every pair has stood through part of the last cycle and its legs have wound up the stance
  // creep since (the front pair longest, since that cycle's front step): each is re-placed
  // where it stands, front first (the pair that has stood longest), then middle, then rear, so
  // that every foot enters the traverse's three-foot stances with a fresh contact, latched where
  // it is sensed.  Measured on configs/sweeps/pole_ledge_side.toml (156 runs with noise): front
  // only 42, all (rear first) 52 successes with the presses as insets; with the designed presses
  // all rear first 98, front first 102 (traverse.0 failures at k_f >= 1.0: 5 -> 1: the front feet
  // slid while the rear and middle pairs stepped).
  if (pp.replace != "none") step_pair(b, f, pp.swing, pp.gallop, "traverse.0", {4, 5}, 0.0);
  if (pp.replace == "all") {
    step_pair(b, f, pp.swing, pp.gallop, "traverse.0", {2, 3}, 0.0);
    step_pair(b, f, pp.swing, pp.gallop, "traverse.0", {0, 1}, 0.0);
  }
  pp.traverse.release_lift_m = pp.traverse_release_lift_m;
  PoleGeometry squeeze = pp.pole;
  if (pp.traverse_inset_m > 0) squeeze.inset_m = pp.traverse_inset_m;
  // The body may traverse nearer the axis (ledge.traverse_d): the hanging couple m g d is what
  // the lone foot of each three-foot stance must resist.  Six-foot moves in and out.
  if (pp.traverse_d > 0) squeeze.d = pp.traverse_d;
  const PoleFrame across{r, squeeze, f.D};
  if (pp.traverse_d > 0) b.stage("traverse.in", 2 * pp.gallop.stage_time, across.on_pole(zc), {});
  const double tau = append_side_traverse(b, across, pp.swing, pp.traverse, pp.gallop.stage_time, zc, 0);
  if (pp.traverse_d > 0) b.stage("traverse.out", 2 * pp.gallop.stage_time, f.on_pole_at(zc, tau), {});
  // Its presses were shaped for the body's pose at each landing, the traverse's for another:
  // the feet stand as the traverse left them until they first move (millimetres).
  // The descent: the transition in reverse time, carried half round the pole and up onto
  // the ledge.  The robot knows the ledge from its map but its own height only from leg
  // odometry, which drifts on the pole (measured: the body 3-5 cm above its programme after
  // a 0.9 m climb): each foot's first landing on the ledge top searches for it, up to
  // ledge.search_m below, and the gap it finds corrects the odometry (core/control/
  // foothold_latch.hpp).  The first landings (the rear pair's) are followed by a six-foot
  // hold (descent.hold, ledge.touchdown_hold_s) in which that correction comes in, before
  // any other pair leaves the pole.  Each release from the pole ends ledge.release_lift_m
  // off it: the chords leave the pole at an angle.
  GroundToPoleParams down = pp.transition;
  if (pp.descent_stage_time > 0) down.stage_time = pp.descent_stage_time;
  const std::vector<Stage> forward = ground_to_pole_stages(f, pp.swing, down, pp.gallop);
  std::size_t first_landing = 0;  // the last forward stage leaving the ground: the first to land on the ledge
  for (std::size_t k = 0; k < forward.size(); ++k)
    for (const LegPlan& lp : forward[k].legs)
      if (lp.mode == LegMode::Swing && std::fabs(lp.swing.A.z() - r.p.foot_radius) < 1e-9) first_landing = k;
  const Eigen::Isometry3d onto_ledge = f.about_axis(tau, h_ledge);
  int number = 0;
  auto descend = [&](std::vector<Stage> part) {
    part = transformed(time_reversed(part, b.now()), onto_ledge);
    for (Stage& st : part) {
      st.name = "descent." + std::to_string(++number);
      for (LegPlan& lp : st.legs) {
        if (lp.mode != LegMode::Swing) continue;
        lp.swing.release_lift_m = pp.release_lift_m;
        if (std::fabs(lp.swing.B.z() - (h_ledge + r.p.foot_radius)) < 1e-6) {
          lp.swing.search_m = pp.search_m;
          lp.swing.search_dir = -Eigen::Vector3d::UnitZ();
          const bool from_pole = std::fabs(lp.swing.A.z() - (h_ledge + r.p.foot_radius)) > 1e-6;
          if (from_pole && pp.landing_height_m > 0) lp.swing.height_m = pp.landing_height_m;
          if (from_pole && pp.landing_window > 0) lp.swing.chord_window = pp.landing_window;
        }
      }
    }
    b.append_from_here(std::move(part), 0.03);
  };
  descend(std::vector<Stage>(forward.begin() + std::ptrdiff_t(first_landing), forward.end()));
  if (pp.touchdown_hold_s > 0) b.stage_path("descent.hold", pp.touchdown_hold_s, hold_pose(b.body()), b.body(), {});
  descend(std::vector<Stage>(forward.begin(), forward.begin() + std::ptrdiff_t(first_landing)));
  pp.walk.distance = -(mid_x - end_x);
  pp.walk.prefix = "back.";
  pp.walk.close_name = "back.close";
  append_tripod_walk(b, stance, pp.walk);
  pp.turn.angle_deg = 180;
  pp.turn.swing = pp.walk.swing;
  const BodyPose end = append_turn_in_place(b, stance, pp.turn);
  if (pp.hold_time > 0) b.stage_path("hold", pp.hold_time, hold_pose(end), end, {});
  m->programme = std::move(b).build();
}

}  // namespace hexclimb
