#pragma once
// Onto the top (SPEC §6.2): from the climbing stance high on a vertical pole onto its top
// disc — the last climbing stages to the onto-top start, then the paper's seven stages
// onto_top.1 … onto_top.7 (with pole.top_turn_split and pole.top_body6_z a stage of the
// same name is split in two).  Its keys are its own (OntoTopParams::fields).
#include "core/stages/pole_frame.hpp"

namespace hexclimb {

struct OntoTopParams {
  double x_star_top = 0.06;   ///< x* of the onto-top footholds (SPEC §6.2) [m]
  bool top_rearrange = true;  ///< re-arrange into the paper's onto-top start stance (x*_top) before onto_top.1
  bool top_rear_first = false; ///< onto_top.2 moves the rear pair, onto_top.3 the middle pair (paper: the reverse)
  // Onto the top: heights relative to the top h, horizontal positions relative to the
  // pole axis, X along the robot's heading (−η), Y = ξ (configs/scenarios/pole_climb.toml).
  double top_stage_time = 0;         ///< t* of the onto-top stages (0: pole.stage_time) [s]
  double top_rise = 0.0;             ///< body centre at t3 [m] (paper: 0, the rim)
  double top_front_polar_deg = 0;    ///< stage 1 front footholds round towards the robot [deg]
  double top_middle_z = -0.108;      ///< stage 2 middle footholds [m]
  double top_middle_polar_deg = -23; ///< ... their polar position (paper η = −0.37r) [deg]
  double top_rear_z = -0.258;        ///< stage 3 rear footholds [m]
  double top_rear_polar_deg = 38;    ///< ... (paper η = 0.59r) [deg]
  double top_turn_x = 0.0;           ///< stage 4 end: body centre X [m] (paper 0)
  double top_turn_z = 0.14;          ///< stage 4 end: body centre height [m] (paper 0.67 h0)
  double top_turn_deg = 90;          ///< τ at the end of stage 4 [deg] (paper 90: horizontal)
  double top_body5_deg = 90;         ///< τ at the end of stage 5 [deg]
  double top_turn_split = 0;         ///< share of the turn done with six feet standing, before the front pair swings [-]
  double top_front_x = 0.147, top_front_y = 0.15;      ///< stage 4 front footholds on the top [m]
  double top_middle5_x = -0.042, top_middle5_y = 0.21; ///< stage 5 middle footholds [m]
  double top_rear_x = -0.147, top_rear_y = 0.15;       ///< stage 6 rear footholds [m]
  double top_middle_x = 0.0, top_middle_y = 0.21;      ///< stage 7 (final) middle footholds [m]
  double top_body5_x = 0.0, top_body5_z = 0.0;  ///< body centre at the end of stage 5 (z = 0: stays where stage 4 ended) [m]
  double top_body45_x = 0.0, top_body45_z = 0.0, top_body45_deg = 90;  ///< body pose before the middle pair leaves the side (z = 0: no such move) [m, m, deg]
  double top_body6_x = 0.0, top_body6_z = 0.0, top_body6_deg = 90;  ///< body pose before the rear pair leaves the side (z = 0: no such move) [m, m, deg]
  double top_body_x = 0.0;           ///< final body centre X [m]
  double top_body_z = 0.2625;        ///< final body centre height [m] (paper 1.25 h0)
  double top_step_height = 0.05;     ///< apex of the onto-top steps [m]
  std::string top_turn_law = "ellipse";  ///< body law of the turn: "ellipse" (the paper's) or "roll" (over the rim at a gap)
  double top_roll_gap = 0.045;       ///< roll: gap between the belly and the rim once horizontal [m]
  double top_roll_x = 0.0;           ///< roll: body centre X once horizontal [m]
  std::string top_plan;              ///< non-empty: the stages onto the top as data (replaces onto_top.1–7; see fields)
  std::string top_plan_file;         ///< the plan in its own file; resolved into top_plan when the scenario loads
  double top_search_m = 0;           ///< plan 'top' steps search this far below the top for it (0: no search) [m]

