#include "core/control/balance_design.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>

#include "core/kinematics/leg.hpp"
#include "core/physics/multibody.hpp"
#include "core/sim/model.hpp"
#include "core/statics/programme_statics.hpp"

namespace hexclimb {

namespace {

using Vec = Eigen::Matrix<double, 6 + kJoints, 1>;

/// The rigid rotation about the line (p0, u) at unit rate, in Multibody::velocity()'s coordinates.
Vec rotation_about(const Eigen::Vector3d& p0, const Eigen::Vector3d& u, const Eigen::Vector3d& base_p) {
  Vec v = Vec::Zero();
  v.head<3>() = u.cross(base_p - p0);
  v.segment<3>(3) = u;
  return v;
}

/// Gains (k1, k2, k3, k4) of the generalised force Q_ψ = −k1 θ − k2 θ̇ − k4 ψ − k3 ψ̇.
struct K4 {
  double k1, k2, k3, k4;
};
K4 gains_of(const BalancePlant& p, const BalanceParams& law) {
  return {law.c3 * p.xi_per_rad, law.c4 * p.xi_per_rad, 2 * (law.c7 + p.c_e), 2 * law.c6};
}

/// One derivative of the reduced model: x = (θ, ψ, θ̇, ψ̇).  `u_out`: U3 − G3 before the clamp.
/// `held`: four feet stand, the body is held and the pole returns (U3 − G3 = c5 (χ1 ψ + χ2 ψ̇) + c2 ψ̇).
Eigen::Vector4d reduced_rate(const BalancePlant& p, const BalanceParams& law, const Eigen::Vector4d& x, double force_y,
                             bool saturate, bool linear, bool held, double* u_out) {
  const double th = x[0], ps = x[1], thd = x[2], psd = x[3];
  const double g = p.xi_per_rad;
  double u = held ? law.c5 * (p.beta_kp * ps + p.beta_kd * psd) + law.c2 * psd
                  : (law.c3 * g * (linear ? th : std::sin(th)) + law.c4 * g * thd * (linear ? 1.0 : std::cos(th))) / 2 +
                        law.c6 * ps + law.c7 * psd;
  if (u_out) *u_out = u;
  if (saturate) u = std::clamp(u, -p.u_max, p.u_max);
  const double m3 = u + p.c_e * psd;  // M3 = U3 − c_e β̇3, β3 = −ψ
  const double q_theta = p.gravity_k * (linear ? th : std::sin(th)) + force_y * p.push_arm_m;
  const double q_psi = -2 * m3;
  if (held && p.roll_k_four <= 0) return {0, psd, 0, q_psi / p.inertia_pole};  // the body held
  const double q_roll = held ? -p.roll_k_four * th - p.roll_c_four * thd : 0.0;
  Eigen::Matrix2d M;
  M << p.inertia_theta, p.inertia_cross, p.inertia_cross, p.inertia_pole;
  const Eigen::Vector2d acc = M.ldlt().solve(Eigen::Vector2d(held ? q_roll : q_theta, q_psi));
  return {thd, psd, acc[0], acc[1]};
}

/// RK4 over [0, horizon] at 0.25 ms; `visit(t, x, u)` after each step.
/// Four feet stand over [land_s, land_s + four_s) and from land_s + four_s + next_s on; the
/// body is held there (θ̇ = 0) unless the plant has its four-foot roll.
template <class F>
void integrate_reduced(const BalancePlant& p, const BalanceParams& law, Eigen::Vector4d x, double force_y, double push_s,
                       bool saturate, bool linear, double horizon_s, F visit, double land_s = INFINITY,
                       double four_s = INFINITY, double next_s = 0) {
  constexpr double h = 2.5e-4;
  const int n = int(std::ceil(horizon_s / h));
  for (int i = 0; i < n; ++i) {
    const double t = i * h;
    const bool held = t >= land_s && !(t >= land_s + four_s && t < land_s + four_s + next_s);
    if (held && p.roll_k_four <= 0) x[2] = 0;
    const double f = t < push_s && !held ? force_y : 0.0;
    double u = 0;
    const Eigen::Vector4d a = reduced_rate(p, law, x, f, saturate, linear, held, &u);
    const Eigen::Vector4d b = reduced_rate(p, law, x + h / 2 * a, f, saturate, linear, held, nullptr);
    const Eigen::Vector4d c = reduced_rate(p, law, x + h / 2 * b, f, saturate, linear, held, nullptr);
    const Eigen::Vector4d d = reduced_rate(p, law, x + h * c, f, saturate, linear, held, nullptr);
    x += h / 6 * (a + 2 * b + 2 * c + d);
    visit(t + h, x, u);
  }
}

}  // namespace

BalancePlant balance_plant(const RobotModel& robot, const Stance& s, const DriveParams& beta) {
  std::array<int, 2> pair{-1, -1};
  int n = 0;
  for (int leg = 0; leg < kLegs; ++leg)
    if (s.standing[leg]) {
      if (n < 2) pair[std::size_t(n)] = leg;
      ++n;
    }
  if (n != 2) throw std::invalid_argument("balance_plant: the stance must have exactly two standing feet, it has " + std::to_string(n));
  BalancePlant p;
  p.c_e = beta.c_e;
  p.u_max = beta.u_max;
  p.beta_kp = beta.kp;
  p.beta_kd = beta.kd;
  const double rf = robot.p.foot_radius;
  const Eigen::Vector3d ca = s.world_p_contact[std::size_t(pair[0])] + rf * s.world_n[std::size_t(pair[0])];
  const Eigen::Vector3d cb = s.world_p_contact[std::size_t(pair[1])] + rf * s.world_n[std::size_t(pair[1])];
  Eigen::Vector3d u = (cb - ca).normalized();
  const Eigen::Vector3d com = robot_com(robot, s.world_p_body, s.world_q_body, s.q);
  const Eigen::Vector3d r = com - ca;
  // ξ_c's direction as the law has it (core/control/balance.cpp): horizontal across the line, towards the body's left.
  Eigen::Vector3d uh(u.x(), u.y(), 0);
  uh.normalize();
  Eigen::Vector3d across(-uh.y(), uh.x(), 0);
  if (across.dot(s.world_q_body * Eigen::Vector3d::UnitY()) < 0) across = -across;
  if (across.dot(u.cross(r)) < 0) u = -u;
  p.world_p_line = ca;
  p.world_u_line = u;
  p.xi_per_rad = across.dot(u.cross(r));
  p.xi_stance_m = across.dot(r);
  const Eigen::Vector3d r_perp = r - r.dot(u) * u;
  p.gravity_k = robot.total_mass * kGravity * r_perp.z();
  p.push_arm_m = u.cross(s.world_p_body - ca).y();

  Multibody mb(robot);
  std::array<double, kJoints> q{}, qd{};
  for (int leg = 0; leg < kLegs; ++leg)
    for (int k = 0; k < 3; ++k) q[std::size_t(3 * leg + k)] = s.q[std::size_t(leg)][k];
  mb.set_state({s.world_p_body, s.world_q_body, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()}, q, qd);
  const Eigen::MatrixXd M = mb.mass_blocks().dense();
  const Vec v_theta = rotation_about(ca, u, s.world_p_body);
  Vec v_psi = Vec::Zero();
  v_psi[6 + kBalanceJoint3] = -1;
  v_psi[6 + kBalanceJoint4] = 1;
  p.inertia_theta = v_theta.dot(M * v_theta);
  p.inertia_pole = v_psi.dot(M * v_psi);
  p.inertia_cross = v_theta.dot(M * v_psi);
  return p;
}

BalanceParams place_balance_poles(const BalancePlant& p, const std::array<std::complex<double>, 4>& poles,
                                  const BalanceParams& base) {
  // Π (s − s_i) = s⁴ + a3 s³ + a2 s² + a1 s + a0.
  std::array<std::complex<double>, 5> c{1.0, 0.0, 0.0, 0.0, 0.0};  // c[k]: coefficient of s^(4−k)
  int deg = 0;
  for (const auto& si : poles) {
    for (int k = deg + 1; k >= 1; --k) c[std::size_t(k)] -= si * c[std::size_t(k - 1)];
    ++deg;
  }
  const double a3 = c[1].real(), a2 = c[2].real(), a1 = c[3].real(), a0 = c[4].real();
  const double D = p.inertia_theta * p.inertia_pole - p.inertia_cross * p.inertia_cross;
  const double K = p.gravity_k, IO = p.inertia_theta, Ip = p.inertia_pole, Ic = p.inertia_cross;
  const double k4 = -a0 * D / K, k3 = -a1 * D / K;
  const double k2 = (IO * k3 - a3 * D) / Ic, k1 = (IO * k4 - K * Ip - a2 * D) / Ic;
  BalanceParams out = base;
  out.c3 = k1 / p.xi_per_rad;
  out.c4 = k2 / p.xi_per_rad;
  out.c6 = k4 / 2;
  out.c7 = k3 / 2 - p.c_e;
  return out;
}

std::array<std::complex<double>, 4> balance_poles(const BalancePlant& p, const BalanceParams& law) {
  const K4 k = gains_of(p, law);
  const double D = p.inertia_theta * p.inertia_pole - p.inertia_cross * p.inertia_cross;
  const double K = p.gravity_k, IO = p.inertia_theta, Ip = p.inertia_pole, Ic = p.inertia_cross;
  const double a3 = (IO * k.k3 - Ic * k.k2) / D, a2 = (IO * k.k4 - K * Ip - Ic * k.k1) / D, a1 = -K * k.k3 / D,
               a0 = -K * k.k4 / D;
  Eigen::Matrix4d C = Eigen::Matrix4d::Zero();  // companion matrix
  C(0, 0) = -a3;
  C(0, 1) = -a2;
  C(0, 2) = -a1;
  C(0, 3) = -a0;
  C(1, 0) = C(2, 1) = C(3, 2) = 1;
  const Eigen::EigenSolver<Eigen::Matrix4d> es(C);
  std::array<std::complex<double>, 4> out;
  for (int i = 0; i < 4; ++i) out[std::size_t(i)] = es.eigenvalues()[i];
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) {
    return std::abs(a) != std::abs(b) ? std::abs(a) < std::abs(b) : a.imag() < b.imag();
  });
  return out;
}

