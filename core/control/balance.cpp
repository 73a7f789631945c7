#include "core/control/balance.hpp"

#include <cmath>

#include <Eigen/Geometry>

#include "core/kinematics/leg.hpp"
#include "core/statics/stance.hpp"

namespace hexclimb {

namespace {

Eigen::Vector3d leg_q(const std::array<double, kJoints>& phi, int leg) {
  return {phi[3 * leg], phi[3 * leg + 1], phi[3 * leg + 2]};
}

/// ξ_c for joint angles `phi` and attitude `R` (the feet fixed in the world).
double deviation(const RobotModel& robot, const std::array<double, kJoints>& phi, const Eigen::Quaterniond& R,
                 const std::array<Eigen::Vector3d, kLegs>& feet, const std::array<int, 2>& pair, Eigen::Vector3d* com_out) {
  std::array<Eigen::Vector3d, kLegs> q;
  for (int leg = 0; leg < kLegs; ++leg) q[leg] = leg_q(phi, leg);
  Eigen::Vector3d body = Eigen::Vector3d::Zero();
  for (int leg : pair) {
    const Eigen::Vector3d foot = leg_fk({robot.p.l1, robot.p.l2, robot.side[leg]}, q[leg]);
    body += feet[leg] - R * (robot.body_p_attach[leg] + foot);
  }
  body /= 2;
  const Eigen::Vector3d com = robot_com(robot, body, R, q);
  if (com_out) *com_out = com;
  const Eigen::Vector3d& fa = feet[pair[0]];
  Eigen::Vector3d u = feet[pair[1]] - fa;
  u.z() = 0;
  if (u.norm() < 1e-9) return 0;
  u.normalize();
  Eigen::Vector3d n(-u.y(), u.x(), 0);  // horizontal, across the support line
  const Eigen::Vector3d left = R * Eigen::Vector3d::UnitY();
  if (n.dot(left) < 0) n = -n;  // towards the body's left
  return n.dot(com - fa);
}

/// The first two standing legs; returns how many stand.
int support_pair(const std::array<bool, kLegs>& standing, std::array<int, 2>* pair) {
  int n = 0;
  *pair = {-1, -1};
  for (int leg = 0; leg < kLegs; ++leg)
    if (standing[leg]) {
      if (n < 2) (*pair)[std::size_t(n)] = leg;
      ++n;
    }
  return n;
}

constexpr double kRateStep = 1e-4;  ///< [s, rad]: the central differences of the estimate

}  // namespace

BalanceEstimate estimate_balance(const RobotModel& robot, const SensorReadings& s,
                                 const std::array<Eigen::Vector3d, kLegs>& feet, const std::array<bool, kLegs>& standing) {
  BalanceEstimate out;
  std::array<int, 2> pair;
  out.standing = support_pair(standing, &pair);
  if (out.standing < 2) return out;
  const Eigen::Quaterniond R = s.world_q_body.normalized();
  out.xi_c_m = deviation(robot, s.phi, R, feet, pair, &out.com);
  // The rate: the estimate's derivative along the sensed motion (central difference).
  constexpr double h = kRateStep;  // [s]
  std::array<double, kJoints> plus = s.phi, minus = s.phi;
  for (int j = 0; j < kJoints; ++j) {
    plus[j] += h * s.phi_dot[j];
    minus[j] -= h * s.phi_dot[j];
  }
  const Eigen::Vector3d w = s.world_w_body * h;
  const double wn = w.norm();
  const Eigen::Quaterniond turn = wn > 0 ? Eigen::Quaterniond(Eigen::AngleAxisd(wn, w / wn)) : Eigen::Quaterniond::Identity();
  const double xp = deviation(robot, plus, (turn * R).normalized(), feet, pair, nullptr);
  const double xm = deviation(robot, minus, (turn.conjugate() * R).normalized(), feet, pair, nullptr);
  out.xi_dot_mps = (xp - xm) / (2 * h);
  return out;
}

Eigen::Matrix<double, 6 + kJoints, 1> xi_rate_gradient(const RobotModel& robot, const SensorReadings& s,
                                                        const std::array<Eigen::Vector3d, kLegs>& feet,
                                                        const std::array<bool, kLegs>& standing) {
  Eigen::Matrix<double, 6 + kJoints, 1> g = Eigen::Matrix<double, 6 + kJoints, 1>::Zero();
  std::array<int, 2> pair;
  if (support_pair(standing, &pair) < 2) return g;
  // Forward differences from the estimate itself (22 evaluations of it, not 42: the row only
  // linearises the law over one step; its error, O(h) = 1e-4 relative, is far below the step's).
  const Eigen::Quaterniond R = s.world_q_body.normalized();
  constexpr double h = kRateStep;
  const double x0 = deviation(robot, s.phi, R, feet, pair, nullptr);
  for (int k = 0; k < 3; ++k) {  // the body's rate (world): R turned by h about axis k
    const Eigen::Quaterniond turn(Eigen::AngleAxisd(h, Eigen::Vector3d::Unit(k)));
    g[3 + k] = (deviation(robot, s.phi, (turn * R).normalized(), feet, pair, nullptr) - x0) / h;
  }
  for (int j = 0; j < kJoints; ++j) {  // each joint's rate
    std::array<double, kJoints> plus = s.phi;
    plus[j] += h;
    g[6 + j] = (deviation(robot, plus, R, feet, pair, nullptr) - x0) / h;
  }
  return g;
}

double straight_leg_gravity_moment(const RobotModel& robot, int leg, const SensorReadings& s) {
  const Eigen::Vector3d q(s.phi[3 * leg], s.phi[3 * leg + 1], 0.0);
  const LegStatics ls = leg_statics(robot, leg, s.world_q_body.normalized(), q, Eigen::Vector3d::Zero(),
                                    Eigen::Vector3d(0, 0, -kGravity));
  return ls.g_nm[1];
}

BalanceCommand balance_law(const RobotModel& robot, const BalanceParams& p, const DriveParams& beta, BalanceMode mode,
                           const SensorReadings& s, const std::array<Eigen::Vector3d, kLegs>& feet,
                           const std::array<bool, kLegs>& standing, bool rate_row) {
  BalanceCommand out;
  const double b3 = s.phi[kBalanceJoint3], b3d = s.phi_dot[kBalanceJoint3];
  const double b4 = s.phi[kBalanceJoint4], b4d = s.phi_dot[kBalanceJoint4];
  const double g3 = straight_leg_gravity_moment(robot, 2, s), g4 = straight_leg_gravity_moment(robot, 3, s);
  if (mode == BalanceMode::TwoFeet) {
    out.est = estimate_balance(robot, s, feet, standing);
    out.u3 = (p.c3 * out.est.xi_c_m + p.c4 * out.est.xi_dot_mps) / 2 - p.c6 * b3 - p.c7 * b3d + g3;
    out.slope3 = p.c7;
    if (rate_row) out.row3 = -(p.c4 / 2) * xi_rate_gradient(robot, s, feet, standing);
  } else {
    out.u3 = -p.c5 * (beta.kp * b3 + beta.kd * b3d) - p.c2 * b3d + g3;
    out.slope3 = p.c5 * beta.kd + p.c2;
  }
  out.u4 = -p.c1 * (beta.kp * (b4 + b3) + beta.kd * b4d) - p.c2 * b4d + g4;
  out.slope4 = p.c1 * beta.kd + p.c2;
  return out;
}

}  // namespace hexclimb
