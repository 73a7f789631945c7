// Wall time per simulated second, for the standing robot and for walk, at the
// default step (sim.dt_s).  Target (issue 2): walk ≥ 100× real time on one core.
#include <benchmark/benchmark.h>

#include "core/sim/simulate.hpp"
#include "experiments/scenario.hpp"

using namespace hexclimb;

namespace {
// Plain figures from our own clock: ms of wall time per simulated second, µs per step, × real time.
void report(benchmark::State& st, double wall_s_total, double sim_s, std::int64_t steps) {
  const double wall_per_run = wall_s_total / double(st.iterations());
  st.counters["sim_s"] = sim_s;
  st.counters["wall_ms_per_sim_s"] = 1e3 * wall_per_run / sim_s;
  st.counters["us_per_step"] = 1e6 * wall_per_run / double(steps);
  st.counters["x_realtime"] = sim_s / wall_per_run;
}

// Simulates the model once per benchmark iteration: the last result and the summed wall time.
std::pair<SimResult, double> simulate_repeatedly(benchmark::State& st, const Model& model) {
  SimResult r;
  double wall = 0;
  for (auto _ : st) {
    r = simulate(model, {});
    wall += r.wall_time_s;
    benchmark::DoNotOptimize(r.body_final);
  }
  return {r, wall};
}

void stand(benchmark::State& st, std::vector<std::string> overrides) {
  LoadedScenario sc = load_scenario(HEXCLIMB_SOURCE_DIR "/configs/scenarios/walk.toml", overrides);
  ProgrammeBuilder pb(sc.model.programme.initial_body, sc.model.programme.initial_feet);
  pb.stage_path("hold", 5.0, hold_pose(sc.model.programme.initial_body), sc.model.programme.initial_body, {});
  sc.model.programme = std::move(pb).build();
  sc.model.goal = nullptr;
  const auto [r, wall] = simulate_repeatedly(st, sc.model);
  st.counters["success"] = r.success;
  report(st, wall, r.sim_time_s, r.steps);
}
void BM_Stand(benchmark::State& st) { stand(st, {}); }

void BM_Walk(benchmark::State& st) {
  LoadedScenario sc = load_scenario(HEXCLIMB_SOURCE_DIR "/configs/scenarios/walk.toml", {});
  const auto [r, wall] = simulate_repeatedly(st, sc.model);
  if (!r.success) st.SkipWithError("walk did not succeed");
  report(st, wall, r.sim_time_s, r.steps);
}
// The pole's rim climb (ground -> pole -> rim) with the conservative collision broad phase
// and with a full check at every step: the difference per step is what the broad phase saves.
void pole_climb(benchmark::State& st, const char* mode) {
  LoadedScenario sc = load_scenario(HEXCLIMB_SOURCE_DIR "/configs/scenarios/pole_climb.toml",
                                    {"pole.until=\"rim\"", "sim.scheme=\"implicit\"", "sim.dt_s=0.002", "control.stance_press_share=0.7",
                                     std::string("sim.collision_check=\"") + mode + "\""});
  const auto [r, wall] = simulate_repeatedly(st, sc.model);
  st.counters["full_checks_per_step"] = double(r.collision_checks) / double(r.steps);
  report(st, wall, r.sim_time_s, r.steps);
}
void BM_PoleClimbConservativeCheck(benchmark::State& st) { pole_climb(st, "conservative"); }
void BM_PoleClimbEveryStepCheck(benchmark::State& st) { pole_climb(st, "every_step"); }

// Each shipped scenario on its defaults, and on the explicit reference scheme at the step the
// scenario used before the implicit scheme (core/physics/implicit_step.hpp), side by side:
// Scheme/<scenario>/<scheme>/<dt>.  The model is loaded once; a run's wall time is its own.
void scenario(benchmark::State& st, const std::string& file, std::vector<std::string> overrides) {
  overrides.push_back("sim.dt_guard=false");
  LoadedScenario sc = load_scenario(std::string(HEXCLIMB_SOURCE_DIR "/configs/scenarios/") + file, overrides);
  const auto [r, wall] = simulate_repeatedly(st, sc.model);
  st.counters["success"] = r.success;
  report(st, wall, r.sim_time_s, r.steps);
}

void register_schemes() {
  // The standing robot at each scheme's steps (for the comparison with other engines).
  for (const char* scheme : {"explicit", "implicit"})
    for (const char* dt : {"0.001", "0.002", "0.004", "0.008"})
      benchmark::RegisterBenchmark((std::string("Stand/") + scheme + "/" + dt).c_str(), stand,
                                   std::vector<std::string>{std::string("sim.scheme=\"") + scheme + "\"",
                                                            std::string("sim.dt_s=") + dt, "sim.dt_guard=false"})
          ->Unit(benchmark::kMillisecond)->MinTime(1.0);
  struct Case { const char* file; const char* explicit_dt; };
  for (const Case c : {Case{"walk.toml", "0.001"}, Case{"pole_climb.toml", "0.0005"}, Case{"pole_ledge.toml", "0.001"},
                       Case{"beam.toml", "0.0005"}, Case{"corner.toml", "0.001"}}) {
    const std::string name = std::string("Scheme/") + c.file;
    benchmark::RegisterBenchmark((name + "/default").c_str(), scenario, c.file, std::vector<std::string>{})
        ->Unit(benchmark::kMillisecond)->MinTime(1.0);
    benchmark::RegisterBenchmark((name + "/explicit/" + c.explicit_dt).c_str(), scenario, c.file,
                                 std::vector<std::string>{"sim.scheme=\"explicit\"", std::string("sim.dt_s=") + c.explicit_dt})
        ->Unit(benchmark::kMillisecond)->MinTime(1.0);
  }
}
}  // namespace

BENCHMARK(BM_PoleClimbConservativeCheck)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_PoleClimbEveryStepCheck)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_Stand)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_Walk)->Unit(benchmark::kMillisecond)->MinTime(2.0);

int main(int argc, char** argv) {
  register_schemes();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