BalanceFigures balance_figures(const BalancePlant& p, const BalanceParams& law, double push_duration_s) {
  BalanceFigures f;
  f.poles = balance_poles(p, law);
  f.damping_min = INFINITY;
  f.slowest_rate = INFINITY;
  for (const auto& s : f.poles) {
    f.damping_min = std::min(f.damping_min, -s.real() / std::abs(s));
    f.bandwidth_rads = std::max(f.bandwidth_rads, std::abs(s));
    f.slowest_rate = std::min(f.slowest_rate, -s.real());
  }
  // The linear region: from ξ_c = 1 mm at rest, the peak |U3 − G3|; U is linear in the offset.
  double u_peak = 0;
  Eigen::Vector4d x0(0.001 / p.xi_per_rad, 0, 0, 0);
  integrate_reduced(p, law, x0, 0, 0, false, true, 6.0, [&](double, const Eigen::Vector4d& x, double u) {
    u_peak = std::max(u_peak, std::fabs(u));
    f.psi_peak_per_mm = std::max(f.psi_peak_per_mm, std::fabs(x[1]));
  });
  f.linear_xi_m = u_peak > 0 ? 0.001 * p.u_max / u_peak : INFINITY;
  // 1 N·s along y over the push's duration.
  integrate_reduced(p, law, Eigen::Vector4d::Zero(), 1.0 / push_duration_s, push_duration_s, false, true, 6.0,
                    [&](double, const Eigen::Vector4d& x, double u) {
                      f.xi_peak_per_ns = std::max(f.xi_peak_per_ns, std::fabs(p.xi_per_rad * x[0]));
                      f.psi_peak_per_ns = std::max(f.psi_peak_per_ns, std::fabs(x[1]));
                      f.u_peak_per_ns = std::max(f.u_peak_per_ns, std::fabs(u));
                    });
  return f;
}