  template <class V>
  void fields(V& v) {
    v("pole.x_star_top", x_star_top, "m", 0.005, 0.5, "x* of the onto-top footholds");
    v("pole.top_rearrange", top_rearrange,
      "before onto_top.1, re-arrange the feet into the paper's onto-top start stance (front feet x*_top below the front "
      "attachments, middle level, rear x*_top above the rear ones); false: start onto_top.1 from the climbing stance");
    v("pole.top_rear_first", top_rear_first,
      "onto top: stage 2 moves the rear pair up and stage 3 the middle pair (false: the paper's order, middle first)");
    v("pole.top_stage_time", top_stage_time, "s", 0, 100, "t* of the onto-top stages (0: pole.stage_time)");
    v("pole.top_rise", top_rise, "m", -1, 1, "onto top: body centre height at the end of stage 3, relative to the top");
    v("pole.top_front_polar_deg", top_front_polar_deg, "deg", -60, 60, "onto top, stage 1: front footholds round towards the robot");
    v("pole.top_middle_z", top_middle_z, "m", -1, 0, "onto top, stage 2: middle footholds, height relative to the top");
    v("pole.top_middle_polar_deg", top_middle_polar_deg, "deg", -60, 60, "onto top, stage 2: middle footholds round towards the robot");
    v("pole.top_rear_z", top_rear_z, "m", -1, 0, "onto top, stage 3: rear footholds, height relative to the top");
    v("pole.top_rear_polar_deg", top_rear_polar_deg, "deg", -60, 60, "onto top, stage 3: rear footholds round towards the robot");
    v("pole.top_turn_x", top_turn_x, "m", -1, 1, "onto top, end of stage 4: body centre ahead of the pole axis");
    v("pole.top_turn_deg", top_turn_deg, "deg", 10, 90, "onto top: the body's turn tau at the end of stage 4 (90: horizontal)");
    v("pole.top_body5_deg", top_body5_deg, "deg", 10, 90, "onto top: the body's turn tau at the end of stage 5 (with top_body5_z > 0)");
    v("pole.top_turn_split", top_turn_split, "-", 0, 0.95,
      "onto top, stage 4: share of the turn done with all six feet standing before the front pair swings (0: the paper's)");
    v("pole.top_turn_z", top_turn_z, "m", -1, 1, "onto top, end of stage 4: body centre height above the top");
    v("pole.top_front_x", top_front_x, "m", -1, 1, "onto top, stage 4: front footholds ahead of the axis");
    v("pole.top_front_y", top_front_y, "m", 0, 1, "onto top, stage 4: front footholds' lateral distance from the axis");
    v("pole.top_middle5_x", top_middle5_x, "m", -1, 1, "onto top, stage 5: middle footholds ahead of the axis");
    v("pole.top_middle5_y", top_middle5_y, "m", 0, 1, "onto top, stage 5: middle footholds' lateral distance");
    v("pole.top_rear_x", top_rear_x, "m", -1, 1, "onto top, stage 6: rear footholds ahead of the axis");
    v("pole.top_rear_y", top_rear_y, "m", 0, 1, "onto top, stage 6: rear footholds' lateral distance");
    v("pole.top_middle_x", top_middle_x, "m", -1, 1, "onto top, stage 7: final middle footholds ahead of the axis");
    v("pole.top_middle_y", top_middle_y, "m", 0, 1, "onto top, stage 7: final middle footholds' lateral distance");
    v("pole.top_body5_x", top_body5_x, "m", -1, 1, "onto top: body centre ahead of the axis at the end of stage 5");
    v("pole.top_body5_z", top_body5_z, "m", 0, 2, "onto top: body centre height at the end of stage 5 (0: as at the end of stage 4)");
    v("pole.top_body45_x", top_body45_x, "m", -1, 1,
      "onto top: with top_body45_z > 0, once the front pair stands on the top and before the middle pair leaves the side, the body "
      "moves (six feet standing) to this centre X");
    v("pole.top_body45_z", top_body45_z, "m", 0, 2, "onto top: ... and this height above the top (0: no such move)");
    v("pole.top_body45_deg", top_body45_deg, "deg", 10, 90, "onto top: ... turned by this tau (90: horizontal)");
    v("pole.top_body6_x", top_body6_x, "m", -1, 1,
      "onto top: with top_body6_z > 0, before the rear pair leaves the side the body moves (six feet standing) to this centre X");
    v("pole.top_body6_z", top_body6_z, "m", 0, 2, "onto top: ... and this height above the top (0: no such move)");
    v("pole.top_body6_deg", top_body6_deg, "deg", 10, 90, "onto top: ... turned by this tau (90: horizontal)");
    v("pole.top_body_x", top_body_x, "m", -1, 1, "onto top: final body centre ahead of the axis");
    v("pole.top_body_z", top_body_z, "m", 0, 2, "onto top: final body centre height above the top");
    v("pole.top_step_height", top_step_height, "m", 0, 0.5, "onto top: apex of the steps");
    v("pole.top_turn_law", top_turn_law,
      "onto top: body law of the turn: 'ellipse' (the paper's quarter ellipse, pole.top_turn_x/_z; body moves of stages 5-6 "
      "are straight to their poses) or 'roll' (the belly rolls over the rim at a gap: every turn, stages 4-6, follows it to "
      "the stage's tau, pole.top_turn_deg / top_body45_deg / top_body5_deg / top_body6_deg; their _x/_z keys unused)",
      {"ellipse", "roll"});
    v("pole.top_roll_gap", top_roll_gap, "m", 0.0, 0.5,
      "onto top, roll: gap between the belly and the rim when horizontal (from pole.d - r - c/2 when vertical, linear in tau)");
    v("pole.top_plan", top_plan,
      "onto top as data (empty: the seven stages above): stages onto_top.1..N separated by ';', each of words "
      "'body X Z DEG' (the body moves, six feet or the others standing, lambda-blended to centre X ahead of the axis, "
      "height Z above the top, turned DEG from vertical: 0 on the side, 90 horizontal), 'top LEGS x y' (one leg or a "
      "pair, e.g. 56, steps onto the top at x ahead of the axis, lateral y), 'edge LEGS x y' (onto the rim's edge where the top "
      "foothold x, y beyond the rim would hang over it, the ball touching the edge), 'side LEGS z polar' (onto the side at "
      "height z relative to the top, polar deg towards the robot), 'tuck LEGS x y z' (off the support to x, y (outward), z "
      "from the hip in the body frame, then held there, carried with the body and not supporting, until it steps again), "
      "'time T' [s], 'lift H' (step apex) [m]; '#' starts a comment to the end of its line");
    v("pole.top_plan_file", top_plan_file,
      "onto top: the plan (pole.top_plan's stages, '#' comments) in its own file, a path relative to the scenario "
      "file; its content becomes pole.top_plan when the scenario loads (so the content, not the path, is in the run's "
      "parameters and digest) and this key is left empty.  Give the plan either here or inline: a --set of one "
      "replaces the scenario's other");
    v("pole.top_search_m", top_search_m, "m", 0, 0.1,
      "onto top, plan: each 'top' step searches for the top up to this far below it, and the gap it finds corrects the leg "
      "odometry (every foothold moves with it; 0: no search, the landing foot is snapped onto the disc)");
    v("pole.top_roll_x", top_roll_x, "m", -1, 1, "onto top, roll: body centre ahead of the axis when horizontal");
  }
};

/// ζ_C(t0) of the onto-top stages: the body centre when its front edge reaches h − x*_top.
double onto_top_start_z(const PoleFrame& f, const OntoTopParams& p);

/// Appends the stages onto the top from the climbing stance of the body (vertical) at zc;
/// `stage_time` is the climb's t* (also the onto-top one when pole.top_stage_time = 0).
/// Returns the final body centre height.
double append_onto_top(ProgrammeBuilder& b, const PoleFrame& f, const PoleSwingParams& sw, const OntoTopParams& p,
                       double stage_time, double zc);

}  // namespace hexclimb
