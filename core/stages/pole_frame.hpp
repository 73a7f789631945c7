#pragma once
// The pole and its frame, shared by the pole stage elements (ground_to_pole, gallop_climb,
// onto_top; SPEC §6.2).
//
// Frames: the pole axis stands at world (D, 0); the paper's frame is
// ξ = y, η = D − x, ζ = z.  On the pole the body is vertical, its long axis up
// (body x → world z), its belly towards the pole (body z → world −x), its
// centre at distance d from the axis; feet stand on the two opposite
// generatrices ξ = ±x_f, η = 0 with x_f = r − inset, i.e. inside the surface:
// the servo error of each leg squeezes the pole (SPEC §6.2 "Why it holds").
#include "core/model/robot.hpp"
#include "core/motion/programme.hpp"
#include "core/stages/climb_surface.hpp"

namespace hexclimb {

/// The pole and how the robot stands on it.
struct PoleGeometry {
  double radius = 0.24;        ///< r [m]
  double height = 1.2;         ///< h [m]
  double inset_m = 0.015;      ///< footholds at x_f = r − inset [m]
  double rim_margin_m = 0.04;  ///< front feet stop this far below the rim [m]
  double d = 0.30;             ///< body centre to pole axis when on the pole [m]
  double h0 = 0.15;            ///< height of the body's edges on the ground [m]
  double wrap_front_deg = 0;   ///< front feet this far round to the pole's far side [deg]
  double wrap_rear_deg = 7;    ///< rear feet this far round to its near side [deg]
  double wrap_middle_deg = 0;  ///< middle feet this far round to its near side [deg]
};

/// Geometry of the pole manoeuvres in world coordinates.  How the foot steps on the pole
/// side: PoleSwingParams (core/stages/climb_surface.hpp).
struct PoleFrame : ClimbSurface {
  PoleFrame(const RobotModel& robot_, const PoleGeometry& p_, double D_) : robot(robot_), p(p_), D(D_) {}
  const RobotModel& robot;
  PoleGeometry p;
  double D;  ///< pole axis at world x = D [m]

  // ClimbSurface: the body on the pole, the feet on their generatrices (polar).
  BodyPose on_surface(double zc) const override { return on_pole(zc); }
  double attach_z(int leg, double zc) const override { return zc + robot.body_p_attach[leg].x(); }
  Eigen::Vector3d side_point(int leg, double z) const override { return side_point(leg, z, polar(leg)); }
  ProgrammeBuilder::Swing onto(const PoleSwingParams& sw, int leg, double z, const BodyPose& at) const override;

  Eigen::Quaterniond vertical() const { return Eigen::Quaterniond(Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitY())); }
  BodyPose on_pole(double zc) const {
    BodyPose b;
    b.p = Eigen::Vector3d(D - p.d, 0, zc);
    b.q = vertical();
    return b;
  }
  /// Polar position of a leg's foothold on the pole, from the lateral generatrix,
  /// positive towards the robot: front feet wrap to the far side, rear feet to the
  /// near side, middle feet as pole.wrap_middle_deg says (pole.wrap_front_deg, pole.wrap_rear_deg; 0 = the paper's opposite
  /// generatrices).  Wrapping turns part of the squeeze into the couple that holds
  /// the hanging body upright: upper normal forces pull it towards the pole, lower
  /// ones push it away.
  double polar(int leg) const {
    return (leg >= 4 ? -p.wrap_front_deg : leg <= 1 ? p.wrap_rear_deg : p.wrap_middle_deg) * M_PI / 180;
  }
  Eigen::Vector3d normal(int leg) const { return normal_at(leg, polar(leg)); }
  Eigen::Vector3d normal_at(int leg, double polar_rad) const {
    return Eigen::Vector3d(-std::sin(polar_rad), robot.side[leg] * std::cos(polar_rad), 0);
  }
  /// Foot centre touching the pole side at height z and polar position `polar_rad`.
  Eigen::Vector3d side_point(int leg, double z, double polar_rad) const {
    return Eigen::Vector3d(D, 0, z) + (p.radius + robot.p.foot_radius) * normal_at(leg, polar_rad);
  }
  /// Press for a leg standing on the pole side at (z, polar) while the body is at `body`:
  /// the surface point moved inside the pole so that its normal depth is the inset.
  /// The direction is shaped by the leg's compliance (Δ ∝ J Jᵀ n for equal joint
  /// gains): a blocked foot's servo error then pushes along the normal only, so
  /// the squeeze does not spend the friction budget on parasitic tangential force.
  Eigen::Vector3d side_press(int leg, double z, double polar_rad, const BodyPose& body) const;
  Eigen::Vector3d side_press(int leg, double z, const BodyPose& body) const { return side_press(leg, z, polar(leg), body); }
  /// The rigid motion turning the world by `tau` about the pole axis (anticlockwise seen from
  /// above), then raising it by dz.
  Eigen::Isometry3d about_axis(double tau, double dz = 0) const {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translate(Eigen::Vector3d(D, 0, dz));
    T.rotate(Eigen::AngleAxisd(tau, Eigen::Vector3d::UnitZ()));
    T.translate(Eigen::Vector3d(-D, 0, 0));
    return T;
  }
  /// on_pole(zc) carried round the axis by tau (the body centre at polar angle tau from the
  /// near side, its belly still towards the axis).
  BodyPose on_pole_at(double zc, double tau) const {
    const Eigen::Isometry3d T = about_axis(tau);
    BodyPose b = on_pole(zc);
    b.p = T * b.p;
    b.q = (Eigen::Quaterniond(T.linear()) * b.q).normalized();
    return b;
  }
  /// The polar position, in `polar`'s convention for `leg`, of a point beside the axis.
  double polar_of(int leg, const Eigen::Vector3d& p) const {
    return std::atan2(-(p.x() - D), robot.side[leg] * p.y());
  }
};

/// A swing onto the pole side at height z and polar position `polar_rad`, pressed for the
/// body pose `at` (where it lands).
ProgrammeBuilder::Swing onto_pole_at(const PoleFrame& f, const PoleSwingParams& sw, int leg, double z, double polar_rad,
                                     const BodyPose& at);
/// The same at the leg's own polar position (PoleFrame::polar).
ProgrammeBuilder::Swing onto_pole(const PoleFrame& f, const PoleSwingParams& sw, int leg, double z, const BodyPose& at);

}  // namespace hexclimb
