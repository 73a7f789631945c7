// beam — from one ledge to another over a narrow horizontal beam, balanced by the straightened
// middle legs as a balance pole (SPEC §6.4).  A composition of stage elements (core/stages/):
//   settle; the approach to the first ledge's edge on the wide track (tripod_walk); the seven
//   stages onto the narrow track (track_change: track.1 … track.7); the crossing on diagonal
//   pairs (beam_crossing: cross.<k>.a / .body / .b, cross.end) with the balance law on two feet
//   (core/control/balance.hpp); the track change in reverse time on the second ledge
//   (untrack.1 … untrack.7), ending in the tripod stance; a final hold.
//
// Placement (SPEC §6.4, in the paper's frame Oξηζ with its origin at the first ledge's base
// centre, η along the beam): ledge a_h × b_h × c_h centred at (0, 0, c_h/2), beam
// a_b × b_b × c_b at (0, −b_b/2 − b_h/2, c_h − c_b/2), second ledge at (0, −b_h − b_b, c_h/2).
// The robot walks towards −η with its heading along world +x: world x = −η + x0, y = ξ, z = ζ,
// with x0 chosen so that the body starts beam.start_distance before the first ledge's edge
// (the world origin below the body centre at the start, on the ground under the ledge).
#include <algorithm>
#include <cmath>

#include "core/sim/model.hpp"
#include "core/sim/params.hpp"
#include "core/stages/beam_crossing.hpp"
#include "core/stages/track_change.hpp"
#include "core/stages/tripod_walk.hpp"
#include "experiments/manoeuvres/goal_rules.hpp"

namespace hexclimb {

namespace {
// The keys, in the order its results list them (part of every stored result: keep it).
struct BeamParams {
  double beam_width = 0.25;     ///< a_b, across the beam (ξ) [m]
  double beam_length = 0.6;      ///< b_b, along it (η) [m]
  double beam_thickness = 0.1;   ///< c_b [m]
  double ledge_height = 0.5;     ///< c_h [m]
  double ledge_width = 1.2;      ///< a_h, across (ξ) [m]
  double ledge_depth = 1.6;      ///< b_h, along (η) [m]
  double track_ratio = 0.6;      ///< x_b: the narrow track ξ = ±x_b a_b/2 [-]
  double foot_margin = 0.01;     ///< the narrow track's feet keep this much beam beside their ball [m]
  double edge_margin = 0.03;     ///< feet on a ledge stand at least this far inside its edge [m]
  double start_distance = 0.9;   ///< body centre to the first ledge's edge at the start [m]
  double body_height = 0.30;     ///< body centre above the ledge top on the wide track [m]
  double foot_span = 0.24;       ///< the wide (tripod) track: lateral distance foot-attachment [m]
  TripodWalkParams walk;         ///< the approach (its distance: derived)
  TrackChangeParams track;
  BeamCrossingParams cross;
  BalanceParams balance;
  double settle_time = 0.5;      ///< [s]
  double hold_time = 1.0;        ///< final hold [s]
  double friction_ground = 1.0, friction_ledge_top = 1.0, friction_ledge_side = 1.0;
  double friction_beam_top = 1.0, friction_beam_side = 1.0;

  BeamParams() {
    walk.step_length = 0.15;
    walk.swing.stage_time = 0.6;
    walk.swing.step_height = 0.04;
  }

