#pragma once
// Shared fixtures of the physics tests: a general pose of the robot (every joint off zero, the
// body turned about a skew axis) and flat ground.
#include <array>
#include <vector>

#include <Eigen/Geometry>

#include "core/model/obstacles.hpp"
#include "core/physics/multibody.hpp"

namespace hexclimb::test {

inline std::array<double, kJoints> general_joint_angles() {
  std::array<double, kJoints> q{};
  for (int j = 0; j < kJoints; ++j) q[j] = 0.1 * (j % 3 + 1) * (j % 2 ? 1 : -1) + (j % 3 == 2 ? 1.5 : 0);
  return q;
}

inline BaseState general_base() {
  return {Eigen::Vector3d(0.3, -0.2, 0.5), Eigen::Quaterniond(Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized())),
          Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
}

/// The robot at rest in the general pose.
inline void pose_generally(Multibody& mb) {
  std::array<double, kJoints> qd{};
  mb.set_state(general_base(), general_joint_angles(), qd);
}

inline std::vector<Obstacle> flat_ground(double friction) {
  std::vector<Obstacle> g(1);
  g[0].name = "ground";
  g[0].kind = ShapeKind::Ground;
  g[0].centre.setZero();
  g[0].size.setZero();
  g[0].friction_top = g[0].friction_side = friction;
  return g;
}

}  // namespace hexclimb::test
