#pragma once
// The pole climb's rim climb (pole.until = "rim") at the step and stance-press share its figures
// were measured at.  configs/scenarios/pole_climb.toml's defaults are the paper's whole manoeuvre,
// onto the top, which needs sim.dt_s = 0.0005 and control.stance_press_share = 1.0.
#include <string>
#include <vector>

namespace hexclimb {

/// `head`, then `sets` (later sets win).
inline std::vector<std::string> with(std::vector<std::string> head, const std::vector<std::string>& sets) {
  head.insert(head.end(), sets.begin(), sets.end());
  return head;
}

inline std::vector<std::string> rim_climb(const std::vector<std::string>& sets = {}) {
  return with({"pole.until=\"rim\"", "sim.scheme=\"implicit\"", "sim.dt_s=0.002", "control.stance_press_share=0.7"}, sets);
}

/// The scenario's seven onto-top stages of SPEC 6.2 (pole.top_plan empty, the paper's start stance),
/// at the rim climb's step and share, as they were measured before the shipped plan.
inline std::vector<std::string> seven_stages(const std::vector<std::string>& sets = {}) {
  return with({"sim.scheme=\"implicit\"", "sim.dt_s=0.002", "control.stance_press_share=0.7", "pole.top_plan=\"\"", "pole.top_rearrange=true"}, sets);
}

}  // namespace hexclimb
