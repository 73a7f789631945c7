#pragma once
// Analytic obstacles with exact signed distance and outward normal (SPEC §3).
// All are placed in the world frame (z up).  Each obstacle has a friction
// coefficient per surface kind (its top, its sides).
#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace hexclimb {

enum class ShapeKind { Ground, Cylinder, Box, Corner };

/// Which face of an obstacle a point is nearest to (selects the friction).
enum class SurfaceKind { Top, Side };

struct Obstacle {
  std::string name;       ///< e.g. "ground", "pole" — used in events and friction keys
  ShapeKind kind;
  Eigen::Vector3d centre; ///< Ground: a point of the plane; Cylinder: base centre;
                          ///< Box: centre; Corner: foot of the vertical edge [m]
  Eigen::Vector3d size;   ///< Box: full lengths (x, y, z); Cylinder: (radius, -, height);
                          ///< Corner: (-, -, height) [m]
  double heading_rad = 0; ///< Corner: direction the edge points to (bisector, outward), world yaw
  double friction_top;    ///< Coulomb k_f on the top face (ground: the plane) [-]
  double friction_side;   ///< k_f on the side faces [-]
  /// Corner: interior (dihedral) angle θ of the solid between its two faces, in (0, π);
  /// the faces stand at ±θ/2 to the bisector, their outward normals at ±(π/2 − θ/2) to the
  /// heading.  π/2: a house corner [rad]
  double dihedral_rad = M_PI / 2;
};

struct SurfaceQuery {
  double distance;         ///< signed distance (negative inside) [m]
  Eigen::Vector3d normal;  ///< outward unit normal at the nearest surface point
  SurfaceKind surface;
};

SurfaceQuery query(const Obstacle& o, const Eigen::Vector3d& p);

/// The obstacle whose surface lies nearest to p (the first of equals) and its query;
/// index −1 when there is none.
struct NearestSurface {
  int index = -1;
  SurfaceQuery q{};
};
NearestSurface nearest_surface(const std::vector<Obstacle>& obstacles, const Eigen::Vector3d& p);
double friction_of(const Obstacle& o, SurfaceKind s);
const char* surface_name(SurfaceKind s);

/// Smallest signed distance from the segment [p0, p1] to the obstacle (convex
/// shapes: minimised along the segment).  When the distance is certainly above
/// `stop_above` (a signed distance is 1-Lipschitz, so it is at least the
/// midpoint's minus half the length), that lower bound is returned instead:
/// callers that only compare with `stop_above` get the same answer, cheaply.
double segment_distance(const Obstacle& o, const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                        double stop_above = INFINITY);

/// Representative edges of an obstacle that could poke into a body without any
/// of the body's own edges touching it (box edges, the cylinder's top rim, the
/// corner's edge).  Ground has none.
std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> feature_edges(const Obstacle& o);

}  // namespace hexclimb
