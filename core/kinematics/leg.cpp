#include "core/kinematics/leg.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

namespace hexclimb {

Eigen::Vector3d leg_fk(const LegGeometry& g, const Eigen::Vector3d& q) {
  const double a = q[0], b = q[1], c = q[2];
  const double rho = g.l1 * std::cos(b) + g.l2 * std::cos(b - c);
  const double z = g.l1 * std::sin(b) + g.l2 * std::sin(b - c);
  return {rho * std::sin(a), g.side * rho * std::cos(a), z};
}

Eigen::Vector3d leg_knee(const LegGeometry& g, const Eigen::Vector3d& q) {
  const double rho = g.l1 * std::cos(q[1]);
  return {rho * std::sin(q[0]), g.side * rho * std::cos(q[0]), g.l1 * std::sin(q[1])};
}

Eigen::Matrix3d leg_jacobian(const LegGeometry& g, const Eigen::Vector3d& q) {
  const double a = q[0], b = q[1], c = q[2];
  const double sa = std::sin(a), ca = std::cos(a);
  const double rho = g.l1 * std::cos(b) + g.l2 * std::cos(b - c);
  const double z = g.l1 * std::sin(b) + g.l2 * std::sin(b - c);
  const double s = g.side;
  Eigen::Matrix3d J;
  J.col(0) << rho * ca, -s * rho * sa, 0.0;
  J.col(1) << -z * sa, -s * z * ca, rho;
  const double sbc = std::sin(b - c), cbc = std::cos(b - c);
  J.col(2) << g.l2 * sbc * sa, s * g.l2 * sbc * ca, -g.l2 * cbc;
  return J;
}

LegKinematics leg_kinematics(const LegGeometry& g, const Eigen::Vector3d& q) {
  const double sa = std::sin(q[0]), ca = std::cos(q[0]);
  const double sb = std::sin(q[1]), cb = std::cos(q[1]);
  const double sbc = std::sin(q[1] - q[2]), cbc = std::cos(q[1] - q[2]);
  const double s = g.side;
  const double rho = g.l1 * cb + g.l2 * cbc, z = g.l1 * sb + g.l2 * sbc;
  LegKinematics k;
  k.foot = {rho * sa, s * rho * ca, z};
  k.knee = {g.l1 * cb * sa, s * g.l1 * cb * ca, g.l1 * sb};
  k.J.col(0) << rho * ca, -s * rho * sa, 0.0;
  k.J.col(1) << -z * sa, -s * z * ca, rho;
  k.J.col(2) << g.l2 * sbc * sa, s * g.l2 * sbc * ca, -g.l2 * cbc;
  return k;
}

namespace {

/// The knee-up solution in the leg plane at `alpha`, for the foot at signed reach `rho` in it and height `z`.
IkResult in_plane_ik(const LegGeometry& g, double alpha, double rho, double z, bool straighten) {
  IkResult out;
  double d = std::hypot(rho, z);
  out.reach_m = d;
  const double dmax = g.l1 + g.l2, dmin = std::fabs(g.l1 - g.l2);
  if (d > dmax) {
    if (!straighten) out.status = IkStatus::Unreachable;
    d = dmax;
  } else if (d < dmin) {
    out.status = IkStatus::Unreachable;
    d = dmin;
  }
  double cg = (d * d - g.l1 * g.l1 - g.l2 * g.l2) / (2 * g.l1 * g.l2);
  cg = std::clamp(cg, -1.0, 1.0);
  const double gamma = std::acos(cg);  // knee up: γ ∈ [0, π]
  const double psi = std::atan2(g.l2 * std::sin(gamma), g.l1 + g.l2 * std::cos(gamma));
  const double beta = std::atan2(z, rho) + psi;
  out.q = {alpha, beta, gamma};
  return out;
}

}  // namespace

IkResult leg_ik(const LegGeometry& g, const Eigen::Vector3d& r, double alpha_hint, bool straighten) {
  const double s = g.side;
  const double hx = r.x(), hy = s * r.y();  // hy > 0: foot outboard of the attachment
  const double horiz = std::hypot(hx, hy);
  double alpha, rho;
  if (horiz < 1e-3) {
    alpha = alpha_hint;
    rho = hx * std::sin(alpha) + hy * std::cos(alpha);  // in-plane projection
  } else if (hy >= 0) {
    alpha = std::atan2(hx, hy);
    rho = horiz;
  } else {  // foot under the body: same leg plane, negative reach
    alpha = std::atan2(-hx, -hy);
    rho = -horiz;
  }
  return in_plane_ik(g, alpha, rho, r.z(), straighten);
}

IkResult leg_ik_at_alpha(const LegGeometry& g, const Eigen::Vector3d& r, double alpha, bool straighten) {
  const double hx = r.x(), hy = g.side * r.y();
  return in_plane_ik(g, alpha, hx * std::sin(alpha) + hy * std::cos(alpha), r.z(), straighten);
}

Eigen::Vector3d leg_rates(const LegGeometry& g, const Eigen::Vector3d& q, const Eigen::Vector3d& v) {
  const Eigen::Matrix3d J = leg_jacobian(g, q);
  // Away from singular poses the exact inverse (closed form for 3×3); near them
  // damped least squares, which stays bounded (straight leg, foot under the hip).
  const double det = J.determinant();
  if (std::fabs(det) > 1e-5) return J.inverse() * v;  // [m³]: well-conditioned
  constexpr double mu2 = 1e-8;  // [m²]
  const Eigen::Matrix3d A = J.transpose() * J + mu2 * Eigen::Matrix3d::Identity();
  return A.ldlt().solve(J.transpose() * v);
}

}  // namespace hexclimb
