// The statics LP (SPEC §9) against cases with a known answer.
#include <cmath>

#include <gtest/gtest.h>

#include "core/kinematics/leg.hpp"
#include "core/model/obstacles.hpp"
#include "core/physics/multibody.hpp"
#include "core/sim/model.hpp"
#include "core/statics/least_friction.hpp"
#include "core/statics/stance.hpp"

using namespace hexclimb;

namespace {

constexpr double kDeg = M_PI / 180;

std::array<double, kJoints> limits(double alpha, double beta, double gamma) {
  std::array<double, kJoints> u;
  for (int j = 0; j < kJoints; ++j) u[j] = j % 3 == 0 ? alpha : j % 3 == 1 ? beta : gamma;
  return u;
}
std::array<double, kJoints> default_limits() { return limits(50, 80, 50); }

/// Joint angles putting each foot centre at `world_foot` (knee-up IK).
void solve_legs(const RobotModel& m, Stance& s, const std::array<Eigen::Vector3d, kLegs>& world_foot) {
  const Eigen::Matrix3d R = s.world_q_body.toRotationMatrix();
  for (int leg = 0; leg < kLegs; ++leg) {
    const Eigen::Vector3d body_r = R.transpose() * (world_foot[leg] - s.world_p_body) - m.body_p_attach[leg];
    const IkResult ik = leg_ik({m.p.l1, m.p.l2, m.side[leg]}, body_r, 0.0);
    ASSERT_EQ(ik.status, IkStatus::Ok) << "leg " << leg + 1;
    s.q[leg] = ik.q;
  }
}

/// The walk's standing stance: body 0.18 m up, feet 0.24 m outboard of their attachments, on level ground.
Stance ground_stance(const RobotModel& m) {
  Stance s;
  s.world_p_body = Eigen::Vector3d(0, 0, 0.18);
  std::array<Eigen::Vector3d, kLegs> feet;
  for (int leg = 0; leg < kLegs; ++leg) {
    feet[leg] = m.body_p_attach[leg] + Eigen::Vector3d(0, m.side[leg] * 0.24, 0);
    feet[leg].z() = m.p.foot_radius;
    s.standing[leg] = true;
    s.world_p_contact[leg] = Eigen::Vector3d(feet[leg].x(), feet[leg].y(), 0);
    s.world_n[leg] = Eigen::Vector3d::UnitZ();
  }
  solve_legs(m, s, feet);
  return s;
}

Eigen::Vector3d tilted_gravity(double theta, double psi) {
  return kGravity * Eigen::Vector3d(std::sin(theta) * std::cos(psi), std::sin(theta) * std::sin(psi), -std::cos(theta));
}

/// The robot hugging a convex right-angle corner (house corner, SPEC §6): body
/// vertical, belly towards the edge, left feet on one face, right feet on the other.
struct CornerStance {
  Obstacle corner;
  Stance s;
};
CornerStance corner_stance(const RobotModel& m, double d = 0.08, double Y = 0.12) {
  CornerStance c;
  c.corner = {"corner", ShapeKind::Corner, Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 2.0), M_PI, 1, 1};
  Stance& s = c.s;
  const double zc = 0.8;
  s.world_p_body = Eigen::Vector3d(-d, 0, zc);
  s.world_q_body = Eigen::Quaterniond(Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitY()));  // body x up, belly +x
  std::array<Eigen::Vector3d, kLegs> feet;
  for (int leg = 0; leg < kLegs; ++leg) {
    const double z = zc + m.body_p_attach[leg].x();
    const Eigen::Vector3d surface(Y, m.side[leg] * Y, z);  // on the face of this side (45° from the heading)
    feet[leg] = surface + m.p.foot_radius * Eigen::Vector3d(-1, m.side[leg], 0).normalized();
    s.standing[leg] = true;
    const SurfaceQuery at = query(c.corner, feet[leg]);
    s.world_p_contact[leg] = feet[leg] - at.distance * at.normal;
    s.world_n[leg] = at.normal;
  }
  solve_legs(m, s, feet);
  return c;
}

}  // namespace

