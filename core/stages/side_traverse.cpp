#include "core/stages/side_traverse.hpp"

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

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
  // The end pairs wrap further round the pole while traversing (their first swing adds
  // p.extra_wrap_deg, their last takes it back): front feet to the far side, rear feet to the
  // near side, so that more of the hanging couple comes from normal forces.
  const double wrap = p.extra_wrap_deg * M_PI / 180;
  auto swing_of = [&](int leg, const BodyPose& end, int cycle) {
    const Eigen::Vector3d& from = b.chord_end(leg);
    const double z = from.z(), polar0 = f.polar_of(leg, from);
    const double toward = leg >= 4 ? -1.0 : leg <= 1 ? 1.0 : 0.0;  // PoleFrame::polar's sense of the wrap
    const double extra = toward * wrap * ((cycle == 1 ? 1.0 : 0.0) - (cycle == cycles ? 1.0 : 0.0));
    const double polar1 = polar0 + f.robot.side[leg] * sigma + extra;  // turned by σ about the axis
    ProgrammeBuilder::Swing s = onto_pole_at(f, sw, leg, z, polar1, end);
    s.e_n = f.normal_at(leg, (polar0 + polar1) / 2);
    s.release_lift_m = p.release_lift_m;
    return s;
  };
  if (p.gait == "pairs") {
    // The body leads by σ/2 with six feet standing, each pair then turns by σ (from σ/2 behind
    // the body to σ/2 ahead), and so on; the last body turn is σ/2 again, so no foot is ever
    // more than σ/2 from the body's polar angle (as with tripods).
    int k = 0;
    auto turn_body = [&](double by) {
      const double tau1 = tau + by;
      b.stage_path("traverse." + std::to_string(++k), T, staged_law(law, tau, tau1, b.now(), T), law(tau1), {});
      tau = tau1;
    };
    turn_body(sigma / 2);
    for (int c = 1; c <= cycles; ++c) {
      for (const std::vector<int>& pair : {std::vector<int>{4, 5}, std::vector<int>{2, 3}, std::vector<int>{0, 1}})
        b.stage("traverse." + std::to_string(++k), T, b.body(), {swing_of(pair[0], b.body(), c), swing_of(pair[1], b.body(), c)});
      turn_body(c == cycles ? sigma / 2 : sigma);
    }
    return tau;
  }
  for (int k = 1; k <= 2 * cycles; ++k) {
    const double tau1 = tau + sigma / 2;
    const BodyPose end = law(tau1);
    std::vector<ProgrammeBuilder::Swing> swings;
    for (int leg : gait.groups[(k - 1) % 2]) swings.push_back(swing_of(leg, end, (k + 1) / 2));
    b.stage_path("traverse." + std::to_string(k), T, staged_law(law, tau, tau1, b.now(), T), end, swings);
    tau = tau1;
  }
  return tau;
}

}  // namespace hexclimb
