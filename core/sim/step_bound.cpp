#include "core/sim/step_bound.hpp"

#include <cmath>

#include <Eigen/Dense>

#include "core/kinematics/robot_points.hpp"
#include "core/physics/multibody.hpp"

namespace hexclimb {

namespace {
double h_star(double omega2, double beta) {
  if (omega2 <= 0) return beta > 0 ? 2 / beta : INFINITY;
  return (-beta + std::sqrt(beta * beta + 4 * omega2)) / omega2;
}

double largest_eigenvalue(const Eigen::MatrixXd& Minv, const Eigen::MatrixXd& K) {
  // M⁻¹K is similar to the symmetric K^{1/2} M⁻¹ K^{1/2}: real, non-negative spectrum.
  Eigen::EigenSolver<Eigen::MatrixXd> es(Minv * K, false);
  double best = 0;
  for (int i = 0; i < es.eigenvalues().size(); ++i) best = std::max(best, es.eigenvalues()[i].real());
  return best;
}
}  // namespace

namespace {
/// The bound at one pose: the body, the joint angles, and which feet are taken in contact.
StepBound bound_at(const Model& m, const BaseState& base, const std::array<double, kJoints>& q, const std::array<bool, kLegs>& touching) {
  std::array<double, kJoints> qd{};
  Multibody mb(m.robot);
  mb.set_state(base, q, qd);
  const Eigen::MatrixXd Minv = mb.inverse_mass_matrix();
  const int n = 6 + kJoints;
  Eigen::MatrixXd Kd = Eigen::MatrixXd::Zero(n, n), Cd = Eigen::MatrixXd::Zero(n, n);
  for (int j = 0; j < kJoints; ++j) {
    const DriveParams& dp = m.drives.cls[j % 3];
    Kd(6 + j, 6 + j) = dp.kp;
    Cd(6 + j, 6 + j) = dp.kd + dp.c_e;
  }
  Eigen::MatrixXd K = Kd, C = Cd;
  const double depth_w = m.robot.total_mass * kGravity / m.contact.stiffness;
  const Eigen::Matrix3d R = base.world_q.toRotationMatrix();
  for (int leg = 0; leg < kLegs; ++leg) {
    if (!touching[leg]) continue;
    const LegKinematics k = leg_kinematics(leg_geometry(m.robot, leg), Eigen::Vector3d(q[3 * leg], q[3 * leg + 1], q[3 * leg + 2]));
    const Eigen::Vector3d r = R * (m.robot.body_p_attach[leg] + k.foot);
    Eigen::MatrixXd J = Eigen::MatrixXd::Zero(3, n);  // v_foot = v + ω × r + R J_leg q̇_leg
    J.block<3, 3>(0, 0).setIdentity();
    J.block<3, 3>(0, 3) << 0, r.z(), -r.y(), -r.z(), 0, r.x(), r.y(), -r.x(), 0;  // −[r]×
    J.block<3, 3>(0, 6 + 3 * leg) = R * k.J;
    K += m.contact.stiffness * J.transpose() * J;
    C += m.contact.damping * depth_w * J.transpose() * J;
  }
  StepBound b;
  b.omega2_max = largest_eigenvalue(Minv, K);
  b.beta_max = largest_eigenvalue(Minv, C);
  b.drives_only_s = h_star(largest_eigenvalue(Minv, Kd), largest_eigenvalue(Minv, Cd));
  b.h_star_s = h_star(b.omega2_max, b.beta_max);
  b.resolution_s = b.omega2_max > 0 ? kImplicitResolution / std::sqrt(b.omega2_max) : INFINITY;
  b.implicit = m.sim.scheme == "implicit";
  b.allowed_s = b.implicit ? b.resolution_s : kStepSafety * b.h_star_s;
  return b;
}
}  // namespace

StepBound step_bound(const Model& m, bool over_programme) {
  const Programme& prog = m.programme;
  // The initial pose, all six feet in contact.
  const BaseState base{prog.initial_body.p, prog.initial_body.q, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  std::array<double, kJoints> q{};
  bool reachable = true;
  for (int leg = 0; leg < kLegs; ++leg) {
    const Eigen::Vector3d body_r = base.world_q.conjugate() * (prog.start_feet[leg] - base.world_p) - m.robot.body_p_attach[leg];
    const IkResult ik = leg_ik(leg_geometry(m.robot, leg), body_r, 0.0);
    for (int k = 0; k < 3; ++k) q[3 * leg + k] = ik.q[k];
    reachable &= ik.status == IkStatus::Ok;
  }
  std::array<bool, kLegs> all;
  all.fill(true);
  StepBound b = bound_at(m, base, q, all);
  b.reachable = reachable;
  if (!reachable || !over_programme) return b;
  // The stances the programme passes through (the mass matrix and the feet's Jacobians change
  // with the pose): each stage's middle and end, the standing feet in contact.  The worst one
  // sets the bound.
  std::array<double, kLegs> hint{};
  for (int leg = 0; leg < kLegs; ++leg) hint[leg] = q[3 * leg];
  for (const Stage& st : prog.stages)
    for (const double t : {0.5 * (st.t0 + st.t1), st.t1 - 1e-9}) {
      const ProgrammedState ps = prog.eval(t);
      const BaseState body{ps.body.p, ps.body.q, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
      std::array<bool, kLegs> touching{};
      bool ok = true;
      for (int leg = 0; leg < kLegs; ++leg) {
        const LegPlan& lp = st.legs[leg];
        touching[leg] = lp.mode == LegMode::Stance && !st.non_supporting[leg];
        const Eigen::Vector3d foot = touching[leg] ? Eigen::Vector3d(lp.foothold - lp.press) : ps.legs[leg].world_p;
        const Eigen::Vector3d body_r = ps.body.q.conjugate() * (foot - ps.body.p) - m.robot.body_p_attach[leg];
        const IkResult ik = leg_ik(leg_geometry(m.robot, leg), body_r, hint[leg], ps.legs[leg].straighten);
        ok &= ik.status == IkStatus::Ok || ps.legs[leg].straighten;
        hint[leg] = ik.q[0];
        for (int k = 0; k < 3; ++k) q[3 * leg + k] = ik.q[k];
      }
      if (!ok) continue;  // an unreachable pose is the run's own outcome, not the step's
      const StepBound here = bound_at(m, body, q, touching);
      if (here.allowed_s < b.allowed_s) {
        b = here;
        b.reachable = true;
        b.worst_stage = st.name;
      }
    }
  return b;
}

void check_step_size(const Model& m) {
  if (!m.sim.dt_guard) return;
  const StepBound b = step_bound(m);
  if (b.reachable && m.sim.dt_s > b.allowed_s)
    throw InputError("sim.dt_s = " + format_double(m.sim.dt_s) + " s is above the stable step bound " +
                     format_double(b.allowed_s) + " s of this model (" +
                     (b.implicit ? "sim.scheme implicit: " + format_double(kImplicitResolution) + " / omega_max, omega_max = " +
                                       format_double(std::sqrt(b.omega2_max)) + " rad/s"
                                 : format_double(kStepSafety) + " x h* = " + format_double(b.h_star_s) + " s") +
                     " from its stiffest drive/contact mode, " +
                     (b.worst_stage.empty() ? std::string("at the initial pose") : "in the stance of stage " + b.worst_stage) +
                     "; the drives alone allow " + format_double(b.drives_only_s) +
                     " s; see core/sim/step_bound.hpp); lower sim.dt_s, "
                     "or set sim.dt_guard = false to run unguarded");
}

}  // namespace hexclimb