TEST(Statics, PyramidOverstatementIsUnderHalfAPercent) {
  EXPECT_NEAR(pyramid_overstatement(32), 1 / std::cos(M_PI / 32) - 1, 1e-15);
  EXPECT_LT(pyramid_overstatement(32), 0.005);
  EXPECT_GT(pyramid_overstatement(32), 0.0048);
  EXPECT_THROW(StaticsSolver(StaticsOptions{16, true}), std::logic_error);
}

TEST(Statics, LegStaticsMatchesKinematicsAndFiniteDifferences) {
  const RobotModel m{RobotParams{}};
  const Eigen::Quaterniond R(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, -2, 0.5).normalized()));
  for (int leg = 0; leg < kLegs; ++leg) {
    const Eigen::Vector3d q(0.3 - 0.1 * leg, 0.5, 1.1 + 0.05 * leg);
    const LegGeometry g{m.p.l1, m.p.l2, m.side[leg]};
    // At the shank tip the contact Jacobian is the leg Jacobian.
    const LegStatics tip = leg_statics(m, leg, R, q, leg_fk(g, q), Eigen::Vector3d(0, 0, -kGravity));
    EXPECT_LT((tip.world_J - R.toRotationMatrix() * leg_jacobian(g, q)).norm(), 1e-12);
    // Gravity torque = −∂(potential)/∂q … with V = −Σ m g·p: g_leg = ∂V/∂q (the drive holds the links).
    auto potential = [&](const Eigen::Vector3d& qq) {
      const LegKinematics k = leg_kinematics(g, qq);
      const Eigen::Vector3d gb = R.conjugate() * Eigen::Vector3d(0, 0, -kGravity);
      return -(m.p.thigh_mass * gb.dot(k.knee / 2) + m.p.shank_mass * gb.dot((k.knee + k.foot) / 2));
    };
    for (int k = 0; k < 3; ++k) {
      Eigen::Vector3d dq = Eigen::Vector3d::Zero();
      dq[k] = 1e-6;
      EXPECT_NEAR(tip.g_nm[k], (potential(q + dq) - potential(q - dq)) / 2e-6, 1e-6) << "leg " << leg + 1 << " joint " << k;
    }
  }
}

TEST(Statics, TorqueSignConventionHoldsABulletLegStill) {
  // Fixed body; leg 3 at a pose with a force on its foot at the contact point below the tip.
  // The drive torques τ = g_leg − Jᵀ f must leave every joint at rest.
  const RobotModel m{RobotParams{}};
  Multibody mb(m, /*fixed_base=*/true);
  const BaseState base{Eigen::Vector3d(0, 0, 1.0), Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX())),
                       Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  std::array<double, kJoints> q{}, qd{};
  for (int j = 0; j < kJoints; ++j) q[j] = j % 3 == 0 ? 0.2 : j % 3 == 1 ? 0.6 : 1.4;
  const int leg = 2;
  const Eigen::Vector3d ql(q[3 * leg], q[3 * leg + 1], q[3 * leg + 2]);
  const LegGeometry g{m.p.l1, m.p.l2, m.side[leg]};
  const LegKinematics k = leg_kinematics(g, ql);
  const Eigen::Matrix3d R = base.world_q.toRotationMatrix();
  const Eigen::Vector3d world_tip = base.world_p + R * (m.body_p_attach[leg] + k.foot);
  const Eigen::Vector3d n = Eigen::Vector3d(0.2, -0.1, 1).normalized();
  const Eigen::Vector3d world_contact = world_tip - m.p.foot_radius * n;
  const Eigen::Vector3d f(12.0, -7.0, 40.0);
  const LegStatics ls = leg_statics(m, leg, base.world_q, ql,
                                    R.transpose() * (world_contact - base.world_p) - m.body_p_attach[leg],
                                    Eigen::Vector3d(0, 0, -kGravity));
  auto run = [&](bool hold) {
    mb.set_state(base, q, qd);
    const Eigen::Vector3d shank_com = base.world_p + R * (m.body_p_attach[leg] + (k.knee + k.foot) / 2);
    mb.add_link_force_at(3 * leg + 2, f, world_contact, shank_com);
    for (int j = 0; j < kJoints; ++j) {
      const int l = j / 3;
      const Eigen::Vector3d qq(q[3 * l], q[3 * l + 1], q[3 * l + 2]);
      const LegStatics other = leg_statics(m, l, base.world_q, qq, leg_fk({m.p.l1, m.p.l2, m.side[l]}, qq),
                                           Eigen::Vector3d(0, 0, -kGravity));
      double tau = other.g_nm[j % 3];  // the other legs just hold themselves
      if (l == leg) tau = ls.g_nm[j % 3] - ls.world_J.col(j % 3).dot(f);
      if (hold) mb.add_joint_torque(j, tau);
    }
    mb.step(1e-4);
    double worst = 0;
    for (int j = 0; j < kJoints; ++j) worst = std::max(worst, std::fabs(mb.qd(j)));
    return worst;
  };
  const double free_rate = run(false), held_rate = run(true);
  EXPECT_GT(free_rate, 1e-3);                // without the drives the legs fall
  EXPECT_LT(held_rate, 1e-9 * 1e4 * free_rate);  // with them: at rest to 1e-5 of that
}