  template <class V>
  void fields(V& v) {
    v("beam.width", beam_width, "m", 0.01, 10, "a_b, width of the beam (across it)");
    v("beam.length", beam_length, "m", 0.05, 20, "b_b, length of the beam between the ledges");
    v("beam.thickness", beam_thickness, "m", 0.01, 10, "c_b, thickness of the beam (its top at the ledges' height)");
    v("ledge.height", ledge_height, "m", 0.05, 20, "c_h, height of both ledges (and of the beam's top)");
    v("ledge.width", ledge_width, "m", 0.1, 20, "a_h, size of each ledge across the beam");
    v("ledge.depth", ledge_depth, "m", 0.1, 20, "b_h, size of each ledge along the beam");
    v("beam.track_ratio", track_ratio, "-", 0.01, 0.99, "x_b < 1: the narrow track puts the feet at xi = +-x_b a_b / 2");
    v("beam.foot_margin", foot_margin, "m", 0, 0.5,
      "a beam is too narrow unless x_b a_b/2 + robot.foot_radius + this margin <= a_b/2");
    v("beam.edge_margin", edge_margin, "m", 0, 0.5, "feet on a ledge stand at least this far inside its edges");
    v("beam.start_distance", start_distance, "m", 0.1, 20, "the body centre's distance from the first ledge's edge at the start");
    v("beam.body_height", body_height, "m", 0.05, 1.0, "body centre above the ledge top on the wide track (the narrow track adds track.raise)");
    v("beam.foot_span", foot_span, "m", 0.02, 1.0, "the wide (tripod) track: lateral distance of each foot from its attachment");
    v("beam.approach_step", walk.step_length, "m", 0.01, 1.0, "approach: foot displacement per swing of the tripod walk");
    v("beam.approach_stage_time", walk.swing.stage_time, "s", 0.05, 100, "approach: t* of the tripod walk");
    v("beam.step", cross.step, "m", 0.001, 0.5, "d_x: on the beam each diagonal pair steps 4 d_x, the body advances 4 d_x per cycle");
    v("beam.stage_time", cross.stage_time, "s", 0.05, 100, "t* of a diagonal pair's step (two feet stand)");
    v("beam.body_time", cross.body_time, "s", 0.05, 100, "duration of each four-foot body move on the beam");
    v("beam.rest_time", cross.rest_time, "s", 0, 100, "cross.0: four-foot rest before the first pair's step (0: none)");
    v("beam.end_time", cross.end_time, "s", 0.05, 100, "four-foot rest after the last pair's step (the middle legs come back straight)");
    v("beam.step_height", cross.step_height, "m", 0, 0.5, "apex of the step cycle on the beam, in the approach and the track changes");
    v("track.stage_time", track.stage_time, "s", 0.05, 100, "t* of each of the seven track-change stages");
    v("track.raise", track.raise_m, "m", 0, 0.5, "the body rises this much before the track change (the paper: 0.1a)");
    v("track.straighten_time", track.straighten_time, "s", 0, 100, "duration of stage 7, the middle legs' straightening (0: track.stage_time)");
    v("track.straighten_margin", track.straighten_margin_m, "m", 0.001, 2,
      "the middle legs' straighten target lies this far beyond reach (the paper: b/2)");
    balance.fields(v);
    v("beam.settle_time", settle_time, "s", 0.0, 100, "standing still before the first stage");
    v("beam.hold_time", hold_time, "s", 0.0, 100, "standing still at the end (the success hold)");
    v("contact.friction_ground", friction_ground, "-", 0.0, 10, "Coulomb friction of the ground");
    v("contact.friction_ledge_top", friction_ledge_top, "-", 0.0, 10, "Coulomb friction of both ledges' tops");
    v("contact.friction_ledge_side", friction_ledge_side, "-", 0.0, 10, "Coulomb friction of both ledges' walls");
    v("contact.friction_beam_top", friction_beam_top, "-", 0.0, 10, "Coulomb friction of the beam's top");
    v("contact.friction_beam_side", friction_beam_side, "-", 0.0, 10, "Coulomb friction of the beam's sides");
  }
};

}  // namespace

void declare_beam(ParamSet& p) { declare_fields(p, BeamParams{}); }

void build_beam(const ParamSet& ps, Model* m) {
  BeamParams bp = read_fields<BeamParams>(ps);
  const RobotModel& r = m->robot;
  const double rf = r.p.foot_radius;
  const double a_b = bp.beam_width, b_b = bp.beam_length, c_b = bp.beam_thickness;
  const double a_h = bp.ledge_width, b_h = bp.ledge_depth, c_h = bp.ledge_height;
  bp.track.narrow_half_m = bp.track_ratio * a_b / 2;
  bp.track.step_height = bp.cross.step_height;
  bp.walk.swing.step_height = bp.cross.step_height;
  bp.cross.straighten_margin_m = bp.track.straighten_margin_m;

  // Input checks: the narrow track on the beam, the tripod stance on the ledges.
  const double need_half = bp.track.narrow_half_m + rf + bp.foot_margin;
  if (need_half > a_b / 2 + 1e-12)
    throw InputError("beam.width = " + fmt_mm(a_b) + " m is too narrow for the feet with beam.track_ratio = " +
                     format_double(bp.track_ratio) + ": x_b a_b/2 + foot radius + beam.foot_margin = " + fmt_mm(need_half) +
                     " m must be <= a_b/2 = " + fmt_mm(a_b / 2) + " m (needs beam.width >= " +
                     fmt_mm(2 * (rf + bp.foot_margin) / (1 - bp.track_ratio)) + " m at this ratio)");
  const TripodStance stance = tripod_stance(r, bp.foot_span, c_h);
  double half_span = 0, half_length = 0;  // the tripod stance's feet round the body centre
  for (const auto& f : stance.body_p_foot) {
    half_span = std::max(half_span, std::fabs(f.y()));
    half_length = std::max(half_length, std::fabs(f.x()));
  }
  const double foot_room = rf + bp.edge_margin;
  if (a_h / 2 < half_span + foot_room)
    throw InputError("ledge.width = " + fmt_mm(a_h) + " m is too small for the tripod stance: its feet stand " + fmt_mm(half_span) +
                     " m either side of the body, so with the foot radius and beam.edge_margin it needs ledge.width >= " +
                     fmt_mm(2 * (half_span + foot_room)) + " m");

  // Along the way (world x): the first ledge's edge at E1, the second's near wall at E2.
  const double E1 = bp.start_distance, E2 = E1 + b_b;
  const double x0 = E1 - b_h / 2;  // the paper's η = 0 (first ledge centre)
  const double start_rear = half_length + foot_room;
  if (E1 + start_rear > b_h)
    throw InputError("ledge.depth = " + fmt_mm(b_h) + " m is too small for the tripod stance at beam.start_distance = " + fmt_mm(E1) +
                     " m from the edge: the rear feet need ledge.depth >= " + fmt_mm(E1 + start_rear) + " m");
  const double x_stop = E1 - half_length - foot_room;  // the front feet's edge margin at the track change
  if (x_stop < 0)
    throw InputError("beam.start_distance = " + fmt_mm(E1) + " m: the robot starts too near the edge; it needs at least " +
                     fmt_mm(half_length + foot_room) + " m for its front feet");
  const double x_goal = E2 + half_length + foot_room;  // the rear feet on the second ledge
  const int cycles = crossing_cycles(bp.cross, x_goal - x_stop);
  const double x_end = x_stop + cycles * 4 * bp.cross.step;
  if (x_end + half_length + foot_room > E2 + b_h)
    throw InputError("ledge.depth = " + fmt_mm(b_h) + " m is too small for the tripod stance on the second ledge: the crossing ends " +
                     fmt_mm(x_end - E2) + " m beyond its near wall, so it needs ledge.depth >= " +
                     fmt_mm(x_end - E2 + half_length + foot_room) + " m");

  m->obstacles.push_back({"ground", ShapeKind::Ground, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), 0, bp.friction_ground,
                          bp.friction_ground});
  auto world = [x0](double xi, double eta, double zeta) { return Eigen::Vector3d(-eta + x0, xi, zeta); };
  m->obstacles.push_back({"ledge1", ShapeKind::Box, world(0, 0, c_h / 2), Eigen::Vector3d(b_h, a_h, c_h), 0,
                          bp.friction_ledge_top, bp.friction_ledge_side});
  m->obstacles.push_back({"beam", ShapeKind::Box, world(0, -b_b / 2 - b_h / 2, c_h - c_b / 2), Eigen::Vector3d(b_b, a_b, c_b), 0,
                          bp.friction_beam_top, bp.friction_beam_side});
  m->obstacles.push_back({"ledge2", ShapeKind::Box, world(0, -b_h - b_b, c_h / 2), Eigen::Vector3d(b_h, a_h, c_h), 0,
                          bp.friction_ledge_top, bp.friction_ledge_side});

