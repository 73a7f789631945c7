// pole_climb — climbing a vertical pole by friction alone (SPEC §6.2).
//
// Frames: the pole axis stands at world (D, 0); the paper's frame is
// ξ = y, η = D − x, ζ = z.  On the pole the body is vertical, its long axis up
// (body x → world z), its belly towards the pole (body z → world −x), its
// centre at distance d from the axis; feet stand on the two opposite
// generatrices ξ = ±x_f, η = 0 with x_f = r − inset, i.e. inside the surface:
// the servo error of each leg squeezes the pole (SPEC §6.2 "Why it holds").
//
// Climbing cycle (the paper leaves it open; hexclimb's design, in the
// modified-gallop spirit): the body stands still while pairs step — front
// pair up by 2x*, middle pair up by x*, rear pair up by 2x*, middle pair up by
// x* (the middle legs step twice as often, each time landing nearer the pair
// that moves next) — then the body rises by 2x* with all six feet standing.
// Four feet always stand while a pair swings.
#include <algorithm>
#include <cmath>

#include "core/kinematics/robot_points.hpp"
#include "core/sim/model.hpp"
#include "core/sim/params.hpp"

namespace hexclimb {

namespace {
struct PoleParams {
  double radius = 0.24;       ///< r [m]
  double height = 1.2;        ///< h [m]
  double height_ratio = 0;    ///< h / a; > 0 sets h = height_ratio · robot.a (the paper's axis) [-]
  double inset_m = 0.015;      ///< footholds at x_f = r − inset [m]
  double rim_margin_m = 0.04; ///< front feet stop this far below the rim [m]
  double d = 0.30;            ///< body centre to pole axis when on the pole [m]
  double h0 = 0.15;           ///< height of the body's edges on the ground [m]
  double x_star = 0.03;       ///< x*: half the nominal step [m]
  double stage_time = 0.8;    ///< t* [s]
  double transition_stage_time = 1.2;  ///< t* of the ground → pole stages (0: pole.stage_time) [s]
  double step_height = 0.05;  ///< apex of the step cycle, away from the surface [m]
  double middle_gap = 0.0;   ///< middle feet land this far from the feet of the pair moving next [m]
  double wrap_front_deg = 0;  ///< front feet this far round to the pole's far side [deg]
  double wrap_rear_deg = 7;   ///< rear feet this far round to its near side [deg]
  double chord_window = 0.2;  ///< part of a swing at each end spent lifting off / setting down only [-]
  double press_fraction = 0.2; ///< part of a swing for releasing and for applying the press, each [-]
  double x_star_transition = 0.1; ///< x* of the ground stance and of the rear pair's step on the ground (2x*) [m]
  double foot_span = 0.22;    ///< lateral distance foot–attachment in the ground stance [m]
  double ground_middle_ahead = 0.08; ///< middle feet this far ahead of their attachments on the ground [m]
  double transition_polar_deg = 20;  ///< ground → pole: front footholds of stage 1 round towards the robot [deg]
  double transition_polar_middle_deg = 15;  ///< ground → pole: middle footholds round towards the robot [deg]
  double rise_1 = 0.3, rise_2 = 0.6, rise_3 = 1.0;  ///< share of the front edge's rise a done by the end of stages 1..3 [-]
  double transition_front_dz = 0.3;    ///< ground → pole: front footholds above the front attachments at the end of stage 1 [m]
  double transition_middle_dz = -0.16; ///< ground → pole: middle footholds above the middle attachments at the end of stage 3 [m]
  double transition_rear_dz = -0.03;   ///< ground → pole: rear footholds above the rear attachments at the end of stage 4 [m]
  double transition_rear_lift_deg = 45;  ///< ground → pole: the rear swing's step plane tilted from the pole normal towards up [deg]
  bool transition_front_replace = true;  ///< re-place the front feet onto the generatrices before the rear pair leaves the ground
  std::string until = "cycles"; ///< "cycles": pole.cycles; "rim": climb until the front edge nears the rim; "top": then onto the top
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
  double top_body6_x = 0.0, top_body6_z = 0.0, top_body6_deg = 90;  ///< body pose before the rear pair leaves the side (z = 0: no such move) [m, m, deg]
  double top_body_x = 0.0;           ///< final body centre X [m]
  double top_body_z = 0.2625;        ///< final body centre height [m] (paper 1.25 h0)
  double top_step_height = 0.05;     ///< apex of the onto-top steps [m]
  std::string start = "pole"; ///< "pole": start in the gallop stance on the pole
  double start_height = 0.6;  ///< start = pole: body centre height [m]
  std::int64_t cycles = 2;    ///< start = pole: climbing cycles (0 = hold only)
  double settle_time = 0.5;   ///< [s]
  double hold_time = 1.0;     ///< final hold [s]
  double friction_ground = 1.0, friction_pole_side = 1.0, friction_pole_top = 1.0;

