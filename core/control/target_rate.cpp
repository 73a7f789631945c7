#include "core/control/target_rate.hpp"

#include <algorithm>
#include <cmath>

namespace hexclimb {

IkResult rate_limited_targets(const LegGeometry& g, const Eigen::Vector3d& r, const IkResult& ik,
                              const Eigen::Vector3d& prev, const TargetLimits& lim, bool straighten) {
  const double max_step = lim.max_step;
  const auto limit = [&](double to, double from) {
    return max_step > 0 ? from + std::clamp(to - from, -max_step, max_step) : to;
  };
  IkResult out = ik;
  const bool hold = lim.hold_radius_m > 0 && std::hypot(r.x(), r.y()) < lim.hold_radius_m;
  const double alpha = limit(hold ? prev[0] : ik.q[0], prev[0]);
  if (alpha != ik.q[0]) out.q = leg_ik_at_alpha(g, r, alpha, straighten).q;
  for (int k = 1; k < 3; ++k) out.q[k] = limit(out.q[k], prev[k]);
  return out;
}

}  // namespace hexclimb
