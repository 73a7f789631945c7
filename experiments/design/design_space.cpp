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

// The corner's designed part: the whole programme, ground_to_corner.1-8 and the gallop climb on the
// faces (its cycles repeat one stance sequence, so the climb's height is not part of a design; a
// candidate is judged climbing to 2a on a 2 m corner).  Every free key is a law of the corner's
// angle θ, not a foothold for one angle: the footholds' half-span across the bisector is
// x_f = corner.foot_span + corner.span_per_deg (θ - 90°) (the slope is a dependency, the offset is
// searched), the edge and the body stand at x_f / tan(θ/2) and a belly clearance from it, the
// footholds' heights are multiples of x* and a above the body's height on the ground, and the
// presses are shares: the ground stages' tangential share F_t/F_n and the depth inside the face.
// The ranges are the same at every θ; they hold the values tuned at 90° well inside them.
const DesignSpace kCorner{
    "corner",
    "corner/1",
    "the ground -> corner transition (ground_to_corner.1-8) and the gallop climb on the faces",
    {
        {"corner.foot_span", 0.16, 0.34},
        // From 18 mm: at 15.9 mm the body touched the corner in ground_to_corner.1 at 90 deg, noise-free
        // (the dry run's 12 mm there is taken up by the body's lag as it pitches up); 17.8 mm, the
        // keys tuned at 90 deg, did not.
        {"corner.belly_clearance", 0.018, 0.05},
        {"corner.h0", 0.15, 0.25},
        {"corner.inset_m", 0.008, 0.03},
        {"corner.ground_x_star", 0.0, 0.12},
        {"corner.ground_foot_span", 0.15, 0.26},
        {"corner.ground_middle_ahead", -0.05, 0.12},
        {"corner.k_front1", 2, 8},
        {"corner.k_rear2", 2, 7},
        {"corner.k_middle3_a", 0.2, 0.9},
        {"corner.k_front4", 4, 11},
        {"corner.k_rear5", -2, 4},
        {"corner.k_middle6", -3, 5},
        {"corner.rear5_lift", 0.3, 2},
        {"corner.ground_press_ratio", 0, 2},
        {"corner.climb_x_star", 0.025, 0.05},
        {"corner.middle_gap", 0.1, 0.3},
        {"corner.step_height", 0.015, 0.04},
        {"corner.chord_window", 0.02, 0.3},
        {"corner.press_fraction", 0.05, 0.3},
    },
    {"corner.angle_deg", "corner.span_per_deg", "robot.a", "robot.b", "robot.c", "robot.l1", "robot.l2", "robot.hip_offset"},
    {"robot.", "corner.", "obstacles."},
    {"corner.climb_ratio", "corner.height", "corner.rim_margin_m", "corner.hold_time"},
    {"corner.climb_ratio=2.0", "corner.height=2.0", "corner.rim_margin_m=0.04", "corner.hold_time=1.0"},
    nullptr,
    nullptr,
    // The dry run and the statics alone leave programmes that fail in the dynamics far above their
    // bound: at 90 deg the robot tipped over its middle pair as the front pair lifted (the rear feet
    // held 7 N in the statics' best distribution), at 75 and 105 deg a front foot slid in
    // ground_to_corner.5 at k_f 2.0 against bounds of 1.07 and 1.64.
    // 16 along the search's path (of 6, at 90 deg only the start, the keys tuned there, succeeded at
    // mu* + 0.15), each at mu* + 0.05 ... 0.2: the least noise-free threshold wins.
    0.2,
    16,
};

bool matches(const std::string& key, const std::string& pattern) {
  const char last = pattern.empty() ? 0 : pattern.back();
  if (last == '.' || last == '_') return key.rfind(pattern, 0) == 0;
  return key == pattern;
}

}  // namespace

const std::vector<const DesignSpace*>& design_spaces() {
  static const std::vector<const DesignSpace*> all{&kPoleClimb, &kCorner};
  return all;
}

const DesignSpace* design_space(const std::string& manoeuvre) {
  for (const DesignSpace* s : design_spaces())
    if (manoeuvre == s->manoeuvre) return s;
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
