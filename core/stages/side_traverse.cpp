#include "core/stages/side_traverse.hpp"

#include <cmath>
#include <stdexcept>

namespace hexclimb {

int side_traverse_cycles(const SideTraverseParams& p) {
  if (!(p.sigma_deg > 0)) throw std::logic_error("side traverse: sigma_deg must be positive");
  return std::max(1, int(std::ceil(std::fabs(p.angle_deg) / p.sigma_deg - 1e-9)));
}

double append_side_traverse(ProgrammeBuilder& b, const PoleFrame& f, const PoleSwingParams& sw,
                            const SideTraverseParams& p, double stage_time, double zc, double tau0) {
  const double T = p.stage_time > 0 ? p.stage_time : stage_time;
  const int cycles = side_traverse_cycles(p);
  const double sigma = p.angle_deg * M_PI / 180 / cycles;  // signed polar step per cycle
  const GaitSchedule gait = tripod_gait();
  auto law = [f, zc](double tau) { return f.on_pole_at(zc, tau); };
  double tau = tau0;
  for (int k = 1; k <= 2 * cycles; ++k) {
    const double tau1 = tau + sigma / 2;
    const BodyPose end = law(tau1);
    std::vector<ProgrammeBuilder::Swing> swings;
    for (int leg : gait.groups[(k - 1) % 2]) {
      const Eigen::Vector3d& from = b.chord_end(leg);
      const double z = from.z(), polar0 = f.polar_of(leg, from);
      const double polar1 = polar0 + f.robot.side[leg] * sigma;  // turned by σ about the axis
      ProgrammeBuilder::Swing s = onto_pole_at(f, sw, leg, z, polar1, end);
      s.e_n = f.normal_at(leg, (polar0 + polar1) / 2);
      swings.push_back(s);
    }
    b.stage_path("traverse." + std::to_string(k), T, staged_law(law, tau, tau1, b.now(), T), end, swings);
    tau = tau1;
  }
  return tau;
}

}  // namespace hexclimb
