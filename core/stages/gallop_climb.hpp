#pragma once
// The gallop climb (SPEC §6.2 "Up the pole", §6.5): climbing cycles up a vertical support
// (a ClimbSurface: the pole's side, the two faces of a corner).
//
// Climbing cycle (the paper leaves it open; hexclimb's design, in the
// modified-gallop spirit): the body stands still while pairs step — front
// pair up by 2x*, middle pair up by x*, rear pair up by 2x*, middle pair up by
// x* (the middle legs step twice as often, each time landing nearer the pair
// that moves next) — then the body rises by 2x* with all six feet standing.
// Four feet always stand while a pair swings.  Every stage is named `climb`.
#include <array>
#include <cstdint>

#include "core/stages/climb_surface.hpp"
#include "core/stages/pole_frame.hpp"

namespace hexclimb {

struct GallopClimbParams {
  double x_star = 0.03;      ///< x*: half the nominal step [m]
  double stage_time = 0.8;   ///< t* [s]
  double middle_gap = 0.0;   ///< middle feet land this far from the feet of the pair moving next (0: x* twice) [m]
};

/// Climbing stance: front and rear feet x* below their attachments, so that each end pair
/// ranges over [−x*, +x*] about its attachment during a cycle; middle level. 
double gallop_offset(const GallopClimbParams& g, int leg);
/// Height of a leg's foothold in the climbing stance with the (vertical) body at zc.
double gallop_foot_z(const ClimbSurface& f, const GallopClimbParams& g, int leg, double zc);

/// The climbing stance on the pole with the body at zc: the body, each foot on the pole's side
/// and its press (PoleFrame::side_press).
struct PoleClimbingStance {
  BodyPose body;
  std::array<Eigen::Vector3d, kLegs> feet, press;
};
PoleClimbingStance pole_climbing_stance(const PoleFrame& f, const GallopClimbParams& g, double zc);

/// A stage named `name` in which the pair `legs` steps up the side by dz, the body still.
void step_pair(ProgrammeBuilder& b, const ClimbSurface& f, const PoleSwingParams& sw, const GallopClimbParams& g,
               const std::string& name, const std::vector<int>& legs, double dz);

/// Pair transfers (up or round) that bring the feet not yet there into the climbing stance
/// of the body at zc.
void append_gallop_stance(ProgrammeBuilder& b, const ClimbSurface& f, const PoleSwingParams& sw, const GallopClimbParams& g,
                          double zc);

/// The rim rule: how many cycles, from the body at zc0, keep the body centre at or below
/// zc_max (the front edge then ends within 2x* of zc_max + a/2).
std::int64_t rim_cycles(const GallopClimbParams& g, double zc0, double zc_max);

/// One climbing cycle that raises the body by `advance` (≤ 2x*): the pairs step by `advance`
/// (the middle pair twice by half of it, or seeking the next pair with middle_gap), then the
/// body rises; returns the body centre height at the end.
double append_gallop_cycle(ProgrammeBuilder& b, const ClimbSurface& f, const PoleSwingParams& sw, const GallopClimbParams& g,
                           double zc, double advance);

/// `cycles` climbing cycles from the climbing stance with the body at zc; returns the body
/// centre height at the end.
double append_gallop_climb(ProgrammeBuilder& b, const ClimbSurface& f, const PoleSwingParams& sw, const GallopClimbParams& g,
                           double zc, std::int64_t cycles);

/// Climbs the body by exactly `rise`: full cycles of 2x*, then one shorter cycle for the rest
/// (none if under 1 µm); returns the body centre height at the end.
double append_gallop_climb_by(ProgrammeBuilder& b, const ClimbSurface& f, const PoleSwingParams& sw,
                              const GallopClimbParams& g, double zc, double rise);

}  // namespace hexclimb
