#pragma once
// The joint drive law (SPEC §4):
//   U0 = −χ1 (φ − φ0) − χ2 (φ̇ − φ̇0)      PD on the programmed angle, with rate feed-forward
//   U  = clamp(U0, −U_max, U_max)           voltage saturation (expressed as torque)
//   M  = U − c_e φ̇                          shaft torque with back-EMF
// The paper prints U0 = −χ1(φ − φ0) + χ2 φ̇; we read its sign as damping and add
// the programmed rate φ̇0 as feed-forward, deliberately, so that a moving
// programme is tracked without lag.
#include <algorithm>
#include <string>

namespace hexclimb {

struct DriveParams {
  double kp = 1200.0;   ///< χ1 [N·m/rad]
  double kd = 6.0;     ///< χ2 [N·m·s/rad]
  double u_max = 50.0; ///< U_max [N·m]
  double c_e = 0.5;    ///< back-EMF coefficient [N·m·s/rad]

  template <class V>
  void fields(V& v, const std::string& cls) {
    v("drive." + cls + ".kp", kp, "N*m/rad", 0.0, 1e6, "chi1, proportional gain of the drive");
    v("drive." + cls + ".kd", kd, "N*m*s/rad", 0.0, 1e4, "chi2, damping gain of the drive");
    v("drive." + cls + ".u_max", u_max, "N*m", 0.0, 1e5, "U_max, saturation of the drive voltage (as torque)");
    v("drive." + cls + ".c_e", c_e, "N*m*s/rad", 0.0, 1e4, "c_e, back-EMF coefficient");
  }
};

struct DriveOutput {
  double u;          ///< U [N·m], |U| ≤ U_max
  double m;          ///< shaft torque M [N·m]
  bool saturated;    ///< |U0| > U_max
};

/// `phi_dot` is the true joint rate (back-EMF); the controller sees the measured values.
inline DriveOutput drive_law(const DriveParams& p, double u_max, double phi_dot, double phi0, double phi0_dot,
                             double measured_phi, double measured_phi_dot) {
  const double u0 = -p.kp * (measured_phi - phi0) - p.kd * (measured_phi_dot - phi0_dot);
  const double u = std::clamp(u0, -u_max, u_max);
  return {u, u - p.c_e * phi_dot, u0 > u_max || u0 < -u_max};
}

/// The drive with its voltage set by another law (the balance pole, core/control/balance.hpp):
/// U = clamp(U0, −U_max, U_max), M = U − c_e φ̇ as in drive_law.
inline DriveOutput drive_voltage(const DriveParams& p, double u_max, double u0, double phi_dot) {
  const double u = std::clamp(u0, -u_max, u_max);
  return {u, u - p.c_e * phi_dot, u0 > u_max || u0 < -u_max};
}

}  // namespace hexclimb