  template <class V>
  void fields(V& v) {
    v("pole.radius", radius, "m", 0.05, 2.0, "r, pole radius");
    v("pole.height", height, "m", 0.2, 20, "h, pole height");
    v("pole.height_ratio", height_ratio, "-", 0, 40, "h / a: > 0 sets the pole height to height_ratio * robot.a (overrides pole.height)");
    v("pole.inset_m", inset_m, "m", 0.0, 0.2, "footholds lie this far inside the pole surface (squeeze)");
    v("pole.rim_margin_m", rim_margin_m, "m", 0.0, 0.5, "front feet stop this far below the top rim");
    v("pole.d", d, "m", 0.05, 2.0, "distance of the body centre from the pole axis on the pole");
    v("pole.h0", h0, "m", 0.05, 1.0, "height of the body's edges before the transition");
    v("pole.x_star", x_star, "m", 0.005, 0.5, "x*, half the nominal step");
    v("pole.stage_time", stage_time, "s", 0.05, 100, "t*, duration of a stage");
    v("pole.transition_stage_time", transition_stage_time, "s", 0, 100, "t* of the ground-to-pole stages (0: pole.stage_time)");
    v("pole.step_height", step_height, "m", 0.0, 0.5, "apex of the step cycle away from the surface");
    v("pole.wrap_front_deg", wrap_front_deg, "deg", -45, 45, "front footholds wrap this far round to the pole's far side");
    v("pole.wrap_rear_deg", wrap_rear_deg, "deg", -45, 45, "rear footholds wrap this far round to the pole's near side");
    v("pole.chord_window", chord_window, "-", 0.0, 0.45, "fraction of a swing at each end that only lifts off / sets down");
    v("pole.press_fraction", press_fraction, "-", 0.0, 0.3, "fraction of a swing spent releasing, and applying, the press");
    v("pole.middle_gap", middle_gap, "m", 0.0, 1.0, "middle feet land this far from the feet of the pair that moves next");
    v("pole.x_star_transition", x_star_transition, "m", 0.005, 0.5,
      "ground-to-pole x*: front feet x* behind, rear x* ahead of their attachments on the ground; the rear pair steps 2x* in stage 2");
    v("pole.foot_span", foot_span, "m", 0.02, 1.0, "lateral distance of each foot from its attachment on the ground");
    v("pole.ground_middle_ahead", ground_middle_ahead, "m", -0.3, 0.3,
      "middle feet ahead of their attachments in the ground stance (static stability while the front pair moves)");
    v("pole.transition_polar_deg", transition_polar_deg, "deg", -60, 80, "ground-to-pole: front footholds round towards the robot");
    v("pole.transition_polar_middle_deg", transition_polar_middle_deg, "deg", -60, 80,
      "ground-to-pole: middle footholds round towards the robot");
    v("pole.rise_1", rise_1, "-", 0, 1, "ground-to-pole: share of the front edge's rise a done by the end of stage 1");
    v("pole.rise_2", rise_2, "-", 0, 1, "ground-to-pole: share of the front edge's rise done by the end of stage 2");
    v("pole.rise_3", rise_3, "-", 0, 1, "ground-to-pole: share of the front edge's rise done by the end of stage 3");
    v("pole.transition_front_replace", transition_front_replace,
      "ground-to-pole: before the rear pair leaves the ground, re-place the front feet onto their climbing footholds");
    v("pole.transition_front_dz", transition_front_dz, "m", -0.5, 0.5,
      "ground-to-pole: front footholds this far above the front attachments at the end of stage 1");
    v("pole.transition_middle_dz", transition_middle_dz, "m", -0.5, 0.5,
      "ground-to-pole: middle footholds this far above the middle attachments at the end of stage 3");
    v("pole.transition_rear_lift_deg", transition_rear_lift_deg, "deg", 0, 90,
      "ground -> pole: the rear pair's step plane (e_n) tilted from the pole normal towards up, so the feet leave the ground upwards");
    v("pole.transition_rear_dz", transition_rear_dz, "m", -0.5, 0.5,
      "ground-to-pole: rear footholds this far above the rear attachments at the end of stage 4 (body vertical)");
    v("pole.until", until,
      "how far to climb: 'cycles' (pole.cycles cycles), 'rim' (as many cycles as pole.height allows: the front edge "
      "ends within 2 x* + x*_top of the rim), 'top' (then the seven stages onto the top disc)",
      {"cycles", "rim", "top"});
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
    v("pole.top_body6_x", top_body6_x, "m", -1, 1,
      "onto top: with top_body6_z > 0, before the rear pair leaves the side the body moves (six feet standing) to this centre X");
    v("pole.top_body6_z", top_body6_z, "m", 0, 2, "onto top: ... and this height above the top (0: no such move)");
    v("pole.top_body6_deg", top_body6_deg, "deg", 10, 90, "onto top: ... turned by this tau (90: horizontal)");
    v("pole.top_body_x", top_body_x, "m", -1, 1, "onto top: final body centre ahead of the axis");
    v("pole.top_body_z", top_body_z, "m", 0, 2, "onto top: final body centre height above the top");
    v("pole.top_step_height", top_step_height, "m", 0, 0.5, "onto top: apex of the steps");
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

/// Geometry of the manoeuvre in world coordinates.
struct PoleFrame {
  const RobotModel& robot;
  PoleParams p;
  double D;  ///< pole axis at world x = D [m]

  Eigen::Quaterniond vertical() const { return Eigen::Quaterniond(Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitY())); }
  BodyPose on_pole(double zc) const {
    BodyPose b;
    b.p = Eigen::Vector3d(D - p.d, 0, zc);
    b.q = vertical();
    return b;
  }
  /// Polar position of a leg's foothold on the pole, from the lateral generatrix,
  /// positive towards the robot: front feet wrap to the far side, rear feet to the
  /// near side (pole.wrap_front_deg, pole.wrap_rear_deg; 0 = the paper's opposite
  /// generatrices).  Wrapping turns part of the squeeze into the couple that holds
  /// the hanging body upright: upper normal forces pull it towards the pole, lower
  /// ones push it away.
  double polar(int leg) const {
    return leg >= 4 ? -p.wrap_front_deg * M_PI / 180 : leg <= 1 ? p.wrap_rear_deg * M_PI / 180 : 0.0;
  }
  Eigen::Vector3d normal(int leg) const { return normal_at(leg, polar(leg)); }
  Eigen::Vector3d normal_at(int leg, double polar_rad) const {
    return Eigen::Vector3d(-std::sin(polar_rad), robot.side[leg] * std::cos(polar_rad), 0);
  }
  /// Foot centre touching the pole side at height z and polar position `polar_rad`.
  Eigen::Vector3d side_point(int leg, double z, double polar_rad) const {
    return Eigen::Vector3d(D, 0, z) + (p.radius + robot.p.foot_radius) * normal_at(leg, polar_rad);
  }
  Eigen::Vector3d side_point(int leg, double z) const { return side_point(leg, z, polar(leg)); }
  /// Press for a leg standing on the pole side at (z, polar) while the body is at `body`:
  /// the surface point moved inside the pole so that its normal depth is the inset.
  /// The direction is shaped by the leg's compliance (Δ ∝ J Jᵀ n for equal joint
  /// gains): a blocked foot's servo error then pushes along the normal only, so
  /// the squeeze does not spend the friction budget on parasitic tangential force.
  Eigen::Vector3d side_press(int leg, double z, double polar_rad, const BodyPose& body) const {
    const Eigen::Vector3d surf = side_point(leg, z, polar_rad);
    const Eigen::Vector3d n_in = -normal_at(leg, polar_rad);  // into the pole, world
    const Eigen::Matrix3d R = body.q.toRotationMatrix();
    const Eigen::Vector3d rel = R.transpose() * (surf - body.p) - robot.body_p_attach[leg];
    const LegGeometry g = leg_geometry(robot, leg);
    const IkResult ik = leg_ik(g, rel, 0.0);
    if (ik.status != IkStatus::Ok) return p.inset_m * n_in;  // the run reports it unreachable
    const Eigen::Matrix3d J = R * leg_jacobian(g, ik.q);
    const Eigen::Vector3d dir = J * J.transpose() * n_in;
    return p.inset_m * dir / n_in.dot(dir);
  }
  Eigen::Vector3d side_press(int leg, double z, const BodyPose& body) const { return side_press(leg, z, polar(leg), body); }
  Eigen::Vector3d away(int leg) const { return normal(leg); }
  /// Height of a leg's attachment when the body (vertical) is at zc.
  double attach_z(int leg, double zc) const { return zc + robot.body_p_attach[leg].x(); }
};

/// Ground → pole body law (SPEC §6.2): the front edge rises vertically at η = d,
/// ζ_f = h0 + s, while the rear edge slides along the ground, η_r = d + sqrt(a² − s²),
/// ζ_r = h0.  Staged: over [t0, t0 + T) s goes from a·share0 to a·share1, λ-blended
/// (SPEC §4), so the body is at rest at every stage boundary.
BodyPose ground_to_pole_pose(const PoleFrame& f, double share) {
  const double a = f.robot.p.a, s = a * std::clamp(share, 0.0, 1.0), c = std::sqrt(std::max(0.0, a * a - s * s));
  const Eigen::Vector3d F(f.D - f.p.d, 0, f.p.h0 + s), R(f.D - f.p.d - c, 0, f.p.h0);
  BodyPose b;
  b.p = (F + R) / 2;
  b.q = Eigen::Quaterniond(Eigen::AngleAxisd(-std::atan2(s, c), Eigen::Vector3d::UnitY()));
  return b;
}
BodyPath ground_to_pole_path(const PoleFrame& f, double share0, double share1, double t0, double T) {
  auto pose = [=](double t) { return ground_to_pole_pose(f, share0 + (share1 - share0) * blend(t, t0, T).lambda); };
  const BodyPath moving = differentiated_path(pose);
  return [moving, pose, t0, T](double t) {
    if (t <= t0 || t >= t0 + T) return pose(t);  // at rest outside the stage
    return moving(t);
  };
}

}  // namespace

void declare_pole_climb(ParamSet& p) { declare_fields(p, PoleParams{}); }

void build_pole_climb(const ParamSet& ps, Model* m) {
  PoleParams pp = read_fields<PoleParams>(ps);
  const RobotModel& r = m->robot;
  if (pp.height_ratio > 0) pp.height = pp.height_ratio * r.p.a;
  const PoleFrame f{r, pp, pp.d + r.p.a / 2};
  if (pp.inset_m >= pp.radius) throw InputError("pole.inset_m must be smaller than pole.radius");
  if (pp.d - r.p.c / 2 <= pp.radius)
    throw InputError("pole.d = " + format_double(pp.d) + " m puts the body inside the pole (needs > pole.radius + robot.c/2 = " +
                     format_double(pp.radius + r.p.c / 2) + " m)");
  m->obstacles.push_back({"ground", ShapeKind::Ground, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), 0,
                          pp.friction_ground, pp.friction_ground});
  m->obstacles.push_back({"pole", ShapeKind::Cylinder, Eigen::Vector3d(f.D, 0, 0), Eigen::Vector3d(pp.radius, 0, pp.height),
                          0, pp.friction_pole_top, pp.friction_pole_side});
  const double xs = pp.x_star, dur = pp.stage_time;
  const double a = r.p.a;
  // Climbing stance: front and rear feet x* below their attachments, so that each end pair
  // ranges over [−x*, +x*] about its attachment during a cycle; middle level.
  auto gallop_offset = [&](int leg) { return leg >= 4 || leg <= 1 ? -xs : 0.0; };
  const bool from_ground = pp.start == "ground";
  const double zc0 = from_ground ? pp.h0 + a / 2 : pp.start_height;
  std::array<Eigen::Vector3d, kLegs> press, start;
  BodyPose body;
  if (from_ground) {
    // Gallop start stance on the ground: front feet x* behind, rear x* ahead of their attachments.
    body.p = Eigen::Vector3d(0, 0, pp.h0);
    for (int leg = 0; leg < kLegs; ++leg) {
      const double off = leg >= 4 ? -pp.x_star_transition : leg <= 1 ? pp.x_star_transition : pp.ground_middle_ahead;
      start[leg] = Eigen::Vector3d(r.body_p_attach[leg].x() + off, r.body_p_attach[leg].y() + r.side[leg] * pp.foot_span, r.p.foot_radius);
      press[leg].setZero();
    }
  } else {
    body = f.on_pole(zc0);
    for (int leg = 0; leg < kLegs; ++leg) {
      const double z = f.attach_z(leg, zc0) + gallop_offset(leg);
      press[leg] = f.side_press(leg, z, body);
      start[leg] = f.side_point(leg, z);
    }
    const double lowest = f.attach_z(0, zc0) + gallop_offset(0);
    if (lowest < 0.05) throw InputError("pole.start_height: the rear feet would stand below the ground");
  }
  const bool onto_top = pp.until == "top", to_rim = pp.until != "cycles";
  const double top_needed = to_rim ? zc0 + a / 2 + pp.x_star_top + 2 * xs
                                         : f.attach_z(4, zc0) + gallop_offset(4) + pp.cycles * 2 * xs + 2 * xs + pp.rim_margin_m;
  if (top_needed > pp.height)
    throw InputError("pole.height = " + format_double(pp.height) + " m (h/a = " + format_double(pp.height / a) +
                     ") is too short for the programme (pole.start, pole.until, pole.cycles): it needs at least " +
                     format_double(std::ceil(top_needed * 1000) / 1000) + " m (h/a = " +
                     format_double(std::ceil(top_needed / a * 1000) / 1000) + ")");

