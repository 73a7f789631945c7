#include "experiments/design/design_space.hpp"

#include <algorithm>
#include <cmath>

namespace hexclimb {

namespace {

std::string pole_climb_not_applicable(const ParamSet& p) {
  if (p.has("pole.start") && p.string("pole.start") == "top")
    return "pole.start = \"top\": the run starts past the ground -> pole transition and the climb that a design shapes";
  return "";
}

// pole.belly_clearance 0 means "pole.d as given": the search starts at the clearance d gives.
double pole_climb_start(const ParamSet& p, const std::string& key) {
  if (key == "pole.belly_clearance" && p.real(key) == 0)
    return p.real("pole.d") - p.real("pole.radius") - p.real("robot.c") / 2;
  return NAN;
}

// The pole climb's designed part: the ground -> pole transition (ground_to_pole.1-4) and the gallop
// climb's stance to the rim.  The ranges hold the values tuned for r = 0.24 well inside them, and
// reach as far as the keys stay meaningful (a rise share past 1, a foothold behind the hip are not).
const DesignSpace kPoleClimb{
    "pole_climb",
    "pole_climb.rim/1",
    "the ground -> pole transition and the climb to the rim (pole.until = \"top\" runs the shipped onto-top plan after it)",
    {
        // From 40 mm: the stance feet stand pressed 19 mm (pole.inset_m) into the pole, so a foot that
        // gives way lets the body that much nearer; at 30 mm the body touched the pole in noisy runs
        // at r = 0.33 and 0.36 (feet sliding), at 20 mm noise-free at r = 0.36.
        {"pole.belly_clearance", 0.04, 0.07},
        {"pole.h0", 0.17, 0.27},
        {"pole.wrap_front_deg", -8, 20},
        {"pole.wrap_rear_deg", -8, 20},
        {"pole.wrap_middle_deg", -10, 25},
        {"pole.x_star", 0.02, 0.04},
        {"pole.step_height", 0.03, 0.07},
        {"pole.chord_window", 0.05, 0.3},
        {"pole.x_star_transition", 0.06, 0.14},
        {"pole.foot_span", 0.15, 0.27},
        {"pole.ground_middle_ahead", 0.0, 0.14},
        {"pole.transition_polar_deg", 5, 40},
        {"pole.transition_polar_middle_deg", 0, 40},
        {"pole.rise_1", 0.2, 0.45},
        {"pole.rise_2", 0.4, 0.7},
        {"pole.transition_front_dz", 0.12, 0.32},
        {"pole.transition_middle_dz", -0.26, -0.05},
        {"pole.transition_rear_dz", -0.16, 0.02},
        {"pole.transition_rear_lift_deg", 40, 85},
    },
    {"pole.radius", "pole.height", "pole.height_ratio", "robot.a", "robot.b", "robot.c", "robot.l1", "robot.l2",
     "robot.hip_offset"},
    {"robot.", "pole.", "obstacles."},
    {"pole.until", "pole.cycles", "pole.top_", "pole.x_star_top", "pole.hold_time", "pole.start"},
    {"pole.until=\"rim\""},
    &pole_climb_not_applicable,
    &pole_climb_start,
};

bool matches(const std::string& key, const std::string& pattern) {
  const char last = pattern.empty() ? 0 : pattern.back();
  if (last == '.' || last == '_') return key.rfind(pattern, 0) == 0;
  return key == pattern;
}

}  // namespace

const DesignSpace* design_space(const std::string& manoeuvre) {
  if (manoeuvre == kPoleClimb.manoeuvre) return &kPoleClimb;
  return nullptr;
}

void declare_design_keys(ParamSet& p) {
  p.declare({"design.digest", ParamType::String, std::string(), "-", 0, 0,
             "the stored design (hexclimb design) this run's free keys come from: its digest; empty: the keys as given",
             false, {}});
  p.declare({"design.unbuildable", ParamType::String, std::string(), "-", 0, 0,
             "non-empty: the design found no clean programme for this geometry, and this is why; the run is "
             "unreachable at stage 'design' (set by a design's overlay, not by hand)",
             false, {}});
}

bool design_depends_on(const DesignSpace& space, const std::string& key) {
  if (std::none_of(space.depends_prefixes.begin(), space.depends_prefixes.end(),
                   [&](const std::string& pre) { return key.rfind(pre, 0) == 0; }))
    return false;
  for (const DesignKey& f : space.free)
    if (f.key == key) return false;
  return std::none_of(space.ignore.begin(), space.ignore.end(), [&](const std::string& i) { return matches(key, i); });
}

}  // namespace hexclimb