  // The programme.
  BodyPose body;
  body.p = Eigen::Vector3d(0, 0, c_h + bp.body_height);
  ProgrammeBuilder b(body, tripod_feet(stance, body));
  if (bp.settle_time > 0) b.stage_path("settle", bp.settle_time, hold_pose(body), body, {});
  bp.walk.distance = x_stop;
  bp.walk.prefix = "approach.";
  bp.walk.close_name = "approach.close";
  if (x_stop > 1e-9) append_tripod_walk(b, stance, bp.walk);
  append_track_change(b, r, bp.track, "track.");
  append_beam_crossing(b, r, bp.cross, cycles, "cross.");
  // The change back, built from the final tripod stance on the second ledge.
  BodyPose final_body = body;
  final_body.p.x() = x_end;
  b.append_from_here(track_change_back(r, bp.track, final_body, tripod_feet(stance, final_body), b.now(), "untrack."), 1e-6);
  if (bp.hold_time > 0) b.stage_path("hold", bp.hold_time, hold_pose(final_body), final_body, {});
  m->programme = std::move(b).build();
  m->balance = bp.balance;

  // Success: the pole climb's rule with the second ledge as the goal.
  const double stand_n = m->outcome.stand_force_n;
  m->goal = [stand_n, stance](const GoalView& g) -> std::string {
    std::string why = six_feet_standing(g, stand_n, "ledge2", "the second ledge's top");
    if (why.empty()) why = body_horizontal(g);
    if (why.empty()) why = in_tripod_stance(g, stance);
    return why;
  };
}

}  // namespace hexclimb
