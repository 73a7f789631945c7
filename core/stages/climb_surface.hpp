#pragma once
// A vertical support the gallop climb runs on (core/stages/gallop_climb.hpp): the pole's side
// (core/stages/pole_frame.hpp) or the two faces of a vertical corner
// (core/stages/corner_frame.hpp).  The climb needs only this much of it: where the vertical
// body stands at a height, where each leg's foothold is at a height, and the swing onto it
// (with the press that makes the squeeze).
#include <array>

#include <Eigen/Core>

#include "core/model/robot.hpp"
#include "core/motion/programme.hpp"

namespace hexclimb {

/// How a foot steps on a vertical support.
struct PoleSwingParams {
  double step_height = 0.05;    ///< apex of the step cycle, away from the surface [m]
  double chord_window = 0.2;    ///< part of a swing at each end spent lifting off / setting down only [-]
  double press_fraction = 0.2;  ///< part of a swing for releasing and for applying the press, each [-]
};

struct ClimbSurface {
  virtual ~ClimbSurface() = default;
  /// The body vertical on the support, its long axis up, its centre at height zc.
  virtual BodyPose on_surface(double zc) const = 0;
  /// Height of a leg's attachment when the body (vertical) is at zc [m].
  virtual double attach_z(int leg, double zc) const = 0;
  /// Foot centre touching the support at a leg's own foothold line, at height z [m].
  virtual Eigen::Vector3d side_point(int leg, double z) const = 0;
  /// A swing of `leg` onto its foothold line at height z, pressed for the body pose `at`.
  virtual ProgrammeBuilder::Swing onto(const PoleSwingParams& sw, int leg, double z, const BodyPose& at) const = 0;
};

/// The gallop start stance on the ground in front of a vertical support, shared by the ground →
/// pole and ground → corner transitions: body horizontal at height h0 over the world origin,
/// front feet x* behind, rear x* ahead of their attachments, middle feet `middle_ahead` ahead,
/// each `foot_span` out from its attachment, the foot centres one foot radius above the ground.
struct GroundStance {
  BodyPose body;
  std::array<Eigen::Vector3d, kLegs> feet;  ///< world [m]
};
GroundStance gallop_ground_stance(const RobotModel& r, double h0, double x_star, double foot_span, double middle_ahead);

/// The press of a foot standing at the surface point `surf` (normal inward `n_in`): the target
/// moved so that its depth along n_in is `inset`, along J Jᵀ·dir (J the leg's Jacobian at that
/// stance, `body` the body pose).  For equal joint gains the leg's Cartesian stiffness is
/// ∝ (J Jᵀ)⁻¹, so a blocked foot's servo error then pushes along `dir`: dir = n_in squeezes
/// along the normal only.  Unreachable: inset · n_in (the run reports it unreachable).
Eigen::Vector3d compliance_press(const RobotModel& robot, int leg, const Eigen::Vector3d& surf, const Eigen::Vector3d& n_in,
                                 const Eigen::Vector3d& dir, double inset, const BodyPose& body);

}  // namespace hexclimb
