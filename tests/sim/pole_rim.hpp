#pragma once
// The pole climb's rim climb (pole.until = "rim") at the step and stance-press share its figures
// were measured at.  configs/scenarios/pole_climb.toml's defaults are the paper's whole manoeuvre,
// onto the top, which needs sim.dt_s = 0.0005 and control.stance_press_share = 1.0.
#include <string>
#include <vector>

namespace hexclimb {

inline std::vector<std::string> rim_climb(const std::vector<std::string>& sets = {}) {
  std::vector<std::string> out = {"pole.until=\"rim\"", "sim.dt_s=0.001", "control.stance_press_share=0.7"};
  out.insert(out.end(), sets.begin(), sets.end());
  return out;
}

/// The scenario's seven onto-top stages of SPEC 6.2 (pole.top_plan empty, the paper's start stance),
/// at the rim climb's step and share, as they were measured before the shipped plan.
inline std::vector<std::string> seven_stages(const std::vector<std::string>& sets = {}) {
  std::vector<std::string> out = {"sim.dt_s=0.001", "control.stance_press_share=0.7", "pole.top_plan=\"\"",
                                  "pole.top_rearrange=true"};
  out.insert(out.end(), sets.begin(), sets.end());
  return out;
}

}  // namespace hexclimb
