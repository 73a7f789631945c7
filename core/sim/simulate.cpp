// The step pipeline (STYLE.md), as named steps over the run's one mutable state:
//
//   sense → programme → drives → contact → perturb → solve → judge → record → (goal) → integrate
//
// sense      the true state of this step (for physics and judging) and the sensor
//            readings (the only thing the controller sees, SPEC §4)
// programme  stage change: re-latch footholds from the sensed state; programmed body
//            and feet at t; inverse kinematics → φ0, φ̇0
// drives     the drive law on the sensed joint state; shaft torques applied
// contact    the paper's foot contact forces, applied
// perturb    the push on the body
// solve      sim.scheme = "implicit": the step's end velocity, with the drives and the
//            contacts taken at it (core/physics/implicit_step.hpp); the torques and forces
//            judged and recorded are then the ones applied over the step
// judge      the outcomes of SPEC §7: numerical, collision, fall, slip (per contact
//            interval), unreachable
// record     metrics and the trace
// integrate  one step of the multibody dynamics (implicit: the positions, with the solved velocity)
#include "core/sim/simulate.hpp"

#include <chrono>
#include <cmath>
#include <iomanip>

#include "core/control/foothold_latch.hpp"
#include "core/control/target_rate.hpp"
#include "core/control/sensors.hpp"
#include "core/kinematics/robot_points.hpp"
#include "core/physics/collision.hpp"
#include "core/physics/collision_watch.hpp"
#include "core/physics/implicit_step.hpp"
#include "core/physics/multibody.hpp"
#include "core/sim/contact_interval.hpp"
#include "core/sim/rng.hpp"

namespace hexclimb {

namespace {

const char* kClass[3] = {"alpha", "beta", "gamma"};

/// The forbidden-contact check looks this far ahead: pairs farther apart bound the skip at this.
constexpr double kCollisionLookaheadM = 0.05;

struct Failure {
  int rank;  // within one step: numerical 0, collision 1, fall 2, slip 3, unreachable 4, timeout 5
  std::string mode;
  Event ev;
};

/// The sensors' noise of a run (control.attitude_sensor = false: no attitude reading to draw).
SensorNoise sensor_noise(const Model& m) {
  const PerturbParams& pp = m.perturb;
  if (!m.sim.attitude_sensor) return {pp.noise_angle_rad, pp.noise_rate_rads, 0, 0, 0};  // no attitude sensor: nothing drawn for it
  const double keep = pp.noise_attitude_tau_s > 0 ? std::exp(-m.sim.dt_s / pp.noise_attitude_tau_s) : 0.0;
  return {pp.noise_angle_rad, pp.noise_rate_rads, pp.noise_attitude_rad, pp.noise_attitude_rate_rads, keep};
}

/// All that changes during a run (one per run, never shared).
struct RunState {
  RunState(const Model& m, std::uint64_t seed)
      : implicit(m.sim.scheme == "implicit"), noise(sensor_noise(m)), mb(m.robot), rng(seed),
        watch(m.robot, m.sim.collision_check == "every_step") {}
  const bool implicit;  ///< sim.scheme = "implicit" (core/physics/implicit_step.hpp)
  const SensorNoise noise;  ///< the sensors' noise (fixed for the run)
  Multibody mb;
  Rng rng;
  double t = 0;  ///< [s]
  double tp = 0;  ///< the programme's time: t, or SimOptions::freeze_programme_s once frozen [s]
  std::int64_t step = 0;
  // sense: the true state of this step (physics, judging, metrics only) ...
  BaseState body{};
  std::array<double, kJoints> q{}, qd{};     ///< true joint angles [rad] and rates [rad/s]
  std::array<LegPoints, kLegs> legs{};
  // ... and what the controller sees.
  SensorReadings sensed;
  SensorState sensor_state;   ///< the attitude error carried between samples
  // programme
  ProgrammedState ps{};
  std::array<double, kJoints> phi0{}, phi0_dot{};  ///< programmed joint angles [rad], rates [rad/s]
  std::array<double, kLegs> alpha_hint{};          ///< last programmed α per leg [rad] (IK branch memory)
  int stage = -1;                                  ///< stage of the previous step
  FootLatch latch{};                               ///< what the controller latched at the stage start
  // drives
  std::array<double, kJoints> torque{}, u{};       ///< shaft torque M and drive voltage U [N·m]
  std::array<bool, kJoints> saturated{};
  std::array<bool, kJoints> past_limit{};
  std::array<DriveLinear, kJoints> drive_lin{};    ///< implicit scheme: each drive over the step
  DriveRows drive_rows{};                          ///< implicit scheme: drives reading other velocities (the balance law on β3)
  bool balance_on = false;                         ///< the balance law drives β3, β4 this step
  // contact
  std::array<FootContact, kLegs> feet{};
  std::array<ContactLinear, kLegs> foot_lin{};     ///< implicit scheme: each foot over the step
  std::array<ContactInterval, kLegs> interval{};
  // judge
  CollisionWatch watch;
  double no_stand_s = 0;                           ///< time with no foot standing [s]
  std::optional<Failure> failure;
  // goal, perturbation, record
  std::optional<Eigen::Vector3d> settle_from;      ///< body position at the start of the settle window [m]
  double push_start_s = 0;
  bool pushed = false;
  Eigen::Vector3d push_dir = Eigen::Vector3d::UnitX();
  double next_trace_s = 0;
  double next_frame_s = 0;
  double track_sq_sum = 0;
  SimResult r;

