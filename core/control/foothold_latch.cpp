#include "core/control/foothold_latch.hpp"

#include "core/kinematics/leg.hpp"

#include <algorithm>

namespace hexclimb {

std::optional<SensedFoot> sensed_foot(const RobotModel& robot, const std::vector<Obstacle>& obstacles,
                                      const Eigen::Vector3d& world_p_body, const Eigen::Quaterniond& world_q_body,
                                      const Eigen::Vector3d& phi, int leg, double max_gap_m) {
  const LegKinematics k = leg_kinematics({robot.p.l1, robot.p.l2, robot.side[leg]}, phi);
  const Eigen::Vector3d foot = world_p_body + world_q_body * (robot.body_p_attach[leg] + k.foot);
  const NearestSurface near = nearest_surface(obstacles, foot);
  if (near.index < 0 || near.q.distance - robot.p.foot_radius > max_gap_m) return std::nullopt;
  return SensedFoot{foot, foot - (near.q.distance - robot.p.foot_radius) * near.q.normal, near.q.normal};
}

Eigen::Vector3d unloaded_foot(const RobotModel& robot, const BodyPose& body, const Eigen::Vector3d& phi, int leg) {
  const LegKinematics k = leg_kinematics({robot.p.l1, robot.p.l2, robot.side[leg]}, phi);
  return body.p + body.q * (robot.body_p_attach[leg] + k.foot);
}

bool starts_on_support(const Programme& prog, int stage, int leg) {
  if (stage <= 0) return true;
  const LegPlan& before = prog.stages[stage - 1].legs[leg];
  return before.mode == LegMode::Stance || !(before.straighten || before.airborne);
}

Eigen::Vector3d estimate_body_position(const RobotModel& robot, const Programme& prog, int stage,
                                       const BodyPose& programmed_body, const SensorReadings& sensed,
                                       const FootLatch& previous) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  int n = 0;
  for (int leg = 0; leg < kLegs && stage > 0; ++leg) {
    const LegPlan& before = prog.stages[stage - 1].legs[leg];
    if (before.mode != LegMode::Stance) continue;  // on its support at the boundary
    const Eigen::Vector3d stand =
        previous.stand[leg] ? Eigen::Vector3d(*previous.stand[leg] + previous.shift) : Eigen::Vector3d(before.foothold - before.press);
    const Eigen::Vector3d phi(sensed.phi[3 * leg], sensed.phi[3 * leg + 1], sensed.phi[3 * leg + 2]);
    const LegKinematics k = leg_kinematics({robot.p.l1, robot.p.l2, robot.side[leg]}, phi);
    sum += stand - sensed.world_q_body * (robot.body_p_attach[leg] + k.foot);
    ++n;
  }
  return n > 0 ? Eigen::Vector3d(sum / n) : programmed_body.p;
}

FootLatch latch_footholds(const RobotModel& robot, const std::vector<Obstacle>& obstacles, const Programme& prog,
                          int stage, const BodyPose& programmed_body, const SensorReadings& sensed,
                          const LatchOptions& options, const FootLatch& previous,
                          const std::array<Eigen::Vector3d, kLegs>& last_target) {
  FootLatch out;
  out.shear_share = options.shear_share;
  out.ramp_s = options.ramp_s;
  const double max_gap_m = options.max_gap_m;
  const Eigen::Vector3d body_p = estimate_body_position(robot, prog, stage, programmed_body, sensed, previous);
  Eigen::Vector3d correction = Eigen::Vector3d::Zero();
  int searched = 0;
  for (int leg = 0; leg < kLegs; ++leg) {
    const bool stood_through = stage > 0 && prog.stages[stage - 1].legs[leg].mode == LegMode::Stance;
    const bool swings = prog.stages[stage].legs[leg].mode == LegMode::Swing;
    // A landing that searched for its support (StepCycle::search_m) finds it up to its depth away.
    const LegPlan* before = stage > 0 ? &prog.stages[stage - 1].legs[leg] : nullptr;
    const double search = before && before->mode == LegMode::Swing ? before->swing.search_m : 0.0;
    out.stand[leg] = previous.stand[leg];
    if (out.stand[leg]) *out.stand[leg] += previous.shift;
    if (!starts_on_support(prog, stage, leg)) {  // lifted off every support (a straightened leg): nothing to latch,
      out.stand[leg].reset();                    // and an old stand must not become its next lift-off point
      continue;
    }
    if (stood_through && !swings) continue;
    const Eigen::Vector3d phi(sensed.phi[3 * leg], sensed.phi[3 * leg + 1], sensed.phi[3 * leg + 2]);
    const auto at = sensed_foot(robot, obstacles, body_p, sensed.world_q_body, phi, leg, std::max(max_gap_m, search));
    if (!at) {
      if (stage == 0 || before->mode != LegMode::Swing) continue;  // a swing start off every support: its old stand
      // A foot that has just landed, sensed farther than the gap from every known surface: the programme
      // landed it on the support of its foothold B, so the gap is odometry's error, not where the foot is.
      // It stands where it is sensed (through the same odometry as the feet that stood through: no strain
      // against them), and the gap along that support's normal re-localises the odometry (shift), as a
      // search's does.  (Before: it kept its old stand, the point it lifted off from, and its servo strained
      // the stuck foot towards it.)
      const Eigen::Vector3d foot = unloaded_foot(robot, BodyPose{body_p, sensed.world_q_body}, phi, leg);
      out.stand[leg] = foot;
      const NearestSurface at_b = nearest_surface(obstacles, before->swing.B);
      if (at_b.index >= 0) {
        const Eigen::Vector3d n = at_b.q.normal;
        const Eigen::Vector3d on_b = before->swing.B - (at_b.q.distance - robot.p.foot_radius) * n;
        correction += n * n.dot(on_b - foot);
        ++searched;
      }
      if (options.ramp_s > 0) out.landed_from[leg] = last_target[leg];
      continue;
    }
    if (swings && stage > 0) {
      out.stand[leg] = unloaded_foot(robot, programmed_body, phi, leg);
      out.release_from[leg] = last_target[leg];
      out.release_normal[leg] = at->normal;
    } else if (search > 0) {
      // The foot stands where it is sensed; the gap to the map's support along the search is odometry's
      // error (the search measures along its own direction only: a foot landing near a rim, whose nearest
      // surface is the edge, says nothing of the odometry's error across it).
      out.stand[leg] = at->foot;
      const Eigen::Vector3d dir = before->swing.search_dir.normalized();
      correction += dir * dir.dot(at->foothold - at->foot);
      ++searched;
    } else {
      out.stand[leg] = at->foothold;
    }
    if (stage > 0 && options.ramp_s > 0) out.landed_from[leg] = last_target[leg];
  }
  if (searched > 0) out.shift = correction / searched;
  return out;
}

}  // namespace hexclimb
