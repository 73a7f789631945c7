#include "core/stages/gallop_climb.hpp"

#include <cmath>

namespace hexclimb {

double gallop_offset(const GallopClimbParams& g, int leg) { return leg >= 4 || leg <= 1 ? -g.x_star : 0.0; }

double gallop_foot_z(const ClimbSurface& f, const GallopClimbParams& g, int leg, double zc) {
  return f.attach_z(leg, zc) + gallop_offset(g, leg);
}

PoleClimbingStance pole_climbing_stance(const PoleFrame& f, const GallopClimbParams& g, double zc) {
  PoleClimbingStance s;
  s.body = f.on_pole(zc);
  for (int leg = 0; leg < kLegs; ++leg) {
    const double z = gallop_foot_z(f, g, leg, zc);
    s.press[leg] = f.side_press(leg, z, s.body);
    s.feet[leg] = f.side_point(leg, z);
  }
  return s;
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

double append_gallop_cycle(ProgrammeBuilder& b, const ClimbSurface& f, const PoleSwingParams& sw, const GallopClimbParams& g,
                           double zc, double advance) {
  // Middle pair to `gap` below the front feet (or above the rear feet): it takes over the
  // role of the pair that moves next, so the lever between upper and lower supports stays long.
  auto middle_to = [&](double z) { step_pair(b, f, sw, g, "climb", {2, 3}, z - b.chord_end(2).z()); };
  // middle_gap = 0: the middle pair steps half the advance twice, without seeking the next pair.
  if (g.middle_gap > 0) middle_to(b.chord_end(4).z() - g.middle_gap);
  else step_pair(b, f, sw, g, "climb", {2, 3}, advance / 2);
  step_pair(b, f, sw, g, "climb", {4, 5}, advance);
  if (g.middle_gap > 0) middle_to(b.chord_end(0).z() + g.middle_gap);
  else step_pair(b, f, sw, g, "climb", {2, 3}, advance / 2);
  step_pair(b, f, sw, g, "climb", {0, 1}, advance);
  zc += advance;
  b.stage("climb", g.stage_time, f.on_surface(zc), {});
  return zc;
}

double append_gallop_climb(ProgrammeBuilder& b, const ClimbSurface& f, const PoleSwingParams& sw, const GallopClimbParams& g,
                           double zc, std::int64_t cycles) {
  for (int k = 1; k <= cycles; ++k) zc = append_gallop_cycle(b, f, sw, g, zc, 2 * g.x_star);
  return zc;
}

double append_gallop_climb_by(ProgrammeBuilder& b, const ClimbSurface& f, const PoleSwingParams& sw,
                              const GallopClimbParams& g, double zc, double rise) {
  const double goal = zc + rise;
  const std::int64_t full = rim_cycles(g, zc, goal);
  zc = append_gallop_climb(b, f, sw, g, zc, full);
  if (goal - zc > 1e-6) zc = append_gallop_cycle(b, f, sw, g, zc, goal - zc);
  return zc;
}

}  // namespace hexclimb
