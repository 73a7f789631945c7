#include "core/stages/gallop_climb.hpp"

#include <cmath>

namespace hexclimb {

double gallop_offset(const GallopClimbParams& g, int leg) { return leg >= 4 || leg <= 1 ? -g.x_star : 0.0; }

double gallop_foot_z(const ClimbSurface& f, const GallopClimbParams& g, int leg, double zc) {
  return f.attach_z(leg, zc) + gallop_offset(g, leg);
}

void step_pair(ProgrammeBuilder& b, const ClimbSurface& f, const PoleSwingParams& sw, const GallopClimbParams& g,
               const std::string& name, const std::vector<int>& legs, double dz) {
  std::vector<ProgrammeBuilder::Swing> swings;
  for (int leg : legs) swings.push_back(f.onto(sw, leg, b.chord_end(leg).z() + dz, b.body()));
  b.stage(name, g.stage_time, b.body(), swings);
}

void append_gallop_stance(ProgrammeBuilder& b, const ClimbSurface& f, const PoleSwingParams& sw, const GallopClimbParams& g,
                          double zc) {
  for (std::vector<int> pair : {std::vector<int>{4, 5}, std::vector<int>{2, 3}, std::vector<int>{0, 1}}) {
    const Eigen::Vector3d goal = f.side_point(pair[0], gallop_foot_z(f, g, pair[0], zc));
    if ((b.chord_end(pair[0]) - goal).norm() > 1e-3)
      step_pair(b, f, sw, g, "climb", pair, gallop_foot_z(f, g, pair[0], zc) - b.chord_end(pair[0]).z());
  }
}

std::int64_t rim_cycles(const GallopClimbParams& g, double zc0, double zc_max) {
  return std::int64_t(std::floor((zc_max - zc0) / (2 * g.x_star) + 1e-9));
}

double append_gallop_climb(ProgrammeBuilder& b, const ClimbSurface& f, const PoleSwingParams& sw, const GallopClimbParams& g,
                           double zc, std::int64_t cycles) {
  const double xs = g.x_star;
  // Middle pair to `gap` below the front feet (or above the rear feet): it takes over the
  // role of the pair that moves next, so the lever between upper and lower supports stays long.
  auto middle_to = [&](double z) { step_pair(b, f, sw, g, "climb", {2, 3}, z - b.chord_end(2).z()); };
  for (int k = 1; k <= cycles; ++k) {
    // middle_gap = 0: the middle pair steps x* twice, without seeking the next pair.
    if (g.middle_gap > 0) middle_to(b.chord_end(4).z() - g.middle_gap);
    else step_pair(b, f, sw, g, "climb", {2, 3}, xs);
    step_pair(b, f, sw, g, "climb", {4, 5}, 2 * xs);
    if (g.middle_gap > 0) middle_to(b.chord_end(0).z() + g.middle_gap);
    else step_pair(b, f, sw, g, "climb", {2, 3}, xs);
    step_pair(b, f, sw, g, "climb", {0, 1}, 2 * xs);
    zc += 2 * xs;
    b.stage("climb", g.stage_time, f.on_surface(zc), {});
  }
  return zc;
}

}  // namespace hexclimb