TEST(Statics, LevelGroundNeedsNoFriction) {
  const RobotModel m{RobotParams{}};
  StaticsSolver solver;
  const LeastFriction r = solver.least_friction(stance_problem(m, default_limits(), ground_stance(m)));
  EXPECT_LE(r.mu, 1e-6);
  EXPECT_EQ(r.lattice, 0);
  // The forces carry the weight.
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const auto& f : r.forces) sum += f;
  EXPECT_NEAR(sum.z(), m.total_mass * kGravity, 1e-6);
}

TEST(Statics, TiltedGravityNeedsTanTheta) {
  const RobotModel m{RobotParams{}};
  const Stance s = ground_stance(m);
  for (double theta_deg : {10.0, 30.0}) {
    const double tan_t = std::tan(theta_deg * kDeg);
    StaticsSolver solver;
    // Along a pyramid edge (the world x axis on the ground): exact up to the lattice.
    const LeastFriction edge = solver.least_friction(stance_problem(m, default_limits(), s, tilted_gravity(theta_deg * kDeg, 0)));
    EXPECT_GE(edge.mu, tan_t - 1e-9) << theta_deg;
    EXPECT_LE(edge.mu, tan_t + 1e-3) << theta_deg;
    EXPECT_LE(edge.mu, tan_t + kFrictionStep + 1e-9) << theta_deg;
    // Midway between two edges: within the pyramid's overstatement.
    const LeastFriction mid =
        solver.least_friction(stance_problem(m, default_limits(), s, tilted_gravity(theta_deg * kDeg, M_PI / kPyramidSides)));
    EXPECT_GE(mid.mu, tan_t - 1e-9) << theta_deg;
    EXPECT_LE(mid.mu, tan_t * (1 + pyramid_overstatement()) + kFrictionStep + 1e-9) << theta_deg;
    EXPECT_GT(mid.mu, edge.mu) << theta_deg;  // the face midway is the pyramid's weakest direction
  }
}

namespace {
/// A test body of mass 10 kg squeezing a vertical wedge whose faces' outward
/// normals are 180° − 2β apart (edge vertical, along gravity): two feet per face
/// at heights ±0.2 m, the centre of mass at their centroid.  With `lever` > 0
/// each foot's "drive" limits its normal force: τ = −lever·N, |τ| ≤ U.
StaticsProblem wedge_problem(double beta, double lever = 0, double u_max = 0) {
  StaticsProblem p;
  p.mass_kg = 10;
  const double s = 0.3;
  for (int side : {-1, 1})
    for (double z : {-0.2, 0.2}) {
      StaticsContact c;
      c.leg = int(p.contacts.size());
      c.world_p = Eigen::Vector3d(s * std::cos(beta), side * s * std::sin(beta), z);
      c.world_n = Eigen::Vector3d(-std::sin(beta), side * std::cos(beta), 0);
      p.contacts.push_back(c);
      if (lever > 0) {
        StaticsJoint j;
        j.name = "foot " + std::to_string(c.leg + 1) + " press";
        j.contact = c.leg;
        j.world_a = lever * c.world_n;
        j.u_max_nm = u_max;
        p.joints.push_back(j);
      }
    }
  p.world_com = Eigen::Vector3d(s * std::cos(beta), 0, 0);
  return p;
}

/// μ* of the wedge with normal forces N per foot at most U/lever, for the inscribed pyramid.
double wedge_exact(double beta, double lever, double u_max, double mass = 10) {
  const int K = kPyramidSides;
  const double N = u_max / lever, H = N * std::tan(beta), V = mass * kGravity / 4;
  double delta = std::atan2(V, H);  // angle of the tangential force from the horizontal edge
  delta = std::fmod(delta, 2 * M_PI / K);
  return std::hypot(H, V) / N * std::cos(delta - M_PI / K) / std::cos(M_PI / K);
}
}  // namespace

