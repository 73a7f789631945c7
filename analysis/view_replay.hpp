#pragma once
// Views of runs (analysis/view.hpp) for the commands: `sim --view`, `replay --view` and the
// report's pre-rendered views.  A view's frames come from the run itself (run_scenario with
// a ViewRun, SimOptions::frames): one simulation gives the JSON that is compared with the
// stored run (replay, verify) and the frames the page shows.
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "analysis/view.hpp"
#include "experiments/runner/plan.hpp"
#include "experiments/runner/verify.hpp"
#include "experiments/run.hpp"

namespace hexclimb {

/// run_scenario(req) with its frames: the JSON and the view of one simulation.
struct RunWithFrames {
  RunJson json;
  ViewRun view;
};
RunWithFrames run_with_frames(const RunRequest& req);

/// An Engine (experiments/runner/plan.hpp) that runs run_with_frames and keeps the last one.
struct FrameCapture {
  std::mutex m;
  std::optional<RunWithFrames> last;
};
runner::Engine frame_capturing_engine(std::shared_ptr<FrameCapture> capture);

/// "hexclimb sim SCENARIO --seed N --set k=v …"
std::string sim_command(const std::string& scenario, std::uint64_t seed, const std::vector<std::string>& overrides);

struct ViewWritten {
  std::filesystem::path file;
  std::uintmax_t bytes = 0;
  std::size_t frames = 0;     ///< frames in the page (kept of `candidates`)
  std::size_t candidates = 0; ///< frames of the run at the view's rate it chose from
  double max_pose_error_m = 0;  ///< the page's poses against every step of the run (analysis::ViewStats)
  double write_s = 0;         ///< rendering and writing the page (after the simulation) [s]
};
/// Writes the page of a frame run.  `warning` is shown at the top of the page when not empty.
/// `shared_script` (not empty): the page loads its libraries from that file beside it (ViewInput).
ViewWritten write_run_view(const RunWithFrames& run, const std::string& title, std::vector<std::string> facts,
                           const std::string& warning, const std::filesystem::path& file, double hz,
                           const std::string& shared_script = "");

/// Re-simulates stored run `key` (as `hexclimb replay` does), compares it with the stored run
/// (runner::compare, as verify does) and writes its view; a mismatch is stated in the page.
struct StoredRunView {
  ViewWritten written;
  std::vector<runner::Mismatch> mismatches;
  runner::Reconstructed run;
};
StoredRunView write_stored_run_view(runner::Db& db, const std::string& key, const std::string& base_dir,
                                    const std::filesystem::path& file, double hz, const std::string& shared_script = "");

/// The text of a digest mismatch for the page and stderr ("" when none).
std::string mismatch_warning(const std::string& key, const std::vector<runner::Mismatch>& ms);

/// "hexclimb replay --db DB --run KEY --view FILE"
std::string replay_view_command(const std::string& db, const std::string& key, const std::string& file);

}  // namespace hexclimb
