#include "experiments/view_run.hpp"

#include <cmath>

namespace hexclimb {

ViewRun simulate_for_view(const RunRequest& req) {
  ViewRun v{load_scenario(req.scenario_path, req.overrides), {}, {}};
  SimOptions opts;
  opts.seed = req.seed;
  opts.frames = &v.frames;
  opts.frame_hz = 1e12;  // every step: simulate() samples when t >= the next sample time
  v.result = simulate(v.scenario.model, opts);
  return v;
}

std::vector<std::string> view_run_mismatches(const ViewRun& v, const RunJson& j) {
  std::vector<std::string> out;
  auto vec = [&](const char* key, const Eigen::Vector3d& p) {
    if (!j.contains(key)) return;
    const auto& o = j[key];
    const Eigen::Vector3d q(o["x"].get<double>(), o["y"].get<double>(), o["z"].get<double>());
    if (!(q == p)) out.push_back(std::string(key) + " differs");
  };
  vec("body_initial", v.result.body_initial);
  vec("body_final", v.result.body_final);
  if (j.value("success", false) != v.result.success) out.push_back("success differs");
  const std::string mode = j["failure_mode"].is_null() ? "" : j["failure_mode"].get<std::string>();
  if (mode != v.result.failure_mode) out.push_back("failure_mode differs");
  if (j.contains("events") && j["events"].size() != v.result.events.size()) out.push_back("event count differs");
  if (j.contains("steps") && j["steps"].get<std::int64_t>() != v.result.steps) out.push_back("step count differs");
  return out;
}

}  // namespace hexclimb