TEST(Statics, WedgeSqueezeWithoutTorqueLimitsNeedsTanBeta) {
  for (double beta_deg : {20.0, 45.0}) {
    const double tb = std::tan(beta_deg * kDeg);
    StaticsSolver solver(StaticsOptions{kPyramidSides, /*torque_limits=*/false});
    const LeastFriction r = solver.least_friction(wedge_problem(beta_deg * kDeg));
    ASSERT_TRUE(std::isfinite(r.mu));
    EXPECT_GE(r.mu, tb) << beta_deg;
    EXPECT_LE(r.mu, tb + 1e-3) << beta_deg;
    // An infimum: no force distribution makes μ = tan β itself.
    EXPECT_FALSE(solver.feasible(wedge_problem(beta_deg * kDeg), tb));
  }
}

TEST(Statics, WedgeSqueezeWithTorqueLimitsExceedsTanBetaAndTendsToIt) {
  for (double beta_deg : {20.0, 45.0}) {
    const double beta = beta_deg * kDeg, tb = std::tan(beta);
    double prev = INFINITY;
    for (double u : {2.0, 4.0, 8.0, 16.0, 64.0, 256.0, 4096.0}) {
      StaticsSolver solver;
      const LeastFriction r = solver.least_friction(wedge_problem(beta, 0.1, u));
      ASSERT_TRUE(std::isfinite(r.mu)) << beta_deg << " " << u << ": " << r.reason;
      EXPECT_GT(r.mu, tb) << beta_deg << " U " << u;
      EXPECT_LE(r.mu, prev) << beta_deg << " U " << u;
      // The exact answer of the symmetric squeeze, on the lattice.
      const double exact = wedge_exact(beta, 0.1, u);
      EXPECT_GE(r.mu, exact - 1e-9) << beta_deg << " U " << u;
      EXPECT_LE(r.mu, exact + kFrictionStep + 1e-9) << beta_deg << " U " << u;
      prev = r.mu;
    }
    EXPECT_LT(prev - tb, 1e-3) << beta_deg;
  }
}

TEST(Statics, TheLargestReserveOnEveryFootIsWhatTheConeLeavesAtTheDrivesLimit) {
  // The wedge's feet squeeze with N ≤ U/lever = 80 N, and each needs |f_t| = μ* N of tangential
  // force on it (μ* the exact least friction).  With a reserve R the cone at μ holds |f_t| on
  // N − R, so the largest common reserve at μ is 80 (1 − μ*/μ), capped at r_max; each foot of the
  // distribution carries at least R, within its cone on N − R and its drive, and the stance balances.
  const double beta = 30 * kDeg;
  const StaticsProblem p = wedge_problem(beta, 0.1, 8.0);
  const double mu_star = wedge_exact(beta, 0.1, 8.0);
  for (const auto& [ratio, r_max] : std::vector<std::pair<double, double>>{{1.2, 100.0}, {1.2, 10.0}, {2.0, 100.0}}) {
    const double mu = ratio * mu_star;
    StaticsSolver solver;
    std::vector<Eigen::Vector3d> f;
    const double R = solver.max_reserve(p, mu, r_max, &f);
    EXPECT_NEAR(R, std::min(r_max, 80.0 * (1 - 1 / ratio)), 1e-6) << ratio << " " << r_max;
    Eigen::Vector3d F = p.mass_kg * p.world_gravity, M = Eigen::Vector3d::Zero();
    ASSERT_EQ(f.size(), p.contacts.size());
    for (std::size_t c = 0; c < p.contacts.size(); ++c) {
      const double N = p.contacts[c].world_n.dot(f[c]);
      EXPECT_GE(N, R - 1e-9) << ratio << " foot " << c + 1;
      EXPECT_LE((f[c] - N * p.contacts[c].world_n).norm(), mu * (N - R) + 1e-6) << ratio << " foot " << c + 1;
      EXPECT_LE(std::fabs(p.joints[c].g_nm - p.joints[c].world_a.dot(f[c])), p.joints[c].u_max_nm + 1e-9);
      F += f[c];
      M += (p.contacts[c].world_p - p.world_com).cross(f[c]);
    }
    EXPECT_LT(F.norm(), 1e-6) << ratio;
    EXPECT_LT(M.norm(), 1e-6) << ratio;
  }
  // Below μ* no distribution at all, with or without a reserve.
  StaticsSolver solver;
  EXPECT_EQ(solver.max_reserve(p, 0.95 * mu_star, 10.0, nullptr), -1);
}

