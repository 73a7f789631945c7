#include "core/stages/onto_top.hpp"
#include "core/stages/held_leg.hpp"

#include <array>
#include <cmath>
#include <optional>
#include <sstream>

#include "core/motion/blend.hpp"
#include "core/sim/params.hpp"

namespace hexclimb {

namespace {
// The body over the top: centre X ahead of the pole axis at height z, turned by τ from
// vertical (long axis up, belly towards the axis) towards horizontal (τ = π/2).
// With `yaw` ψ the body is first turned by ψ about its own normal (ψ = −90°: the long axis
// along the rim, the left legs up), so that τ rolls it about its long axis.
BodyPose turned_over(double D, double X, double z, double tau, double yaw = 0) {
  BodyPose e;
  e.p = Eigen::Vector3d(D + X, 0, z);
  e.q = Eigen::Quaterniond(Eigen::AngleAxisd(-(M_PI / 2 - tau), Eigen::Vector3d::UnitY()) *
                           Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
  return e;
}
// The step plane of a swing leaving `from`: on the pole's side along the outward normal (with
// `and_up`, and up, so that a step onto the top clears the rim), on the top straight up.
Eigen::Vector3d leave_direction(const PoleFrame& f, const Eigen::Vector3d& from, bool and_up) {
  const Eigen::Vector3d up(0, 0, 1);
  Eigen::Vector3d radial(from.x() - f.D, from.y(), 0);
  const bool on_side = from.z() < f.p.height - 1e-6 && radial.norm() > 1e-9;
  if (!on_side) return up;
  return and_up ? Eigen::Vector3d(up + radial.normalized()).normalized() : Eigen::Vector3d(radial.normalized());
}
// The body centre (X ahead of the axis, height z) turned by τ with the pole's rim point
// R = (−r, h) at body x = s below the belly (half thickness c/2) at the gap g.  With the long
// axis e_x = (sin τ, cos τ) and the back e_z = (−cos τ, sin τ) in (X, z):
// C = R − s e_x + (c/2 + g) e_z.
Eigen::Vector2d roll_centre(double r, double h, double half_c, double s, double g, double tau) {
  const double ex = std::sin(tau), ez = std::cos(tau);
  return Eigen::Vector2d(-r - s * ex - (half_c + g) * ez, h - s * ez + (half_c + g) * ex);
}
// A step onto the top disc at (x ahead of the axis, lateral y, mirrored for the right legs).
ProgrammeBuilder::Swing top_step(const PoleFrame& f, const PoleSwingParams& sw, int leg, const Eigen::Vector3d& from, double x,
                                 double y, double height) {
  return ProgrammeBuilder::Swing{leg, Eigen::Vector3d(f.D + x, f.robot.side[leg] * y, f.p.height + f.robot.p.foot_radius),
                                 leave_direction(f, from, true), height, false, Eigen::Vector3d::Zero(), sw.chord_window,
                                 sw.press_fraction};
}
// A step onto the rim's edge: the ball rests on the edge circle where the top foothold (x, y)
// would hang over it (|(x, y)| > r), touching it along the normal a ball just over the top's
// plane at (x, y) would have (the contact of SPEC §3 on the rim: the surface's nearest point is
// the edge, its normal tilted out of the vertical).
ProgrammeBuilder::Swing edge_step(const PoleFrame& f, const PoleSwingParams& sw, int leg, const Eigen::Vector3d& from, double x,
                                  double y, double height) {
  ProgrammeBuilder::Swing s = top_step(f, sw, leg, from, x, y, height);
  const double rho = f.robot.p.foot_radius;
  const Eigen::Vector2d radial = Eigen::Vector2d(x, f.robot.side[leg] * y).normalized();
  const Eigen::Vector3d edge(f.D + f.p.radius * radial.x(), f.p.radius * radial.y(), f.p.height);
  s.target = edge + rho * (s.target - edge).normalized();
  return s;
}
}  // namespace

double onto_top_start_z(const PoleFrame& f, const OntoTopParams& p) { return f.p.height - p.x_star_top - f.robot.p.a / 2; }

static double append_onto_top_plan(ProgrammeBuilder& b, const PoleFrame& f, const PoleSwingParams& sw, const OntoTopParams& p,
                            double stage_time) {
  const double h = f.p.height;
  // Where the body stands now, in the plan's coordinates (it starts vertical on the side).
  const Eigen::Vector3d c0 = b.body().p;
  double X = c0.x() - f.D, Z = c0.z() - h, tau_deg = 0, yaw_deg = 0;
  // Legs held off the support (tuck): their target in the body frame, carried with the body.
  std::array<std::optional<Eigen::Vector3d>, kLegs> tucked;
  bool searched_top = false;  // the first step onto the top has been given its search
  // '#' starts a comment that runs to the end of its line (the shipped plan explains its stages).
  std::string text;
  {
    std::stringstream lines(p.top_plan);
    std::string line;
    for (bool first = true; std::getline(lines, line); first = false) text += (first ? "" : "\n") + line.substr(0, line.find('#'));
  }
  std::stringstream all(text);
  std::string item;
  int n = 0;
  while (std::getline(all, item, ';')) {
    std::stringstream in(item);
    std::string word;
    if (!(in >> word)) continue;  // empty item (a trailing ';')
    ++n;
    const std::string where = "pole.top_plan: stage " + std::to_string(n) + " ('" + item + "'): ";
    auto number = [&](const char* what) {
      double x;
      if (!(in >> x)) throw InputError(where + "expected a number for " + what + " after '" + word + "'");
      return x;
    };
    double duration = stage_time, lift = p.top_step_height, X1 = X, Z1 = Z, deg1 = tau_deg, yaw1 = yaw_deg;
    bool rolled = false;
    double s1 = 0, g1 = 0;
    enum class To { Top, Edge, Side, Tuck };
    struct Step { int leg; To to; double u, v, w; };
    std::vector<Step> steps;
    do {
      if (word == "body") {
        X1 = number("X");
        Z1 = number("Z");
        deg1 = number("the turn in deg");
        if (deg1 < 0 || deg1 > 90) throw InputError(where + "the turn must lie in 0..90 deg");
      } else if (word == "roll") {
        s1 = number("s");
        g1 = number("the gap");
        deg1 = number("the turn in deg");
        if (deg1 < 0 || deg1 > 90) throw InputError(where + "the turn must lie in 0..90 deg");
        if (g1 <= 0) throw InputError(where + "the gap under the belly must be > 0 m");
        rolled = true;
      } else if (word == "yaw") {
        yaw1 = number("the yaw in deg");
        if (std::fabs(yaw1) > 90) throw InputError(where + "the yaw must lie in -90..90 deg");
      } else if (word == "time") {
        duration = number("the duration");
        if (duration <= 0) throw InputError(where + "the duration must be > 0 s");
      } else if (word == "lift") {
        lift = number("the step height");
      } else if (word == "top" || word == "edge" || word == "side") {
        std::string legs;
        if (!(in >> legs) || legs.empty() || legs.size() > 2)
          throw InputError(where + "expected one leg or a pair (e.g. 5 or 56) after '" + word + "'");
        const bool side = word == "side";
        const double u = number(side ? "z" : "x"), v = number(side ? "the polar angle" : "y");
        if (word == "edge" && !(std::hypot(u, v) > f.p.radius))
          throw InputError(where + "an edge foothold (x, y) must lie beyond the rim: |(x, y)| = " + format_double(std::hypot(u, v)) +
                           " m, pole.radius = " + format_double(f.p.radius) + " m (on the disc, use 'top')");
        for (char c : legs) {
          if (c < '1' || c > '6') throw InputError(where + "legs are numbered 1..6, got '" + legs + "'");
          steps.push_back({c - '1', side ? To::Side : word == "top" ? To::Top : To::Edge, u, v, 0});
        }
      } else if (word == "tuck") {
        std::string legs;
        if (!(in >> legs) || legs.empty() || legs.size() > 2)
          throw InputError(where + "expected one leg or a pair (e.g. 5 or 56) after 'tuck'");
        const double bx = number("x"), by = number("y"), bz = number("z");
        for (char c : legs) {
          if (c < '1' || c > '6') throw InputError(where + "legs are numbered 1..6, got '" + legs + "'");
          steps.push_back({c - '1', To::Tuck, bx, by, bz});
        }
      } else {
        throw InputError(where + "unknown word '" + word + "' (expected body, roll, yaw, top, edge, side, tuck, time or lift)");
      }
    } while (in >> word);
    if (steps.size() > 2 || (steps.size() == 2 && steps[0].leg / 2 != steps[1].leg / 2))
      throw InputError(where + "at most one pair (1 2, 3 4 or 5 6) swings in a stage");
    // roll s g DEG: the rim point R (nearest the robot) at body x = s, the gap g under the belly
    // (roll_centre), (s, g, τ) moving linearly in λ from where the body is, so no point of the
    // belly comes nearer the rim than the smaller gap.
    const double r = f.p.radius, half_c = f.robot.p.c / 2;
    if (rolled) {
      const Eigen::Vector2d c = roll_centre(r, h, half_c, s1, g1, deg1 * M_PI / 180);
      X1 = c.x();
      Z1 = c.y() - h;
    }
    const BodyPose to = turned_over(f.D, X1, h + Z1, deg1 * M_PI / 180, yaw1 * M_PI / 180);
    std::vector<ProgrammeBuilder::Swing> swings;
    std::array<bool, kLegs> stepping{};
    for (const Step& st : steps) {
      stepping[st.leg] = true;
      ProgrammeBuilder::Swing s;
      if (st.to == To::Tuck) {
        // Off the support, to a point of the body frame (offset from its hip, y outward): it
        // leaves along the support's normal and is then held there, carried with the body.
        const Eigen::Vector3d body_t = f.robot.body_p_attach[st.leg] + Eigen::Vector3d(st.u, f.robot.side[st.leg] * st.v, st.w);
        const Eigen::Vector3d e_n = leave_direction(f, b.chord_end(st.leg), false);
        s = ProgrammeBuilder::Swing{st.leg, to.p + to.q * body_t, e_n, lift, false, Eigen::Vector3d::Zero(), sw.chord_window,
                                    sw.press_fraction};
        s.airborne = true;
        tucked[st.leg] = body_t;
      } else if (st.to == To::Top) {
        s = top_step(f, sw, st.leg, b.chord_end(st.leg), st.u, st.v, lift);
      } else if (st.to == To::Edge) {
        s = edge_step(f, sw, st.leg, b.chord_end(st.leg), st.u, st.v, lift);
      } else {
        s = onto_pole_at(f, sw, st.leg, h + st.u, st.v * M_PI / 180, to);
        s.height_m = lift;
        // From the top down onto the side: the step plane tilts up (between the side's normal
        // and the vertical), so the foot leaves the disc and clears the rim instead of being
        // dragged across the top towards the edge along the side's horizontal normal.
        if (!tucked[st.leg] && b.chord_end(st.leg).z() > h - 1e-6) s.e_n = (s.e_n + Eigen::Vector3d::UnitZ()).normalized();
      }
      swings.push_back(s);
    }
    // Tucked legs that do not step now stay held in the body frame, off the support.
    std::array<bool, kLegs> held{};
    for (int leg = 0; leg < kLegs; ++leg) {
      if (!tucked[leg]) continue;
      if (stepping[leg]) {
        bool tucks_again = false;
        for (const Step& st : steps) tucks_again |= st.leg == leg && st.to == To::Tuck;
        if (!tucks_again) tucked[leg].reset();
        continue;
      }
      swings.push_back(held_in_air(leg, *tucked[leg]));
      held[leg] = true;
    }
    const std::string name = "onto_top." + std::to_string(n);
    if (rolled) {
      // Where the body stands now, in the roll's coordinates.
      const double tau0 = tau_deg * M_PI / 180;
      const Eigen::Vector2d rc(-r - X, -Z);  // R − C
      const double s0 = rc.x() * std::sin(tau0) + rc.y() * std::cos(tau0);
      const double g0 = -(-rc.x() * std::cos(tau0) + rc.y() * std::sin(tau0)) - half_c;
      if (yaw1 != yaw_deg) throw InputError(where + "a roll keeps the yaw (turn it in a body stage)");
      const double ts = b.now(), tau1 = deg1 * M_PI / 180, D = f.D, hh = h, psi = yaw1 * M_PI / 180;
      BodyPath path = differentiated_path([=](double t) {
        const double l = blend(t, ts, duration).lambda, tau = tau0 + (tau1 - tau0) * l;
        const Eigen::Vector2d c = roll_centre(r, hh, half_c, s0 + (s1 - s0) * l, g0 + (g1 - g0) * l, tau);
        return turned_over(D, c.x(), c.y(), tau, psi);
      });
      b.stage_path(name, duration, path, to, swings);
    } else if (X1 != X || Z1 != Z || deg1 != tau_deg || yaw1 != yaw_deg)
      b.stage_path(name, duration, blended_move(b.body(), to, b.now(), duration), to, swings);
    else
      b.stage(name, duration, b.body(), swings);
    for (int leg = 0; leg < kLegs; ++leg)
      if (held[leg]) b.last_stage().non_supporting[leg] = true;
    // The first step onto the top searches for it (pole.top_search_m): the robot knows the top's height from its
    // map and its own only from leg odometry, which sinks with the stance feet's creep on the side (the
    // body 12 mm below its programme at the rim after a 3a climb); the gap the landing finds is
    // odometry's error and moves every foothold with it (FootLatch::shift), where snapping the one foot
    // onto the disc would strain the feet on the side by the gap.  Only the first: the later landings
    // come after the climb's drift is known, and near the rim (legs 1, 3, 5 in onto_top.129-131) a
    // search's press into the disc read as odometry error rocked the body by 3 cm.
    if (p.top_search_m > 0 && !searched_top)
      for (const Step& st : steps)
        if (st.to == To::Top) {
          StepCycle& c = b.last_stage().legs[st.leg].swing;
          c.search_m = p.top_search_m;
          c.search_dir = -Eigen::Vector3d::UnitZ();
          searched_top = true;
        }
    X = X1;
    Z = Z1;
    tau_deg = deg1;
    yaw_deg = yaw1;
  }
  if (n == 0) throw InputError("pole.top_plan: no stages");
  return b.body().p.z();
}

double append_onto_top(ProgrammeBuilder& b, const PoleFrame& f, const PoleSwingParams& sw, const OntoTopParams& p,
                       double stage_time, double zc) {
  const double a = f.robot.p.a, dur = stage_time;
  const double xtop = p.x_star_top, h = f.p.height;
  const double zt = onto_top_start_z(f, p);  // ζ_C(t0) of the onto-top stages
  // The last part of the climb: the body rises to ζ_C(t0) = h − x*_top − a/2, then the
  // feet re-arrange into the onto-top gallop stance on the generatrices.
  if (zt > zc + 1e-9) {
    zc = zt;
    b.stage("climb", dur, f.on_pole(zc), {});
  }
  const std::array<double, kLegs> z0 = {zt - a / 2 + xtop, zt - a / 2 + xtop, zt, zt, zt + a / 2 - xtop, zt + a / 2 - xtop};
  for (std::vector<int> pair : {std::vector<int>{4, 5}, std::vector<int>{2, 3}, std::vector<int>{0, 1}})
    if (p.top_rearrange && std::fabs(b.chord_end(pair[0]).z() - z0[pair[0]]) > 1e-3)
      b.stage("climb", dur, b.body(), {onto_pole(f, sw, pair[0], z0[pair[0]], b.body()), onto_pole(f, sw, pair[1], z0[pair[1]], b.body())});
  if (!p.top_plan.empty()) return append_onto_top_plan(b, f, sw, p, p.top_stage_time > 0 ? p.top_stage_time : dur);
  // Stages 1–3 (SPEC §6.2; footholds: configs/scenarios/pole_climb.toml): the feet are
  // re-placed up the side while the body centre rises to h + pole.top_rise.
  const double tt = p.top_stage_time > 0 ? p.top_stage_time : dur;
  const double t0 = b.now();
  const BodyPose rim = f.on_pole(h + p.top_rise);
  const BodyPath rise = blended_move(b.body(), rim, t0, 3 * tt);
  auto at = [&](double t) { BodyPose e = rise(t); e.v.setZero(); e.w.setZero(); return e; };
  auto side = [&](int leg, double z, double polar_deg, const BodyPose& when) {
    ProgrammeBuilder::Swing s = onto_pole_at(f, sw, leg, h + z, polar_deg * M_PI / 180, when);
    s.height_m = p.top_step_height;
    return s;
  };
  b.stage_path("onto_top.1", tt, rise, at(t0 + tt),
               {side(4, -f.p.rim_margin_m, p.top_front_polar_deg, at(t0 + tt)),
                side(5, -f.p.rim_margin_m, p.top_front_polar_deg, at(t0 + tt))});
  // Stages 2 and 3: the middle pair, then the rear pair (the paper's order); with
  // pole.top_rear_first the rear pair first, so that the middle pair — the upper support
  // while the front pair goes onto the top — can land high with the front and rear feet
  // standing far apart.
  auto pair_up = [&](const std::string& name, int first, double z, double polar_deg, const BodyPose& end) {
    b.stage_path(name, tt, rise, end, {side(first, z, polar_deg, end), side(first + 1, z, polar_deg, end)});
  };
  const int second = p.top_rear_first ? 0 : 2, third = p.top_rear_first ? 2 : 0;
  auto z_of = [&](int leg) { return leg == 0 ? p.top_rear_z : p.top_middle_z; };
  auto polar_of = [&](int leg) { return leg == 0 ? p.top_rear_polar_deg : p.top_middle_polar_deg; };
  pair_up("onto_top.2", second, z_of(second), polar_of(second), at(t0 + 2 * tt));
  pair_up("onto_top.3", third, z_of(third), polar_of(third), rim);
  // Stage 4: the body turns horizontal over the top, rotated by τ = (π/2) λ (SPEC §6.2;
  // λ so that it ends at rest), its centre on the quarter ellipse
  // X = −d cos τ + X4 sin τ, Z = z3 + (Z4 − z3) sin τ (the paper's: X4 = 0, Z4 − z3 = 0.67 h0);
  // the front feet go onto the top.
  const double d = f.p.d, z3 = h + p.top_rise, X4 = p.top_turn_x, Z4 = h + p.top_turn_z;
  // The body over the top: centre X ahead of the axis at height z, turned by τ from
  // vertical (long axis up) towards horizontal (τ = π/2).
  auto turned = [D = f.D](double X, double z, double tau) { return turned_over(D, X, z, tau); };
  // pole.top_turn_law = roll: the belly rolls over the rim at a gap (roll_centre), with s and
  // g linear in τ from the vertical pose at the end
  // of stage 3 (s = −top_rise, g = d − r − c/2) to the horizontal one (C at X = top_roll_x,
  // g = top_roll_gap).  No point of the body then comes nearer the rim than the gap.
  const bool roll = p.top_turn_law == "roll";
  const double r = f.p.radius, half_c = f.robot.p.c / 2;
  const double s0 = -p.top_rise, s1 = -r - p.top_roll_x, g0 = d - r - half_c, g1 = p.top_roll_gap;
  auto turn_at = [=](double tau) {
    if (!roll) return turned(-d * std::cos(tau) + X4 * std::sin(tau), z3 + (Z4 - z3) * std::sin(tau), tau);
    const double u = tau / (M_PI / 2), s = s0 + (s1 - s0) * u, g = g0 + (g1 - g0) * u;
    const Eigen::Vector2d c = roll_centre(r, h, half_c, s, g, tau);
    return turned(c.x(), c.y(), tau);
  };
  auto turn_path = [&](double tau0, double tau1) {  // τ from tau0 to tau1 over the next stage, λ-blended
    const double ts = b.now();
    return differentiated_path([=](double t) { return turn_at(tau0 + (tau1 - tau0) * blend(t, ts, tt).lambda); });
  };
  auto on_top = [&](int leg, double x, double y) { return top_step(f, sw, leg, b.chord_end(leg), x, y, p.top_step_height); };
  // pole.top_turn_deg < 90: stage 4 ends with the body still pitched (the turn is
  // finished in stages 5–6); pole.top_turn_split > 0: the body first turns that share
  // with all six feet standing (a second stage of the same name), then the front pair swings.
  const double tau4 = p.top_turn_deg * M_PI / 180, tau_a = tau4 * p.top_turn_split;
  if (p.top_turn_split > 0) b.stage_path("onto_top.4", tt, turn_path(0, tau_a), turn_at(tau_a), {});
  BodyPose level = turn_at(tau4);
  b.stage_path("onto_top.4", tt, turn_path(tau_a, tau4), level,
               {on_top(4, p.top_front_x, p.top_front_y), on_top(5, p.top_front_x, p.top_front_y)});
  // Stage 5: the middle pair steps onto the top while the body moves to (top_body5_x,
  // top_body5_z) pitched by top_body5_deg (top_body5_z = 0: it stays where stage 4 left it).
  // With the roll law every later move turns on along it, from the τ reached so far to the
  // stage's own (a move happens where that τ is larger); otherwise straight to the pose.
  double tau_now = tau4;
  auto move = [&](const std::string& name, double X, double z, double deg, bool wanted,
                  std::vector<ProgrammeBuilder::Swing> swings) {
    const double tau = deg * M_PI / 180;
    if (roll) {
      if (tau > tau_now + 1e-9) {
        level = turn_at(tau);
        b.stage_path(name, tt, turn_path(tau_now, tau), level, std::move(swings));
        tau_now = tau;
      } else if (!swings.empty()) {
        b.stage(name, tt, level, std::move(swings));
      }
      return;
    }
    if (wanted) level = turned(X, h + z, tau);
    if (wanted || !swings.empty()) b.stage(name, tt, level, std::move(swings));
  };
  // Six feet standing (front on the top, middle and rear on the side): the body moves over
  // the rim before the middle pair lets go.
  move("onto_top.5", p.top_body45_x, p.top_body45_z, p.top_body45_deg, p.top_body45_z > 0, {});
  move("onto_top.5", p.top_body5_x, p.top_body5_z, p.top_body5_deg, p.top_body5_z > 0,
       {on_top(2, p.top_middle5_x, p.top_middle5_y), on_top(3, p.top_middle5_x, p.top_middle5_y)});
  // Six feet standing (front and middle on the top, rear on the side): the body moves over
  // the top before the rear pair lets go, so that the feet on the top carry it alone.
  move("onto_top.6", p.top_body6_x, p.top_body6_z, p.top_body6_deg, p.top_body6_z > 0, {});
  BodyPose high = level;  // final: horizontal
  high.p = Eigen::Vector3d(f.D + p.top_body_x, 0, h + p.top_body_z);
  high.q = Eigen::Quaterniond::Identity();
  const double t5 = b.now();
  const BodyPath lift = blended_move(level, high, t5 + tt / 8, tt * 7 / 8);
  b.stage_path("onto_top.6", tt, [lift, level, t5, tt](double t) { return t < t5 + tt / 8 ? level : lift(t); }, high,
               {on_top(0, p.top_rear_x, p.top_rear_y), on_top(1, p.top_rear_x, p.top_rear_y)});
  b.stage("onto_top.7", tt, high, {on_top(2, p.top_middle_x, p.top_middle_y), on_top(3, p.top_middle_x, p.top_middle_y)});
  return high.p.z();
}

}  // namespace hexclimb
