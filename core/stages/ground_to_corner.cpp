#include "core/stages/ground_to_corner.hpp"

#include <algorithm>
#include <cmath>

#include "core/motion/blend.hpp"
#include "core/sim/params.hpp"

namespace hexclimb {

GroundStance corner_ground_stance(const CornerFrame& f, const GroundToCornerParams& p) {
  return gallop_ground_stance(f.robot, f.p.h0, p.ground_x_star, p.ground_foot_span, p.ground_middle_ahead);
}

double corner_rise_paper(const CornerFrame& f, const GroundToCornerParams& p, double tau) {
  const double T = p.stage_time;
  const double u = tau <= 0 ? 0.0 : tau <= 1.5 * T ? tau : tau < 2 * T ? 1.5 * T : tau - 0.5 * T;
  return std::min(p.v_s * p.x_star / T * u, f.robot.p.a);
}

double corner_rise(const CornerFrame& f, const GroundToCornerParams& p, double tau) {
  // (1.1)'s breakpoints: rising to ζ'(1.5t*) = 1.5 v_s x* by τ = 1.5t*, still until 2t*, then
  // rising to a at τ_a = 0.5t* + a t* / (v_s x*).  Between them the body's pitch ψ
  // (ζ_s = a sin ψ) is λ-blended (SPEC §4), so that the body is at rest at each breakpoint and
  // the rear edge's speed, a ψ̇ sin ψ, stays bounded (with ζ_s linear in time it grows without
  // bound as the body turns vertical).
  const double T = p.stage_time, a = f.robot.p.a;
  const double z1 = std::min(1.5 * p.v_s * p.x_star, a), ta = 0.5 * T + a * T / (p.v_s * p.x_star);
  const double psi1 = std::asin(z1 / a), psi2 = M_PI / 2;
  double psi;
  if (tau <= 0) psi = 0;
  else if (tau < 1.5 * T) psi = psi1 * blend(tau, 0, 1.5 * T).lambda;
  else if (tau <= 2 * T || z1 >= a) psi = psi1;
  else if (tau < ta) psi = psi1 + (psi2 - psi1) * blend(tau, 2 * T, ta - 2 * T).lambda;
  else psi = psi2;
  return tau >= ta || psi >= psi2 ? a : a * std::sin(psi);
}

BodyPose corner_rise_pose(const CornerFrame& f, double s) {
  const double a = f.robot.p.a, c = std::sqrt(std::max(0.0, a * a - s * s));
  const Eigen::Vector3d F(f.D - f.d, 0, f.p.h0 + s), R(f.D - f.d - c, 0, f.p.h0);
  BodyPose b;
  b.p = (F + R) / 2;
  b.q = Eigen::Quaterniond(Eigen::AngleAxisd(-std::atan2(s, c), Eigen::Vector3d::UnitY()));
  return b;
}

double append_ground_to_corner(ProgrammeBuilder& b, const CornerFrame& f, const PoleSwingParams& sw,
                               const GroundToCornerParams& p) {
  const RobotModel& r = f.robot;
  const double a = r.p.a, xs = p.x_star, T = p.stage_time, h0 = f.p.h0;
  const double t0 = b.now();
  auto onto_g = [&](int leg, double z, const BodyPose& at) {
    return f.onto_at_ratio(sw, leg, z, at, p.ground_press_ratio);
  };
  // Stages 1–3: the body law (1.1), one function of time over the three stages.
  auto law = [f, p, t0](double t) { return corner_rise_pose(f, corner_rise(f, p, t - t0)); };
  const BodyPath rising = differentiated_path(law);
  const double t_end = t0 + 3 * T;
  auto at_end_of = [&](int k) { return law(t0 + k * T); };
  // The body must stand vertical by the end of stage 3 (the paper's "by the start of stage 4").
  if (corner_rise_paper(f, p, 3 * T) < a - 1e-9)
    throw InputError("corner.v_s * corner.x_star = " + format_double(p.v_s * p.x_star) +
                     " m: the body law (1.1) does not bring the body vertical within stages 1-3 (needs v_s x* >= a / 2.5 = " +
                     format_double(a / 2.5) + " m)");
  BodyPath path13 = [rising, law, t0, t_end](double t) {
    if (t <= t0 || t >= t_end) return law(t);  // at rest outside
    return rising(t);
  };
  const double z2 = h0 + a - p.k_front1 * xs;
  {
    const BodyPose end = at_end_of(1);
    b.stage_path("ground_to_corner.1", T, path13, end, {onto_g(4, z2, end), onto_g(5, z2, end)});
  }
  {
    const BodyPose end = at_end_of(2);
    std::vector<ProgrammeBuilder::Swing> rear;
    for (int leg : {0, 1})
      rear.push_back({leg, b.chord_end(leg) + Eigen::Vector3d(p.k_rear2 * xs, 0, 0), Eigen::Vector3d::UnitZ(), sw.step_height,
                      false, Eigen::Vector3d::Zero(), sw.chord_window});
    b.stage_path("ground_to_corner.2", T, path13, end, rear);
  }
  const double z1 = z2 - p.k_middle3_a * a + xs;
  const BodyPose vertical = f.on_surface(h0 + a / 2);
  b.stage_path("ground_to_corner.3", T, path13, vertical, {onto_g(2, z1, vertical), onto_g(3, z1, vertical)});
  {
    const double z = b.chord_end(4).z() + p.k_front4 * xs;
    b.stage("ground_to_corner.4", T, vertical, {onto_g(4, z, vertical), onto_g(5, z, vertical)});
  }
  {
    const double z0 = h0 - p.k_rear5 * xs;
    std::vector<ProgrammeBuilder::Swing> rear;
    for (int leg : {0, 1}) {
      rear.push_back(f.onto(sw, leg, z0, vertical));
      rear.back().e_n = Eigen::Vector3d(0, r.side[leg], p.rear5_lift).normalized();
    }
    b.stage("ground_to_corner.5", T, vertical, rear);
  }
  // Stages 6–8: the body rises x* per stage at constant speed (the paper's linear law).
  const double zc5 = vertical.p.z();
  const double t5 = b.now();
  auto rise_law = [f, zc5, t5, xs, T](double t) { return f.on_surface(zc5 + xs * std::clamp((t - t5) / T, 0.0, 3.0)); };
  const BodyPath rising68 = differentiated_path(rise_law);
  const double t8 = t5 + 3 * T;
  BodyPath path68 = [rising68, rise_law, t5, t8](double t) {
    if (t <= t5 || t >= t8) return rise_law(t);
    return rising68(t);
  };
  const double z_front5 = b.chord_end(4).z();
  {
    const BodyPose end = f.on_surface(zc5 + xs);
    const double z = z_front5 - a / 2 - p.k_middle6 * xs;
    b.stage_path("ground_to_corner.6", T, path68, end, {f.onto(sw, 2, z, end), f.onto(sw, 3, z, end)});
  }
  {
    const BodyPose end = f.on_surface(zc5 + 2 * xs);
    const double z = b.chord_end(4).z() + 2 * xs;
    b.stage_path("ground_to_corner.7", T, path68, end, {f.onto(sw, 4, z, end), f.onto(sw, 5, z, end)});
  }
  {
    const BodyPose end = f.on_surface(zc5 + 3 * xs);
    const double z = b.chord_end(0).z() + 2 * xs;
    b.stage_path("ground_to_corner.8", T, path68, end, {f.onto(sw, 0, z, end), f.onto(sw, 1, z, end)});
  }
  return zc5 + 3 * xs;
}

}  // namespace hexclimb