TEST(Statics, WedgeTooWeakADriveNamesItsJoint) {
  // Each foot's vertical force loads a drive through a 0.1 m lever; four drives of
  // 1 N·m carry 40 N at most, less than the 98 N weight: no friction is enough.
  StaticsProblem p = wedge_problem(20 * kDeg);
  for (const StaticsContact& c : p.contacts) {
    StaticsJoint j;
    j.name = "foot " + std::to_string(c.leg + 1) + " lift";
    j.contact = c.leg;
    j.world_a = 0.1 * Eigen::Vector3d::UnitZ();
    j.u_max_nm = 1.0;
    p.joints.push_back(j);
  }
  StaticsSolver solver;
  const LeastFriction r = solver.least_friction(p);
  EXPECT_TRUE(std::isinf(r.mu));
  EXPECT_NE(r.reason.find("foot 1 lift torque"), std::string::npos) << r.reason;
  // With 4 N·m each (160 N) it holds again.
  for (StaticsJoint& j : p.joints) j.u_max_nm = 4.0;
  EXPECT_TRUE(std::isfinite(solver.least_friction(p).mu));
}

TEST(Statics, CornerNeedsMoreThanOneWithTheLPsOwnNormalForces) {
  const RobotModel m{RobotParams{}};
  const CornerStance c = corner_stance(m);
  for (int leg = 0; leg < kLegs; ++leg)
    EXPECT_NEAR(std::fabs(c.s.world_n[leg].x()), std::sqrt(0.5), 1e-9) << "leg " << leg + 1 << " on a side face";
  StaticsSolver solver;
  const StaticsProblem p = stance_problem(m, default_limits(), c.s);
  const LeastFriction r = solver.least_friction(p);
  ASSERT_TRUE(std::isfinite(r.mu)) << r.reason;
  EXPECT_GT(r.mu, 1.0);
  // Normal force per face (mean of the two faces' totals) at the LP's own solution.
  double N_left = 0, N_right = 0;
  for (std::size_t i = 0; i < p.contacts.size(); ++i)
    (m.side[p.contacts[i].leg] > 0 ? N_left : N_right) += p.contacts[i].world_n.dot(r.forces[i]);
  const double N = (N_left + N_right) / 2, W = m.total_mass * kGravity;
  EXPECT_GT(N, 0);
  EXPECT_GE(r.mu, std::sqrt(1 + std::pow(W / (2 * N), 2)) - 1e-6) << "N per face " << N;
  // More drive, less friction needed, never more; the bound of the squeeze is tan 45° = 1.
  StaticsSolver strong;
  const LeastFriction r2 = strong.least_friction(stance_problem(m, limits(100, 160, 100), c.s));
  EXPECT_LE(r2.mu, r.mu);
  EXPECT_GT(r2.mu, 1.0);
  const std::vector<std::string> bind = solver.binding(p, r);
  EXPECT_FALSE(bind.empty());
}

TEST(Statics, DoublingUmaxNeverRaisesMuStar) {
  const RobotModel m{RobotParams{}};
  std::vector<std::pair<Stance, Eigen::Vector3d>> cases = {
      {ground_stance(m), tilted_gravity(25 * kDeg, 0.4)},
      {ground_stance(m), tilted_gravity(12 * kDeg, 2.0)},
      {corner_stance(m).s, Eigen::Vector3d(0, 0, -kGravity)},
      {corner_stance(m, 0.1, 0.1).s, Eigen::Vector3d(0, 0, -kGravity)},
  };
  int finite = 0;
  for (const auto& [s, g] : cases) {
    double prev = INFINITY;
    for (double scale : {0.125, 0.25, 0.5, 1.0, 2.0, 4.0}) {
      StaticsSolver solver;
      const LeastFriction r = solver.least_friction(stance_problem(m, limits(50 * scale, 80 * scale, 50 * scale), s, g));
      EXPECT_LE(r.mu, prev) << "scale " << scale;
      finite += std::isfinite(r.mu);
      prev = r.mu;
    }
  }
  EXPECT_GT(finite, 12);
}

