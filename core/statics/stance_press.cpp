#include "core/statics/stance_press.hpp"

#include <cmath>

#include "core/kinematics/leg.hpp"
#include "core/kinematics/robot_points.hpp"
#include "core/statics/programme_statics.hpp"
#include "core/statics/stance.hpp"

namespace hexclimb {

namespace {
constexpr double kSampleS = 0.05;   ///< stance sampling for the choice of each stage's middle [s]
constexpr double kLevelNz = 0.9;    ///< a surface with |n_z| above this is level: no squeeze needed
}  // namespace

StancePressResult design_stance_presses(Model& m, double torque_share, double blend_s) {
  StancePressResult out;
  const ProgrammeStances stances = programme_stances(m, kSampleS);
  std::array<double, kJoints> u_max = drive_limits(m.drives, m.perturb);
  for (double& u : u_max) u *= torque_share;
  StaticsSolver solver;
  std::vector<const StaticsSample*> middle(m.programme.stages.size(), nullptr);
  for (const StaticsSample& smp : stances.samples) {
    if (smp.unreachable_leg >= 0 || smp.stage < 0 || smp.stage >= int(middle.size())) continue;
    const Stage& st = m.programme.stages[std::size_t(smp.stage)];
    const double tm = (st.t0 + st.t1) / 2;
    const StaticsSample*& best = middle[std::size_t(smp.stage)];
    if (!best || std::fabs(smp.t_s - tm) < std::fabs(best->t_s - tm)) best = &smp;
  }
  for (std::size_t k = 0; k < middle.size(); ++k) {
    if (!middle[k]) continue;
    const Stance& s = middle[k]->stance;
    bool squeezes = false;
    for (int leg = 0; leg < kLegs; ++leg) squeezes |= s.standing[leg] && std::fabs(s.world_n[leg].z()) < kLevelNz;
    if (!squeezes) continue;
    const StaticsProblem p = stance_problem(m.robot, u_max, s);
    const LeastFriction lf = solver.least_friction(p);
    if (!std::isfinite(lf.mu) || lf.forces.size() != p.contacts.size()) {
      ++out.infeasible;
      continue;
    }
    Stage& st = m.programme.stages[k];
    for (std::size_t c = 0; c < p.contacts.size(); ++c) {
      const int leg = p.contacts[c].leg;
      if (st.legs[std::size_t(leg)].mode != LegMode::Stance) continue;
      const Eigen::Vector3d& f = lf.forces[c];
      LegPlan& lp = st.legs[std::size_t(leg)];
      // Exactly, through the kinematics (the α axis lies nearly through a pole foot: a linear
      // J K⁻¹ τ is off by a factor ~2 there): the foot stands f/c_n inside its anchor, with
      // angles φ; the drives make τ at φ0 = φ + K⁻¹ τ; the target is the foot at φ0.
      const LegGeometry g = leg_geometry(m.robot, leg);
      const Eigen::Vector3d stand = lp.foothold - lp.press;
      const Eigen::Vector3d at = s.world_q_body.conjugate() * (stand - f / m.contact.stiffness - s.world_p_body) -
                                 m.robot.body_p_attach[std::size_t(leg)];
      const IkResult ik = leg_ik(g, at, s.q[std::size_t(leg)][0]);
      if (ik.status != IkStatus::Ok) continue;
      Eigen::Vector3d phi0 = ik.q;
      for (int k2 = 0; k2 < 3; ++k2) {
        const double kp = m.drives.cls[std::size_t(k2)].kp;
        if (!(kp > 0)) continue;  // a drive without stiffness holds no offset
        const StaticsJoint& joint = p.joints[std::size_t(3 * leg + k2)];
        phi0[k2] += (joint.g_nm - joint.world_a.dot(f)) / kp;
      }
      const Eigen::Vector3d target =
          s.world_p_body + s.world_q_body * (m.robot.body_p_attach[std::size_t(leg)] + leg_kinematics(g, phi0).foot);
      const Eigen::Vector3d press = target - stand;
      lp.foothold += press - lp.press;
      lp.press = press;
    }
    ++out.stages;
  }
  m.programme.press_blend_s = blend_s;
  return out;
}

}  // namespace hexclimb