double balance_settling_time(const BalancePlant& p, const BalanceParams& law, double xi0_m, double band_m) {
  double last = 0;
  integrate_reduced(p, law, Eigen::Vector4d(xi0_m / p.xi_per_rad, 0, 0, 0), 0, 0, false, true, 10.0,
                    [&](double t, const Eigen::Vector4d& x, double) {
                      if (std::fabs(p.xi_per_rad * x[0]) > band_m) last = t;
                    });
  return last;
}

BalancePushResult balance_push(const BalancePlant& p, const BalanceParams& law, double impulse_ns, double duration_s,
                               double swing_limit_rad, double two_feet_s, double four_feet_s, double next_two_feet_s,
                               double horizon_s) {
  BalancePushResult r;
  Eigen::Vector4d last = Eigen::Vector4d::Zero();
  bool out = false;
  integrate_reduced(p, law, Eigen::Vector4d::Zero(), impulse_ns / duration_s, duration_s, true, false, horizon_s,
                    [&](double, const Eigen::Vector4d& x, double u) {
                      if (out) return;
                      r.psi_peak_rad = std::max(r.psi_peak_rad, std::fabs(x[1]));
                      r.xi_peak_m = std::max(r.xi_peak_m, std::fabs(p.xi_per_rad * std::sin(x[0])));
                      if (std::fabs(u) > p.u_max) r.saturated_s += 2.5e-4;
                      if (std::fabs(x[1]) > swing_limit_rad || std::fabs(x[0]) > 1.0) out = true;
                      last = x;
                    },
                    two_feet_s, four_feet_s, next_two_feet_s);
  if (out) {
    r.limit = std::fabs(last[1]) > swing_limit_rad ? "swing" : "fall";
    return r;
  }
  r.recovered = (std::isfinite(two_feet_s) || std::fabs(p.xi_per_rad * last[0]) < 1e-3) && std::fabs(last[3]) < 0.05;
  if (!r.recovered) r.limit = "fall";
  return r;
}

