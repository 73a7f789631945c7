#include "core/physics/implicit_step.hpp"

#include <Eigen/LU>

namespace hexclimb {

namespace {
using V24 = Eigen::Matrix<double, 6 + kJoints, 1>;
using V9 = Eigen::Matrix<double, 9, 1>;

V9 leg_part(const V24& v, int leg) {
  V9 x;
  x.head<6>() = v.head<6>();
  x.tail<3>() = v.segment<3>(6 + 3 * leg);
  return x;
}

/// −1, 0, +1: where U(Δ) lies against ±U_max (`cross`: w·Δ of the drive's DriveRow, or 0).
int saturation(const DriveLinear& d, double delta, double cross) {
  const double u = d.u0 - d.slope * delta - cross;
  return u > d.u_max ? 1 : (u < -d.u_max ? -1 : 0);
}

/// Towards the constraint: sticking, then sliding, then released.
int rank(FootRegime r) { return r == FootRegime::Sticking ? 0 : (r == FootRegime::Sliding ? 1 : 2); }

FootRegime regime_of(const ContactLinear& c, const Eigen::Vector3d& fp, Eigen::Vector3d* t) {
  const double fn = fp.dot(c.n);
  if (!(fn > 0)) return FootRegime::Released;
  const Eigen::Vector3d ft = fp - fn * c.n;
  const double ftn = ft.norm();
  if (ftn >= c.k_f * fn && ftn > 0) {
    *t = ft / ftn;
    return FootRegime::Sliding;
  }
  return FootRegime::Sticking;
}
}  // namespace

void implicit_velocity_step(Multibody& mb, double h, const std::array<DriveLinear, kJoints>& drives,
                            const std::array<ContactLinear, kLegs>& feet, ImplicitOutcome* out,
                            const DriveRows* rows) {
  const V24 v0 = mb.velocity();
  // The drives whose law reads other velocities (DriveRow), and w·Δ of each joint's row.
  std::array<const DriveRow*, kMaxDriveRows> row{};
  int nrows = 0;
  if (rows)
    for (const DriveRow& r : *rows)
      if (r.joint >= 0) row[std::size_t(nrows++)] = &r;
  const auto cross = [&](int j, const V24& delta) {
    double c = 0;
    for (int r = 0; r < nrows; ++r)
      if (row[std::size_t(r)]->joint == j) c += row[std::size_t(r)]->w.dot(delta);
    return c;
  };
  const Multibody::MassBlocks M = mb.mass_blocks();
  mb.free_velocity_update(h);
  const V24 dfree = mb.velocity() - v0;

  std::array<Eigen::Matrix<double, 3, 9>, kLegs> JF, JV;
  for (int leg = 0; leg < kLegs; ++leg)
    if (feet[leg].active) {
      JF[leg] = M.point_jacobian(leg, feet[leg].p_force);
      JV[leg] = M.point_jacobian(leg, feet[leg].p_vel);
    }

  // Regimes at the step's start velocity (Δ = 0).
  std::array<int, kJoints> sat{};
  for (int j = 0; j < kJoints; ++j) sat[j] = saturation(drives[j], 0.0, 0.0);
  std::array<FootRegime, kLegs> reg{};
  std::array<Eigen::Vector3d, kLegs> tdir{};
  for (int leg = 0; leg < kLegs; ++leg)
    reg[leg] = feet[leg].active ? regime_of(feet[leg], feet[leg].fp, &tdir[leg]) : FootRegime::Released;

  V24 delta = dfree;
  out->converged = false;
  int it = 0;
  while (it < kImplicitFreePasses + 2 * (kJoints + kLegs)) {  // each monotone pass moves at least one regime on
    ++it;
    // Assemble M + h B (arrow blocks) and h (f_e − B Δ_free).
    Eigen::Matrix<double, 6, 6> Abb = M.base;
    std::array<Eigen::Matrix<double, 6, 3>, kLegs> Abl = M.coupling;
    std::array<Eigen::Matrix<double, 3, 6>, kLegs> Alb;
    std::array<Eigen::Matrix3d, kLegs> All = M.legs;
    for (int leg = 0; leg < kLegs; ++leg) Alb[leg] = M.coupling[leg].transpose();
    V24 rhs = V24::Zero();
    for (int j = 0; j < kJoints; ++j) {
      const DriveLinear& d = drives[j];
      const double qd = v0[6 + j];
      const double B = sat[j] == 0 ? d.slope + d.c_e : d.c_e;
      const double fe = (sat[j] == 0 ? d.u0 : sat[j] * d.u_max) - d.c_e * qd;
      All[j / 3](j % 3, j % 3) += h * B;
      rhs[6 + j] += h * (fe - B * dfree[6 + j]);
    }
    // The rows of unsaturated drives: h e_j wᵀ on the left, −h w·Δ_free on the right.
    std::array<int, kMaxDriveRows> live{};
    int nlive = 0;
    for (int r = 0; r < nrows; ++r) {
      const DriveRow& dr = *row[std::size_t(r)];
      if (sat[dr.joint] != 0) continue;
      rhs[6 + dr.joint] -= h * dr.w.dot(dfree);
      live[std::size_t(nlive++)] = r;
    }
    for (int leg = 0; leg < kLegs; ++leg) {
      if (reg[leg] == FootRegime::Released) continue;
      const ContactLinear& c = feet[leg];
      Eigen::Matrix3d Bc;
      Eigen::Vector3d Fe;
      if (reg[leg] == FootRegime::Sticking) {
        Bc = c.b * Eigen::Matrix3d::Identity();
        Fe = c.fp;
      } else {
        const Eigen::Vector3d dir = c.n + c.k_f * tdir[leg];
        Bc = c.b * dir * c.n.transpose();
        Fe = c.fp.dot(c.n) * dir;
      }
      const Eigen::Matrix<double, 3, 9> G = (h * Bc).lazyProduct(JV[leg]);
      const Eigen::Matrix<double, 9, 9> H = JF[leg].transpose().lazyProduct(G);
      Abb += H.topLeftCorner<6, 6>();
      Abl[leg] += H.topRightCorner<6, 3>();
      Alb[leg] += H.bottomLeftCorner<3, 6>();
      All[leg] += H.bottomRightCorner<3, 3>();
      const V9 g = JF[leg].transpose() * (h * Fe - G * leg_part(dfree, leg));
      rhs.head<6>() += g.head<6>();
      rhs.segment<3>(6 + 3 * leg) += g.tail<3>();
    }
    // Solve by the Schur complement on the base.
    Eigen::Matrix<double, 6, 6> S = Abb;
    std::array<Eigen::Matrix3d, kLegs> Ainv;
    std::array<Eigen::Matrix<double, 6, 3>, kLegs> AbA;
    for (int leg = 0; leg < kLegs; ++leg) {
      Ainv[leg] = All[leg].inverse();
      AbA[leg] = Abl[leg] * Ainv[leg];
      S -= AbA[leg] * Alb[leg];
    }
    const Eigen::PartialPivLU<Eigen::Matrix<double, 6, 6>> Slu(S);
    const auto arrow_solve = [&](const V24& b) {
      Eigen::Matrix<double, 6, 1> rb = b.head<6>();
      for (int leg = 0; leg < kLegs; ++leg) rb -= AbA[leg] * b.segment<3>(6 + 3 * leg);
      V24 y;
      if (M.fixed_base) y.head<6>().setZero();
      else y.head<6>() = Slu.solve(rb);
      for (int leg = 0; leg < kLegs; ++leg)
        y.segment<3>(6 + 3 * leg) = Ainv[leg] * (b.segment<3>(6 + 3 * leg) - Alb[leg] * y.head<6>());
      return y;
    };
    V24 x = arrow_solve(rhs);
    if (nlive > 0) {
      // (A + U Vᵀ)⁻¹ b = y − Z (I + Vᵀ Z)⁻¹ Vᵀ y,  A y = b, A Z = U; U's columns e_j, V's h w.
      Eigen::Matrix<double, 6 + kJoints, kMaxDriveRows> Z;
      Eigen::Matrix<double, kMaxDriveRows, kMaxDriveRows> C = Eigen::Matrix<double, kMaxDriveRows, kMaxDriveRows>::Identity();
      Eigen::Matrix<double, kMaxDriveRows, 1> vy = Eigen::Matrix<double, kMaxDriveRows, 1>::Zero();
      Z.setZero();
      for (int a = 0; a < nlive; ++a) {
        V24 e = V24::Zero();
        e[6 + row[std::size_t(live[std::size_t(a)])]->joint] = 1;
        Z.col(a) = arrow_solve(e);
      }
      for (int a = 0; a < nlive; ++a) {
        const V24& w = row[std::size_t(live[std::size_t(a)])]->w;
        vy[a] = h * w.dot(x);
        for (int b = 0; b < nlive; ++b) C(a, b) += h * w.dot(Z.col(b));
      }
      const Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxDriveRows, 1> c =
          C.topLeftCorner(nlive, nlive).partialPivLu().solve(vy.head(nlive));
      for (int a = 0; a < nlive; ++a) x -= c[a] * Z.col(a);
    }
    delta = dfree + x;

    // Re-evaluate the regimes at the solution.  From pass kImplicitFreePasses on, a regime may
    // only move towards the constraint (a drive into saturation; a foot from sticking to
    // sliding to released), so that the passes end.
    const bool monotone = it >= kImplicitFreePasses;
    bool same = true, forced = false;
    for (int j = 0; j < kJoints; ++j) {
      const int n = saturation(drives[j], delta[6 + j], cross(j, delta));
      if (n == sat[j]) continue;
      if (monotone && sat[j] != 0) {
        forced = true;
        continue;
      }
      same = false;
      sat[j] = n;
    }
    for (int leg = 0; leg < kLegs; ++leg) {
      if (!feet[leg].active) continue;
      const Eigen::Vector3d fp = feet[leg].fp - feet[leg].b * (JV[leg] * leg_part(delta, leg));
      Eigen::Vector3d t = tdir[leg];
      const FootRegime n = regime_of(feet[leg], fp, &t);
      if (n == reg[leg]) continue;
      if (monotone && rank(n) < rank(reg[leg])) {
        forced = true;
        continue;
      }
      same = false;
      reg[leg] = n;
      tdir[leg] = t;
    }
    if (same) {
      out->converged = !forced;
      break;
    }
  }
  out->iterations = it;

  // What was applied over the step, in the regimes of the last solve.
  const V24 v1 = v0 + delta;
  for (int j = 0; j < kJoints; ++j) {
    const DriveLinear& d = drives[j];
    out->saturated[j] = sat[j] != 0;
    out->u[j] = sat[j] == 0 ? d.u0 - d.slope * delta[6 + j] - cross(j, delta) : sat[j] * d.u_max;
    out->torque[j] = out->u[j] - d.c_e * v1[6 + j];
  }
  for (int leg = 0; leg < kLegs; ++leg) {
    out->regime[leg] = reg[leg];
    out->force[leg].setZero();
    out->v_foot_end[leg].setZero();
    if (!feet[leg].active) continue;
    const ContactLinear& c = feet[leg];
    const Eigen::Vector3d fp = c.fp - c.b * (JV[leg] * leg_part(delta, leg));
    if (reg[leg] == FootRegime::Sticking) out->force[leg] = fp;
    else if (reg[leg] == FootRegime::Sliding) out->force[leg] = fp.dot(c.n) * (c.n + c.k_f * tdir[leg]);
    out->v_foot_end[leg] = JV[leg] * leg_part(v1, leg);
  }
  mb.set_velocity(v1);
}

}  // namespace hexclimb
