#include "core/stages/tilt_descent.hpp"

#include "core/motion/step_cycle.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <vector>

#include <Eigen/Geometry>

#include "core/kinematics/leg.hpp"
#include "core/kinematics/robot_points.hpp"
#include "core/physics/collision.hpp"
#include "core/stages/held_leg.hpp"

namespace hexclimb {

namespace {

Eigen::Quaterniond yaw_pitch(double yaw, double pitch) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()));
}

double yaw_of(const Eigen::Quaterniond& q) {
  const Eigen::Matrix3d R = q.toRotationMatrix();
  return std::atan2(R(1, 0), R(0, 0));
}

}  // namespace

std::string append_tilt_descent(ProgrammeBuilder& b, const PoleFrame& f, const std::vector<Obstacle>& obstacles,
                                const TripodStance& stance, double h_ledge, const BodyPose& goal, const TiltDescentParams& p) {
  const RobotModel& r = f.robot;
  const double rho = r.p.foot_radius, R = f.p.radius, top = f.p.height, D = f.D;
  const double wall_x = D + R, ledge_x = wall_x + p.near_m, disc_r = R - p.rim_m;
  const double half_h = r.p.c / 2 + r.p.body_margin;  // the body's underside below its centre
  int n = 0;
  // A foothold on the pole's face (p.face) lies between the ledge top and the disc: its support's
  // normal points out of the face, every other foothold's up.
  auto on_face = [&](const Eigen::Vector3d& q) { return q.z() < top - 1e-6 && q.z() > h_ledge + rho + 1e-6; };
  auto normal_of = [&](const Eigen::Vector3d& q) {
    return on_face(q) ? Eigen::Vector3d(Eigen::Vector3d(q.x() - D, q.y(), 0).normalized()) : Eigen::Vector3d(Eigen::Vector3d::UnitZ());
  };
  // A foot leaving the pole's face leaves along the face's normal (its first swing's step plane, and
  // a chord window): a chord that starts along the face would drag the foot over it.
  auto leave_face = [&](ProgrammeBuilder::Swing& s, const Eigen::Vector3d& from) {
    s.e_n = normal_of(from);
    s.chord_window = 0.2;
  };
  auto swing = [&](int leg, const Eigen::Vector3d& to, double height, bool airborne) {
    ProgrammeBuilder::Swing s{leg, to, Eigen::Vector3d::UnitZ(), height, false, Eigen::Vector3d::Zero(), 0.0};
    s.airborne = airborne;
    return s;
  };

  // The turn on the disc: every foot turned round the vertical through the body centre (over the
  // axis), half a cycle ahead of the body; then the body, six feet standing.
  const BodyPose s0 = b.body();
  const double yaw0 = yaw_of(s0.q), turn = -yaw0;  // to heading +x
  const int turns = std::max(1, int(std::ceil(std::fabs(turn) * 180 / M_PI / p.turn_step_deg - 1e-9)));
  std::array<Eigen::Vector3d, kLegs> foot0;
  for (int leg = 0; leg < kLegs; ++leg) foot0[std::size_t(leg)] = b.chord_end(leg);
  auto turned_foot = [&](int leg, double t) {
    const Eigen::Vector3d d = foot0[std::size_t(leg)] - s0.p;
    return Eigen::Vector3d(s0.p + Eigen::AngleAxisd(t, Eigen::Vector3d::UnitZ()) * d);
  };
  auto turned_body = [&](double t) {
    BodyPose q = s0;
    q.q = Eigen::Quaterniond(Eigen::AngleAxisd(t, Eigen::Vector3d::UnitZ())) * s0.q;
    return q;
  };
  const int turn_order[kLegs] = {5, 0, 3, 4, 1, 2};  // left front, right rear, left middle, right front, left rear, right middle
  const double dt = turn / turns;
  for (int k = 1; k <= turns; ++k) {
    for (int leg : turn_order)
      b.stage("tilt.turn." + std::to_string(++n), p.stage_time, turned_body((k - 1) * dt),
              {swing(leg, turned_foot(leg, (k - 0.5) * dt), p.step_height, false)});
    b.stage("tilt.turn." + std::to_string(++n), p.stage_time, turned_body(k * dt), {});
  }
  for (int leg : turn_order) b.stage("tilt.turn." + std::to_string(++n), p.stage_time, turned_body(turn), {swing(leg, turned_foot(leg, turn), p.step_height, false)});

  n = 0;

  // The pitch: nose down by pitch_deg, shift_m towards the ledge, as low as the underside clears the rim.
  const double th = p.pitch_deg * M_PI / 180, front_x = r.body_p_attach[5].x();
  BodyPose p1 = turned_body(turn);
  p1.q = yaw_pitch(0, th);
  p1.p.x() = D + p.shift_m;
  p1.p.z() = top + p.rim_clear_m + (wall_x - p1.p.x()) * std::tan(th) + half_h / std::cos(th);
  // The line: still pitched, until the rear edge clears the rim with the front hips body_h over the
  // ledge top (never above where it starts, never so low that the underside meets the rim); then level.
  const double x2 = std::max(wall_x + p.rim_clear_m + r.p.a / 2 * std::cos(th) + half_h * std::sin(th),
                            wall_x + p.rear_beyond_m - r.body_p_attach[0].x() * std::cos(th));
  const double z2_bound = top + p.rim_clear_m + (wall_x - x2) * std::tan(th) + half_h / std::cos(th);
  // Where the line ends the rear hips stand rear_h over the ledge top (the rear feet reach it).
  const double z2 = std::max(z2_bound, std::min(p1.p.z(), h_ledge + p.rear_h - front_x * std::sin(th)));
  if (goal.p.x() <= x2)
    return "the ledge's turn point lies " + std::to_string(goal.p.x() - x2) + " m beyond the end of the pitched line";
  const std::vector<Eigen::Vector3d> path{p1.p, Eigen::Vector3d(x2, p1.p.y(), z2), goal.p};
  std::vector<double> at{0};
  for (std::size_t k = 1; k < path.size(); ++k) {
    const Eigen::Vector3d d = path[k] - path[k - 1];
    at.push_back(at.back() + std::max(d.head<2>().norm(), std::fabs(d.z())));
  }
  const double total = at.back();
  const int cycles = std::max(1, int(std::ceil(total / p.step_m - 1e-9)) + p.extra_cycles);
  auto body_at = [&](double lam) {
    BodyPose q = p1;
    const double s = std::clamp(lam, 0.0, 1.0) * total;
    const std::size_t k = s <= at[1] ? 1 : 2;
    const double u = (s - at[k - 1]) / (at[k] - at[k - 1]);
    q.p = path[k - 1] + u * (path[k] - path[k - 1]);
    q.q = yaw_pitch(0, k == 1 ? th : th * (1 - u));
    return q;
  };

  // The front feet stand folded under the body: they cross their hips' alpha axes in the air and are
  // carried forward (held below their hips) through the pitch, then land on the ledge.
  std::array<std::optional<Eigen::Vector3d>, kLegs> held;
  // A stage of the descent: the held legs stay held (not supporting) unless they swing in it.
  auto stage = [&](const std::string& name, double duration, const BodyPose& body, std::vector<ProgrammeBuilder::Swing> swings) {
    std::array<bool, kLegs> moving{};
    for (const auto& s : swings) moving[std::size_t(s.leg)] = true;
    for (int leg = 0; leg < kLegs; ++leg)
      if (held[std::size_t(leg)] && !moving[std::size_t(leg)]) swings.push_back(held_in_air(leg, *held[std::size_t(leg)]));
    b.stage(name, duration, body, swings);
    for (int leg = 0; leg < kLegs; ++leg)
      if (held[std::size_t(leg)] && !moving[std::size_t(leg)]) b.last_stage().non_supporting[std::size_t(leg)] = true;
  };
  // The supports: the ledge top, near_m in from its wall, and the disc, rim_m inside its rim; a grid
  // of candidate footholds on each.
  auto supported = [&](Eigen::Vector3d q) -> std::optional<Eigen::Vector3d> {
    if (q.x() >= ledge_x) q.z() = h_ledge + rho;
    else if (std::hypot(q.x() - D, q.y()) <= disc_r) q.z() = top + rho;
    else return std::nullopt;
    return q;
  };
  std::vector<Eigen::Vector3d> grid;
  for (double x = ledge_x; x <= ledge_x + 0.8 + 1e-9; x += 0.02)
    for (double y = -0.6; y <= 0.6 + 1e-9; y += 0.02) grid.push_back(*supported(Eigen::Vector3d(x, y, 0)));
  for (double rr = 0; rr <= disc_r + 1e-9; rr += 0.03)
    for (double a = 0; a < 360 - 1e-9; a += rr > 0 ? 10 : 360)
      grid.push_back(*supported(Eigen::Vector3d(D + rr * std::cos(a * M_PI / 180), rr * std::sin(a * M_PI / 180), 0)));
  // The pole's face above the ledge (p.face): points within face_half_deg of the direction to the
  // ledge, from face_above_m over the ledge top to face_below_m under the rim.
  if (p.face)
    for (double z = h_ledge + rho + p.face_above_m; z <= top - p.face_below_m + 1e-9; z += 0.03)
      for (double a = -p.face_half_deg; a <= p.face_half_deg + 1e-9; a += 5)
        grid.push_back(Eigen::Vector3d(D + (R + rho) * std::cos(a * M_PI / 180), (R + rho) * std::sin(a * M_PI / 180), z));
  const LegGeometry geo_left{r.p.l1, r.p.l2, +1}, geo_right{r.p.l1, r.p.l2, -1};
  // Which side of its hip's alpha axis a foot at q lies, for the body at `body` (+1 outboard, -1
  // inboard), or 0 where the leg cannot stand on it (reach, stops, too near the axis, a link
  // nearer than clear_m to an obstacle, the body or another leg).
  // In the air (`standing` false) only the reach, the stops and the clearances count.
  auto side_of = [&](int leg, const Eigen::Vector3d& q, const BodyPose& body, bool standing = true, double clear = -1) {
    const std::size_t i = std::size_t(leg);
    const Eigen::Vector3d rel = body.q.conjugate() * (q - body.p) - r.body_p_attach[i];
    const IkResult ik = leg_ik(r.side[i] > 0 ? geo_left : geo_right, rel, 0.0);
    if (ik.status != IkStatus::Ok || ik.reach_m > r.p.l1 + r.p.l2 - (standing ? p.reach_m : 0.0)) return 0;
    for (int j = 0; j < 3; ++j)
      if (ik.q[j] < r.joint_min[3 * i + std::size_t(j)] || ik.q[j] > r.joint_max[3 * i + std::size_t(j)]) return 0;
    const double hy = r.side[i] * rel.y();
    if (standing && (std::fabs(hy) < 0.02 || rel.head<2>().norm() < 0.05)) return 0;
    // Its links clear the obstacles, the body and the other legs (standing where they stand, held
    // where they are held) by clear_m.
    const BaseState base{body.p, body.q, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
    std::array<LegPoints, kLegs> legs;
    for (int other = 0; other < kLegs; ++other) {
      const std::size_t o = std::size_t(other);
      Eigen::Vector3d qo = ik.q;
      if (other != leg) {
        const Eigen::Vector3d target = held[o] ? *held[o] : Eigen::Vector3d(body.q.conjugate() * (b.chord_end(other) - body.p));
        qo = leg_ik(r.side[o] > 0 ? geo_left : geo_right, target - r.body_p_attach[o], 0.0, true).q;
      }
      legs[o] = leg_points(r, base, other, qo, Eigen::Vector3d::Zero());
    }
    if (leg_closest_approach(r, base, legs, obstacles, leg + 1, true, clear >= 0 ? clear : p.clear_m)) return 0;
    return hy >= 0 ? 1 : -1;
  };
  auto clear_of_feet = [&](int leg, const Eigen::Vector3d& q) {
    for (int other = 0; other < kLegs; ++other)
      if (other != leg && (b.chord_end(other) - q).head<2>().norm() < (p.face ? p.face_spacing_m : p.spacing_m)) return false;
    return true;
  };
  // A transfer: across the hip's alpha axis in the air first if the foot changes sides of it; a
  // step down moves out over its foothold first, then straight down.  Its swings, each a stage with
  // the body still: from the foot's place (or where it is held), to `to`.
  auto transfer_path = [&](int leg, const Eigen::Vector3d& to, const BodyPose& body) {
    const std::size_t i = std::size_t(leg);
    const Eigen::Vector3d from = b.chord_end(leg);
    const double up = std::max(from.z(), to.z()) + p.step_height;
    const Eigen::Vector3d rel_from = body.q.conjugate() * (from - body.p) - r.body_p_attach[i];
    const Eigen::Vector3d rel_to = body.q.conjugate() * (to - body.p) - r.body_p_attach[i];
    const double s_from = r.side[i] * rel_from.y(), s_to = r.side[i] * rel_to.y();
    std::vector<ProgrammeBuilder::Swing> out;
    if (s_from * s_to < 0 && !held[i]) {
      const Eigen::Matrix3d Rb = body.q.toRotationMatrix();
      for (double v : {std::copysign(0.03, s_from), std::copysign(0.03, s_to)}) {
        Eigen::Vector3d at_hip = body.p + Rb * (r.body_p_attach[i] + Eigen::Vector3d(0, r.side[i] * v, 0));
        at_hip += Rb.col(2) * ((up - at_hip.z()) / Rb(2, 2));
        out.push_back(swing(leg, at_hip, v == std::copysign(0.03, s_from) ? p.step_height : 0.0, true));
      }
    }
    if (on_face(to)) {
      // Onto the face: out over the point 4 cm off it, down to there, then in along its normal.
      const Eigen::Vector3d off = to + 0.04 * normal_of(to);
      out.push_back(swing(leg, Eigen::Vector3d(off.x(), off.y(), std::max(up, off.z())), held[i] || !out.empty() ? 0.0 : p.step_height, true));
      out.push_back(swing(leg, off, 0.0, true));
      out.push_back(swing(leg, to, 0.0, false));
      out.back().e_n = normal_of(to);
      return out;
    }
    const double z_now = out.empty() ? from.z() : out.back().target.z();
    if (to.z() < z_now - 0.01) {
      out.push_back(swing(leg, Eigen::Vector3d(to.x(), to.y(), std::max(up, z_now)), held[i] ? 0.0 : p.step_height, true));
      out.push_back(swing(leg, to, 0.0, false));
      return out;
    }
    const double rise = std::max(0.0, to.z() - z_now);
    ProgrammeBuilder::Swing s = swing(leg, to, rise + p.step_height, false);
    s.chord_window = 0.15;  // it meets the support along the normal (a chord motion at touch-down drags the foot)
    out.push_back(s);
    return out;
  };
  // A transfer off the face leaves it along its normal (leave_face).
  auto transfer_swings = [&](int leg, const Eigen::Vector3d& to, const BodyPose& body) {
    std::vector<ProgrammeBuilder::Swing> out = transfer_path(leg, to, body);
    if (on_face(b.chord_end(leg)) && !held[std::size_t(leg)]) leave_face(out.front(), b.chord_end(leg));
    return out;
  };
  // Whether the transfer's whole path is clear: each swing's step cycle (core/motion/step_cycle.hpp),
  // sampled every sixteenth of its time, within the reach and the stops, its links clear by clear_m.
  auto path_clear = [&](int leg, const Eigen::Vector3d& to, const BodyPose& body) {
    const std::size_t i = std::size_t(leg);
    Eigen::Vector3d a = held[i] ? Eigen::Vector3d(body.p + body.q * *held[i]) : b.chord_end(leg);
    for (const ProgrammeBuilder::Swing& s : transfer_swings(leg, to, body)) {
      StepCycle c{a, s.target, s.e_n, s.height_m};
      c.chord_window = s.chord_window;
      for (int k = 1; k < 16; ++k)
        if (side_of(leg, step_cycle(c, k / 16.0, 0.0, 1.0).p, body, false) == 0) return false;
      a = s.target;
    }
    return true;
  };
  auto transfer = [&](int leg, const Eigen::Vector3d& to, const BodyPose& body) {
    for (const ProgrammeBuilder::Swing& s : transfer_swings(leg, to, body)) stage("tilt." + std::to_string(++n), p.stage_time, body, {s});
    held[std::size_t(leg)].reset();
  };

  // A point given from a leg's hip (x along the body, y outboard, z up), in the body frame.
  auto from_hip = [&](int leg, const Eigen::Vector3d& v) {
    const std::size_t i = std::size_t(leg);
    return Eigen::Vector3d(r.body_p_attach[i] + Eigen::Vector3d(v.x(), r.side[i] * v.y(), v.z()));
  };
  // A leg swung through the air, the body still, to points given from its hip, each a stage (the
  // first lifts off), then held at the last.
  auto carry = [&](int leg, const BodyPose& body, const std::vector<Eigen::Vector3d>& via) {
    const std::size_t i = std::size_t(leg);
    for (std::size_t k = 0; k < via.size(); ++k) {
      const Eigen::Vector3d body_t = from_hip(leg, via[k]);
      ProgrammeBuilder::Swing s = swing(leg, body.p + body.q * body_t, k == 0 ? p.step_height : 0.0, true);
      if (k == 0 && !held[i] && on_face(b.chord_end(leg))) leave_face(s, b.chord_end(leg));
      stage("tilt." + std::to_string(++n), p.stage_time, body, {s});
      held[i] = body_t;
    }
  };
  // A leg lifted off its support and held beside its hip, hold_below_m under it (across its hip's
  // alpha axis first if it stands inboard); false (nothing appended) where a point it passes or is
  // held at is out of reach, past a stop or nearer than clear_m to an obstacle, the body or a leg.
  auto lift = [&](int leg, const BodyPose& body) {
    const std::size_t i = std::size_t(leg);
    const Eigen::Vector3d foot_b = body.q.conjugate() * (b.chord_end(leg) - body.p) - r.body_p_attach[i];
    const double below = std::max(-foot_b.z() - p.step_height, 0.15);
    std::vector<Eigen::Vector3d> via;
    if (r.side[i] * foot_b.y() < 0) via = {Eigen::Vector3d(0, -0.03, -below), Eigen::Vector3d(0, 0.03, -below)};
    via.push_back(Eigen::Vector3d(0, 0.08, -std::min(below, p.hold_below_m + 0.03)));
    for (const Eigen::Vector3d& v : via) {
      const Eigen::Vector3d at = body.p + body.q * from_hip(leg, v);
      if (side_of(leg, at, body, false) == 0) return false;
    }
    carry(leg, body, via);
    return true;
  };
  // Whether the feet standing besides `leg` hold the robot: its centre of mass (the body, and each
  // leg at the middle of hip and foot) lies p.support_margin_m inside their support polygon (horizontal).
  // A foot on the pole's face counts only with p.face_bears: it holds the body by friction alone,
  // on the press it stands with.
  auto supported_without = [&](int leg, const BodyPose& body) {
    Eigen::Vector2d com = r.p.body_mass * body.p.head<2>();
    double mass = r.p.body_mass;
    std::vector<Eigen::Vector2d> feet;
    for (int other = 0; other < kLegs; ++other) {
      const std::size_t o = std::size_t(other);
      const Eigen::Vector3d hip = body.p + body.q * r.body_p_attach[o];
      const Eigen::Vector3d foot = held[o] ? Eigen::Vector3d(body.p + body.q * *held[o]) : b.chord_end(other);
      const double m_leg = r.p.thigh_mass + r.p.shank_mass;
      com += m_leg * (hip + foot).head<2>() / 2;
      mass += m_leg;
      if (other != leg && !held[o] && (p.face_bears || !on_face(foot))) feet.push_back(foot.head<2>());
    }
    com /= mass;
    if (feet.size() < 3) return false;
    // Inside the convex hull by the margin: every hull edge (gift wrapping) has the point on its left.
    std::sort(feet.begin(), feet.end(), [](const auto& u, const auto& v) { return u.x() < v.x() || (u.x() == v.x() && u.y() < v.y()); });
    std::vector<Eigen::Vector2d> hull;
    auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& u, const Eigen::Vector2d& v) {
      return (u - o).x() * (v - o).y() - (u - o).y() * (v - o).x();
    };
    for (int pass = 0; pass < 2; ++pass) {
      const std::size_t start = hull.size();
      for (const auto& q : feet) {
        while (hull.size() >= start + 2 && cross(hull[hull.size() - 2], hull.back(), q) <= 0) hull.pop_back();
        hull.push_back(q);
      }
      hull.pop_back();
      std::reverse(feet.begin(), feet.end());
    }
    if (hull.size() < 3) return false;
    for (std::size_t k = 0; k < hull.size(); ++k) {
      const Eigen::Vector2d a = hull[k], e = hull[(k + 1) % hull.size()] - a;
      if ((e.x() * (com - a).y() - e.y() * (com - a).x()) / e.norm() < p.support_margin_m) return false;
    }
    return true;
  };
  // How far along the line (lam, up to `limit`) a foot at q can stand, on the side of its hip's alpha
  // axis it is on at lam = `from`; -1 where it cannot stand there.
  const double sub = 1.0 / (6.0 * cycles);
  // A foot placed with clear_m keeps standing while it clears by keep_clear_m.
  auto lasts = [&](int leg, const Eigen::Vector3d& q, double from, double limit) {
    const int s = side_of(leg, q, body_at(from), true, p.keep_clear_m);
    if (s == 0) return -1.0;
    double last = from;
    while (last < limit - 1e-9 && side_of(leg, q, body_at(last + sub), true, p.keep_clear_m) == s) last += sub;
    return last;
  };
  // Before the pitch, each standing foot moves (middle legs first) to the disc point where it stands
  // longest, from the faced pose through the pitch and on along the line (up to two cycles), unless
  // it already stands that long where it is.
  const BodyPose faced = b.body();
  for (int leg : {3, 2, 1, 0}) {
    auto through = [&](const Eigen::Vector3d& q) {
      const int s = side_of(leg, q, faced);
      return s != 0 && side_of(leg, q, p1) == s ? lasts(leg, q, 0.0, 2.0 / cycles) : -1.0;
    };
    const double here = through(b.chord_end(leg));
    std::optional<Eigen::Vector3d> best;
    double best_last = here;
    for (const auto& q : grid) {
      if (q.x() >= ledge_x || !clear_of_feet(leg, q)) continue;
      const double last = through(q);
      if (last > best_last + 1e-9) {
        best = q;
        best_last = last;
      }
    }
    if (best_last < 0) return "leg " + std::to_string(leg + 1) + " finds no foothold on the disc that it can stand on through the pitch";
    if (best) transfer(leg, *best, faced);
  }
  for (int leg : {5, 4}) {
    const std::size_t i = std::size_t(leg);
    const Eigen::Vector3d foot_b = faced.q.conjugate() * (b.chord_end(leg) - faced.p);
    const double below = r.body_p_attach[i].z() - foot_b.z() - p.step_height;
    // Beside the hip, 3 cm inboard, then 3 cm outboard (across the alpha axis there), then forward
    // and up to hold_below under the hip (clear of the ledge as the nose goes down, and of the
    // middle thigh).
    // Held: hold_below_m under the hip once pitched, but step_height over the ledge top at least.
    const Eigen::Vector3d ahead = r.body_p_attach[i] + Eigen::Vector3d(0.15, r.side[i] * 0.05, 0);
    const double hip_z = (p1.p + p1.q * ahead).z();
    const double w = (std::max(hip_z - p.hold_below_m, h_ledge + rho + p.hold_over_m) - hip_z) / std::cos(th);
    carry(leg, faced, {Eigen::Vector3d(0, -0.03, -below), Eigen::Vector3d(0, 0.03, -below),
                       Eigen::Vector3d(0.15, 0.05, std::clamp(w, -below, 0.05))});
  }
  stage("tilt.pitch", 2 * p.stage_time, p1, {});

  // A foot's place, for the body at lam, which it stands on from the body at `now` on: of the ledge's
  // points it can stand on (from now and a cycle later), the one nearest its tripod-stance place;
  // else, of the disc's, the one it can stand on longest as the body moves on (up to two cycles;
  // then nearest that place).
  auto place = [&](int leg, double lam, double now) -> std::optional<Eigen::Vector3d> {
    const BodyPose from = body_at(now), until = body_at(std::min(1.0, now + 1.0 / cycles));
    const Eigen::Vector2d nominal = body_at(lam).p.head<2>() + stance.body_p_foot[std::size_t(leg)].head<2>();
    // It stands there from now to a cycle later, on one side of its hip's alpha axis, and its swing
    // there is clear at its middle and over the foothold (step_height up).
    const Eigen::Vector3d cur = b.chord_end(leg);
    auto stands = [&](const Eigen::Vector3d& q) {
      const int s = side_of(leg, q, from);
      if (s == 0 || side_of(leg, q, until) != s) return false;
      const double up = std::max(cur.z(), q.z()) + p.step_height;
      const Eigen::Vector3d mid((cur.x() + q.x()) / 2, (cur.y() + q.y()) / 2, up);
      return side_of(leg, mid, from, false) != 0 && side_of(leg, Eigen::Vector3d(q.x(), q.y(), up), from, false) != 0 &&
             path_clear(leg, q, from);
    };
    if (const std::optional<Eigen::Vector3d> exact = supported(Eigen::Vector3d(nominal.x(), nominal.y(), 0));
        exact && exact->x() >= ledge_x && clear_of_feet(leg, *exact) && stands(*exact))
      return exact;
    std::vector<const Eigen::Vector3d*> ledge;
    for (const auto& q : grid)
      if (q.x() >= ledge_x) ledge.push_back(&q);
    std::sort(ledge.begin(), ledge.end(), [&](const Eigen::Vector3d* u, const Eigen::Vector3d* v) {
      return (u->head<2>() - nominal).squaredNorm() < (v->head<2>() - nominal).squaredNorm();
    });
    for (const Eigen::Vector3d* q : ledge)
      if (clear_of_feet(leg, *q) && stands(*q)) return *q;
    std::optional<Eigen::Vector3d> best;
    double best_last = -1, best_d = 0;
    for (const auto& q : grid) {
      if (q.x() >= ledge_x || !clear_of_feet(leg, q) || !stands(q)) continue;
      const double last = lasts(leg, q, std::min(1.0, now + 1.0 / cycles), std::min(1.0, now + 2.0 / cycles));
      const double d = (q.head<2>() - nominal).squaredNorm();
      if (last > best_last + 1e-9 || (std::fabs(last - best_last) <= 1e-9 && d < best_d)) {
        best = q;
        best_last = last;
        best_d = d;
      }
    }
    return best;
  };
  // The front feet land on the ledge, the body still.
  for (int leg : {5, 4})
    if (const std::optional<Eigen::Vector3d> to = place(leg, 0.5 / cycles, 0.0)) transfer(leg, *to, p1);
  const int order[kLegs] = {5, 4, 3, 2, 1, 0};  // front first, left before right
  for (int c = 0; c < cycles; ++c)
    for (int k = 0; k < kLegs; ++k) {
      const double l = double(6 * c + k + 1) / (6.0 * cycles), l0 = l - sub;
      // A standing foot that could not stand through the next move steps first (or is lifted).
      for (int other : order) {
        if (held[std::size_t(other)] || lasts(other, b.chord_end(other), l0, l) >= l - 1e-9) continue;
        // Where the others cannot hold the body without it, another foot that can step first steps
        // to its place, if the body is held without this one then (in the choices with the face).
        for (int helper : order) {
          if (!p.face || supported_without(other, body_at(l0))) break;
          if (helper == other || held[std::size_t(helper)] || !supported_without(helper, body_at(l0))) continue;
          const std::optional<Eigen::Vector3d> to = place(helper, std::min(1.0, l + 0.5 / cycles), l0);
          if (!to || (*to - b.chord_end(helper)).norm() < 1e-4 || lasts(helper, *to, l0, l) < l - 1e-9) continue;
          const ProgrammeBuilder before = b;
          const int n_before = n;
          transfer(helper, *to, body_at(l0));
          if (!supported_without(other, body_at(l0))) {
            b = before;
            n = n_before;
          }
        }
        if (!supported_without(other, body_at(l0)))
          return "at " + std::to_string(int(std::lround(100 * l0))) + " % of the descent leg " + std::to_string(other + 1) +
                 " cannot stand through the next move, and the other standing feet cannot hold the body while it steps "
                 "(its centre of mass leaves their support polygon)";
        if (const std::optional<Eigen::Vector3d> to = place(other, std::min(1.0, l + 0.5 / cycles), l0)) transfer(other, *to, body_at(l0));
        else if (!lift(other, body_at(l0)))
          return "at " + std::to_string(int(std::lround(100 * l0))) + " % of the descent leg " + std::to_string(other + 1) +
                 " cannot stand through the next move, finds no foothold it can stand on, and cannot be lifted clear of "
                 "the obstacles and the other legs";
      }
      const BodyPose body = body_at(l);
      stage("tilt." + std::to_string(++n), p.stage_time, body, {});
      const int leg = order[k];
      const std::optional<Eigen::Vector3d> to = place(leg, std::min(1.0, l + 0.5 / cycles), l);
      const double next = std::min(1.0, l + 1.0 / cycles);
      const bool stays = !held[std::size_t(leg)] && lasts(leg, b.chord_end(leg), l, next) >= next - 1e-9;
      // A foot that can stand where it is until its next turn steps only to a place step_m / 2 nearer
      // its stance place, and not while another leg is held (the support is short of a foot then).
      bool step = to && (*to - b.chord_end(leg)).norm() > 1e-4;
      // Nor where the others cannot hold the body while it swings.
      step = step && supported_without(leg, body);
      if (step && stays) {
        const Eigen::Vector2d nominal = body_at(std::min(1.0, l + 0.5 / cycles)).p.head<2>() + stance.body_p_foot[std::size_t(leg)].head<2>();
        const double gain = (b.chord_end(leg).head<2>() - nominal).norm() - (to->head<2>() - nominal).norm();
        step = gain >= p.step_m / 2 && std::none_of(held.begin(), held.end(), [](const auto& h) { return h.has_value(); });
      }
      if (step) transfer(leg, *to, body);
    }
  // The last places: every foot to its tripod foothold for the goal.
  for (int leg : order) {
    const std::optional<Eigen::Vector3d> to = place(leg, 1.0, 1.0);
    if (!to) return "leg " + std::to_string(leg + 1) + " finds no tripod foothold on the ledge that it reaches";
    if ((*to - b.chord_end(leg)).norm() > 1e-4) transfer(leg, *to, goal);
  }
  return "";
}

}  // namespace hexclimb