BalancePushLimit balance_push_limit(const BalancePlant& p, const BalanceParams& law, double duration_s,
                                    double swing_limit_rad, double two_feet_s, double four_feet_s, double next_two_feet_s) {
  const auto push = [&](double impulse) {
    return balance_push(p, law, impulse, duration_s, swing_limit_rad, two_feet_s, four_feet_s, next_two_feet_s);
  };
  double lo = 0, hi = 1;
  while (push(hi).recovered && hi < 1e3) {
    lo = hi;
    hi *= 2;
  }
  while (hi - lo > 0.01) {
    const double mid = (lo + hi) / 2;
    (push(mid).recovered ? lo : hi) = mid;
  }
  BalancePushLimit out;
  out.impulse_ns = lo;
  const BalancePushResult at = push(lo);
  out.psi_peak_rad = at.psi_peak_rad;
  out.saturated_s = at.saturated_s;
  out.limit = push(hi).limit;
  return out;
}

void four_foot_roll(const RobotModel& robot, const Stance& s, const std::array<DriveParams, 3>& drives,
                    double contact_stiffness, BalancePlant* p) {
  Eigen::Vector3d mid = Eigen::Vector3d::Zero();
  int n = 0;
  for (int leg = 0; leg < kLegs; ++leg)
    if (s.standing[leg]) {
      mid += s.world_p_contact[std::size_t(leg)] + robot.p.foot_radius * s.world_n[std::size_t(leg)];
      ++n;
    }
  if (n < 3) throw std::invalid_argument("four_foot_roll: the stance must have at least three standing feet");
  mid /= n;
  Eigen::Vector3d u = p->world_u_line;  // the two-foot line's sense, through the four feet's middle
  u = Eigen::Vector3d(u.x(), u.y(), 0).normalized();
  const Eigen::Matrix3d Kj = Eigen::Vector3d(drives[0].kp, drives[1].kp, drives[2].kp).asDiagonal();
  const Eigen::Matrix3d Dj = Eigen::Vector3d(drives[0].kd, drives[1].kd, drives[2].kd).asDiagonal();
  double k = 0, c = 0;
  for (int leg = 0; leg < kLegs; ++leg) {
    if (!s.standing[leg]) continue;
    const Eigen::Vector3d q = s.q[std::size_t(leg)];
    const Eigen::Vector3d foot = leg_fk({robot.p.l1, robot.p.l2, robot.side[leg]}, q);
    const Eigen::Matrix3d J =
        leg_statics(robot, leg, s.world_q_body, q, foot, Eigen::Vector3d::Zero()).world_J;
    const Eigen::Matrix3d Kf =
        (J * Kj.inverse() * J.transpose() + Eigen::Matrix3d::Identity() / contact_stiffness).inverse();
    const Eigen::Matrix3d Df = (J * Dj.inverse() * J.transpose()).inverse();
    const Eigen::Vector3d pf = s.world_p_contact[std::size_t(leg)] + robot.p.foot_radius * s.world_n[std::size_t(leg)];
    const Eigen::Vector3d r = u.cross(pf - mid);  // the leg's deflection per rad of the body's roll
    k += r.dot(Kf * r);
    c += r.dot(Df * r);
  }
  const Eigen::Vector3d com = robot_com(robot, s.world_p_body, s.world_q_body, s.q);
  const Eigen::Vector3d rc = com - mid;
  p->roll_k_four = k - robot.total_mass * kGravity * (rc - rc.dot(u) * u).z();
  p->roll_c_four = c;
}

