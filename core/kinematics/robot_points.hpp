#pragma once
// World positions and velocities of each leg's key points, from the base state
// and joint state, using the leg FK of core/kinematics/leg.hpp.
#include <array>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "core/kinematics/leg.hpp"
#include "core/model/robot.hpp"
#include "core/physics/multibody.hpp"

namespace hexclimb {

struct LegPoints {
  Eigen::Vector3d world_p_hip;       ///< attachment [m]
  Eigen::Vector3d world_p_knee;      ///< [m]
  Eigen::Vector3d world_p_foot;      ///< shank tip [m]
  Eigen::Vector3d world_v_foot;      ///< [m/s]
  Eigen::Vector3d world_p_shank_com; ///< [m]
};

inline LegGeometry leg_geometry(const RobotModel& m, int leg) { return {m.p.l1, m.p.l2, m.side[leg]}; }

inline LegPoints leg_points(const RobotModel& m, const BaseState& b, int leg, const Eigen::Vector3d& q,
                            const Eigen::Vector3d& qd) {
  const LegGeometry g = leg_geometry(m, leg);
  const Eigen::Matrix3d R = b.world_q.toRotationMatrix();
  const LegKinematics k = leg_kinematics(g, q);
  const Eigen::Vector3d body_r_foot = m.body_p_attach[leg] + k.foot;
  const Eigen::Vector3d body_r_knee = m.body_p_attach[leg] + k.knee;
  LegPoints out;
  out.world_p_hip = b.world_p + R * m.body_p_attach[leg];
  out.world_p_knee = b.world_p + R * body_r_knee;
  out.world_p_foot = b.world_p + R * body_r_foot;
  out.world_p_shank_com = (out.world_p_knee + out.world_p_foot) / 2;
  out.world_v_foot = b.world_v + b.world_w.cross(R * body_r_foot) + R * (k.J * qd);
  return out;
}

}  // namespace hexclimb
