#include "experiments/run.hpp"

#include "core/sim/params.hpp"

namespace hexclimb {
// Skeleton: the simulation pipeline lands with the walk manoeuvre.
RunJson run_scenario(const RunRequest& req) {
  throw InputError(req.scenario_path + ": no manoeuvre is implemented in this build yet");
}
std::vector<ParamRow> list_params(const std::string& p, const std::vector<std::string>&) {
  throw InputError(p + ": no manoeuvre is implemented in this build yet");
}
RunJson physical_part(const RunJson& r) {
  RunJson out = r;
  out.erase("wall_time_s");
  out.erase("realtime_factor");
  return out;
}
}  // namespace hexclimb
