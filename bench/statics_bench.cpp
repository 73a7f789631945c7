// What the statics cost against a run (issue 11: under 10 % of a run's wall time in a friction
// sweep).  Per case — the programme of a shipped friction sweep — the timed loop is the statics
// uncached (a cache miss: sample the programme, solve every stance, find what binds); the
// counters give the rest:
//   run_ms          mean wall time of the sweep's runs, one per friction value, statics excluded
//   uncached_ms     the loop's time per iteration (programme_statics_cached on an empty cache)
//   cached_ms       a cache hit (sample the programme, digest it, look it up)
//   uncached_pct    uncached_ms / run_ms [%]
//   cached_pct      cached_ms / run_ms [%]
//   sweep_pct       the statics of the whole friction sweep against its runs' wall time: one miss
//                   and (runs − 1) hits over the sum of the runs [%] (runs = frictions × replicates)
//   lps, certified  LPs Clp solved, feasibility questions the previous basis answered
// BM_StaticsPoleFrictionSweep: the same share for the whole pole_friction sweep (five programmes).
//   build/hexclimb-bench --benchmark_filter=Statics
#include <benchmark/benchmark.h>

#include <chrono>
#include <numeric>

#include "core/sim/simulate.hpp"
#include "experiments/run.hpp"
#include "experiments/runner/plan.hpp"
#include "experiments/runner/sweep_spec.hpp"
#include "experiments/scenario.hpp"

using namespace hexclimb;

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// A friction sweep's programme: the sweep file's fixed overrides, `extra` (a point of its
/// other axes), and its friction values.
struct SweepCase {
  std::string scenario;
  std::vector<std::string> overrides;
  std::vector<std::string> frictions;  ///< "contact.friction=V", one run each
  int runs_per_programme = 1;          ///< frictions × replicates
};

SweepCase sweep_case(const std::string& sweep_file, const std::vector<std::string>& extra) {
  const runner::SweepSpec spec = runner::load_sweep_file(HEXCLIMB_SOURCE_DIR "/configs/sweeps/" + sweep_file);
  SweepCase c;
  c.scenario = runner::scenario_path_of(spec);
  c.overrides = spec.fixed_overrides;
  c.overrides.insert(c.overrides.end(), extra.begin(), extra.end());
  for (const auto& a : spec.grid)
    if (a.key == "contact.friction")
      for (const auto& v : a.values) c.frictions.push_back("contact.friction=" + to_text(v));
  c.runs_per_programme = int(c.frictions.size()) * std::max<int>(1, int(spec.replicates));
  return c;
}

/// One programme of a sweep: its runs' mean wall time (statics excluded), the statics uncached
/// (timed by the benchmark loop when `st` is given) and cached.
struct ProgrammeCost {
  double run = 0, uncached = 0, cached = 0;
  int runs = 0;
  std::shared_ptr<const ProgrammeStatics> statics;
};

ProgrammeCost programme_cost(const SweepCase& c, benchmark::State* st) {
  ProgrammeCost out;
  for (const auto& f : c.frictions) {  // the runs: load and simulate, as run_scenario does before the statics
    std::vector<std::string> o = c.overrides;
    o.push_back(f);
    const auto t0 = std::chrono::steady_clock::now();
    const LoadedScenario sc = load_scenario(c.scenario, o);
    simulate(sc.model, {});
    out.run += seconds_since(t0) / double(c.frictions.size());
  }
  const LoadedScenario sc = load_scenario(c.scenario, c.overrides);
  auto miss = [&] {
    statics_cache_clear();
    const auto t0 = std::chrono::steady_clock::now();
    out.statics = programme_statics_cached(sc.model);
    out.uncached += seconds_since(t0);
    benchmark::DoNotOptimize(out.statics->min_friction);
  };
  if (st) {
    for (auto _ : *st) miss();
    out.uncached /= double(st->iterations());
  } else {
    miss();
  }
  const int hits = 5;
  const auto t0 = std::chrono::steady_clock::now();
  for (int k = 0; k < hits; ++k) benchmark::DoNotOptimize(programme_statics_cached(sc.model)->min_friction);
  out.cached = seconds_since(t0) / hits;
  out.runs = c.runs_per_programme;
  return out;
}

void statics_cost(benchmark::State& st, const std::string& sweep_file, const std::vector<std::string>& extra) {
  const ProgrammeCost p = programme_cost(sweep_case(sweep_file, extra), &st);
  const int n = p.runs;
  st.counters["run_ms"] = 1e3 * p.run;
  st.counters["uncached_ms"] = 1e3 * p.uncached;
  st.counters["cached_ms"] = 1e3 * p.cached;
  st.counters["uncached_pct"] = 100 * p.uncached / p.run;
  st.counters["cached_pct"] = 100 * p.cached / p.run;
  st.counters["sweep_pct"] = 100 * (p.uncached + (n - 1) * p.cached) / (n * p.run);
  st.counters["runs"] = n;
  st.counters["lps"] = p.statics->lps;
  st.counters["certified"] = p.statics->certified;
}

// The onto-top candidate: its three runs fail early (about 7 s of a 15 s programme).
void BM_StaticsPoleTopCandidate(benchmark::State& st) { statics_cost(st, "pole_top_candidate.toml", {}); }
// The longest programme of pole_friction (h/a 4: 108 s of climbing cycles), 11 frictions × 2.
void BM_StaticsPoleFrictionHa4(benchmark::State& st) { statics_cost(st, "pole_friction.toml", {"pole.height_ratio=4.0"}); }
// The default pole climb in pole_friction's shortest column (h/a 1.6).
void BM_StaticsPoleFrictionHa16(benchmark::State& st) { statics_cost(st, "pole_friction.toml", {"pole.height_ratio=1.6"}); }
void BM_StaticsWalkFriction(benchmark::State& st) { statics_cost(st, "walk_friction.toml", {"walk.step_length=0.2"}); }

// The whole pole_friction sweep: its five programmes (height ratios), each with its 22 runs.
void BM_StaticsPoleFrictionSweep(benchmark::State& st) {
  double statics = 0, runs = 0;
  int n = 0;
  for (auto _ : st) {
    statics = runs = 0;
    n = 0;
    for (const char* h : {"1.6", "2.2", "2.8", "3.4", "4.0"}) {
      const ProgrammeCost p = programme_cost(sweep_case("pole_friction.toml", {std::string("pole.height_ratio=") + h}), nullptr);
      statics += p.uncached + (p.runs - 1) * p.cached;
      runs += p.runs * p.run;
      n += p.runs;
    }
  }
  st.counters["runs"] = n;
  st.counters["statics_s"] = statics;
  st.counters["runs_s"] = runs;
  st.counters["sweep_pct"] = 100 * statics / runs;
}

}  // namespace

BENCHMARK(BM_StaticsPoleFrictionSweep)->Unit(benchmark::kSecond)->Iterations(1);
BENCHMARK(BM_StaticsPoleTopCandidate)->Unit(benchmark::kMillisecond)->MinTime(1.0);
BENCHMARK(BM_StaticsPoleFrictionHa4)->Unit(benchmark::kMillisecond)->MinTime(1.0);
BENCHMARK(BM_StaticsPoleFrictionHa16)->Unit(benchmark::kMillisecond)->MinTime(1.0);
BENCHMARK(BM_StaticsWalkFriction)->Unit(benchmark::kMillisecond)->MinTime(1.0);
