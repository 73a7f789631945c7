// The step pipeline (STYLE.md): sense → programme → inverse kinematics →
// drives → contact forces → multibody integration → metrics and outcome.
#include "core/sim/simulate.hpp"

#include <chrono>
#include <cmath>
#include <iomanip>

#include "core/kinematics/robot_points.hpp"
#include "core/physics/collision.hpp"
#include "core/physics/multibody.hpp"
#include "core/sim/rng.hpp"

namespace hexclimb {

namespace {

const char* kClass[3] = {"alpha", "beta", "gamma"};

/// All that changes during a run (one per run, never shared).
struct RunState {
  explicit RunState(const Model& m, std::uint64_t seed) : mb(m.robot), rng(seed) {}
  Multibody mb;
  Rng rng;
  double t = 0;                                   ///< [s]
  std::int64_t step = 0;
  std::array<FootContact, kLegs> feet{};
  std::array<double, kLegs> alpha_hint{};         ///< last programmed α per leg [rad]
  int stage = -1;                                 ///< stage of the previous step
  std::array<std::optional<Eigen::Vector3d>, kLegs> stand{};  ///< sensed support point per foot, latched per stage [m]
  std::array<double, kLegs> stance_slip_m{};      ///< slip within the current stance phase [m]
  std::array<LegMode, kLegs> last_mode{};
  std::array<bool, kLegs> was_sliding{};
  std::array<bool, kJoints> past_limit{};
  double no_contact_s = 0;
  std::optional<Eigen::Vector3d> settle_from;     ///< body position at the start of the settle window [m]
  double push_start_s = 0;
  bool pushed = false;
  Eigen::Vector3d push_dir = Eigen::Vector3d::UnitX();
  double next_collision_check_s = 0;
  double next_trace_s = 0;
  double track_sq_sum = 0;
  SimResult r;
};

struct Failure {
  int rank;  // within one step: numerical 0, collision 1, fall 2, slip 3, unreachable 4
  std::string mode;
  Event ev;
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
  os << "\n";
}

}  // namespace

SimResult simulate(const Model& m, const SimOptions& opts) {
  const auto wall0 = std::chrono::steady_clock::now();
  RunState s(m, opts.seed);
  SimResult& r = s.r;
  r.torque_norm_nm = m.robot.torque_norm_nm;
  const Programme& prog = m.programme;
  for (const Stage& st : prog.stages) r.stage_names.push_back(st.name);
  r.stage_torque_peak_nm.assign(prog.stages.size(), {0, 0, 0});
  r.stage_stance_slip_m.assign(prog.stages.size(), {});
  const double dt = m.sim.dt_s;
  const PerturbParams& pp = m.perturb;

  // --- Initial state: programmed pose (with random offsets), joints from IK of the initial footholds.
  BaseState base{prog.initial_body.p, prog.initial_body.q, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  if (pp.init_pos_sigma_m > 0) {
    base.world_p.x() += pp.init_pos_sigma_m * s.rng.normal();
    base.world_p.y() += pp.init_pos_sigma_m * s.rng.normal();
  }
  if (pp.init_yaw_sigma_rad > 0)
    base.world_q = Eigen::AngleAxisd(pp.init_yaw_sigma_rad * s.rng.normal(), Eigen::Vector3d::UnitZ()) * base.world_q;
  std::array<double, kJoints> q0{}, qd0{};
  for (int leg = 0; leg < kLegs; ++leg) {
    const Eigen::Vector3d body_r =
        base.world_q.conjugate() * (prog.start_feet[leg] - base.world_p) - m.robot.body_p_attach[leg];
    const IkResult ik = leg_ik(leg_geometry(m.robot, leg), body_r, 0.0);
    if (ik.status != IkStatus::Ok)
      throw InputError("initial stance: foot of leg " + std::to_string(leg + 1) + " is out of reach");
    for (int k = 0; k < 3; ++k) q0[3 * leg + k] = ik.q[k];
    s.alpha_hint[leg] = ik.q[0];
    s.last_mode[leg] = LegMode::Stance;
  }
  s.mb.set_state(base, q0, qd0);
  s.push_start_s = pp.push_start_s + pp.push_start_jitter_s * s.rng.uniform();
  {
    Eigen::Vector3d d(pp.push_dir[0], pp.push_dir[1], pp.push_dir[2]);
    if (d.norm() < 1e-12) {
      const double a = 2 * M_PI * s.rng.uniform();
      d = Eigen::Vector3d(std::cos(a), std::sin(a), 0);
    }
    s.push_dir = d.normalized();
  }
  if (opts.trace) write_trace_header(*opts.trace);

  const double end_t = prog.end_time();
  std::optional<Failure> failure;
  auto fail = [&](int rank, const std::string& mode, Event ev) {
    if (!failure || rank < failure->rank) failure = Failure{rank, mode, std::move(ev)};
  };

  std::array<double, kJoints> phi0{}, phi0_dot{}, torque{}, u{};
  while (true) {
    // ---------------- sense
    const BaseState b = s.mb.base();
    std::array<double, kJoints> q, qd;
    for (int j = 0; j < kJoints; ++j) {
      q[j] = s.mb.q(j);
      qd[j] = s.mb.qd(j);
    }
    // Adaptive footholds: at the start of each stage, every foot in contact
    // stands where it actually is (its centre just touching the surface under it).
    const int stage_now = prog.stage_at(s.t);
    if (m.sim.relatch_footholds && stage_now != s.stage) {
      for (int leg = 0; leg < kLegs; ++leg) {
        const FootContact& c = s.feet[leg];
        if (!c.active) {
          s.stand[leg].reset();
          continue;
        }
        const LegPoints lp = leg_points(m.robot, b, leg, Eigen::Vector3d(q[3 * leg], q[3 * leg + 1], q[3 * leg + 2]),
                                        Eigen::Vector3d::Zero());
        const SurfaceQuery sq = query(m.obstacles[c.obstacle], lp.world_p_foot);
        // The foot centre where the ball would just touch the surface.
        s.stand[leg] = lp.world_p_foot - (sq.distance - m.robot.p.foot_radius) * sq.normal;
      }
    }
    s.stage = stage_now;
    const ProgrammedState ps = prog.eval(s.t, m.sim.relatch_footholds ? &s.stand : nullptr);
    const std::string& stage_name = prog.stages[ps.stage].name;
    auto event = [&](const std::string& kind, int leg, const std::string& link, const std::string& detail) {
      return Event{s.t, kind, stage_name, leg, link, detail};
    };

    // numerical: NaN or beyond physical bounds
    bool bad = !b.world_p.allFinite() || !b.world_v.allFinite() || !b.world_w.allFinite() || !b.world_q.coeffs().allFinite();
    for (int j = 0; j < kJoints; ++j) bad |= !std::isfinite(q[j]) || !std::isfinite(qd[j]);
    if (bad) {
      fail(0, "numerical", event("numerical", 0, "", "NaN in the state"));
      break;
    }
    if (b.world_v.norm() > m.outcome.max_speed_mps)
      fail(0, "numerical", event("numerical", 0, "body", "body speed beyond physical bounds"));

    std::array<LegPoints, kLegs> legs;
    for (int leg = 0; leg < kLegs; ++leg)
      legs[leg] = leg_points(m.robot, b, leg, Eigen::Vector3d(q[3 * leg], q[3 * leg + 1], q[3 * leg + 2]),
                             Eigen::Vector3d(qd[3 * leg], qd[3 * leg + 1], qd[3 * leg + 2]));

    // ---------------- programme → inverse kinematics → φ0, φ̇0
    const Eigen::Matrix3d Rp = ps.body.q.toRotationMatrix();
    for (int leg = 0; leg < kLegs; ++leg) {
      const ProgrammedLeg& pl = ps.legs[leg];
      const Eigen::Vector3d rel = pl.world_p - ps.body.p;
      const Eigen::Vector3d body_r = Rp.transpose() * rel - m.robot.body_p_attach[leg];
      const Eigen::Vector3d body_v = Rp.transpose() * (pl.world_v - ps.body.v - ps.body.w.cross(rel));
      const LegGeometry g = leg_geometry(m.robot, leg);
      const IkResult ik = leg_ik(g, body_r, s.alpha_hint[leg], pl.straighten);
      if (ik.status == IkStatus::Unreachable)
        fail(4, "unreachable", event("unreachable", leg + 1, "", "programmed foot target out of reach"));
      s.alpha_hint[leg] = ik.q[0];
      const Eigen::Vector3d rates = leg_rates(g, ik.q, body_v);
      for (int k = 0; k < 3; ++k) {
        phi0[3 * leg + k] = ik.q[k];
        phi0_dot[3 * leg + k] = rates[k];
      }
    }

    // ---------------- drives
    for (int j = 0; j < kJoints; ++j) {
      const DriveParams& dp = m.drives.cls[j % 3];
      double umax = dp.u_max;
      if (j == pp.drive_joint) umax *= pp.drive_factor;
      double mq = q[j], mqd = qd[j];
      if (pp.noise_angle_rad > 0) mq += pp.noise_angle_rad * s.rng.normal();
      if (pp.noise_rate_rads > 0) mqd += pp.noise_rate_rads * s.rng.normal();
      const DriveOutput d = drive_law(dp, umax, qd[j], phi0[j], phi0_dot[j], mq, mqd);
      torque[j] = d.m;
      u[j] = d.u;
      if (umax > 0) r.max_abs_u_over_umax = std::max(r.max_abs_u_over_umax, std::fabs(d.u) / umax);
      else if (d.u != 0) r.max_abs_u_over_umax = INFINITY;
      if (d.saturated) r.saturation_s[j] += dt;
      r.torque_peak_nm[j] = std::max(r.torque_peak_nm[j], std::fabs(d.m));
      auto& sp = r.stage_torque_peak_nm[ps.stage][j % 3];
      sp = std::max(sp, std::fabs(d.m));
      r.work_j[j] += std::fabs(d.m * qd[j]) * dt;
      const bool past = q[j] < m.robot.joint_min[j] || q[j] > m.robot.joint_max[j];
      if (past && !s.past_limit[j])
        r.events.push_back(event("joint_limit", j / 3 + 1, kClass[j % 3],
                                 "joint " + std::to_string(j) + " past its stop at " + std::to_string(q[j]) + " rad"));
      s.past_limit[j] = past;
      s.mb.add_joint_torque(j, d.m);
    }

    // ---------------- contact forces
    int in_contact = 0;
    for (int leg = 0; leg < kLegs; ++leg) {
      FootContact& c = s.feet[leg];
      foot_contact(m.contact, m.obstacles, legs[leg].world_p_foot, legs[leg].world_v_foot, m.robot.p.foot_radius, &c);
      if (!c.active) continue;
      ++in_contact;
      s.mb.add_link_force_at(3 * leg + 2, c.world_f, c.world_p_contact, legs[leg].world_p_shank_com);
      if (c.depth_m > m.outcome.max_penetration_m)
        fail(0, "numerical", event("numerical", leg + 1, "foot", "foot deeper than outcome.max_penetration_m"));
    }

    // ---------------- slip metrics (stance feet)
    for (int leg = 0; leg < kLegs; ++leg) {
      const FootContact& c = s.feet[leg];
      const LegMode mode = ps.legs[leg].mode;
      if (mode == LegMode::Stance && s.last_mode[leg] == LegMode::Swing) s.stance_slip_m[leg] = 0;  // new stance phase
      s.last_mode[leg] = mode;
      r.slip_total_m += c.slip_step_m;
      r.slip_per_foot_m[leg] += c.slip_step_m;
      r.slip_peak_speed_mps = std::max(r.slip_peak_speed_mps, c.slip_step_m / dt);
      if (mode != LegMode::Stance) {
        s.was_sliding[leg] = false;
        continue;
      }
      s.stance_slip_m[leg] += c.slip_step_m;
      r.stage_stance_slip_m[ps.stage][leg] += c.slip_step_m;
      if (c.sliding && !s.was_sliding[leg]) ++r.slip_events;
      s.was_sliding[leg] = c.sliding;
      if (c.active && c.normal_n > m.outcome.stand_force_n && c.friction > 0)
        r.peak_utilization = std::max(r.peak_utilization, c.tangential_n / (c.friction * c.normal_n));
      if (s.stance_slip_m[leg] > m.outcome.slip_m)
        fail(3, "slip", event("slip", leg + 1, "foot",
                              "stance foot slid " + std::to_string(s.stance_slip_m[leg]) + " m on " +
                                  (c.active ? m.obstacles[c.obstacle].name : std::string("?"))));
    }

    // ---------------- fall
    const double pos_err = (b.world_p - ps.body.p).norm();
    const double ang_err_deg = angle_between(b.world_q, ps.body.q) * 180 / M_PI;
    s.track_sq_sum += pos_err * pos_err;
    r.track_pos_max_m = std::max(r.track_pos_max_m, pos_err);
    r.track_angle_max_deg = std::max(r.track_angle_max_deg, ang_err_deg);
    if (pos_err > m.outcome.fall_pos_m)
      fail(2, "fall", event("fall", 0, "body", "body " + std::to_string(pos_err) + " m from its programmed position"));
    else if (ang_err_deg > m.outcome.fall_angle_deg)
      fail(2, "fall", event("fall", 0, "body", "body orientation " + std::to_string(ang_err_deg) + " deg off"));
    s.no_contact_s = (in_contact == 0 && prog.stages[ps.stage].expect_stance) ? s.no_contact_s + dt : 0;
    if (s.no_contact_s > m.outcome.no_contact_s)
      fail(2, "fall", event("fall", 0, "", "no foot in contact while stance is expected"));

    // ---------------- collision (periodic geometric check)
    if (s.t >= s.next_collision_check_s) {
      s.next_collision_check_s += m.sim.collision_check_s;
      if (auto hit = find_collision(m.robot, b, legs, m.obstacles))
        fail(1, "collision", event("collision", hit->leg, hit->link, "touches " + hit->other));
    }

    // ---------------- trace
    if (opts.trace && s.t >= s.next_trace_s) {
      s.next_trace_s += 1.0 / m.sim.trace_hz;
      std::ostream& os = *opts.trace;
      os << std::setprecision(17);
      os << format_double(s.t) << "," << stage_name << "," << b.world_p.x() << "," << b.world_p.y() << ","
         << b.world_p.z() << "," << b.world_q.w() << "," << b.world_q.x() << "," << b.world_q.y() << ","
         << b.world_q.z() << "," << ps.body.p.x() << "," << ps.body.p.y() << "," << ps.body.p.z();
      for (int j = 0; j < kJoints; ++j) os << "," << q[j];
      for (int j = 0; j < kJoints; ++j) os << "," << phi0[j];
      for (int j = 0; j < kJoints; ++j) os << "," << torque[j];
      for (int l = 0; l < kLegs; ++l) {
        const FootContact& c = s.feet[l];
        os << "," << int(c.active) << "," << c.normal_n << "," << c.tangential_n << "," << int(c.sliding) << ","
           << legs[l].world_p_foot.x() << "," << legs[l].world_p_foot.y() << "," << legs[l].world_p_foot.z() << ","
           << c.world_f.x() << "," << c.world_f.y() << "," << c.world_f.z() << ","
           << (c.active ? m.obstacles[c.obstacle].name + "." + surface_name(c.surface) : std::string());
      }
      os << "\n";
    }

    if (failure) break;

    // ---------------- end of programme: goal
    if (!s.settle_from && s.t >= end_t - std::min(m.outcome.settle_window_s, end_t)) s.settle_from = b.world_p;
    if (s.t >= end_t) {
      GoalView gv{b, s.feet, &m.obstacles};
      std::string why = m.goal ? m.goal(gv) : std::string();
      // Mean speed over the last window: sensor noise makes the instantaneous speed jitter.
      const double window = std::min(m.outcome.settle_window_s, end_t);
      const double mean_speed = s.settle_from ? (b.world_p - *s.settle_from).norm() / window : b.world_v.norm();
      if (why.empty() && mean_speed > m.outcome.settle_speed_mps)
        why = "body still moving at " + std::to_string(mean_speed) + " m/s (mean over outcome.settle_window_s)";
      if (why.empty()) {
        r.success = true;
      } else {
        fail(5, "timeout", event("timeout", 0, "", "programme ended, goal not reached: " + why));
      }
      break;
    }
    if (s.step >= m.sim.max_steps) {
      fail(5, "timeout", event("timeout", 0, "", "step budget sim.max_steps exhausted"));
      break;
    }
    if (opts.wall_limit_s > 0 && (s.step & 1023) == 0) {
      const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
      if (wall > opts.wall_limit_s) {
        r.status = "aborted";
        break;
      }
    }

    // ---------------- perturbation push
    if (pp.push_force_n > 0 && s.t >= s.push_start_s && s.t < s.push_start_s + pp.push_duration_s) {
      if (!s.pushed) {
        s.pushed = true;
        r.events.push_back(event("push", 0, "body",
                                 std::to_string(pp.push_force_n) + " N for " + std::to_string(pp.push_duration_s) +
                                     " s along (" + std::to_string(s.push_dir.x()) + ", " + std::to_string(s.push_dir.y()) +
                                     ", " + std::to_string(s.push_dir.z()) + ")"));
      }
      s.mb.add_body_force(pp.push_force_n * s.push_dir);
    }

    // ---------------- integrate
    s.mb.step(dt);
    ++s.step;
    s.t = s.step * dt;
  }

  if (failure) {
    r.failure_mode = failure->mode;
    r.failure_stage = failure->ev.stage;
    r.failure_time_s = failure->ev.t;
    r.events.push_back(failure->ev);
  }
  for (int leg = 0; leg < kLegs; ++leg) {
    r.final_normal_n[leg] = s.feet[leg].normal_n;
    r.final_force_n[leg] = s.feet[leg].world_f;
  }
  const BaseState bf = s.mb.base();
  r.body_final = bf.world_p;
  r.sim_time_s = s.t;
  r.steps = s.step;
  r.track_pos_rms_m = std::sqrt(s.track_sq_sum / double(s.step + 1));
  r.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return r;
}

}  // namespace hexclimb
