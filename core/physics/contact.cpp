#include "core/physics/contact.hpp"

#include <cmath>

namespace hexclimb {

namespace {
/// The touch: the surface the foot is on (or its deepest one), its depth, the anchor at first
/// touch.  False (and the memory forgotten) when the ball does not reach a surface.
bool touch(const std::vector<Obstacle>& obstacles, const Eigen::Vector3d& centre, double radius, FootContact* c,
           Eigen::Vector3d* n_out, Eigen::Vector3d* r_C_out) {
  // The foot keeps the surface it is anchored to; otherwise it touches the deepest one.
  int best = -1;
  SurfaceQuery q{};
  if (c->active) {
    best = c->obstacle;
    q = query(obstacles[best], centre);
  } else {
    for (int k = 0; k < int(obstacles.size()); ++k) {
      SurfaceQuery qk = query(obstacles[k], centre);
      if (qk.distance < radius && (best < 0 || qk.distance < q.distance)) {
        best = k;
        q = qk;
      }
    }
  }
  c->slip_step_m = 0;
  c->sliding = false;
  const double delta = radius - q.distance;
  if (best < 0 || delta <= 0) {
    *c = FootContact{};
    return false;
  }
  const Eigen::Vector3d n = q.normal;
  const Eigen::Vector3d r_C = centre - radius * n;  // the ball's point towards the surface
  if (!c->active) {
    // First touch: the anchor is the surface point under the foot.
    c->active = true;
    c->obstacle = best;
    c->world_p_anchor = r_C + delta * n;
  }
  c->surface = q.surface;
  c->friction = friction_of(obstacles[best], q.surface);
  c->depth_m = delta;
  *n_out = n;
  *r_C_out = r_C;
  return true;
}
}  // namespace

void foot_contact(const ContactParams& p, const std::vector<Obstacle>& obstacles, const Eigen::Vector3d& centre,
                  const Eigen::Vector3d& v_C, double radius, FootContact* c) {
  Eigen::Vector3d n, r_C;
  if (!touch(obstacles, centre, radius, c, &n, &r_C)) return;
  const double delta = c->depth_m;

  const Eigen::Vector3d spring = c->world_p_anchor - r_C;
  const Eigen::Vector3d Fp = p.stiffness * spring - p.damping * delta * v_C;
  const double fn = Fp.dot(n);
  if (fn <= 0) {  // unilateral: no pull
    *c = FootContact{};
    return;
  }
  const Eigen::Vector3d N = fn * n;
  Eigen::Vector3d Ft = Fp - N;
  const double ft = Ft.norm();
  const double limit = c->friction * fn;
  if (ft >= limit && ft > 0) {
    Ft *= limit / ft;
    c->sliding = true;
    // Move the anchor so that the tangential spring alone sits on the cone.
    const Eigen::Vector3d spring_n = n * spring.dot(n);
    const Eigen::Vector3d new_anchor = r_C + spring_n + Ft / p.stiffness;
    c->slip_step_m = (new_anchor - c->world_p_anchor).norm();
    c->world_p_anchor = new_anchor;
  }
  c->normal_n = fn;
  c->tangential_n = Ft.norm();
  c->world_f = N + Ft;
  c->world_f_tangential = Ft;
  c->world_p_contact = r_C;
}

void foot_contact_linearise(const ContactParams& p, const std::vector<Obstacle>& obstacles,
                            const Eigen::Vector3d& centre, const Eigen::Vector3d& v_C, double radius,
                            FootContact* c, ContactLinear* lin) {
  Eigen::Vector3d n, r_C;
  *lin = ContactLinear{};
  if (!touch(obstacles, centre, radius, c, &n, &r_C)) return;
  lin->active = true;
  lin->p_force = r_C;
  lin->p_vel = centre;
  lin->n = n;
  lin->fp = p.stiffness * (c->world_p_anchor - r_C) - p.damping * c->depth_m * v_C;
  lin->b = p.damping * c->depth_m;
  lin->k_f = c->friction;
  c->world_p_contact = r_C;
}

void foot_contact_settle(const ContactParams& p, const Eigen::Vector3d& f, FootRegime regime, const Eigen::Vector3d& n,
                         FootContact* c) {
  if (!c->active) return;
  if (regime == FootRegime::Released) {
    *c = FootContact{};
    return;
  }
  const double fn = f.dot(n);
  const Eigen::Vector3d Ft = f - fn * n;
  if (regime == FootRegime::Sliding) {
    // As foot_contact: the tangential spring alone on the cone at r_C, where the step took the
    // spring (explicitly, at its start).  Placing it at the predicted r_C + h v_C+ instead made the
    // spring implicit for a sliding foot only: every one-step slide then carried the anchor along
    // with the foot's motion over the step and left the spring exactly on the cone, so the next
    // step's regime sat on the boundary; the feet chattered stick-slip and crept (the beam at
    // 0.5 ms: 955 slide onsets against 374-399 explicit, 2.5 cm of body drift; see docs/physics.md).
    c->sliding = true;
    const Eigen::Vector3d& r_C = c->world_p_contact;
    const Eigen::Vector3d new_anchor = r_C + n * (c->world_p_anchor - r_C).dot(n) + Ft / p.stiffness;
    c->slip_step_m = (new_anchor - c->world_p_anchor).norm();
    c->world_p_anchor = new_anchor;
  }
  c->normal_n = fn;
  c->tangential_n = Ft.norm();
  c->world_f = f;
  c->world_f_tangential = Ft;
}

}  // namespace hexclimb
