#pragma once
// `--view FILE.html` of `hexclimb sim` and `hexclimb replay` (see analysis/view_replay.hpp).
#include <memory>
#include <string>

#include "analysis/view_replay.hpp"

namespace hexclimb::cli {

/// `sim --view`: run_scenario(req) (returned, as `sim` prints it) and the view of the same run.
RunJson run_and_write_view(const RunRequest& req, const std::string& file, double hz);

/// `replay --view`: writes the view of the re-simulated run captured by `cap`; a mismatch with the
/// stored run is said on stderr and in the page.
void write_replay_view(FrameCapture& cap, const std::string& key, const std::vector<runner::Mismatch>& ms,
                       const runner::Reconstructed& r, const std::string& file, double hz);

}  // namespace hexclimb::cli
