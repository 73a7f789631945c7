#pragma once
// When to run the forbidden-contact check (core/physics/collision.hpp): a
// broad phase that is conservative by construction, so no contact is missed
// however short, and no later slip or fall can be reported first.
//
// Skip rule.  After a full check finds the smallest clearance d over every
// pair (or d = the look-ahead when no pair is closer), the check is skipped for
// as long as 2·T < d, with T the accumulated bound on how far any point of the
// robot can have moved since that check.  A pair's clearance falls by at most
// the sum of its two links' displacements (obstacles do not move), so it stays
// positive while 2·T < d.  Per step, T grows by dt times a bound on the speed
// of every point of the robot, at the velocities the integrator just used for
// that step (semi-implicit Euler: q_{n+1} = q_n + dt·q̇_{n+1}):
//
//   |v_point| ≤ |v_body| + |ω_body|·R + Σ_j |q̇_j|·r_j
//
// R: the largest distance from the body centre to any point of the robot (box
// corner, or attachment + l1 + l2); r_j: the largest distance from joint j's
// axis to a point it moves (α, β: l1 + l2; γ: l2).  Each term bounds the
// velocity contribution of one coordinate along the whole step, so the bound
// holds for the step's entire motion, not only at its ends.
//
// `every_step` turns the skipping off (the reference the skip rule is checked against).
#include <algorithm>
#include <array>
#include <cmath>

#include "core/model/robot.hpp"
#include "core/physics/multibody.hpp"

namespace hexclimb {

class CollisionWatch {
 public:
  CollisionWatch(const RobotModel& m, bool every_step) : every_step_(every_step) {
    const Eigen::Vector3d half(m.p.a / 2, m.p.b / 2, m.p.c / 2);
    double reach = half.norm() + m.p.body_margin;
    for (int leg = 0; leg < kLegs; ++leg) reach = std::max(reach, m.body_p_attach[leg].norm() + m.p.l1 + m.p.l2);
    body_radius_m_ = reach;
    joint_lever_m_ = {m.p.l1 + m.p.l2, m.p.l1 + m.p.l2, m.p.l2};
  }

  /// Bound on any robot point's speed at these velocities [m/s].
  double speed_bound(const BaseState& b, const std::array<double, kJoints>& qd) const {
    double v = b.world_v.norm() + b.world_w.norm() * body_radius_m_;
    double legs = 0;
    for (int leg = 0; leg < kLegs; ++leg) {
      double s = 0;
      for (int k = 0; k < 3; ++k) s += std::fabs(qd[3 * leg + k]) * joint_lever_m_[k];
      legs = std::max(legs, s);
    }
    return v + legs;
  }

  /// Call once per step with the step's speed bound; true when the full check must run now.
  bool due(double speed_bound_mps, double dt) {
    travel_m_ += speed_bound_mps * dt;
    if (!std::isfinite(travel_m_)) return true;
    return every_step_ || !(2 * travel_m_ < clearance_m_);
  }
  /// After a full check: the smallest clearance it found (≤ its look-ahead) [m].
  void checked(double min_clearance_m) {
    clearance_m_ = min_clearance_m;
    travel_m_ = 0;
  }
  std::int64_t full_checks() const { return full_checks_; }
  void count_check() { ++full_checks_; }

 private:
  bool every_step_;
  double body_radius_m_ = 0;
  std::array<double, 3> joint_lever_m_{};
  double clearance_m_ = -1;  ///< before the first check: check now
  double travel_m_ = 0;
  std::int64_t full_checks_ = 0;
};

}  // namespace hexclimb
