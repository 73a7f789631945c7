#pragma once
// A TEST ENGINE, not physics: a scenario file whose first key is `engine = "synthetic"`
// is evaluated in closed form instead of simulated, so that the sweep machinery
// (samplers, the adaptive rounds, the database, resume, verify) is exercised exactly as
// for real runs against a boundary that is known.  The runner's Engine (plan.hpp,
// real_engine()) dispatches on that key; nothing of core/ knows it.
//
//   engine = "synthetic"
//   [synthetic]
//   x = 0.5        # [0, 1]
//   y = 0.5        # [0, 1]
//   z = 0.5        # [0, 1]
//   width = 0.0    # s >= 0: width of the logistic; 0 = noise-free
//   delay_s = 0.0  # wall-clock sleep per run (to interrupt a sweep in tests); no effect on the result
//
// With a top-level key `payload = "FILE.json"` (relative to the scenario file: a real run's
// `hexclimb sim --json`), a run's result is that payload, every number outside its `params`
// scaled by a factor in [0.9, 1.1] drawn from the seed, its `params` with the synthetic keys
// added, its statics per stage those of one of 4 programmes (by x), and the synthetic outcome:
// a database benchmark's realistic result (bench/db_scale.sh).
//
// Success has probability p = logistic((y - f(x, z)) / s) with the stated curve
//   f(x, z) = 0.5 + 0.2 sin(2 pi x) + 0.1 (z - 0.5)
// (s = 0: success iff y > f), drawn with u = unit_interval(counter_hash(seed, "synthetic", {}))
// (success iff u < p): a pure function of the parameters and the seed.
// A failure has failure_mode "synthetic".
#include <string>
#include <vector>

#include "experiments/run.hpp"

namespace hexclimb::runner {

/// The stated curve f(x, z) of the synthetic engine.
double synthetic_boundary(double x, double z);
/// True if the file at `path` is readable TOML whose key `engine` is "synthetic".
bool is_synthetic_scenario(const std::string& path);
RunJson synthetic_run(const RunRequest& req);
std::vector<ParamRow> synthetic_params(const std::string& path, const std::vector<std::string>& overrides);

}  // namespace hexclimb::runner