  const std::string& stage_name(const Model& m) const { return m.programme.stages[ps.stage].name; }
  Event event(const Model& m, const std::string& kind, int leg, const std::string& link, const std::string& detail) const {
    return Event{t, kind, stage_name(m), leg, link, detail};
  }
  void fail(int rank, const std::string& mode, Event ev) {
    if (!failure || rank < failure->rank) failure = Failure{rank, mode, std::move(ev)};
  }
};

double angle_between(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return Eigen::AngleAxisd(a.conjugate() * b).angle();
}


void write_trace_header(std::ostream& os) {
  os << "t,stage,x,y,z,qw,qx,qy,qz,x_prog,y_prog,z_prog";
  for (int j = 0; j < kJoints; ++j) os << ",q" << j;
  for (int j = 0; j < kJoints; ++j) os << ",q0_" << j;
  for (int j = 0; j < kJoints; ++j) os << ",M" << j;
  for (int l = 1; l <= kLegs; ++l)
    os << ",contact" << l << ",fn" << l << ",ft" << l << ",sliding" << l << ",foot" << l << "_x,foot" << l << "_y,foot"
       << l << "_z,f" << l << "_x,f" << l << "_y,f" << l << "_z,surface" << l;
  os << ",clearance_m,closest\n";
}

// ---------------------------------------------------------------- initialise
/// Programmed pose (with random offsets), joints from IK of the start feet.
/// False when the initial stance is out of reach: the run's outcome is then
/// `unreachable` at stage `initial`, time 0 (or at the model's Unbuildable stage).
bool initialise(const Model& m, const SimOptions& opts, RunState& s) {
  const Programme& prog = m.programme;
  const PerturbParams& pp = m.perturb;
  BaseState base{prog.initial_body.p, prog.initial_body.q, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  if (m.unbuildable) {
    s.failure = Failure{4, "unreachable", Event{0.0, "unreachable", m.unbuildable->stage, 0, "", m.unbuildable->detail}};
    s.body = base;
    s.r.body_initial = base.world_p;
    return false;
  }
  if (pp.init_pos_sigma_m > 0) {
    base.world_p.x() += pp.init_pos_sigma_m * s.rng.normal();
    base.world_p.y() += pp.init_pos_sigma_m * s.rng.normal();
  }
  if (pp.init_yaw_sigma_rad > 0)
    base.world_q = Eigen::AngleAxisd(pp.init_yaw_sigma_rad * s.rng.normal(), Eigen::Vector3d::UnitZ()) * base.world_q;
  if (pp.init_offset_y_m != 0) base.world_p += base.world_q * Eigen::Vector3d(0, pp.init_offset_y_m, 0);
  std::array<double, kJoints> q0{}, qd0{};
  for (int leg = 0; leg < kLegs; ++leg) {
    const Eigen::Vector3d body_r =
        base.world_q.conjugate() * (prog.start_feet[leg] - base.world_p) - m.robot.body_p_attach[leg];
    const IkResult ik = leg_ik(leg_geometry(m.robot, leg), body_r, 0.0);
    if (ik.status != IkStatus::Ok) {
      s.failure = Failure{4, "unreachable",
                          Event{0.0, "unreachable", "initial", leg + 1, "",
                                "initial stance: foot of leg " + std::to_string(leg + 1) + " is out of reach"}};
      s.body = base;
      s.r.body_initial = base.world_p;
      return false;
    }
    for (int k = 0; k < 3; ++k) q0[3 * leg + k] = ik.q[k];
    s.alpha_hint[leg] = ik.q[0];
  }
  s.mb.set_state(base, q0, qd0);
  s.r.body_initial = base.world_p;
  double push_start = pp.push_start_s;
  if (!pp.push_stage.empty())
    for (const Stage& st : prog.stages)
      if (st.name == pp.push_stage) {
        push_start = (st.t0 + st.t1) / 2;
        break;
      }
  s.push_start_s = push_start + pp.push_start_jitter_s * s.rng.uniform();
  Eigen::Vector3d d(pp.push_dir[0], pp.push_dir[1], pp.push_dir[2]);
  if (d.norm() < 1e-12) {
    const double a = 2 * M_PI * s.rng.uniform();
    d = Eigen::Vector3d(std::cos(a), std::sin(a), 0);
  }
  s.push_dir = d.normalized();
  if (opts.trace) write_trace_header(*opts.trace);
  return true;
}

// ---------------------------------------------------------------- sense
/// The true state of this step and the sensor readings.  False on a NaN state
/// (recorded as `numerical`; nothing further can be computed from it).
bool sense(const Model& m, RunState& s) {
  s.body = s.mb.base();
  for (int j = 0; j < kJoints; ++j) {
    s.q[j] = s.mb.q(j);
    s.qd[j] = s.mb.qd(j);
  }
  bool finite = s.body.world_p.allFinite() && s.body.world_v.allFinite() && s.body.world_w.allFinite() &&
                s.body.world_q.coeffs().allFinite();
  for (int j = 0; j < kJoints; ++j) finite &= std::isfinite(s.q[j]) && std::isfinite(s.qd[j]);
  if (!finite) {
    s.ps.stage = m.programme.stage_at(s.t);
    s.fail(0, "numerical", s.event(m, "numerical", 0, "", "NaN in the state"));
    return false;
  }
  for (int leg = 0; leg < kLegs; ++leg)
    s.legs[leg] = leg_points(m.robot, s.body, leg, Eigen::Vector3d(s.q[3 * leg], s.q[3 * leg + 1], s.q[3 * leg + 2]),
                             Eigen::Vector3d(s.qd[3 * leg], s.qd[3 * leg + 1], s.qd[3 * leg + 2]));
  s.sensed = read_sensors(s.noise, s.q, s.qd, s.body.world_q, s.body.world_w, s.rng, &s.sensor_state);
  if (!m.sim.attitude_sensor) {  // control.attitude_sensor = false: the programme's attitude stands in (SPEC §4)
    const Stage& st = m.programme.stages[m.programme.stage_at(s.t)];
    const BodyPose prog = st.body(std::min(s.t, st.t1));
    s.sensed.world_q_body = prog.q;
    s.sensed.world_w_body = prog.w;
  }
  return true;
}

// ---------------------------------------------------------------- programme
/// Touch-down searches (StepCycle::search_m): in a searching swing's press sub-phase, the
/// leg meets its support when the sensed foot lags behind the target along the search
/// direction by more than kSearchContactM (the servo error of a blocked leg;
/// encoders only: the sensed foot is the programmed body pose ∘ FK(sensed φ)); the target
/// then stays where it was for the rest of the stage.
constexpr double kSearchContactM = 0.004;  ///< [m]: a free swing lags ~1 mm, a blocked one grows by ~1 mm per 0.6 ms of search

void stop_searches(const Model& m, RunState& s) {
  const Stage& st = m.programme.stages[s.ps.stage];
  const double T = st.t1 - st.t0;
  for (int leg = 0; leg < kLegs; ++leg) {
    const LegPlan& lp = st.legs[leg];
    if (lp.mode != LegMode::Swing || !(lp.swing.search_m > 0) || s.latch.touched[leg]) continue;
    if (s.t < st.t0 + (1 - lp.swing.press_fraction) * T) continue;  // not yet in the press sub-phase
    const Eigen::Vector3d phi(s.sensed.phi[3 * leg], s.sensed.phi[3 * leg + 1], s.sensed.phi[3 * leg + 2]);
    const Eigen::Vector3d sensed = unloaded_foot(m.robot, s.ps.body, phi, leg);
    ProgrammedLeg& pl = s.ps.legs[leg];
    if ((pl.world_p - sensed).dot(lp.swing.search_dir) > kSearchContactM) {
      s.latch.touched[leg] = pl.world_p;
      pl.world_v.setZero();
    }
  }
}

void programme(const Model& m, const SimOptions& opts, RunState& s) {
  const Programme& prog = m.programme;
  const bool frozen = s.t >= opts.freeze_programme_s;
  const double tp = s.tp = frozen ? opts.freeze_programme_s : s.t;
  const int stage_now = prog.stage_at(tp);
  if (m.sim.relatch_footholds && stage_now != s.stage) {
    const Stage& st = prog.stages[stage_now];
    const BodyPose body_prog = st.body(std::min(tp, st.t1));
    std::array<Eigen::Vector3d, kLegs> last_target;
    for (int leg = 0; leg < kLegs; ++leg) last_target[leg] = s.ps.legs[leg].world_p;
    s.latch = latch_footholds(m.robot, m.obstacles, prog, stage_now, body_prog, s.sensed,
                              {m.sim.relatch_max_gap_m, m.sim.release_shear_share, m.sim.latch_ramp_s}, s.latch, last_target);
  }
  s.stage = stage_now;
  s.ps = prog.eval(tp, m.sim.relatch_footholds ? &s.latch : nullptr);
  if (frozen) {
    s.ps.body.v.setZero();
    s.ps.body.w.setZero();
    for (ProgrammedLeg& pl : s.ps.legs) pl.world_v.setZero();
  }
  if (m.sim.relatch_footholds) stop_searches(m, s);
  const Eigen::Matrix3d Rp = s.ps.body.q.toRotationMatrix();
  for (int leg = 0; leg < kLegs; ++leg) {
    const ProgrammedLeg& pl = s.ps.legs[leg];
    const Eigen::Vector3d rel = pl.world_p - s.ps.body.p;
    const Eigen::Vector3d body_r = Rp.transpose() * rel - m.robot.body_p_attach[leg];
    const Eigen::Vector3d body_v = Rp.transpose() * (pl.world_v - s.ps.body.v - s.ps.body.w.cross(rel));
    const LegGeometry g = leg_geometry(m.robot, leg);
    IkResult ik = leg_ik(g, body_r, s.alpha_hint[leg], pl.straighten);
    if (ik.status == IkStatus::Unreachable)
      s.fail(4, "unreachable", s.event(m, "unreachable", leg + 1, "", "programmed foot target out of reach"));
    // control.target_rate_max_rads, control.alpha_hold_radius_m: each target moves at most w_max dt from the
    // last, and alpha holds near its axis (core/control/target_rate.hpp).
    // Where the limit acts, the targets' rates are their steps' (a lagging target does not ask for
    // the programme's rate); elsewhere the programme's, within the limit.
    const double w_max = s.step > 0 ? m.sim.target_rate_max_rads : 0.0;
    const TargetLimits limits{w_max * m.sim.dt_s, s.step > 0 ? m.sim.alpha_hold_radius_m : 0.0};
    const Eigen::Vector3d prev(s.phi0[3 * leg], s.phi0[3 * leg + 1], s.phi0[3 * leg + 2]);
    bool limited = false;
    if (limits.max_step > 0 || limits.hold_radius_m > 0) {
      const IkResult lim = rate_limited_targets(g, body_r, ik, prev, limits, pl.straighten);
      limited = lim.q != ik.q;
      ik = lim;
    }
    s.alpha_hint[leg] = ik.q[0];
    const Eigen::Vector3d rates = limited ? Eigen::Vector3d((ik.q - prev) / m.sim.dt_s) : leg_rates(g, ik.q, body_v);
    for (int k = 0; k < 3; ++k) {
      s.phi0[3 * leg + k] = ik.q[k];
      s.phi0_dot[3 * leg + k] = w_max > 0 ? std::clamp(rates[k], -w_max, w_max) : rates[k];
    }
  }
}

// ---------------------------------------------------------------- drives
/// The balance pole's law for β3 and β4 in a stage that asks for it (Stage::balance), from
/// what the controller knows: the sensed state and the programme's standing feet.
BalanceMode balance_mode(const Model& m, const RunState& s) {
  const Stage& st = m.programme.stages[s.ps.stage];
  if (!m.balance.enabled) return BalanceMode::Off;
  if (st.balance != BalanceMode::TwoFeet) return st.balance;
  // The two-foot law over the middle of the stage only (BalanceParams::lift_share).
  const double edge = m.balance.lift_share * (st.t1 - st.t0);
  return s.tp < st.t0 + edge || s.tp > st.t1 - edge ? BalanceMode::Return : BalanceMode::TwoFeet;
}

std::optional<BalanceCommand> balance_command(const Model& m, const RunState& s) {
  const Stage& st = m.programme.stages[s.ps.stage];
  const BalanceMode mode = balance_mode(m, s);
  if (mode == BalanceMode::Off) return std::nullopt;
  std::array<Eigen::Vector3d, kLegs> feet;
  std::array<bool, kLegs> standing{};
  for (int leg = 0; leg < kLegs; ++leg) {
    feet[leg] = s.ps.legs[leg].world_p - st.legs[leg].press;
    standing[leg] = st.legs[leg].mode == LegMode::Stance && !st.non_supporting[leg];
  }
  BalanceCommand c = balance_law(m.robot, m.balance, m.drives.cls[1], mode, s.sensed, feet, standing, s.implicit);
  // Without an attitude sensor the law reads the programme's rate: the body's true rate does not enter.
  if (!m.sim.attitude_sensor) c.row3.segment<3>(3).setZero();
  return c;
}

void drives(const Model& m, RunState& s) {
  const PerturbParams& pp = m.perturb;
  const std::optional<BalanceCommand> bal = balance_command(m, s);
  SimResult::StageBalance* sb = bal ? &s.r.stage_balance[std::size_t(s.ps.stage)] : nullptr;
  s.balance_on = bal.has_value();
  s.drive_rows = {};
  if (bal && s.implicit && !bal->row3.isZero()) s.drive_rows[0] = {kBalanceJoint3, bal->row3};
  if (sb) {
    sb->law_s += m.sim.dt_s;
    if (balance_mode(m, s) == BalanceMode::TwoFeet)
      sb->xi_peak_m = std::max(sb->xi_peak_m, std::fabs(bal->est.xi_c_m));
    for (int j : {kBalanceJoint3, kBalanceJoint4}) sb->beta_peak_rad = std::max(sb->beta_peak_rad, std::fabs(s.q[j]));
  }
  for (int j = 0; j < kJoints; ++j) {
    const DriveParams& dp = m.drives.cls[j % 3];
    const double umax = perturbed_u_max(dp.u_max, pp, j);
    // The law sees the encoders; the back-EMF is the motor's physics (true rate).
    const bool by_law = bal && (j == kBalanceJoint3 || j == kBalanceJoint4);
    if (s.implicit) {
      // The law over the step (core/physics/implicit_step.hpp); `solve` applies it.
      DriveLinear& dl = s.drive_lin[j];
      dl.u_max = umax;
      dl.c_e = dp.c_e;
      if (by_law) {
        dl.u0 = j == kBalanceJoint3 ? bal->u3 : bal->u4;
        dl.slope = j == kBalanceJoint3 ? bal->slope3 : bal->slope4;
      } else {
        dl.u0 = -dp.kp * (s.sensed.phi[j] - s.phi0[j]) - dp.kd * (s.sensed.phi_dot[j] - s.phi0_dot[j]);
        dl.slope = dp.kd;
      }
      continue;
    }
    const DriveOutput d = by_law ? drive_voltage(dp, umax, j == kBalanceJoint3 ? bal->u3 : bal->u4, s.qd[j])
                                 : drive_law(dp, umax, s.qd[j], s.phi0[j], s.phi0_dot[j], s.sensed.phi[j], s.sensed.phi_dot[j]);
    if (by_law && j == kBalanceJoint3) sb->torque_peak_nm = std::max(sb->torque_peak_nm, std::fabs(d.m));
    s.torque[j] = d.m;
    s.u[j] = d.u;
    s.saturated[j] = d.saturated;
    if (umax > 0) s.r.max_abs_u_over_umax = std::max(s.r.max_abs_u_over_umax, std::fabs(d.u) / umax);
    else if (d.u != 0) s.r.max_abs_u_over_umax = INFINITY;
    s.mb.add_joint_torque(j, d.m);
  }
}

// ---------------------------------------------------------------- contact
void contact(const Model& m, RunState& s) {
  for (int leg = 0; leg < kLegs; ++leg) {
    FootContact& c = s.feet[leg];
    if (s.implicit) {  // the law over the step; `solve` applies it
      foot_contact_linearise(m.contact, m.obstacles, s.legs[leg].world_p_foot, s.legs[leg].world_v_foot,
                             m.robot.p.foot_radius, &c, &s.foot_lin[leg]);
      continue;
    }
    foot_contact(m.contact, m.obstacles, s.legs[leg].world_p_foot, s.legs[leg].world_v_foot, m.robot.p.foot_radius, &c);
    if (c.active) s.mb.add_link_force_at(3 * leg + 2, c.world_f, c.world_p_contact, s.legs[leg].world_p_shank_com);
  }
}

// ---------------------------------------------------------------- solve
/// sim.scheme = "implicit": the step's end velocity with the drives and contacts taken at it;
/// the applied torques and foot forces become this step's (for judging and records).
void solve(const Model& m, RunState& s) {
  if (!s.implicit) return;
  ImplicitOutcome out;
  implicit_velocity_step(s.mb, m.sim.dt_s, s.drive_lin, s.foot_lin, &out, &s.drive_rows);
  for (int j = 0; j < kJoints; ++j) {
    s.torque[j] = out.torque[j];
    s.u[j] = out.u[j];
    s.saturated[j] = out.saturated[j];
    const double umax = s.drive_lin[j].u_max;
    if (umax > 0) s.r.max_abs_u_over_umax = std::max(s.r.max_abs_u_over_umax, std::fabs(out.u[j]) / umax);
    else if (out.u[j] != 0) s.r.max_abs_u_over_umax = INFINITY;
  }
  for (int leg = 0; leg < kLegs; ++leg)
    foot_contact_settle(m.contact, out.force[leg], out.regime[leg], s.foot_lin[leg].n, &s.feet[leg]);
  if (s.balance_on) {
    double& peak = s.r.stage_balance[std::size_t(s.ps.stage)].torque_peak_nm;
    peak = std::max(peak, std::fabs(out.torque[kBalanceJoint3]));
  }
  if (!out.converged && s.r.implicit_unsettled_steps++ == 0)
    s.r.events.push_back(s.event(m, "implicit_unsettled", 0, "",
                                 "the drive/foot regimes of the implicit step did not settle in " +
                                     std::to_string(kImplicitFreePasses) +
                                     " free passes; held towards their constraints (core/physics/implicit_step.hpp)"));
}

// ---------------------------------------------------------------- judge
void judge_numerical(const Model& m, RunState& s) {
  const OutcomeParams& o = m.outcome;
  if (s.body.world_v.norm() > o.max_speed_mps)
    s.fail(0, "numerical", s.event(m, "numerical", 0, "body", "body speed beyond outcome.max_speed_mps"));
  if (s.body.world_w.norm() > o.max_angular_speed_rads)
    s.fail(0, "numerical", s.event(m, "numerical", 0, "body", "body angular speed beyond outcome.max_angular_speed_rads"));
  for (int j = 0; j < kJoints; ++j)
    if (std::fabs(s.qd[j]) > o.max_joint_speed_rads) {
      s.fail(0, "numerical", s.event(m, "numerical", j / 3 + 1, kClass[j % 3],
                                     "joint " + std::to_string(j) + " speed beyond outcome.max_joint_speed_rads"));
      break;
    }
  const double max_fn = o.max_contact_force_mg * m.robot.total_mass * kGravity;
  for (int leg = 0; leg < kLegs; ++leg) {
    const FootContact& c = s.feet[leg];
    if (c.active && c.depth_m > o.max_penetration_m)
      s.fail(0, "numerical", s.event(m, "numerical", leg + 1, "foot", "foot deeper than outcome.max_penetration_m"));
    if (c.active && c.normal_n > max_fn)
      s.fail(0, "numerical", s.event(m, "numerical", leg + 1, "foot",
                                     "foot normal force " + std::to_string(c.normal_n) +
                                         " N beyond outcome.max_contact_force_mg x m g"));
  }
}

void judge_collision(const Model& m, RunState& s) {
  // A foot the stage holds off every support (a straightened middle leg) must not touch one.
  const Stage& st = m.programme.stages[s.ps.stage];
  for (int leg = 0; leg < kLegs; ++leg)
    if (st.non_supporting[leg] && s.feet[leg].active)
      s.fail(1, "collision", s.event(m, "collision", leg + 1, "foot",
                                     "foot of a non-supporting leg touches " + m.obstacles[s.feet[leg].obstacle].name));
  if (!s.watch.due(s.watch.speed_bound(s.body, s.qd), m.sim.dt_s)) return;
  s.watch.count_check();
  const auto hit = closest_approach(m.robot, s.body, s.legs, m.obstacles, kCollisionLookaheadM);
  s.watch.checked(hit ? hit->distance_m : kCollisionLookaheadM);
  if (!hit || hit->distance_m >= 0) return;
  // Which standing feet slide at that moment (a body that meets its support while the feet slide
  // at the friction cone fails for friction; the event says so).
  std::string sliding;
  for (int leg = 0; leg < kLegs; ++leg)
    if (s.feet[leg].active && s.feet[leg].sliding) sliding += (sliding.empty() ? "" : ", ") + std::to_string(leg + 1);
  s.fail(1, "collision", s.event(m, "collision", hit->leg, hit->link,
                                 "touches " + hit->other + (sliding.empty() ? "" : " (feet " + sliding + " sliding)")));
}

void judge_fall(const Model& m, RunState& s) {
  const OutcomeParams& o = m.outcome;
  const double pos_err = (s.body.world_p - s.ps.body.p).norm();
  const double ang_err_deg = angle_between(s.body.world_q, s.ps.body.q) * 180 / M_PI;
  if (pos_err > o.fall_pos_m)
    s.fail(2, "fall", s.event(m, "fall", 0, "body", "body " + std::to_string(pos_err) + " m from its programmed position"));
  else if (ang_err_deg > o.fall_angle_deg)
    s.fail(2, "fall", s.event(m, "fall", 0, "body", "body orientation " + std::to_string(ang_err_deg) + " deg off"));
  int standing = 0;
  for (const FootContact& c : s.feet) standing += stands(c, o.stand_force_n);
  s.no_stand_s = (standing == 0 && m.programme.stages[s.ps.stage].expect_stance) ? s.no_stand_s + m.sim.dt_s : 0;
  if (s.no_stand_s > o.no_contact_s)
    s.fail(2, "fall", s.event(m, "fall", 0, "", "no foot standing (normal force > outcome.stand_force_n) while stance is expected"));
}

/// Slip is judged per contact interval, whatever the programme calls the phase
/// (stance, or a swing's release and press) and whatever the force is meanwhile.
void judge_slip(const Model& m, RunState& s) {
  for (int leg = 0; leg < kLegs; ++leg) {
    const FootContact& c = s.feet[leg];
    ContactInterval& iv = s.interval[leg];
    iv.update(c, m.outcome.stand_force_n);
    if (iv.open && iv.slide_m > m.outcome.slip_m)
      s.fail(3, "slip", s.event(m, "slip", leg + 1, "foot",
                                "standing foot slid " + std::to_string(iv.slide_m) + " m within one contact on " +
                                    m.obstacles[c.obstacle].name));
  }
}

void judge(const Model& m, RunState& s) {
  judge_numerical(m, s);
  judge_collision(m, s);
  judge_fall(m, s);
  judge_slip(m, s);
}

// ---------------------------------------------------------------- record
void record(const Model& m, const SimOptions& opts, RunState& s) {
  SimResult& r = s.r;
  const double dt = m.sim.dt_s;
  for (int j = 0; j < kJoints; ++j) {
    const double am = std::fabs(s.torque[j]);
    if (s.saturated[j]) r.saturation_s[j] += dt;
    r.torque_peak_nm[j] = std::max(r.torque_peak_nm[j], am);
    auto& sp = r.stage_torque_peak_nm[s.ps.stage][j % 3];
    sp = std::max(sp, am);
    r.work_j[j] += std::fabs(s.torque[j] * s.qd[j]) * dt;
    const bool past = s.q[j] < m.robot.joint_min[j] || s.q[j] > m.robot.joint_max[j];
    if (past && !s.past_limit[j])
      r.events.push_back(s.event(m, "joint_limit", j / 3 + 1, kClass[j % 3],
                                 "joint " + std::to_string(j) + " past its stop at " + std::to_string(s.q[j]) + " rad"));
    s.past_limit[j] = past;
  }
  for (int leg = 0; leg < kLegs; ++leg) {
    const FootContact& c = s.feet[leg];
    ContactInterval& iv = s.interval[leg];
    r.slip_total_m += c.slip_step_m;
    r.slip_per_foot_m[leg] += c.slip_step_m;
    r.slip_peak_speed_mps = std::max(r.slip_peak_speed_mps, c.slip_step_m / dt);
    if (!iv.open) continue;
    r.stage_stance_slip_m[s.ps.stage][leg] += c.slip_step_m;
    if (c.sliding && !iv.was_sliding) ++r.slip_events;
    iv.was_sliding = c.sliding;
    if (c.normal_n > m.outcome.stand_force_n && c.friction > 0)
      r.peak_utilization = std::max(r.peak_utilization, c.tangential_n / (c.friction * c.normal_n));
  }
  const double pos_err = (s.body.world_p - s.ps.body.p).norm();
  s.track_sq_sum += pos_err * pos_err;
  r.track_pos_max_m = std::max(r.track_pos_max_m, pos_err);
  r.track_angle_max_deg = std::max(r.track_angle_max_deg, angle_between(s.body.world_q, s.ps.body.q) * 180 / M_PI);

  if (opts.frames && s.t >= s.next_frame_s) {
    s.next_frame_s += 1.0 / opts.frame_hz;
    Frame f;
    f.t = s.t;
    f.stage = s.ps.stage;
    f.body_p = s.body.world_p;
    f.body_q = s.body.world_q;
    f.body_p_prog = s.ps.body.p;
    f.body_q_prog = s.ps.body.q;
    f.q = s.q;
    for (int l = 0; l < kLegs; ++l) {
      const FootContact& c = s.feet[l];
      f.feet[l] = {c.active, c.sliding, c.active && c.friction > 0 && c.normal_n > 0 ? c.tangential_n / (c.friction * c.normal_n) : 0.0,
                   s.legs[l].world_p_foot, c.world_f, s.ps.legs[l].world_p};
    }
    opts.frames->push_back(f);
  }
  if (opts.trace && s.t >= s.next_trace_s) {
    s.next_trace_s += 1.0 / m.sim.trace_hz;
    std::ostream& os = *opts.trace;
    const BaseState& b = s.body;
    os << std::setprecision(17);
    os << format_double(s.t) << "," << s.stage_name(m) << "," << b.world_p.x() << "," << b.world_p.y() << ","
       << b.world_p.z() << "," << b.world_q.w() << "," << b.world_q.x() << "," << b.world_q.y() << ","
       << b.world_q.z() << "," << s.ps.body.p.x() << "," << s.ps.body.p.y() << "," << s.ps.body.p.z();
    for (int j = 0; j < kJoints; ++j) os << "," << s.q[j];
    for (int j = 0; j < kJoints; ++j) os << "," << s.phi0[j];
    for (int j = 0; j < kJoints; ++j) os << "," << s.torque[j];
    for (int l = 0; l < kLegs; ++l) {
      const FootContact& c = s.feet[l];
      const LegPoints& lp = s.legs[l];
      os << "," << int(c.active) << "," << c.normal_n << "," << c.tangential_n << "," << int(c.sliding) << ","
         << lp.world_p_foot.x() << "," << lp.world_p_foot.y() << "," << lp.world_p_foot.z() << "," << c.world_f.x()
         << "," << c.world_f.y() << "," << c.world_f.z() << ","
         << (c.active ? m.obstacles[c.obstacle].name + "." + surface_name(c.surface) : std::string());
    }
    // The true state's closest pair (within 0.1 m; 0.1 and nothing beyond), for reading a collision.
    const auto hit = closest_approach(m.robot, b, s.legs, m.obstacles, 0.1);
    os << "," << (hit ? hit->distance_m : 0.1) << "," << (hit ? describe(*hit) : std::string()) << "\n";
  }
}

// ---------------------------------------------------------------- goal and budgets
/// True when the run is over: the programme ended (goal judged), or a budget ran out.
bool finished(const Model& m, const SimOptions& opts, std::chrono::steady_clock::time_point wall0, RunState& s) {
  const double end_t = m.programme.end_time();
  const double window = std::min(m.outcome.settle_window_s, end_t);
  if (!s.settle_from && s.t >= end_t - window) s.settle_from = s.body.world_p;
  if (s.t >= end_t) {
    GoalView gv{s.body, s.feet, &m.obstacles};
    std::string why = m.goal ? m.goal(gv) : std::string();
    // Mean speed over the last window: sensor noise makes the instantaneous speed jitter.
    const double mean_speed = s.settle_from ? (s.body.world_p - *s.settle_from).norm() / window : s.body.world_v.norm();
    if (why.empty() && mean_speed > m.outcome.settle_speed_mps)
      why = "body still moving at " + std::to_string(mean_speed) + " m/s (mean over outcome.settle_window_s)";
    if (why.empty())
      s.r.success = true;
    else
      s.fail(5, "timeout", s.event(m, "timeout", 0, "", "programme ended, goal not reached: " + why));
    return true;
  }
  if (s.step >= m.sim.max_steps) {
    s.fail(5, "timeout", s.event(m, "timeout", 0, "", "step budget sim.max_steps exhausted"));
    return true;
  }
  if (opts.wall_limit_s > 0 && (s.step & 1023) == 0 &&
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count() > opts.wall_limit_s) {
    s.r.status = "aborted";
    return true;
  }
  return false;
}

// ---------------------------------------------------------------- perturb
void perturb(const Model& m, RunState& s) {
  const PerturbParams& pp = m.perturb;
  if (!(pp.push_force_n > 0 && s.t >= s.push_start_s && s.t < s.push_start_s + pp.push_duration_s)) return;
  if (!s.pushed) {
    s.pushed = true;
    s.r.events.push_back(s.event(m, "push", 0, "body",
                                 std::to_string(pp.push_force_n) + " N for " + std::to_string(pp.push_duration_s) +
                                     " s along (" + std::to_string(s.push_dir.x()) + ", " + std::to_string(s.push_dir.y()) +
                                     ", " + std::to_string(s.push_dir.z()) + ")"));
  }
  s.mb.add_body_force(pp.push_force_n * s.push_dir);
}

// ---------------------------------------------------------------- integrate
void integrate(const Model& m, RunState& s) {
  if (s.implicit) s.mb.advance_positions(m.sim.dt_s);  // velocities: `solve`
  else s.mb.step(m.sim.dt_s);
  ++s.step;
  s.t = s.step * m.sim.dt_s;
}

}  // namespace

SimResult simulate(const Model& m, const SimOptions& opts) {
  const auto wall0 = std::chrono::steady_clock::now();
  RunState s(m, opts.seed);
  SimResult& r = s.r;
  r.torque_norm_nm = m.robot.torque_norm_nm;
  for (const Stage& st : m.programme.stages) r.stage_names.push_back(st.name);
  r.stage_torque_peak_nm.assign(m.programme.stages.size(), {0, 0, 0});
  r.stage_stance_slip_m.assign(m.programme.stages.size(), {});
  r.stage_balance.assign(m.programme.stages.size(), {});

  if (initialise(m, opts, s)) {
    while (true) {
      if (opts.step_hook && !opts.step_hook(s.t, s.mb)) break;
      if (!sense(m, s)) break;
      programme(m, opts, s);
      drives(m, s);
      contact(m, s);
      perturb(m, s);
      solve(m, s);
      judge(m, s);
      record(m, opts, s);
      if (s.failure || finished(m, opts, wall0, s)) break;
      integrate(m, s);
    }
  }

  if (s.failure) {
    r.failure_mode = s.failure->mode;
    r.failure_stage = s.failure->ev.stage;
    r.failure_time_s = s.failure->ev.t;
    r.events.push_back(s.failure->ev);
  }
  for (int leg = 0; leg < kLegs; ++leg) {
    const FootContact& c = s.feet[leg];
    r.final_normal_n[leg] = c.normal_n;
    r.final_force_n[leg] = c.world_f;
    r.final_contacts[leg] = {c.active ? m.obstacles[c.obstacle].name + "." + surface_name(c.surface) : std::string(),
                             c.active ? Eigen::Vector3d(c.world_f - c.world_f_tangential) : Eigen::Vector3d::Zero(),
                             c.active ? c.world_f_tangential : Eigen::Vector3d::Zero()};
  }
  r.body_final = s.body.world_p;
  r.sim_time_s = s.t;
  r.steps = s.step;
  r.collision_checks = s.watch.full_checks();
  r.track_pos_rms_m = std::sqrt(s.track_sq_sum / double(s.step + 1));
  r.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return r;
}

}  // namespace hexclimb
