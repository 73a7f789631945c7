// --view of hexclimb sim | replay
#include "cli/view_commands.hpp"

#include <chrono>
#include <cstdio>
#include <iostream>

#include "experiments/runner/record.hpp"

namespace hexclimb::cli {

namespace {
void report_written(const ViewWritten& w, double sim_wall_s) {
  std::fprintf(stderr,
               "view: %s (%.2f MB, %zu of %zu frames kept, every step within %.2f mm; simulated in %.1f s, page written in "
               "%.2f s)\n",
               w.file.string().c_str(), double(w.bytes) / 1e6, w.frames, w.candidates, w.max_pose_error_m * 1e3,
               sim_wall_s, w.write_s);
}
}  // namespace

RunJson run_and_write_view(const RunRequest& req, const std::string& file, double hz) {
  analysis::check_view_path(file);
  const auto t0 = std::chrono::steady_clock::now();
  const RunWithFrames run = run_with_frames(req);
  const double sim_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const ViewWritten w = write_run_view(run, run.view.scenario.path + " (seed " + std::to_string(req.seed) + ")",
                                       {sim_command(req.scenario_path, req.seed, req.overrides)}, "", file, hz);
  report_written(w, sim_s);
  return run.json;
}

void write_replay_view(FrameCapture& cap, const std::string& key, const std::vector<runner::Mismatch>& ms,
                       const runner::Reconstructed& r, const std::string& file, double hz) {
  if (!cap.last) throw InputError("replay --view: run " + key + " could not be re-simulated: no view written");
  const std::string warning = mismatch_warning(key, ms);
  if (!warning.empty()) std::cerr << "replay: " << warning << "\n";
  const std::string digest = runner::sql_text(r.stored.columns.at("digest"));
  const ViewWritten w = write_run_view(
      *cap.last, "run " + key.substr(0, 16) + " of sweep '" + r.sweep.name + "'",
      {ms.empty() ? "reproduces the stored run (digest " + digest.substr(0, 12) + ")" : "does NOT reproduce the stored run",
       sim_command(r.scenario_path, r.run.seed, r.run.overrides)},
      warning, file, hz);
  report_written(w, 0);
}

}  // namespace hexclimb::cli
