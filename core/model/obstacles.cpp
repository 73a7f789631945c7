#include "core/model/obstacles.hpp"

#include <algorithm>
#include <cmath>

namespace hexclimb {

const char* surface_name(SurfaceKind s) { return s == SurfaceKind::Top ? "top" : "side"; }

double friction_of(const Obstacle& o, SurfaceKind s) { return s == SurfaceKind::Top ? o.friction_top : o.friction_side; }

namespace {

SurfaceQuery query_cylinder(const Obstacle& o, const Eigen::Vector3d& p) {
  const double R = o.size.x(), H = o.size.z();
  const Eigen::Vector2d d(p.x() - o.centre.x(), p.y() - o.centre.y());
  const double r = d.norm();
  const Eigen::Vector2d radial = r > 1e-12 ? Eigen::Vector2d(d / r) : Eigen::Vector2d(1, 0);
  const double zc = o.centre.z() + H / 2;
  const double qr = r - R;                       // radial excess
  const double qz = std::fabs(p.z() - zc) - H / 2; // axial excess
  const double sz = p.z() >= zc ? 1.0 : -1.0;
  SurfaceQuery out;
  if (qr > 0 && qz > 0) {  // outside, nearest the rim circle
    const double n = std::hypot(qr, qz);
    out.distance = n;
    out.normal = Eigen::Vector3d(radial.x() * qr / n, radial.y() * qr / n, sz * qz / n);
    out.surface = sz > 0 ? SurfaceKind::Top : SurfaceKind::Side;
  } else if (qr > qz) {    // nearest the side (inside or outside)
    out.distance = qr > 0 ? qr : std::max(qr, qz);
    out.normal = Eigen::Vector3d(radial.x(), radial.y(), 0);
    out.surface = SurfaceKind::Side;
  } else {                 // nearest a cap
    out.distance = qz > 0 ? qz : std::max(qr, qz);
    out.normal = Eigen::Vector3d(0, 0, sz);
    out.surface = SurfaceKind::Top;  // the bottom cap sits on the ground; treat it as top material
  }
  return out;
}

SurfaceQuery query_box(const Obstacle& o, const Eigen::Vector3d& p) {
  const Eigen::Vector3d h = o.size / 2;
  const Eigen::Vector3d d = p - o.centre;
  const Eigen::Vector3d q = d.cwiseAbs() - h;
  SurfaceQuery out;
  const Eigen::Vector3d qpos = q.cwiseMax(0.0);
  const double outside = qpos.norm();
  if (outside > 0) {
    out.distance = outside;
    Eigen::Vector3d n;
    for (int k = 0; k < 3; ++k) n[k] = (d[k] >= 0 ? 1.0 : -1.0) * qpos[k];
    out.normal = n / outside;
  } else {
    int k;
    out.distance = q.maxCoeff(&k);
    out.normal = Eigen::Vector3d::Zero();
    out.normal[k] = d[k] >= 0 ? 1.0 : -1.0;
  }
  // Top when the upward component dominates the normal.
  out.surface = (out.normal.z() > 0.7071) ? SurfaceKind::Top : SurfaceKind::Side;
  return out;
}

SurfaceQuery query_corner(const Obstacle& o, const Eigen::Vector3d& p) {
  // Convex dihedral (house corner): solid = {n1·(p−e) ≤ 0, n2·(p−e) ≤ 0, z ≤ H} with face
  // normals at ±(π/2 − θ/2) from the heading (the edge points along the heading).  θ = π/2
  // keeps its own exact arithmetic (normals at ±45°).
  const double c = std::cos(o.heading_rad), s = std::sin(o.heading_rad);
  const bool right = o.dihedral_rad == M_PI / 2;
  const double phi = M_PI / 2 - o.dihedral_rad / 2;  // normal to heading
  const double cp = right ? std::sqrt(0.5) : std::cos(phi), sp = right ? std::sqrt(0.5) : std::sin(phi);
  const Eigen::Vector3d n1(cp * c - sp * s, cp * s + sp * c, 0);  // heading rotated +φ
  const Eigen::Vector3d n2(cp * c + sp * s, cp * s - sp * c, 0);  // heading rotated −φ
  const Eigen::Vector3d n3(0, 0, 1);
  const Eigen::Vector3d d = p - o.centre;
  const double d1 = n1.dot(d), d2 = n2.dot(d), d3 = d.z() - o.size.z();
  SurfaceQuery out;
  if (right) {
    // The three planes are mutually perpendicular: exact distance outside.
    const double e1 = std::max(d1, 0.0), e2 = std::max(d2, 0.0), e3 = std::max(d3, 0.0);
    const double outside = std::sqrt(e1 * e1 + e2 * e2 + e3 * e3);
    if (outside > 0) {
      out.distance = outside;
      out.normal = (e1 * n1 + e2 * n2 + e3 * n3) / outside;
    } else {
      out.distance = std::max({d1, d2, d3});
      out.normal = (out.distance == d3) ? n3 : (out.distance == d1 ? n1 : n2);
    }
  } else {
    // The solid is a wedge (2-D, horizontal) times {z ≤ H}: outside, the distance is
    // the hypotenuse of the wedge's and the top's (the top is perpendicular to both faces).
    // The 2-D wedge: the apex is nearest where the point lies in its polar cone (on the
    // outer side of both faces' perpendiculars through the edge), else the face with the
    // larger plane distance (its foot point then lies on that face).
    const Eigen::Vector3d h(c, s, 0);                               // heading, outward
    const Eigen::Vector3d f1 = (cp * n1 - h) / sp, f2 = (cp * n2 - h) / sp;  // along each face, into the solid
    const Eigen::Vector3d dh(d.x(), d.y(), 0);
    double e2d = 0;
    Eigen::Vector3d n2d = n1;
    if (d1 > 0 || d2 > 0) {
      if (f1.dot(dh) <= 0 && f2.dot(dh) <= 0) {
        e2d = dh.norm();
        n2d = dh / e2d;
      } else {
        e2d = std::max(d1, d2);
        n2d = d1 >= d2 ? n1 : n2;
      }
    }
    const double e3 = std::max(d3, 0.0);
    const double outside = std::sqrt(e2d * e2d + e3 * e3);
    if (outside > 0) {
      out.distance = outside;
      out.normal = (e2d * n2d + e3 * n3) / outside;
    } else {
      out.distance = std::max({d1, d2, d3});
      out.normal = (out.distance == d3) ? n3 : (out.distance == d1 ? n1 : n2);
    }
  }
  out.surface = out.normal.z() > 0.7071 ? SurfaceKind::Top : SurfaceKind::Side;
  return out;
}

}  // namespace

SurfaceQuery query(const Obstacle& o, const Eigen::Vector3d& p) {
  switch (o.kind) {
    case ShapeKind::Ground: return {p.z() - o.centre.z(), Eigen::Vector3d(0, 0, 1), SurfaceKind::Top};
    case ShapeKind::Cylinder: return query_cylinder(o, p);
    case ShapeKind::Box: return query_box(o, p);
    case ShapeKind::Corner: return query_corner(o, p);
  }
  return {1e9, Eigen::Vector3d(0, 0, 1), SurfaceKind::Top};
}

NearestSurface nearest_surface(const std::vector<Obstacle>& obstacles, const Eigen::Vector3d& p) {
  NearestSurface best;
  for (int k = 0; k < int(obstacles.size()); ++k) {
    const SurfaceQuery q = query(obstacles[std::size_t(k)], p);
    if (best.index < 0 || q.distance < best.q.distance) best = {k, q};
  }
  return best;
}

double segment_distance(const Obstacle& o, const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, double stop_above) {
  auto f = [&](double u) { return query(o, p0 + u * (p1 - p0)).distance; };
  if (o.kind == ShapeKind::Ground) return std::min(f(0), f(1));
  const double bound = f(0.5) - 0.5 * (p1 - p0).norm();
  if (bound > stop_above) return bound;
  // Signed distance of a convex set is convex along a line: golden-section search.
  const double g = 0.5 * (std::sqrt(5.0) - 1);
  double lo = 0, hi = 1;
  double x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo);
  double f1 = f(x1), f2 = f(x2);
  for (int it = 0; it < 24; ++it) {
    if (f1 < f2) {
      hi = x2; x2 = x1; f2 = f1; x1 = hi - g * (hi - lo); f1 = f(x1);
    } else {
      lo = x1; x1 = x2; f1 = f2; x2 = lo + g * (hi - lo); f2 = f(x2);
    }
  }
  return std::min({f1, f2, f(0), f(1)});
}

