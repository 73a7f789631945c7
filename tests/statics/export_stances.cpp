// hexclimb-statics-export: random stances with their C++ μ*, and the forward
// kinematics values an independent formulation needs (tests/statics_crosscheck.py).
//
// For each leg the file holds FK values at q and at q ± h e_k (k = α, β, γ): the
// shank tip and the knee relative to the attachment and the shank's orientation,
// all in the body frame.  The checker builds its Jacobians by finite differences
// of these values (never from this code's axes), its gravity torques from the
// link centres they give, and solves its own LP with scipy.
//
//   hexclimb-statics-export OUT.json [N=50] [SEED=11]
#include <cmath>
#include <fstream>
#include <iostream>

#include <nlohmann/json.hpp>

#include "core/kinematics/leg.hpp"
#include "core/model/obstacles.hpp"
#include "core/sim/rng.hpp"
#include "core/statics/least_friction.hpp"
#include "core/statics/stance.hpp"

using namespace hexclimb;
using Json = nlohmann::ordered_json;

namespace {

Json vec(const Eigen::Vector3d& v) { return Json::array({v.x(), v.y(), v.z()}); }
Json mat(const Eigen::Matrix3d& m) {
  Json a = Json::array();
  for (int r = 0; r < 3; ++r) a.push_back(Json::array({m(r, 0), m(r, 1), m(r, 2)}));
  return a;
}

/// Orientation of the shank link in the body frame: α about (0,0,−s), then β − γ about (s,0,0).
Eigen::Matrix3d shank_rotation(int side, const Eigen::Vector3d& q) {
  return (Eigen::AngleAxisd(-side * q[0], Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(side * (q[1] - q[2]), Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Json fk_entry(const RobotModel& m, int leg, const Eigen::Vector3d& q) {
  const LegGeometry g{m.p.l1, m.p.l2, m.side[leg]};
  const LegKinematics k = leg_kinematics(g, q);
  const Eigen::Matrix3d Rs = shank_rotation(m.side[leg], q);
  // The shank's own axis (0, s, 0) must point from the knee to the tip.
  if ((Rs * Eigen::Vector3d(0, m.side[leg] * m.p.l2, 0) - (k.foot - k.knee)).norm() > 1e-12) {
    std::cerr << "shank_rotation disagrees with leg_kinematics\n";
    std::exit(3);
  }
  return {{"tip", vec(k.foot)}, {"knee", vec(k.knee)}, {"R_shank", mat(Rs)}};
}

struct Draw {
  Rng rng;
  double u(double lo, double hi) { return lo + (hi - lo) * rng.uniform(); }
};

/// Joint angles for foot centres at `feet`; false if a foot is out of reach.
bool solve(const RobotModel& m, Stance& s, const std::array<Eigen::Vector3d, kLegs>& feet) {
  const Eigen::Matrix3d R = s.world_q_body.toRotationMatrix();
  for (int leg = 0; leg < kLegs; ++leg) {
    const IkResult ik = leg_ik({m.p.l1, m.p.l2, m.side[leg]}, R.transpose() * (feet[leg] - s.world_p_body) - m.body_p_attach[leg], 0);
    if (ik.status != IkStatus::Ok) return false;
    s.q[leg] = ik.q;
  }
  return true;
}

/// On (uneven, tilted) ground: feet around their nominal places, surfaces tilted up to 35°.
bool ground(const RobotModel& m, Draw& d, Stance& s) {
  s.world_p_body = Eigen::Vector3d(d.u(-0.05, 0.05), d.u(-0.05, 0.05), d.u(0.12, 0.22));
  s.world_q_body = Eigen::AngleAxisd(d.u(-M_PI, M_PI), Eigen::Vector3d::UnitZ()) *
                   Eigen::AngleAxisd(d.u(-0.25, 0.25), Eigen::Vector3d::UnitX()) *
                   Eigen::AngleAxisd(d.u(-0.25, 0.25), Eigen::Vector3d::UnitY());
  const Eigen::Matrix3d R = s.world_q_body.toRotationMatrix();
  std::array<Eigen::Vector3d, kLegs> feet;
  for (int leg = 0; leg < kLegs; ++leg) {
    Eigen::Vector3d body = m.body_p_attach[leg] + Eigen::Vector3d(d.u(-0.08, 0.08), m.side[leg] * d.u(0.12, 0.28), 0);
    Eigen::Vector3d contact = s.world_p_body + R * body;
    contact.z() = d.u(-0.04, 0.04);
    const double tilt = d.u(0, 35) * M_PI / 180, az = d.u(-M_PI, M_PI);
    const Eigen::Vector3d n(std::sin(tilt) * std::cos(az), std::sin(tilt) * std::sin(az), std::cos(tilt));
    s.world_p_contact[leg] = contact;
    s.world_n[leg] = n;
    feet[leg] = contact + m.p.foot_radius * n;
    s.standing[leg] = d.u(0, 1) < 0.8;
  }
  return solve(m, s, feet);
}

/// On a vertical pole (the climbing stance, SPEC §6.2): body vertical, belly to the pole,
/// feet on its side round the lateral generatrices.
bool pole(const RobotModel& m, Draw& d, Stance& s) {
  const double r = d.u(0.2, 0.28), dist = d.u(0.28, 0.34), zc = d.u(0.5, 0.9);
  const Obstacle pole{"pole", ShapeKind::Cylinder, Eigen::Vector3d(dist, 0, 0), Eigen::Vector3d(r, 0, 2.0), 0, 1, 1};
  s.world_p_body = Eigen::Vector3d(0, 0, zc);
  s.world_q_body = Eigen::AngleAxisd(d.u(-0.1, 0.1), Eigen::Vector3d::UnitX()) *
                   Eigen::AngleAxisd(-M_PI / 2 + d.u(-0.1, 0.1), Eigen::Vector3d::UnitY());
  std::array<Eigen::Vector3d, kLegs> feet;
  for (int leg = 0; leg < kLegs; ++leg) {
    const double polar = d.u(-25, 25) * M_PI / 180;
    const Eigen::Vector3d n(-std::sin(polar), m.side[leg] * std::cos(polar), 0);
    const double z = zc + m.body_p_attach[leg].x() + d.u(-0.06, 0.06);
    s.world_p_contact[leg] = pole.centre + r * n + Eigen::Vector3d(0, 0, z);
    s.world_n[leg] = query(pole, s.world_p_contact[leg] + 0.01 * n).normal;
    feet[leg] = s.world_p_contact[leg] + m.p.foot_radius * n;
    s.standing[leg] = d.u(0, 1) < 0.85;
  }
  return solve(m, s, feet);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << "usage: hexclimb-statics-export OUT.json [N] [SEED]\n";
    return 2;
  }
  const int n = argc > 2 ? std::atoi(argv[2]) : 50;
  Draw d{Rng(argc > 3 ? std::strtoull(argv[3], nullptr, 10) : 11)};
  const RobotModel m{RobotParams{}};
  const Eigen::Vector3d gravity(0, 0, -kGravity);
  const double h = 1e-6;
  Json robot = {{"body_mass", m.p.body_mass},  {"hip_mass", m.p.hip_mass},     {"thigh_mass", m.p.thigh_mass},
                {"shank_mass", m.p.shank_mass}, {"foot_radius", m.p.foot_radius}, {"total_mass", m.total_mass}};
  Json attach = Json::array();
  for (int leg = 0; leg < kLegs; ++leg) attach.push_back(vec(m.body_p_attach[leg]));
  robot["attach"] = attach;
  Json out = {{"robot", robot},          {"gravity", vec(gravity)},      {"pyramid_sides", kPyramidSides},
              {"friction_step", kFrictionStep}, {"friction_max", kFrictionMax}, {"fd_step", h}};
  Json stances = Json::array();
  int made = 0, tries = 0;
  while (made < n && tries < 100 * n) {
    ++tries;
    Stance s;
    const bool on_pole = made % 10 >= 7;  // 30 % pole stances
    if (!(on_pole ? pole(m, d, s) : ground(m, d, s))) continue;
    std::array<double, kJoints> u;
    const double ua = d.u(8, 60), ub = d.u(10, 90), ug = d.u(8, 60);
    for (int j = 0; j < kJoints; ++j) u[j] = j % 3 == 0 ? ua : j % 3 == 1 ? ub : ug;
    StaticsSolver solver;
    const StaticsProblem p = stance_problem(m, u, s, gravity);
    const LeastFriction r = solver.least_friction(p);
    Json legs = Json::array();
    for (int leg = 0; leg < kLegs; ++leg) {
      Json fk = Json::array();
      fk.push_back(fk_entry(m, leg, s.q[leg]));
      for (int k = 0; k < 3; ++k)
        for (double sign : {1.0, -1.0}) {
          Eigen::Vector3d q = s.q[leg];
          q[k] += sign * h;
          fk.push_back(fk_entry(m, leg, q));
        }
      legs.push_back({{"standing", s.standing[leg]},
                      {"contact", vec(s.world_p_contact[leg])},
                      {"normal", vec(s.world_n[leg])},
                      {"fk", fk}});  // fk: q, then +h, −h for α, β, γ
    }
    Json js = {{"kind", on_pole ? "pole" : "ground"},
               {"body_p", vec(s.world_p_body)},
               {"body_R", mat(s.world_q_body.toRotationMatrix())},
               {"u_max", u},
               {"legs", legs},
               {"cpp_mu", std::isfinite(r.mu) ? Json(r.mu) : Json(nullptr)},
               {"cpp_reason", r.reason}};
    stances.push_back(js);
    ++made;
  }
  out["stances"] = stances;
  std::ofstream f(argv[1]);
  f << out.dump(1) << "\n";
  std::cout << "wrote " << made << " stances to " << argv[1] << "\n";
  return made == n ? 0 : 1;
}
