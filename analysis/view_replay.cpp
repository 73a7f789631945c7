#include "analysis/view_replay.hpp"

#include <chrono>
#include <cstdio>

#include "experiments/runner/record.hpp"

namespace hexclimb {

namespace {
std::string quote(const std::string& s) {
  if (!s.empty() && s.find_first_of(" \t'\"$\\*?;&|<>(){}[]!#~`") == std::string::npos) return s;
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}
std::string outcome_text(const SimResult& r) {
  if (r.success) return "success";
  char t[32];
  std::snprintf(t, sizeof t, "%.3f", r.failure_time_s);
  return "failure: " + r.failure_mode + " in " + r.failure_stage + " at " + t + " s";
}
}  // namespace

RunWithFrames run_with_frames(const RunRequest& req) {
  RunWithFrames out;
  out.json = run_scenario_with_frames(req, out.view);
  return out;
}

runner::Engine frame_capturing_engine(std::shared_ptr<FrameCapture> capture) {
  runner::Engine e = runner::real_engine();
  e.run = [capture](const RunRequest& req) {
    RunWithFrames r = run_with_frames(req);
    RunJson j = r.json;
    std::lock_guard<std::mutex> lock(capture->m);
    capture->last = std::move(r);
    return j;
  };
  return e;
}

std::string sim_command(const std::string& scenario, std::uint64_t seed, const std::vector<std::string>& overrides) {
  std::string cmd = "hexclimb sim " + quote(scenario) + " --seed " + std::to_string(seed);
  for (const auto& o : overrides) cmd += " --set " + quote(o);
  return cmd;
}

std::string replay_view_command(const std::string& db, const std::string& key, const std::string& file) {
  return "hexclimb replay --db " + quote(db) + " --run " + key + " --view " + quote(file);
}

ViewWritten write_run_view(const RunWithFrames& run, const std::string& title, std::vector<std::string> facts,
                           const std::string& warning, const std::filesystem::path& file, double hz,
                           const std::string& shared_script) {
  const auto t0 = std::chrono::steady_clock::now();
  const SimResult& r = run.view.result;
  facts.insert(facts.begin(), outcome_text(r));
  char buf[96];
  std::snprintf(buf, sizeof buf, "%.2f s simulated, %lld steps", r.sim_time_s, (long long)r.steps);
  facts.push_back(buf);
  analysis::ViewInput in;
  in.title = title;
  in.facts = facts;
  in.warning = warning;
  in.model = &run.view.scenario.model;
  in.result = &r;
  in.frames = &run.view.frames;
  in.hz = hz;
  in.shared_script = shared_script;
  analysis::ViewStats stats;
  in.stats = &stats;
  const std::string html = analysis::render_view_html(in);
  analysis::write_view(file, html);
  ViewWritten w;
  w.file = file;
  w.bytes = html.size();
  w.frames = stats.kept;
  w.candidates = stats.candidates;
  w.max_pose_error_m = stats.max_pose_error_m;
  w.write_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return w;
}

std::string mismatch_warning(const std::string& key, const std::vector<runner::Mismatch>& ms) {
  if (ms.empty()) return "";
  std::string w = "This re-simulation does NOT reproduce stored run " + key + " (" + std::to_string(ms.size()) +
                  " difference(s), as `hexclimb verify` would report):";
  std::size_t shown = 0;
  for (const auto& m : ms) {
    if (++shown > 6) {
      w += " …";
      break;
    }
    w += " " + m.what + " stored " + m.stored + ", recomputed " + m.recomputed + ";";
  }
  return w + " The animation shows the recomputed run, not the stored one.";
}

StoredRunView write_stored_run_view(runner::Db& db, const std::string& key, const std::string& base_dir,
                                    const std::filesystem::path& file, double hz, const std::string& shared_script) {
  analysis::check_view_path(file);
  StoredRunView out;
  out.run = runner::reconstruct(db, key, base_dir);
  auto cap = std::make_shared<FrameCapture>();
  const auto engine = frame_capturing_engine(cap);
  const auto rec = runner::execute_run(engine, out.run.scenario_path,
                                       runner::sql_text(out.run.stored.columns.at("scenario")), out.run.run, 0);
  if (!cap->last) {
    std::string err = "status " + runner::to_string(rec.status);
    for (const auto& col : rec.columns)
      if (col.name == "error" && !std::holds_alternative<std::monostate>(col.value)) err = runner::sql_text(col.value);
    throw InputError("run " + key + " could not be re-simulated: " + err);
  }
  out.mismatches = runner::compare(out.run.stored, rec);
  const std::string digest = runner::sql_text(out.run.stored.columns.at("digest"));
  std::vector<std::string> facts{
      out.mismatches.empty() ? "reproduces the stored run (digest " + digest.substr(0, 12) + ")"
                             : "does NOT reproduce the stored run",
      sim_command(out.run.scenario_path, out.run.run.seed, out.run.run.overrides)};
  out.written = write_run_view(*cap->last, "run " + key.substr(0, 16) + " of sweep '" + out.run.sweep.name + "'", facts,
                               mismatch_warning(key, out.mismatches), file, hz, shared_script);
  return out;
}

}  // namespace hexclimb
