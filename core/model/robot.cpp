#include "core/model/robot.hpp"

#include <cmath>

namespace hexclimb {

RobotModel::RobotModel(const RobotParams& params) : p(params) {
  if (p.hip_mass * kLegs >= p.body_mass)
    throw InputError("robot.hip_mass: six hip housings must weigh less than robot.body_mass");
  for (int leg = 0; leg < kLegs; ++leg) {
    const int number = leg + 1;
    side[leg] = (number % 2 == 0) ? +1 : -1;
    const int row = leg / 2;  // 0 rear, 1 middle, 2 front
    body_p_attach[leg] = Eigen::Vector3d((row - 1) * p.a / 2, side[leg] * (p.b / 2 + p.hip_offset), 0.0);
    joint_min[3 * leg + 0] = p.alpha_min;
    joint_max[3 * leg + 0] = p.alpha_max;
    joint_min[3 * leg + 1] = p.beta_min;
    joint_max[3 * leg + 1] = p.beta_max;
    joint_min[3 * leg + 2] = p.gamma_min;
    joint_max[3 * leg + 2] = p.gamma_max;
  }
  total_mass = p.body_mass + kLegs * (p.thigh_mass + p.shank_mass);
  torque_norm_nm = total_mass * kGravity * p.a / 2;
}

}  // namespace hexclimb
