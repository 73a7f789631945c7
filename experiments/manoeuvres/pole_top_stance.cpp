// Final stance on a pole's top disc: the kinematic scan of pole_top_stance.hpp.
#include "experiments/manoeuvres/pole_top_stance.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

#include <Eigen/Geometry>

#include "core/kinematics/robot_points.hpp"
#include "core/physics/collision.hpp"

namespace hexclimb {

namespace {
constexpr double kTop = 1.0;  // the disc's height in the scan's world [m]; nothing depends on it
constexpr std::array<int, 3> kLeft = {1, 3, 5};  // left rear, middle, front (legs 2, 4, 6)

/// Signed distance of `p` inside the convex hull of `pts` (negative: outside) [m].
double hull_margin(std::vector<Eigen::Vector2d> pts, const Eigen::Vector2d& p) {
  std::sort(pts.begin(), pts.end(), [](const auto& a, const auto& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
  auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
  };
  std::vector<Eigen::Vector2d> h(2 * pts.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {  // Andrew's monotone chain, counter-clockwise
    while (k >= 2 && cross(h[k - 2], h[k - 1], pts[i]) <= 0) --k;
    h[k++] = pts[i];
  }
  for (std::size_t i = pts.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && cross(h[k - 2], h[k - 1], pts[i]) <= 0) --k;
    h[k++] = pts[i];
  }
  h.resize(k - 1);
  double m = 1e9;
  for (std::size_t i = 0; i < h.size(); ++i) {
    const Eigen::Vector2d e = h[(i + 1) % h.size()] - h[i];
    m = std::min(m, cross(h[i], h[(i + 1) % h.size()], p) / e.norm());
  }
  return m;
}

struct LegChoice {
  bool ok = false;
  double clearance = -1e9;
  std::string pair;
  Eigen::Vector2d foot = Eigen::Vector2d::Zero();
  Eigen::Vector3d q = Eigen::Vector3d::Zero();
};
}  // namespace

TopStance best_top_stance(const RobotModel& m, const TopStanceQuery& q) {
  const RobotParams& p = m.p;
  const double edge = q.edge_margin_m > 0 ? q.edge_margin_m : p.foot_radius;
  const double r_max = q.radius - edge;
  const std::vector<Obstacle> pole = {
      {"pole", ShapeKind::Cylinder, Eigen::Vector3d::Zero(), Eigen::Vector3d(q.radius, 0, kTop), 0, 1.0, 1.0}};
  // Every foothold of the grid: radius from r_max inwards in steps of step_m, polar angle all round.
  auto for_each_foothold = [&](auto&& visit) {
    for (double rr = r_max; rr > 0.02; rr -= q.step_m)
      for (double deg = 0; deg < 360 - 1e-9; deg += q.polar_step_deg)
        visit(Eigen::Vector2d(rr * std::cos(deg * M_PI / 180), rr * std::sin(deg * M_PI / 180)));
  };
  auto inside_stops = [&](const Eigen::Vector3d& a) {
    return a.x() >= p.alpha_min && a.x() <= p.alpha_max && a.y() >= p.beta_min && a.y() <= p.beta_max &&
           a.z() >= p.gamma_min && a.z() <= p.gamma_max;
  };
  // The other legs' links do not enter a single-leg clearance; park them anywhere.
  std::array<LegPoints, kLegs> legs{};
  auto place = [&](const BaseState& body, int leg, const Eigen::Vector2d& xy, Eigen::Vector3d* angles) {
    const Eigen::Vector3d world(xy.x(), xy.y(), kTop + p.foot_radius);
    const Eigen::Vector3d rel = body.world_q.conjugate() * (world - body.world_p) - m.body_p_attach[leg];
    const IkResult ik = leg_ik(leg_geometry(m, leg), rel, 0.0);
    if (ik.status != IkStatus::Ok || (q.within_stops && !inside_stops(ik.q))) return false;
    legs[leg] = leg_points(m, body, leg, ik.q, Eigen::Vector3d::Zero());
    if (angles) *angles = ik.q;
    return true;
  };

  TopStance best;
  std::array<LegChoice, 3> best_legs;
  const int nx = q.body_x_range > 0 ? int(std::lround(q.body_x_range / q.step_m)) : 0;
  const double z_lo = p.c / 2 + p.body_margin + q.step_m, z_hi = p.l1 + p.l2 + p.foot_radius;
  for (int ix = -nx; ix <= nx; ++ix)
    for (double bz = z_lo; bz <= z_hi + 1e-9; bz += q.step_m) {
      const BaseState body{Eigen::Vector3d(ix * q.step_m, 0, kTop + bz), Eigen::Quaterniond::Identity(),
                           Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
      std::array<LegChoice, 3> choice;
      double bound = 1e9;
      std::string bound_pair;
      for (int k = 0; k < 3; ++k) {
        const int leg = kLeft[k];
        for_each_foothold([&](const Eigen::Vector2d& xy) {
          Eigen::Vector3d angles;
          if (!place(body, leg, xy, &angles)) return;
          const auto hit = leg_closest_approach(m, body, legs, pole, leg + 1, false, 1.0);
          const double c = hit ? hit->distance_m : 1.0;
          if (!choice[k].ok || c > choice[k].clearance) choice[k] = {true, c, hit ? describe(*hit) : "", xy, angles};
        });
        if (!choice[k].ok) {
          bound = -1e9;
          break;
        }
        if (choice[k].clearance < bound) {
          bound = choice[k].clearance;
          bound_pair = choice[k].pair;
        }
      }
      if (bound <= -1e9 || bound <= best.bound_m) continue;
      best.found = true;
      best.bound_m = bound;
      best.bound_pair = bound_pair;
      best.body_x = body.world_p.x();
      best.body_z = bz;
      best_legs = choice;
    }
  if (!best.found) return best;

  // The full stance at the best bound: left footholds as found, right ones mirrored.
  const BaseState body{Eigen::Vector3d(best.body_x, 0, kTop + best.body_z), Eigen::Quaterniond::Identity(),
                       Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  auto place_pair = [&](int k, const Eigen::Vector2d& xy, Eigen::Vector3d* angles) {
    return place(body, kLeft[k], xy, angles) && place(body, kLeft[k] - 1, Eigen::Vector2d(xy.x(), -xy.y()), nullptr);
  };
  auto whole = [&] { return closest_approach(m, body, legs, pole, 1.0); };
  for (int k = 0; k < 3; ++k) place_pair(k, best_legs[k].foot, nullptr);
  auto hit = whole();
  // Legs against legs: re-choose each pair's footholds with the others standing (two rounds).
  for (int round = 0; round < 2 && hit && hit->distance_m < best.bound_m; ++round)
    for (int k = 0; k < 3; ++k) {
      LegChoice keep = best_legs[k];
      double c_keep = hit ? hit->distance_m : 1.0;
      for_each_foothold([&](const Eigen::Vector2d& xy) {
        Eigen::Vector3d angles;
        if (!place_pair(k, xy, &angles)) return;
        const auto h = whole();
        const double c = h ? h->distance_m : 1.0;
        if (c > c_keep) {
          c_keep = c;
          keep = {true, c, h ? describe(*h) : "", xy, angles};
        }
      });
      best_legs[k] = keep;
      place_pair(k, keep.foot, nullptr);
      hit = whole();
    }
  std::vector<Eigen::Vector2d> feet;
  for (int k = 0; k < 3; ++k) {
    best.foot[k] = best_legs[k].foot;
    best.alpha_deg[k] = best_legs[k].q.x() * 180 / M_PI;
    feet.push_back(best.foot[k]);
    feet.push_back(Eigen::Vector2d(best.foot[k].x(), -best.foot[k].y()));
  }
  best.clearance_m = hit ? hit->distance_m : 1.0;
  best.closest = hit ? describe(*hit) : "";
  best.support_margin_m = hull_margin(feet, Eigen::Vector2d(best.body_x, 0));
  return best;
}

}  // namespace hexclimb
