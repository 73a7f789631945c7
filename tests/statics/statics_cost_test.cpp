// What the statics cost against a run (issue 11: < 10 % of a friction sweep's wall time).
// Disabled in the suite (timings, not facts); run with
//   build/hexclimb-tests --gtest_also_run_disabled_tests --gtest_filter='*StaticsCost*'
#include <chrono>
#include <cstdio>

#include <gtest/gtest.h>

#include "core/sim/simulate.hpp"
#include "core/statics/programme_statics.hpp"
#include "experiments/run.hpp"
#include "experiments/scenario.hpp"

using namespace hexclimb;

namespace {
double seconds(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

TEST(StaticsCost, DISABLED_UncachedAndCachedAgainstARun) {
  struct Case {
    const char* label;
    const char* path;
    std::vector<std::string> sets;
    int frictions;  // runs per distinct programme in the shipped friction sweep
  };
  const std::vector<Case> cases = {
      {"walk (default)", "configs/scenarios/walk.toml", {}, 6},
      {"walk_friction point", "configs/scenarios/walk.toml", {"walk.distance=0.6", "walk.step_length=0.2"}, 6},
      {"pole_climb (default)", "configs/scenarios/pole_climb.toml", {}, 22},
      {"pole_friction h/a 4", "configs/scenarios/pole_climb.toml", {"pole.until=\"rim\"", "pole.height_ratio=4"}, 22},
  };
  for (const Case& c : cases) {
    const int reps = 3;
    double run = 1e9, uncached = 1e9, cached = 1e9, input = 1e9;
    int lps = 0;
    for (int r = 0; r < reps; ++r) {
      auto t0 = std::chrono::steady_clock::now();
      LoadedScenario sc = load_scenario(c.path, c.sets);
      simulate(sc.model, {});
      run = std::min(run, seconds(t0));
      t0 = std::chrono::steady_clock::now();
      const StaticsInput in = statics_input(sc.model);
      input = std::min(input, seconds(t0));
      const ProgrammeStatics s = programme_statics(in);
      uncached = std::min(uncached, seconds(t0));
      lps = s.lps;
      statics_cache_clear();
      programme_statics_cached(sc.model);
      t0 = std::chrono::steady_clock::now();
      programme_statics_cached(sc.model);  // a hit: sample the programme, digest, look up
      cached = std::min(cached, seconds(t0));
    }
    const int n = c.frictions;
    const double sweep_share = (uncached + (n - 1) * cached) / (n * run + uncached + (n - 1) * cached);
    std::printf("%-22s run %6.1f ms | statics uncached %6.1f ms (%5d LPs, sampling %4.1f ms) = %5.1f %% of a run | "
                "cached %4.1f ms = %4.1f %% | friction sweep (%d per programme): %4.1f %%\n",
                c.label, run * 1e3, uncached * 1e3, lps, input * 1e3, 100 * uncached / run, cached * 1e3,
                100 * cached / run, n, 100 * sweep_share);
  }
}
