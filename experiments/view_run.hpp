#pragma once
// A run re-simulated for a viewer: the same scenario, overrides and seed as
// run_scenario() (experiments/run.hpp), with a frame recorded at every step, so
// that the first frame is the state at t = 0 and the last one the final state.
#include <vector>

#include "core/sim/simulate.hpp"
#include "experiments/run.hpp"
#include "experiments/scenario.hpp"

namespace hexclimb {

struct ViewRun {
  LoadedScenario scenario;
  SimResult result;
  std::vector<Frame> frames;  ///< one per simulation step (analysis/view.cpp resamples them)
};

/// Loads the scenario of `req` and simulates it with frames (no trace, no wall-clock guard).
/// @throws InputError for bad input, as run_scenario does
ViewRun simulate_for_view(const RunRequest& req);

/// Differences between a frame run and the JSON result of the same request (body_initial,
/// body_final, success, failure mode and time, event count): empty when the frames belong
/// to that result.  Frames are observation only, so a difference is a bug.
std::vector<std::string> view_run_mismatches(const ViewRun& v, const RunJson& result);

}  // namespace hexclimb