  ProgrammeBuilder b(body, start, press);
  if (pp.settle_time > 0) b.stage_path("settle", pp.settle_time, hold_pose(body), body, {});
  // A swing onto the pole side at height z, pressed for the body pose `at` (where it lands).
  auto onto_pole_at = [&](int leg, double z, double polar_rad, const BodyPose& at) {
    return ProgrammeBuilder::Swing{leg, f.side_point(leg, z, polar_rad), f.normal_at(leg, polar_rad), pp.step_height,
                                   false, f.side_press(leg, z, polar_rad, at), pp.chord_window, pp.press_fraction};
  };
  auto onto_pole = [&](int leg, double z, const BodyPose& at) { return onto_pole_at(leg, z, f.polar(leg), at); };
  auto step_pair = [&](const std::string& name, std::vector<int> legs, double dz) {
    std::vector<ProgrammeBuilder::Swing> sw;
    for (int leg : legs) sw.push_back(onto_pole(leg, b.chord_end(leg).z() + dz, b.body()));
    b.stage(name, dur, b.body(), sw);
  };
  if (from_ground) {
    // Ground → pole (SPEC §6.2): stages 1–4 under the body law of ground_to_pole_path,
    // staged: the front edge's rise s = a·share reaches a·rise_k at the end of stage k
    // (λ-blended, at rest at each stage boundary; defaults: 0.3a in stage 1, 0.6a by
    // the end of stage 2, vertical by the end of stage 3, still in stage 4), each
    // stage lasting pole.transition_stage_time.
    //
    // Deviation from the paper's footholds (measured, see configs/scenarios/pole_climb.toml):
    // the paper puts the feet at r_i(t_k) = (±x_f, 0, h0 + h_k) with h_1 = a − 5x*,
    // h_3 = a/2 − 4x*, h_4 = −3x*, i.e. 5x*, 4x* and 3x* below the front, middle and
    // rear attachments of the final vertical pose.  With our proportions these cannot
    // all be met: at the end of stage 1 the front foot is then far above its hip unless
    // x* ≳ 0.05 (the knee-up branch then turns the knee inboard and the front thighs
    // cross), h_4 = −3x* puts the rear feet so far below their hips that the rear
    // thighs reach the ground, and a low front foothold leaves a short lever between
    // the front and the middle feet (the couple m·g·d must come out of it while the
    // rear pair swings: slip).  So here:
    //  * each pair lands relative to its own attachment at the end of its landing
    //    stage (pole.transition_front_dz / _middle_dz / _rear_dz) — the front feet at
    //    the end of stage 1, the middle feet at the end of stage 3, the rear feet (end
    //    of stage 4, body vertical) directly in the climbing stance;
    //  * while the body is still low its leg planes are nearly vertical, and a plane
    //    through a hip and the pole's lateral generatrix cuts the pole: the stage-1
    //    front footholds sit round towards the robot (pole.transition_polar_deg), the
    //    middle ones too (pole.transition_polar_middle_deg; their push away from the
    //    pole is the right one for the lower supports);
    //  * near-side front feet would push the robot away from the pole when the rear
    //    pair leaves the ground, so once the body is vertical, and while the rear feet
    //    still stand on the ground, the front pair steps onto its climbing footholds on
    //    the generatrices (a second stage named ground_to_pole.4: a pair swings only
    //    while four feet stand, and the front pair can neither move in stage 3, when
    //    the middle pair swings, nor in stage 4 proper, when the rear pair does);
    //  * pair transfers named `climb` then bring the middle pair into the climbing stance.
    const double xt = pp.x_star_transition, dur = pp.transition_stage_time > 0 ? pp.transition_stage_time : pp.stage_time;
    double share = 0;
    auto rise_to = [&](double share1) {  // the body path of the next stage and its end pose
      const BodyPath path = ground_to_pole_path(f, share, share1, b.now(), dur);
      share = share1;
      return std::make_pair(path, ground_to_pole_pose(f, share1));
    };
    auto hip_z = [&](int leg, const BodyPose& at) { return (at.p + at.q * r.body_p_attach[leg]).z(); };
    const double pol = pp.transition_polar_deg * M_PI / 180;
    {
      const auto [path, end] = rise_to(pp.rise_1);
      b.stage_path("ground_to_pole.1", dur, path, end,
                   {onto_pole_at(4, hip_z(4, end) + pp.transition_front_dz, pol, end),
                    onto_pole_at(5, hip_z(5, end) + pp.transition_front_dz, pol, end)});
    }
    {
      const auto [path, end] = rise_to(pp.rise_2);
      std::vector<ProgrammeBuilder::Swing> rear;
      for (int leg : {0, 1})
        rear.push_back({leg, b.chord_end(leg) + Eigen::Vector3d(2 * xt, 0, 0), Eigen::Vector3d::UnitZ(), pp.step_height});
      b.stage_path("ground_to_pole.2", dur, path, end, rear);
    }
    const double pol3 = pp.transition_polar_middle_deg * M_PI / 180;
    {
      const auto [path, end] = rise_to(pp.rise_3);
      b.stage_path("ground_to_pole.3", dur, path, end,
                   {onto_pole_at(2, hip_z(2, end) + pp.transition_middle_dz, pol3, end),
                    onto_pole_at(3, hip_z(3, end) + pp.transition_middle_dz, pol3, end)});
    }
    const BodyPose vertical = f.on_pole(zc0);
    if (pp.transition_front_replace) {
      // The front feet onto their climbing footholds while the rear feet still stand on the ground.
      const double z = f.attach_z(4, zc0) + gallop_offset(4);
      b.stage("ground_to_pole.4", dur, b.body(), {onto_pole(4, z, b.body()), onto_pole(5, z, b.body())});
    }
    {
      const auto [path, end] = rise_to(1.0);
      std::vector<ProgrammeBuilder::Swing> rear;
      const double lift = pp.transition_rear_lift_deg * M_PI / 180;
      for (int leg : {0, 1}) {
        rear.push_back(onto_pole(leg, hip_z(leg, vertical) + pp.transition_rear_dz, vertical));
        rear.back().e_n = std::cos(lift) * rear.back().e_n + std::sin(lift) * Eigen::Vector3d::UnitZ();
      }
      b.stage_path("ground_to_pole.4", dur, path, vertical, rear);
    }
    // Pair transfers (up or round) bring the feet not yet there into the climbing stance.
    for (std::vector<int> pair : {std::vector<int>{4, 5}, std::vector<int>{2, 3}, std::vector<int>{0, 1}}) {
      const Eigen::Vector3d goal = f.side_point(pair[0], f.attach_z(pair[0], zc0) + gallop_offset(pair[0]));
      if ((b.chord_end(pair[0]) - goal).norm() > 1e-3)
        step_pair("climb", pair, f.attach_z(pair[0], zc0) + gallop_offset(pair[0]) - b.chord_end(pair[0]).z());
    }
  }
  double zc = zc0;
  // Middle pair to `gap` below the front feet (or above the rear feet): it takes over the
  // role of the pair that moves next, so the lever between upper and lower supports stays long.
  auto middle_to = [&](double z) { step_pair("climb", {2, 3}, z - b.chord_end(2).z()); };
  // Onto the top: the climb ends where the front edge reaches h − x*_top.
  const double xtop = pp.x_star_top, h = pp.height;
  const double zt = h - xtop - a / 2;  // ζ_C(t0) of the onto-top stages
  const std::int64_t cycles = to_rim ? std::int64_t(std::floor((zt - zc0) / (2 * xs) + 1e-9)) : pp.cycles;
  for (int k = 1; k <= cycles; ++k) {
    // middle_gap = 0: the middle pair steps x* twice, without seeking the next pair.
    if (pp.middle_gap > 0) middle_to(b.chord_end(4).z() - pp.middle_gap);
    else step_pair("climb", {2, 3}, xs);
    step_pair("climb", {4, 5}, 2 * xs);
    if (pp.middle_gap > 0) middle_to(b.chord_end(0).z() + pp.middle_gap);
    else step_pair("climb", {2, 3}, xs);
    step_pair("climb", {0, 1}, 2 * xs);
    zc += 2 * xs;
    b.stage("climb", dur, f.on_pole(zc), {});
  }
  if (onto_top) {
    // The last part of the climb: the body rises to ζ_C(t0) = h − x*_top − a/2, then the
    // feet re-arrange into the onto-top gallop stance on the generatrices.
    if (zt > zc + 1e-9) {
      zc = zt;
      b.stage("climb", dur, f.on_pole(zc), {});
    }
    const std::array<double, kLegs> z0 = {zt - a / 2 + xtop, zt - a / 2 + xtop, zt, zt, zt + a / 2 - xtop, zt + a / 2 - xtop};
    for (std::vector<int> pair : {std::vector<int>{4, 5}, std::vector<int>{2, 3}, std::vector<int>{0, 1}})
      if (pp.top_rearrange && std::fabs(b.chord_end(pair[0]).z() - z0[pair[0]]) > 1e-3)
        b.stage("climb", dur, b.body(), {onto_pole(pair[0], z0[pair[0]], b.body()), onto_pole(pair[1], z0[pair[1]], b.body())});
    // Stages 1–3 (SPEC §6.2; footholds: configs/scenarios/pole_climb.toml): the feet are
    // re-placed up the side while the body centre rises to h + pole.top_rise.
    const double tt = pp.top_stage_time > 0 ? pp.top_stage_time : dur;
    const double t0 = b.now();
    const BodyPose rim = f.on_pole(h + pp.top_rise);
    const BodyPath rise = blended_move(b.body(), rim, t0, 3 * tt);
    auto at = [&](double t) { BodyPose e = rise(t); e.v.setZero(); e.w.setZero(); return e; };
    auto side = [&](int leg, double z, double polar_deg, const BodyPose& when) {
      ProgrammeBuilder::Swing s = onto_pole_at(leg, h + z, polar_deg * M_PI / 180, when);
      s.height_m = pp.top_step_height;
      return s;
    };
    b.stage_path("onto_top.1", tt, rise, at(t0 + tt),
                 {side(4, -pp.rim_margin_m, pp.top_front_polar_deg, at(t0 + tt)),
                  side(5, -pp.rim_margin_m, pp.top_front_polar_deg, at(t0 + tt))});
    // Stages 2 and 3: the middle pair, then the rear pair (the paper's order); with
    // pole.top_rear_first the rear pair first, so that the middle pair — the upper support
    // while the front pair goes onto the top — can land high with the front and rear feet
    // standing far apart.
    auto pair_up = [&](const std::string& name, int first, double z, double polar_deg, const BodyPose& end) {
      b.stage_path(name, tt, rise, end, {side(first, z, polar_deg, end), side(first + 1, z, polar_deg, end)});
    };
    const int second = pp.top_rear_first ? 0 : 2, third = pp.top_rear_first ? 2 : 0;
    auto z_of = [&](int leg) { return leg == 0 ? pp.top_rear_z : pp.top_middle_z; };
    auto polar_of = [&](int leg) { return leg == 0 ? pp.top_rear_polar_deg : pp.top_middle_polar_deg; };
    pair_up("onto_top.2", second, z_of(second), polar_of(second), at(t0 + 2 * tt));
    pair_up("onto_top.3", third, z_of(third), polar_of(third), rim);
    // Stage 4: the body turns horizontal over the top, rotated by τ = (π/2) λ (SPEC §6.2;
    // λ so that it ends at rest), its centre on the quarter ellipse
    // X = −d cos τ + X4 sin τ, Z = z3 + (Z4 − z3) sin τ (the paper's: X4 = 0, Z4 − z3 = 0.67 h0);
    // the front feet go onto the top.
    const double d = pp.d, z3 = h + pp.top_rise, X4 = pp.top_turn_x, Z4 = h + pp.top_turn_z;
    // The body over the top: centre X ahead of the axis at height z, turned by τ from
    // vertical (long axis up) towards horizontal (τ = π/2).
    auto turned = [D = f.D](double X, double z, double tau) {  // by value: body paths outlive this function
      BodyPose e;
      e.p = Eigen::Vector3d(D + X, 0, z);
      e.q = Eigen::Quaterniond(Eigen::AngleAxisd(-(M_PI / 2 - tau), Eigen::Vector3d::UnitY()));
      return e;
    };
    auto turn_at = [=](double tau) {
      return turned(-d * std::cos(tau) + X4 * std::sin(tau), z3 + (Z4 - z3) * std::sin(tau), tau);
    };
    auto turn_path = [&](double tau0, double tau1) {  // τ from tau0 to tau1 over the next stage, λ-blended
      const double ts = b.now();
      return differentiated_path([=](double t) { return turn_at(tau0 + (tau1 - tau0) * blend(t, ts, tt).lambda); });
    };
    const Eigen::Vector3d up(0, 0, 1);
    // A step onto the top: from the side it leaves along the outward normal and up (so it
    // clears the rim), on the top straight up.
    auto on_top = [&](int leg, double x, double y) {
      const Eigen::Vector3d from = b.chord_end(leg);
      Eigen::Vector3d radial(from.x() - f.D, from.y(), 0);
      const bool on_side = from.z() < h - 1e-6 && radial.norm() > 1e-9;
      const Eigen::Vector3d e_n = on_side ? Eigen::Vector3d(up + radial.normalized()).normalized() : up;
      return ProgrammeBuilder::Swing{leg, Eigen::Vector3d(f.D + x, r.side[leg] * y, h + r.p.foot_radius), e_n,
                                     pp.top_step_height, false, Eigen::Vector3d::Zero(), pp.chord_window, pp.press_fraction};
    };
    // pole.top_turn_deg < 90: stage 4 ends with the body still pitched (the turn is
    // finished in stages 5–6); pole.top_turn_split > 0: the body first turns that share
    // with all six feet standing (a second stage of the same name), then the front pair swings.
    const double tau4 = pp.top_turn_deg * M_PI / 180, tau_a = tau4 * pp.top_turn_split;
    if (pp.top_turn_split > 0) b.stage_path("onto_top.4", tt, turn_path(0, tau_a), turn_at(tau_a), {});
    BodyPose level = turn_at(tau4);
    b.stage_path("onto_top.4", tt, turn_path(tau_a, tau4), level,
                 {on_top(4, pp.top_front_x, pp.top_front_y), on_top(5, pp.top_front_x, pp.top_front_y)});
    // Stage 5: the middle pair steps onto the top while the body moves to (top_body5_x,
    // top_body5_z) pitched by top_body5_deg (top_body5_z = 0: it stays where stage 4 left it).
    BodyPose mid5 = level;
    if (pp.top_body5_z > 0) mid5 = turned(pp.top_body5_x, h + pp.top_body5_z, pp.top_body5_deg * M_PI / 180);
    b.stage("onto_top.5", tt, mid5, {on_top(2, pp.top_middle5_x, pp.top_middle5_y), on_top(3, pp.top_middle5_x, pp.top_middle5_y)});
    level = mid5;
    if (pp.top_body6_z > 0) {
      // Six feet standing (front and middle on the top, rear on the side): the body moves over
      // the top before the rear pair lets go, so that the feet on the top carry it alone.
      level = turned(pp.top_body6_x, h + pp.top_body6_z, pp.top_body6_deg * M_PI / 180);
      b.stage("onto_top.6", tt, level, {});
    }
    BodyPose high = level;  // final: horizontal
    high.p = Eigen::Vector3d(f.D + pp.top_body_x, 0, h + pp.top_body_z);
    high.q = Eigen::Quaterniond::Identity();
    const double t5 = b.now();
    const BodyPath lift = blended_move(level, high, t5 + tt / 8, tt * 7 / 8);
    b.stage_path("onto_top.6", tt, [lift, level, t5, tt](double t) { return t < t5 + tt / 8 ? level : lift(t); }, high,
                 {on_top(0, pp.top_rear_x, pp.top_rear_y), on_top(1, pp.top_rear_x, pp.top_rear_y)});
    b.stage("onto_top.7", tt, high, {on_top(2, pp.top_middle_x, pp.top_middle_y), on_top(3, pp.top_middle_x, pp.top_middle_y)});
    zc = high.p.z();
  }
  if (pp.hold_time > 0) b.stage_path("hold", pp.hold_time, hold_pose(b.body()), b.body(), {});
  m->programme = std::move(b).build();

  const double stand_n = m->outcome.stand_force_n;
  const double goal_z = zc;
  const double top_z = pp.height;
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
