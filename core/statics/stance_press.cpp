#include "core/statics/stance_press.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

#include "core/kinematics/leg.hpp"
#include "core/kinematics/robot_points.hpp"
#include "core/statics/programme_statics.hpp"
#include "core/statics/stance.hpp"

namespace hexclimb {

namespace {
constexpr double kSampleS = 0.05;   ///< stance sampling for the choice of each stage's design stances [s]
constexpr double kLevelNz = 0.9;    ///< a surface with |n_z| above this is level: no squeeze needed

/// A point per leg, or none.
using PerLeg = std::array<std::optional<Eigen::Vector3d>, kLegs>;

bool squeezes(const Stance& s) {
  for (int leg = 0; leg < kLegs; ++leg)
    if (s.standing[leg] && std::fabs(s.world_n[leg].z()) < kLevelNz) return true;
  return false;
}

/// Per standing foot whose stand point (its centre on the support) is given: the target at which its
/// drives produce the LP's force at the sample's pose.  nullopt if the LP has no distribution within `u_max`.
std::optional<PerLeg> designed_targets(const Model& m, const std::array<double, kJoints>& u_max, const StaticsSample& smp,
                                       const PerLeg& stand) {
  const Stance& s = smp.stance;
  const StaticsProblem p = stance_problem(m.robot, u_max, s);
  // A fresh solver: the LP's optimum may be degenerate, and a kept basis would make the
  // distribution chosen depend on which stances were solved before.
  StaticsSolver solver;
  LeastFriction lf = solver.least_friction(p);
  if (!std::isfinite(lf.mu) || lf.forces.size() != p.contacts.size()) return std::nullopt;
  // The least-friction distribution is a vertex of the LP: it may leave a standing foot
  // unloaded (onto the top, a foot on the pole's side at 0 N in 370 of the design stances), and
  // the servo then shears it along its surface with nothing pressing it on.  Instead, at μ* plus
  // control.stance_press_mu_margin, the distribution that gives every foot the largest normal
  // reserve up to control.stance_press_min_n beyond its cone's need.
  const double reserve = m.sim.stance_press_min_n;
  bool light = false;
  for (std::size_t c = 0; c < p.contacts.size(); ++c) light = light || p.contacts[c].world_n.dot(lf.forces[c]) < reserve;
  if (light) {
    StaticsSolver reserved;
    std::vector<Eigen::Vector3d> f;
    const double R = reserved.max_reserve(p, lf.mu + m.sim.stance_press_mu_margin, reserve, &f);
    if (R > 0 && f.size() == p.contacts.size()) lf.forces = std::move(f);
  }
  PerLeg out;
  for (std::size_t c = 0; c < p.contacts.size(); ++c) {
    const int leg = p.contacts[c].leg;
    if (!stand[std::size_t(leg)]) continue;
    const Eigen::Vector3d& f = lf.forces[c];
    // Exactly, through the kinematics (the α axis lies nearly through a pole foot: a linear
    // J K⁻¹ τ is off by a factor ~2 there): the foot stands f/c_n inside its anchor, with
    // angles φ; the drives make τ at φ0 = φ + K⁻¹ τ; the target is the foot at φ0.
    const LegGeometry g = leg_geometry(m.robot, leg);
    const Eigen::Vector3d at = s.world_q_body.conjugate() * (*stand[std::size_t(leg)] - f / m.sim.design_contact_stiffness - s.world_p_body) -
                               m.robot.body_p_attach[std::size_t(leg)];
    const IkResult ik = leg_ik(g, at, s.q[std::size_t(leg)][0]);
    if (ik.status != IkStatus::Ok) continue;
    Eigen::Vector3d phi0 = ik.q;
    for (int k = 0; k < 3; ++k) {
      const double kp = m.drives.cls[std::size_t(k)].kp;
      if (!(kp > 0)) continue;  // a drive without stiffness holds no offset
      const StaticsJoint& joint = p.joints[std::size_t(3 * leg + k)];
      phi0[k] += (joint.g_nm - joint.world_a.dot(f)) / kp;
    }
    const Eigen::Vector3d target =
        s.world_p_body + s.world_q_body * (m.robot.body_p_attach[std::size_t(leg)] + leg_kinematics(g, phi0).foot);
    out[std::size_t(leg)] = target;
  }
  return out;
}

/// Where each stance leg of `st` stands (its foothold less its press).
PerLeg stance_stands(const Stage& st) {
  PerLeg out;
  for (int leg = 0; leg < kLegs; ++leg)
    if (st.legs[std::size_t(leg)].mode == LegMode::Stance) out[std::size_t(leg)] = st.legs[std::size_t(leg)].foothold - st.legs[std::size_t(leg)].press;
  return out;
}

void set_press(LegPlan& lp, const Eigen::Vector3d& press) {
  lp.foothold += press - lp.press;
  lp.press = press;
}
}  // namespace

StancePressResult design_stance_presses(Model& m, double torque_share, double blend_s, bool at_ends) {
  StancePressResult out;
  const ProgrammeStances stances = programme_stances(m, kSampleS);
  // The robot as built: the drives' nominal U_max (a derated drive is a perturbation the
  // controller cannot sense) and its own nominal contact stiffness (control.contact_stiffness).
  std::array<double, kJoints> u_max = drive_limits(m.drives);
  for (double& u : u_max) u *= torque_share;
  std::vector<Stage>& stages = m.programme.stages;
  // Per stage, the sampled stances nearest its design times: the middle, or a quarter in from
  // each end (after a swing's release, before its landing press), and its last one.
  struct Picks {
    const StaticsSample *mid = nullptr, *a = nullptr, *b = nullptr, *last = nullptr;
  };
  std::vector<Picks> picks(stages.size());
  auto nearer = [](const StaticsSample*& best, const StaticsSample& smp, double t) {
    if (!best || std::fabs(smp.t_s - t) < std::fabs(best->t_s - t)) best = &smp;
  };
  for (const StaticsSample& smp : stances.samples) {
    if (smp.unreachable_leg >= 0 || smp.stage < 0 || smp.stage >= int(stages.size())) continue;
    const Stage& st = stages[std::size_t(smp.stage)];
    const double T = st.t1 - st.t0;
    Picks& pk = picks[std::size_t(smp.stage)];
    nearer(pk.mid, smp, st.t0 + T / 2);
    nearer(pk.a, smp, st.t0 + std::max(T / 4, blend_s));  // after the press blend across the stage start
    nearer(pk.b, smp, st.t1 - T / 4);
    if (!pk.last || smp.t_s > pk.last->t_s) pk.last = &smp;
  }
  for (std::size_t k = 0; k < stages.size(); ++k) {
    const Picks& pk = picks[k];
    if (!pk.mid) continue;
    // A stage is designed if it squeezes: at its middle, or (at_ends) at any of its design stances.
    const bool squeeze = squeezes(pk.mid->stance) ||
                         (at_ends && ((pk.a && squeezes(pk.a->stance)) || (pk.b && squeezes(pk.b->stance)) ||
                                      (pk.last && squeezes(pk.last->stance))));
    if (!squeeze) continue;
    Stage& st = stages[k];
    const auto stands = stance_stands(st);
    // Designed at one stance (the middle) or at two, blended between (at_ends).
    const StaticsSample* sa = at_ends ? pk.a : pk.mid;
    const StaticsSample* sb = at_ends ? pk.b : pk.mid;
    const auto pa = designed_targets(m, u_max, *sa, stands);
    const auto pb = sb == sa ? pa : designed_targets(m, u_max, *sb, stands);
    if (!pa && !pb) {
      ++out.infeasible;
      continue;
    }
    for (int leg = 0; leg < kLegs; ++leg) {
      LegPlan& lp = st.legs[std::size_t(leg)];
      std::optional<Eigen::Vector3d> a = pa ? (*pa)[std::size_t(leg)] : std::nullopt;
      std::optional<Eigen::Vector3d> b = pb ? (*pb)[std::size_t(leg)] : std::nullopt;
      if (a) *a -= *stands[std::size_t(leg)];
      if (b) *b -= *stands[std::size_t(leg)];
      if (!a && !b) continue;
      set_press(lp, a ? *a : *b);
      if (a && b && sb->t_s > sa->t_s) {
        lp.press_end = *b;
        lp.press_t0 = std::max(sa->t_s, st.t0 + blend_s);
        lp.press_t1 = sb->t_s;
      }
    }
    // The feet that land in this stage: their landing press from its last stance (the next
    // stage, if it squeezes, designs its own; the latch ramps a landed foot into it).
    if (at_ends && pk.last) {
      PerLeg landing;
      for (int leg = 0; leg < kLegs; ++leg) {
        const LegPlan& lp = st.legs[std::size_t(leg)];
        if (lp.mode == LegMode::Swing && !lp.carried && pk.last->stance.standing[std::size_t(leg)])  // where the sample has it
          landing[std::size_t(leg)] = pk.last->stance.world_p_contact[std::size_t(leg)] +
                                      m.robot.p.foot_radius * pk.last->stance.world_n[std::size_t(leg)];
      }
      if (const auto pl = designed_targets(m, u_max, *pk.last, landing))
        for (int leg = 0; leg < kLegs; ++leg)
          if ((*pl)[std::size_t(leg)]) st.legs[std::size_t(leg)].swing.press_B = *(*pl)[std::size_t(leg)] - st.legs[std::size_t(leg)].swing.B;
    }
    ++out.stages;
  }
  m.programme.press_blend_s = blend_s;
  return out;
}

}  // namespace hexclimb
