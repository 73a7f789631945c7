#include "core/physics/collision.hpp"

#include <algorithm>
#include <cmath>

namespace hexclimb {

double segment_segment_distance(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& q0,
                                const Eigen::Vector3d& q1) {
  // Closest points of two segments (Ericson, Real-Time Collision Detection §5.1.9).
  const Eigen::Vector3d d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  double s, t;
  if (a <= 1e-18 && e <= 1e-18) return r.norm();
  if (a <= 1e-18) {
    s = 0;
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= 1e-18) {
      t = 0;
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2), denom = a * e - b * b;
      s = denom > 1e-18 ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0) {
        t = 0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1) {
        t = 1;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  return ((p0 + s * d1) - (q0 + t * d2)).norm();
}

namespace {
struct Capsule {
  int leg;
  const char* link;
  Eigen::Vector3d a, b;
  double radius;
};

// Signed distance to the body box (in world coordinates).
double body_box_distance(const RobotModel& m, const BaseState& body, const Eigen::Vector3d& world_p) {
  const Eigen::Vector3d p = body.world_q.conjugate() * (world_p - body.world_p);
  const Eigen::Vector3d h(m.p.a / 2, m.p.b / 2, m.p.c / 2);
  const Eigen::Vector3d q = p.cwiseAbs() - h;
  return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
}

// Smallest box distance along a segment (convex along it: 17 samples), or a value above
// `skip_above` as soon as the 1-Lipschitz bound from the midpoint shows it stays there.
double segment_box_distance(const RobotModel& m, const BaseState& body, const Eigen::Vector3d& a,
                            const Eigen::Vector3d& b, double skip_above) {
  const double bound = body_box_distance(m, body, (a + b) / 2) - (b - a).norm() / 2;
  if (bound > skip_above) return bound;
  double best = 1e9;
  for (int s = 0; s <= 16; ++s) best = std::min(best, body_box_distance(m, body, a + (b - a) * (s / 16.0)));
  return best;
}
}  // namespace

namespace {
/// Which pairs to visit: all (leg = 0), or only those of one leg (1..6), with or without
/// its pairs against the other legs.
struct PairFilter {
  int leg = 0;
  bool other_legs = true;
  bool keep(int a) const { return leg == 0 || a == leg; }
  bool keep(int a, int b) const { return other_legs && (leg == 0 || a == leg || b == leg); }
};

/// Visits every link/obstacle, body/obstacle and leg/leg pair whose clearance
/// is below `cutoff` (read at each pair, so a visitor may lower it); the
/// visitor returns true to stop.  One enumeration serves the failure check
/// and the kinematic clearance report.
template <class Visit>
void scan_pairs(const RobotModel& m, const BaseState& body, const std::array<LegPoints, kLegs>& legs,
                const std::vector<Obstacle>& obstacles, const double& cutoff, Visit&& visit, PairFilter only = {}) {
  std::array<Capsule, 2 * kLegs> caps;
  for (int leg = 0; leg < kLegs; ++leg) {
    const LegPoints& lp = legs[leg];
    const Eigen::Vector3d shank = lp.world_p_foot - lp.world_p_knee;
    const double len = shank.norm();
    const double keep = len > m.p.foot_length ? (len - m.p.foot_length) / len : 0.0;
    caps[2 * leg] = {leg + 1, "thigh", lp.world_p_hip, lp.world_p_knee, m.p.thigh_radius};
    caps[2 * leg + 1] = {leg + 1, "shank", lp.world_p_knee, lp.world_p_knee + keep * shank, m.p.shank_radius};
  }
  // Links against obstacles.
  for (const Obstacle& o : obstacles)
    for (const Capsule& c : caps) {
      if (!only.keep(c.leg)) continue;
      const double d = segment_distance(o, c.a, c.b, cutoff + c.radius) - c.radius;
      if (d < cutoff && visit(CollisionHit{c.leg, c.link, o.name, d})) return;
    }
  // The body box against obstacles: its edges against the shape, the shape's edges against the box.
  const Eigen::Matrix3d R = body.world_q.toRotationMatrix();
  const Eigen::Vector3d h(m.p.a / 2, m.p.b / 2, m.p.c / 2);
  std::array<Eigen::Vector3d, 8> corner;
  for (int k = 0; k < 8; ++k)
    corner[k] = body.world_p + R * Eigen::Vector3d((k & 1 ? 1 : -1) * h.x(), (k & 2 ? 1 : -1) * h.y(), (k & 4 ? 1 : -1) * h.z());
  for (const Obstacle& o : obstacles) {
    if (only.leg != 0) break;
    for (int k = 0; k < 8; ++k)
      for (int bit : {1, 2, 4})
        if (!(k & bit)) {
          const double d = segment_distance(o, corner[k], corner[k | bit], cutoff + m.p.body_margin) - m.p.body_margin;
          if (d < cutoff && visit(CollisionHit{0, "body", o.name, d})) return;
        }
    for (const auto& [a, b] : feature_edges(o)) {
      const double d = segment_box_distance(m, body, a, b, cutoff + m.p.body_margin) - m.p.body_margin;
      if (d < cutoff && visit(CollisionHit{0, "body", o.name, d})) return;
    }
  }
  // Links against the body box (a leg cannot pass through the body).  A thigh starts at
  // its attachment on the body's side face, so its first hip_radius + thigh_radius
  // (the hip housing) is not checked against the body.
  for (std::size_t i = 0; i < caps.size(); ++i) {
    const Capsule& c = caps[i];
    if (!only.keep(c.leg)) continue;
    Eigen::Vector3d a = c.a;
    if (i % 2 == 0) {  // a thigh
      const Eigen::Vector3d d = c.b - c.a;
      const double len = d.norm(), skip = m.p.hip_radius + m.p.thigh_radius;
      if (len <= skip) continue;
      a = c.a + d * (skip / len);
    }
    const double d = segment_box_distance(m, body, a, c.b, cutoff + c.radius) - c.radius;
    if (d < cutoff && visit(CollisionHit{c.leg, c.link, "body", d})) return;
  }
  // Leg against leg (links of different legs).
  for (int i = 0; i < 2 * kLegs; ++i)
    for (int j = i + 1; j < 2 * kLegs; ++j) {
      if (caps[i].leg == caps[j].leg || !only.keep(caps[i].leg, caps[j].leg)) continue;
      const double d = segment_segment_distance(caps[i].a, caps[i].b, caps[j].a, caps[j].b) - caps[i].radius - caps[j].radius;
      if (d < cutoff && visit(CollisionHit{caps[i].leg, caps[i].link, "leg " + std::to_string(caps[j].leg) + " " + caps[j].link, d}))
        return;
    }
}
}  // namespace

std::optional<CollisionHit> find_collision(const RobotModel& m, const BaseState& body,
                                           const std::array<LegPoints, kLegs>& legs,
                                           const std::vector<Obstacle>& obstacles) {
  std::optional<CollisionHit> hit;
  const double cutoff = 0;
  scan_pairs(m, body, legs, obstacles, cutoff, [&](const CollisionHit& h) {
    hit = h;
    return true;  // the first forbidden contact is the failure
  });
  return hit;
}

namespace {
/// The pair with the smallest clearance below `below_m` among those `only` keeps.
std::optional<CollisionHit> closest_of(const RobotModel& m, const BaseState& body, const std::array<LegPoints, kLegs>& legs,
                                       const std::vector<Obstacle>& obstacles, double below_m, PairFilter only) {
  std::optional<CollisionHit> best;
  double cutoff = below_m;
  scan_pairs(
      m, body, legs, obstacles, cutoff,
      [&](const CollisionHit& h) {
        best = h;
        cutoff = h.distance_m;
        return false;
      },
      only);
  return best;
}
}  // namespace

std::optional<CollisionHit> closest_approach(const RobotModel& m, const BaseState& body,
                                             const std::array<LegPoints, kLegs>& legs,
                                             const std::vector<Obstacle>& obstacles, double below_m) {
  return closest_of(m, body, legs, obstacles, below_m, PairFilter{});
}

std::optional<CollisionHit> leg_closest_approach(const RobotModel& m, const BaseState& body,
                                                 const std::array<LegPoints, kLegs>& legs,
                                                 const std::vector<Obstacle>& obstacles, int leg, bool with_other_legs,
                                                 double below_m) {
  return closest_of(m, body, legs, obstacles, below_m, PairFilter{leg, with_other_legs});
}

std::string describe(const CollisionHit& hit) {
  return (hit.leg ? "leg " + std::to_string(hit.leg) + " " : std::string()) + hit.link + " - " + hit.other;
}

}  // namespace hexclimb