BalanceTimeline crossing_timeline(const Model& m, const std::string& stage) {
  const auto& st = m.programme.stages;
  std::size_t i = 0;
  while (i < st.size() && st[i].name != stage) ++i;
  if (i + 2 >= st.size()) throw std::invalid_argument("crossing_timeline: no stage " + stage + " followed by two more");
  const double share = m.balance.lift_share;
  const auto T = [&](std::size_t k) { return st[k].t1 - st[k].t0; };
  BalanceTimeline tl;
  tl.two_feet_s = (0.5 - share) * T(i);
  tl.four_feet_s = share * T(i) + T(i + 1) + share * T(i + 2);
  tl.next_two_feet_s = (1 - 2 * share) * T(i + 2);
  tl.body_stage = st[i + 1].name;
  return tl;
}

Stance mid_stage_stance(const Model& m, const std::string& stage) {
  double mid = NAN;
  for (const Stage& st : m.programme.stages)
    if (st.name == stage) mid = (st.t0 + st.t1) / 2;
  if (std::isnan(mid)) throw std::invalid_argument("mid_stage_stance: no stage " + stage);
  const ProgrammeStances ps = programme_stances(m, 0.01);
  const StaticsSample* best = nullptr;
  for (const StaticsSample& s : ps.samples)
    if (!best || std::fabs(s.t_s - mid) < std::fabs(best->t_s - mid)) best = &s;
  return best->stance;
}

std::array<std::complex<double>, 4> designed_balance_poles() {
  using C = std::complex<double>;
  return {C(-2, -1), C(-2, 1), C(-5, -2), C(-5, 2)};
}

}  // namespace hexclimb
