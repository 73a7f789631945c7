#include "core/stages/pole_frame.hpp"

#include "core/kinematics/robot_points.hpp"

namespace hexclimb {

Eigen::Vector3d compliance_press(const RobotModel& robot, int leg, const Eigen::Vector3d& surf, const Eigen::Vector3d& n_in,
                                 const Eigen::Vector3d& dir, double inset, const BodyPose& body) {
  const Eigen::Matrix3d R = body.q.toRotationMatrix();
  const Eigen::Vector3d rel = R.transpose() * (surf - body.p) - robot.body_p_attach[leg];
  const LegGeometry g = leg_geometry(robot, leg);
  const IkResult ik = leg_ik(g, rel, 0.0);
  if (ik.status != IkStatus::Ok) return inset * n_in;  // the run reports it unreachable
  const Eigen::Matrix3d J = R * leg_jacobian(g, ik.q);
  const Eigen::Vector3d shaped = J * J.transpose() * dir;
  return inset * shaped / n_in.dot(shaped);
}

Eigen::Vector3d PoleFrame::side_press(int leg, double z, double polar_rad, const BodyPose& body) const {
  const Eigen::Vector3d n_in = -normal_at(leg, polar_rad);  // into the pole, world
  return compliance_press(robot, leg, side_point(leg, z, polar_rad), n_in, n_in, p.inset_m, body);
}

ProgrammeBuilder::Swing PoleFrame::onto(const PoleSwingParams& sw, int leg, double z, const BodyPose& at) const {
  return onto_pole(*this, sw, leg, z, at);
}

ProgrammeBuilder::Swing onto_pole_at(const PoleFrame& f, const PoleSwingParams& sw, int leg, double z, double polar_rad,
                                     const BodyPose& at) {
  return ProgrammeBuilder::Swing{leg, f.side_point(leg, z, polar_rad), f.normal_at(leg, polar_rad), sw.step_height,
                                 false, f.side_press(leg, z, polar_rad, at), sw.chord_window, sw.press_fraction};
}

ProgrammeBuilder::Swing onto_pole(const PoleFrame& f, const PoleSwingParams& sw, int leg, double z, const BodyPose& at) {
  return onto_pole_at(f, sw, leg, z, f.polar(leg), at);
}

}  // namespace hexclimb
