#include "core/stages/corner_frame.hpp"

#include <cmath>

namespace hexclimb {

CornerFrame::CornerFrame(const RobotModel& robot_, const CornerGeometry& p_)
    : robot(robot_), p(p_), theta(p_.angle_deg * M_PI / 180) {
  x_f = p.foot_span + p.span_per_deg * (p.angle_deg - 90);
  eta_e = x_f / std::tan(theta / 2);
  d = eta_e + robot.p.c / 2 + p.belly_clearance;
  D = d + robot.p.a / 2;
}

Eigen::Vector3d CornerFrame::normal(int leg) const {
  return Eigen::Vector3d(-std::sin(theta / 2), robot.side[leg] * std::cos(theta / 2), 0);
}

Obstacle CornerFrame::obstacle(double friction_side, double friction_top) const {
  Obstacle o{"corner", ShapeKind::Corner, Eigen::Vector3d(D - eta_e, 0, 0), Eigen::Vector3d(0, 0, p.height), M_PI,
             friction_top, friction_side};
  o.dihedral_rad = theta;
  return o;
}

BodyPose CornerFrame::on_surface(double zc) const {
  BodyPose b;
  b.p = Eigen::Vector3d(D - d, 0, zc);
  b.q = vertical();
  return b;
}

Eigen::Vector3d CornerFrame::side_point(int leg, double z) const {
  return Eigen::Vector3d(D, robot.side[leg] * x_f, z) + robot.p.foot_radius * normal(leg);
}

Eigen::Vector3d CornerFrame::press(int leg, double z, const BodyPose& body) const {
  return compliance_press(robot, leg, side_point(leg, z), -normal(leg), -lateral(leg), p.inset_m, body);
}

Eigen::Vector3d CornerFrame::towards_edge(int leg) const {
  return Eigen::Vector3d(-std::cos(theta / 2), -robot.side[leg] * std::sin(theta / 2), 0);
}

Eigen::Vector3d CornerFrame::press_at_ratio(int leg, double z, const BodyPose& body, double ratio) const {
  const Eigen::Vector3d n_in = -normal(leg);
  return compliance_press(robot, leg, side_point(leg, z), n_in, n_in + ratio * towards_edge(leg), p.inset_m, body);
}

ProgrammeBuilder::Swing CornerFrame::onto_at_ratio(const PoleSwingParams& sw, int leg, double z, const BodyPose& at,
                                                   double ratio) const {
  ProgrammeBuilder::Swing s = onto(sw, leg, z, at);
  s.press = press_at_ratio(leg, z, at, ratio);
  return s;
}

ProgrammeBuilder::Swing CornerFrame::onto(const PoleSwingParams& sw, int leg, double z, const BodyPose& at) const {
  return ProgrammeBuilder::Swing{leg, side_point(leg, z), step_plane(leg), sw.step_height, false, press(leg, z, at),
                                 sw.chord_window, sw.press_fraction};
}

}  // namespace hexclimb
