#pragma once
// The vertical convex corner (a house corner, SPEC §6.5) and its frame, shared by the corner
// stage elements (ground_to_corner, and gallop_climb through ClimbSurface).
//
// Frames: as the pole's (SPEC §2), the paper's frame has its origin at world (D, 0), ξ = y,
// η = D − x, ζ = z.  The corner's vertical edge lies on the bisector plane ξ = 0 pointing
// towards the approaching robot (heading −x); its two faces stand at ±θ/2 to the approach,
// so that their outward normals are (−sin(θ/2), ±cos(θ/2), 0).  The edge stands at
// η_e = x_f / tan(θ/2) (θ = 90°: η_e = x_f), so that the paper's footholds
// ((−1)^i x_f, 0, ζ) lie on the faces; x_f follows θ by CornerGeometry::span_per_deg.  On
// the corner the body is vertical, its long axis up, its belly towards the edge, its centre at
// η = d = η_e + c/2 + belly clearance.
#include <string>

#include "core/model/obstacles.hpp"
#include "core/model/robot.hpp"
#include "core/motion/programme.hpp"
#include "core/stages/climb_surface.hpp"

namespace hexclimb {

struct CornerGeometry {
  double angle_deg = 90;          ///< θ, interior angle of the dihedral [deg]
  double height = 2.0;            ///< H, height of the corner [m]
  double foot_span = 0.28;        ///< x_f at θ = 90° [m]
  /// x_f = foot_span + span_per_deg · (θ − 90°): the footholds move out on a wider corner and in on
  /// a narrower one, so that the hips keep their feet within reach and α off its stops [m/deg].
  double span_per_deg = 0.0;
  double inset_m = 0.018;         ///< depth of each foothold inside its face, along the face normal [m]
  double belly_clearance = 0.02;  ///< the belly's distance from the edge while on the corner [m]
  double h0 = 0.2;                ///< height of the body's edges on the ground [m]
  std::string step_plane = "lateral";  ///< swings on the faces: e_n "lateral" (the paper's Oξ) or the face "normal"
};

struct CornerFrame : ClimbSurface {
  CornerFrame(const RobotModel& robot_, const CornerGeometry& p_);
  const RobotModel& robot;
  CornerGeometry p;
  double theta;   ///< θ [rad]
  double x_f;     ///< the footholds' half-span across the bisector at this θ (span_per_deg) [m]
  double eta_e;   ///< the edge's η, x_f / tan(θ/2) [m]
  double d;       ///< the body centre's η on the corner [m]
  double D;       ///< the paper's origin at world x = D = d + a/2 (the body starts centred over the world origin) [m]

  Eigen::Quaterniond vertical() const { return Eigen::Quaterniond(Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitY())); }
  /// Outward normal of the face a leg stands on (left legs: the +y face).
  Eigen::Vector3d normal(int leg) const;
  /// The corner as an obstacle, with the friction of its faces and top.
  Obstacle obstacle(double friction_side, double friction_top) const;
  /// Press of a foot standing on its face at height z while the body is at `body`: depth
  /// inset along the normal, shaped (compliance_press) so that the servo error pushes
  /// the foot across the bisector (lateral, ∓y): the two faces' reactions then add up to a
  /// lateral squeeze, with the tangential share tan(θ/2) that the balance along the
  /// approach needs (SPEC §9), and no push along the approach.
  Eigen::Vector3d press(int leg, double z, const BodyPose& body) const;
  /// A press whose reaction on a blocked foot has the tangential share `ratio` (F_t / F_n):
  /// along n_in + ratio · t_in (t_in: in the face, horizontal, towards the edge).  0: along the
  /// normal (the pole's press: the foot itself needs no friction, its push along the approach
  /// must be carried elsewhere, by feet on the ground); tan(θ/2): across the bisector (press()).
  Eigen::Vector3d press_at_ratio(int leg, double z, const BodyPose& body, double ratio) const;
  /// In-face horizontal unit vector of a leg's face, pointing towards the edge.
  Eigen::Vector3d towards_edge(int leg) const;
  /// onto() with press_at_ratio (for footholds taken while feet still stand on the ground).
  ProgrammeBuilder::Swing onto_at_ratio(const PoleSwingParams& sw, int leg, double z, const BodyPose& at, double ratio) const;
  /// Lateral, away from the bisector.
  Eigen::Vector3d lateral(int leg) const { return Eigen::Vector3d(0, robot.side[leg], 0); }
  /// The step plane e_n of a swing on the faces: lateral (the paper's "ordinates parallel to
  /// Oξ"), or the face normal (step_plane = "normal": the foot leaves and lands square to the
  /// face, without dragging along it).
  Eigen::Vector3d step_plane(int leg) const { return p.step_plane == "normal" ? normal(leg) : lateral(leg); }

  // ClimbSurface
  BodyPose on_surface(double zc) const override;
  double attach_z(int leg, double zc) const override { return zc + robot.body_p_attach[leg].x(); }
  Eigen::Vector3d side_point(int leg, double z) const override;
  ProgrammeBuilder::Swing onto(const PoleSwingParams& sw, int leg, double z, const BodyPose& at) const override;
};

}  // namespace hexclimb
