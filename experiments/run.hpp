#pragma once
// One run = (scenario file, parameter overrides, seed) → deterministic result.
// This is the single entry point every command (sim, sweep, verify, replay)
// goes through, so that a stored run can always be reproduced exactly.
#include <cstdint>
#include <string>
#include <vector>

#include <memory>

#include <nlohmann/json.hpp>

#include "core/sim/simulate.hpp"
#include "core/statics/programme_statics.hpp"
#include "experiments/scenario.hpp"

namespace hexclimb {

struct RunRequest {
  std::string scenario_path;               ///< path of the scenario TOML
  std::vector<std::string> overrides;      ///< "key=value", applied in order after the file
  std::uint64_t seed = 0;
  std::string trace_path;                  ///< empty: no trace CSV
  double wall_limit_s = 0;                 ///< per-run wall-clock guard, 0 = none
};

/// The result of one run as the JSON object `hexclimb sim --json` prints
/// (ordered keys; see README "What a run produces").  Floating-point values are
/// written in shortest round-trip form, so two runs compare byte for byte apart
/// from `wall_time_s`.
///
/// Keys: scenario, manoeuvre, seed, params{dotted key: value}, status ("done",
/// "aborted"), success, failure_mode, failure_stage, failure_time_s,
/// sim_time_s, wall_time_s (sim_time_s / wall_time_s is the speed against real time), steps, body_final{x,y,z},
/// tracking{...}, slip{total_m, events, peak_speed_mps, peak_utilization, per_foot_m[6]},
/// torque_peak_nm{alpha,beta,gamma,per_joint[18]}, torque_peak_norm{...},
/// saturation_s{total, per_joint[18]}, work_j{total, per_joint[18]},
/// stage_torque_peak_norm{stage: {alpha,beta,gamma}}, events[{t,kind,stage,leg,link,detail}],
/// statics{min_friction, reason, per_stage[{stage, min_friction, time_s, binding}]}: the
/// programme's static bound (SPEC §9; null where no friction is enough or there are no
/// stances, with the reason), a lower bound on the friction it needs, computed from the
/// programme — not the dynamics — and cached (see programme_statics_cached).
using RunJson = nlohmann::ordered_json;

/// What a viewer needs of a run beside its JSON: the loaded scenario (robot, obstacles,
/// programme), the simulation's result and a frame at every step (SimOptions::frames), the
/// first at t = 0 and the last the final state.
struct ViewRun {
  LoadedScenario scenario;
  SimResult result;
  std::vector<Frame> frames;  ///< one per simulation step (analysis/view.cpp resamples them)
};

/// Loads, validates and simulates.  Throws InputError for bad input (before
/// simulating).  A simulation that goes bad is a result (failure_mode
/// "numerical"), not an exception.  An exception thrown while simulating is
/// a bug; callers that must survive it (the sweep runner) catch std::exception
/// and record status "error".
RunJson run_scenario(const RunRequest& req);
/// run_scenario that also hands back the run's scenario, result and frames in `view`: one
/// simulation gives both.  Frames only observe, so the JSON is bit-identical to run_scenario's.
RunJson run_scenario_with_frames(const RunRequest& req, ViewRun& view);

/// Resolved parameter listing for `hexclimb params`: key, value text, unit, range, doc.
struct ParamRow {
  std::string key, value, unit, range, doc;
};
std::vector<ParamRow> list_params(const std::string& scenario_path, const std::vector<std::string>& overrides);
/// The same rows from the resolved parameters alone, without building the model (load_params):
/// what can be checked of a geometry before its design's keys are known.  @throws InputError
std::vector<ParamRow> list_param_keys(const std::string& scenario_path, const std::vector<std::string>& overrides);
/// The same listing for `hexclimb params --json`: one member per key, in declaration order,
/// {value, type, unit, range, description}; the value whole and typed as in `sim --json`'s
/// "params" (a number, integer, boolean, string or [x, y, z]; null where unset).
RunJson list_params_json(const std::string& scenario_path, const std::vector<std::string>& overrides);

/// Kinematic dry run of the scenario's programme (see core/sim/programme_check.hpp):
/// one row per stage name (stages of one name merged: worst values).
struct StageCheckRow {
  std::string stage;
  int samples, unreachable, joint_limit;
  double min_reach_margin_m, max_abs_alpha_deg, min_clearance_m;
  std::string closest;
  double closest_t;        ///< when the smallest clearance occurs [s]
  double max_joint_jump_deg;  ///< largest change of a programmed joint angle between two samples [deg]
  std::string worst_stop;  ///< the joint furthest past a stop, or empty
  double min_friction = NAN;  ///< statics: the largest μ* (a lower bound on the friction needed; +inf: none enough)
  double min_axis_m = 1e9;    ///< closest approach of a standing foot's target to its hip's α axis [m] (StageCheck)
  int axis_leg = 0;
  double max_support_gap_m = 0;  ///< largest gap between a standing foot and its support [m] (StageCheck)
  int gap_leg = 0;
};
/// `step` (optional): the model's sim.dt_s and its stable step bound over the programme's
/// stances (core/sim/step_bound.hpp, over_programme).
struct CheckStep {
  double dt_s = 0, allowed_s = 0;
  std::string worst_stage;
  std::string unbuildable;  ///< non-empty: the programme could not be built (Model::unbuildable): its stage and why
};
std::vector<StageCheckRow> check_scenario(const std::string& scenario_path, const std::vector<std::string>& overrides,
                                          double sample_s, const std::string& trace_csv = "", CheckStep* step = nullptr);

/// The statics of a scenario's programme (SPEC §9; core/statics/programme_statics.hpp),
/// sampled every `sample_s`.  `csv` (optional): μ* of every sample (full bisection).
/// `torque_share` (0, 1]: every drive's U_max scaled by it (what designed stance presses leave
/// to the distribution: control.stance_press_share).
ProgrammeStatics statics_scenario(const std::string& scenario_path, const std::vector<std::string>& overrides,
                                  double sample_s, const std::string& csv = "", double torque_share = 1.0);

/// The programme statics of a model, from a process-wide cache keyed by a digest of
/// everything they depend on (statics_key: the programme where it is sampled, the robot,
/// the drive limits, the obstacles' surfaces):
/// a friction sweep computes them once per distinct programme.  A pure function, so
/// the results are bit-identical with or without the cache; HEXCLIMB_STATICS_CACHE=0
/// in the environment turns it off (to measure it).  Thread-safe.
std::shared_ptr<const ProgrammeStatics> programme_statics_cached(const Model& model);
struct StaticsCacheStats {
  long hits = 0, misses = 0;
};
StaticsCacheStats statics_cache_stats();
void statics_cache_clear();

/// The `statics` object of a run's JSON.
RunJson statics_json(const ProgrammeStatics& s);

/// Same JSON without its wall-clock field (wall_time_s): the
/// part of a result that must be bit-identical across runs.
RunJson physical_part(const RunJson& result);

}  // namespace hexclimb