TEST(Statics, TinyUmaxIsInfiniteAndNamesAJoint) {
  const RobotModel m{RobotParams{}};
  StaticsSolver solver;
  const LeastFriction r = solver.least_friction(stance_problem(m, limits(0.5, 0.5, 0.5), ground_stance(m)));
  EXPECT_TRUE(std::isinf(r.mu));
  EXPECT_EQ(r.lattice, -1);
  EXPECT_NE(r.reason.find("leg "), std::string::npos) << r.reason;
  EXPECT_NE(r.reason.find("torque"), std::string::npos) << r.reason;
}

TEST(Statics, FailedDriveOnALegInTheAirNamesIt) {
  const RobotModel m{RobotParams{}};
  Stance s = ground_stance(m);
  s.standing[2] = false;  // leg 3 lifted: its β drive must hold the leg
  std::array<double, kJoints> u = default_limits();
  u[3 * 2 + 1] = 0;       // … and it has failed
  StaticsSolver solver;
  const LeastFriction r = solver.least_friction(stance_problem(m, u, s));
  EXPECT_TRUE(std::isinf(r.mu));
  EXPECT_NE(r.reason.find("leg 3 beta"), std::string::npos) << r.reason;
}

TEST(Statics, NoStandingFootIsInfiniteWithThatReason) {
  const RobotModel m{RobotParams{}};
  Stance s = ground_stance(m);
  s.standing.fill(false);
  StaticsSolver solver;
  const LeastFriction r = solver.least_friction(stance_problem(m, default_limits(), s));
  EXPECT_TRUE(std::isinf(r.mu));
  EXPECT_EQ(r.reason, "no standing foot");
  EXPECT_TRUE(solver.binding(stance_problem(m, default_limits(), s), r).empty());
}

TEST(Statics, CentreOfMassOutsideTheSupportIsABalanceFailure) {
  const RobotModel m{RobotParams{}};
  Stance s = ground_stance(m);
  for (int leg : {0, 1, 2, 3}) s.standing[leg] = false;  // only the front pair stands: the body tips back
  StaticsSolver solver(StaticsOptions{kPyramidSides, false});
  const LeastFriction r = solver.least_friction(stance_problem(m, default_limits(), s));
  EXPECT_TRUE(std::isinf(r.mu));
  EXPECT_NE(r.reason.find("balance"), std::string::npos) << r.reason;
}

TEST(Statics, HintShortcutAgreesWithFullBisection) {
  const RobotModel m{RobotParams{}};
  const Stance s = ground_stance(m);
  StaticsSolver a, b;
  for (double theta : {5.0, 11.0, 17.0, 23.0}) {
    const StaticsProblem p = stance_problem(m, default_limits(), s, tilted_gravity(theta * kDeg, 0.3));
    const LeastFriction full = a.least_friction(p);
    ASSERT_TRUE(std::isfinite(full.mu));
    const LeastFriction above = b.least_friction(p, full.lattice + 5);
    EXPECT_TRUE(above.at_most);
    const LeastFriction below = b.least_friction(p, full.lattice / 2);
    EXPECT_FALSE(below.at_most);
    EXPECT_EQ(below.lattice, full.lattice);
  }
}

TEST(Statics, BindingNamesTheConesWhenFrictionLimits) {
  const RobotModel m{RobotParams{}};
  StaticsSolver solver;
  const StaticsProblem p = stance_problem(m, default_limits(), ground_stance(m), tilted_gravity(20 * kDeg, 0));
  const LeastFriction r = solver.least_friction(p);
  ASSERT_GT(r.lattice, 0);
  const auto bind = solver.binding(p, r);
  ASSERT_FALSE(bind.empty());
  for (const auto& b : bind) EXPECT_NE(b.find("cone"), std::string::npos) << b;
}