std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> feature_edges(const Obstacle& o) {
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> e;
  switch (o.kind) {
    case ShapeKind::Ground: break;
    case ShapeKind::Box: {
      const Eigen::Vector3d h = o.size / 2;
      for (int axis = 0; axis < 3; ++axis)
        for (int s1 : {-1, 1})
          for (int s2 : {-1, 1}) {
            Eigen::Vector3d a = o.centre, b = o.centre;
            const int u = (axis + 1) % 3, v = (axis + 2) % 3;
            a[axis] -= h[axis]; b[axis] += h[axis];
            a[u] += s1 * h[u]; b[u] += s1 * h[u];
            a[v] += s2 * h[v]; b[v] += s2 * h[v];
            e.emplace_back(a, b);
          }
      break;
    }
    case ShapeKind::Cylinder: {
      const int n = 24;
      const double R = o.size.x(), z = o.centre.z() + o.size.z();
      for (int k = 0; k < n; ++k) {
        const double a0 = 2 * M_PI * k / n, a1 = 2 * M_PI * (k + 1) / n;
        e.emplace_back(Eigen::Vector3d(o.centre.x() + R * std::cos(a0), o.centre.y() + R * std::sin(a0), z),
                       Eigen::Vector3d(o.centre.x() + R * std::cos(a1), o.centre.y() + R * std::sin(a1), z));
      }
      break;
    }
    case ShapeKind::Corner:
      e.emplace_back(o.centre, o.centre + Eigen::Vector3d(0, 0, o.size.z()));
      break;
  }
  return e;
}

}  // namespace hexclimb
