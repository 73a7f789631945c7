#include "core/sim/programme_check.hpp"

#include <algorithm>
#include <cmath>

#include "core/kinematics/robot_points.hpp"
#include "core/physics/collision.hpp"
#include "core/statics/programme_statics.hpp"

namespace hexclimb {

std::vector<StageCheck> check_programme(const Model& m, double sample_s, std::ostream* trace, double from_s) {
  const Programme& prog = m.programme;
  std::vector<StageCheck> out;
  for (const Stage& s : prog.stages) {
    StageCheck c;
    c.name = s.name;
    c.t0 = s.t0;
    c.t1 = s.t1;
    out.push_back(std::move(c));
  }
  std::array<double, kLegs> alpha_hint{};
  std::array<Eigen::Vector3d, kLegs> q_prev;
  bool have_prev = false;
  std::vector<double> worst_excess(out.size(), 0.0);
  if (trace) {
    *trace << "t_s,stage";
    for (int leg = 1; leg <= kLegs; ++leg)
      *trace << ",alpha" << leg << "_deg,beta" << leg << "_deg,gamma" << leg << "_deg,reach_margin" << leg << "_m";
    *trace << ",closest,clearance_m";
    for (int leg = 1; leg <= kLegs; ++leg) *trace << ",axis" << leg << "_m";  // standing feet only (else empty)
    *trace << "\n";
  }
  for (double t = std::max(from_s, 0.0); t <= prog.end_time() + 1e-12; t += sample_s) {
    const ProgrammedState ps = prog.eval(t);
    StageCheck& c = out[ps.stage];
    ++c.samples;
    const BaseState body{ps.body.p, ps.body.q, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
    const Eigen::Matrix3d R = ps.body.q.toRotationMatrix();
    std::array<LegPoints, kLegs> legs;
    bool unreachable = false, past = false;
    const Stage& st = prog.stages[ps.stage];
    std::array<Eigen::Vector3d, kLegs> q_deg;
    std::array<double, kLegs> margin{};
    std::array<double, kLegs> axis_m;
    axis_m.fill(NAN);
    for (int leg = 0; leg < kLegs; ++leg) {
      const LegGeometry g = leg_geometry(m.robot, leg);
      // Where the foot can physically be: presses into a surface are servo error
      // the surface stops, so the dry run places the foot on the support point.
      Eigen::Vector3d world_foot;
      const LegPlan& lp = st.legs[leg];
      if (lp.mode == LegMode::Stance) {
        world_foot = lp.foothold - lp.press;
      } else if (lp.carried) {
        world_foot = carried_point(ps.body, lp.body_target).p;
      } else {
        const StepCycle c = stopped_by_support(lp.swing);
        world_foot = step_cycle(c, std::min(t, st.t1), st.t0, st.t1 - st.t0).p;
      }
      const Eigen::Vector3d target = R.transpose() * (world_foot - ps.body.p) - m.robot.body_p_attach[leg];
      if (lp.mode == LegMode::Stance && !st.non_supporting[leg]) {
        const Eigen::Vector3d aim = R.transpose() * (ps.legs[leg].world_p - ps.body.p) - m.robot.body_p_attach[leg];
        const double axis = axis_m[leg] = std::hypot(aim.x(), aim.y());
        if (axis < c.min_axis_m) {
          c.min_axis_m = axis;
          c.axis_leg = leg + 1;
        }
        const NearestSurface near = nearest_surface(m.obstacles, world_foot);
        const double gap = near.index < 0 ? 0.0 : std::fabs(near.q.distance - m.robot.p.foot_radius);
        if (gap > c.max_support_gap_m) {
          c.max_support_gap_m = gap;
          c.gap_leg = leg + 1;
        }
      }
      const IkResult ik = leg_ik(g, target, alpha_hint[leg], ps.legs[leg].straighten);
      alpha_hint[leg] = ik.q[0];
      if (have_prev)
        c.max_joint_jump_deg = std::max(c.max_joint_jump_deg, (ik.q - q_prev[leg]).cwiseAbs().maxCoeff() * 180 / M_PI);
      q_prev[leg] = ik.q;
      unreachable |= ik.status == IkStatus::Unreachable;
      margin[leg] = g.l1 + g.l2 - ik.reach_m;
      c.min_reach_margin_m = std::min(c.min_reach_margin_m, margin[leg]);
      q_deg[leg] = ik.q * (180 / M_PI);
      c.max_abs_alpha_rad = std::max(c.max_abs_alpha_rad, std::fabs(ik.q[0]));
      for (int k = 0; k < 3; ++k) {
        const int j = 3 * leg + k;
        const double excess = std::max(m.robot.joint_min[j] - ik.q[k], ik.q[k] - m.robot.joint_max[j]);
        past |= excess > 0;
        if (excess > worst_excess[ps.stage]) {
          worst_excess[ps.stage] = excess;
          static const char* names[3] = {"alpha", "beta", "gamma"};
          c.worst_stop = "leg " + std::to_string(leg + 1) + " " + names[k] + " " + std::to_string(ik.q[k]) + " rad";
        }
      }
      legs[leg] = leg_points(m.robot, body, leg, ik.q, Eigen::Vector3d::Zero());
    }
    have_prev = true;
    c.unreachable += unreachable;
    c.joint_limit += past;
    // One scan per sample: below the stage's best so far, or (tracing) below 1 m.
    const auto hit = closest_approach(m.robot, body, legs, m.obstacles, trace ? 1.0 : c.min_clearance_m);
    const std::string pair = hit ? describe(*hit) : "";
    if (hit && hit->distance_m < c.min_clearance_m) {
      c.min_clearance_m = hit->distance_m;
      c.closest_t = t;
      c.closest = pair;
    }
    if (trace) {
      *trace << t << "," << st.name;
      for (int leg = 0; leg < kLegs; ++leg)
        *trace << "," << q_deg[leg][0] << "," << q_deg[leg][1] << "," << q_deg[leg][2] << "," << margin[leg];
      *trace << "," << pair << "," << (hit ? hit->distance_m : 1.0);
      for (int leg = 0; leg < kLegs; ++leg) {
        *trace << ",";
        if (std::isfinite(axis_m[leg])) *trace << axis_m[leg];
      }
      *trace << "\n";
    }
  }
  ProgrammeStaticsOptions so;
  so.sample_s = sample_s;
  StaticsInput in = statics_input(m, so);
  if (from_s > 0) {
    auto& smp = in.stances.samples;
    smp.erase(std::remove_if(smp.begin(), smp.end(), [&](const StaticsSample& x) { return x.t_s < from_s - 1e-9; }), smp.end());
  }
  const ProgrammeStatics statics = programme_statics(in);
  for (std::size_t k = 0; k < out.size() && k < statics.stages.size(); ++k) {
    out[k].min_friction = statics.stages[k].min_friction;
    out[k].friction_binding = statics.stages[k].binding;
  }
  return out;
}

}  // namespace hexclimb
