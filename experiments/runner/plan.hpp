#pragma once
// From a sweep spec to the list of runs: canonical order, seeds, overrides, keys,
// and the slice (--max-runs, --shard) one invocation executes.
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "experiments/design/design.hpp"
#include "experiments/run.hpp"
#include "experiments/runner/sweep_spec.hpp"

namespace hexclimb::runner {

/// What the runner needs from the simulation: run one request, and list the
/// resolved parameters of (scenario, overrides).  The binary plugs run_scenario
/// and list_params; tests plug cheap deterministic fakes.
struct Engine {
  std::function<RunJson(const RunRequest&)> run;
  std::function<std::vector<ParamRow>(const std::string& scenario_path, const std::vector<std::string>& overrides)> resolve;
  /// As `resolve`, from the parameters alone (the model not built): how a sweep with design = true
  /// checks its keys and values before the designs exist (a geometry may need its design to build).
  /// Unset: `resolve`.
  std::function<std::vector<ParamRow>(const std::string& scenario_path, const std::vector<std::string>& overrides)>
      resolve_keys;
  /// Sweeps with design = true (docs/design-sweeps.md): the design digest of a run's geometry, the
  /// designs stored outside the database (shipped, then the cache; `path` names the file), and the
  /// search.  real_engine() plugs design_digest, find_design and design_programme (design.hpp).
  std::function<std::string(const std::string& scenario_path, const std::vector<std::string>& overrides)> design_digest;
  std::function<std::optional<Design>(const std::string& scenario_path, const std::string& digest, std::string* path)>
      find_design;
  std::function<Design(const std::string& scenario_path, const std::vector<std::string>& overrides, const DesignOptions&)>
      design;
};
Engine real_engine();

struct PlannedRun {
  std::uint64_t run_index = 0;  ///< canonical order: point * replicates + replicate
  std::uint64_t point = 0;
  std::uint64_t replicate = 0;
  std::uint64_t seed = 0;       ///< derive_run_seed(sweep seed, point, replicate)
  std::vector<std::pair<std::string, ParamValue>> varied;  ///< varied key → value, spec.varied_keys() order
  std::vector<std::string> overrides;                      ///< fixed overrides, then varied, as "key=value"
  std::string key;              ///< run key (empty until computed)
  std::optional<std::int64_t> adaptive_round;  ///< adaptive sweeps: the round that placed the run (0 = initial design)
  std::string parent;           ///< key of the run this one perturbs (`hexclimb margin`); empty for a sweep's own runs
};

struct DesignRun;
/// A run of an adaptive design (adaptive.hpp) as a planned run (without key).
PlannedRun plan_design_run(const SweepSpec& spec, const DesignRun& run);

/// The scenario path of a sweep: relative paths are taken from the sweep file's directory.
std::string scenario_path_of(const SweepSpec& spec);

/// Run `run_index` of the sweep (without key).  `unit_samples` as for point_values().
PlannedRun plan_run(const SweepSpec& spec, const std::vector<std::vector<double>>& unit_samples, std::uint64_t run_index);

/// Stable run key: SHA-1 over the code version, the scenario file's text hash,
/// every resolved parameter (key=value, in listing order) and the seed.
std::string run_key(const std::string& code_version, const std::string& scenario_sha1,
                    const std::vector<ParamRow>& resolved, std::uint64_t seed);

/// Stored run keys computed otherwise (by a hexclimb of the same code version id that computed the
/// runs' parameters otherwise: grid values rounded otherwise, another listing) name the same run
/// when every override agrees within this (relative to the larger value, absolute below 1) and the
/// seed is the same (resume: adopt_rekeyed_runs(), runner.cpp; merge).
inline constexpr double kSameParameterTolerance = 1e-9;
/// How the overrides and seed `a` differ from `b` ("" if the same parameters within
/// kSameParameterTolerance), as "KEY A <as_a>, B <as_b>" ("fake.a 0.6 stored, 0.7 now"); `changed`
/// gets the first value that differs within it, in the same form.
std::string parameter_difference(const std::vector<std::string>& a, std::uint64_t seed_a, const std::vector<std::string>& b,
                                 std::uint64_t seed_b, std::string& changed, const std::string& as_a = "stored",
                                 const std::string& as_b = "now");

struct Shard {
  std::uint64_t index = 0;  ///< K, 0-based
  std::uint64_t count = 1;  ///< N
};
/// Parses "K/N" with 0 <= K < N.  @throws InputError naming --shard
Shard parse_shard(const std::string& text);

/// Canonical indices this invocation runs: the first `max_runs` runs (all if unset),
/// then every N-th of those starting at K (round-robin: shards get similar mixes of cost).
std::vector<std::uint64_t> select_runs(std::uint64_t total_runs, std::optional<std::uint64_t> max_runs, Shard shard);

/// Everything an invocation needs, validated before any run starts.
struct SweepPlan {
  SweepSpec spec;
  std::string scenario_path;   ///< resolved file path
  std::string scenario_sha1;   ///< of the scenario file text
  std::string code_version;
  std::vector<ParamRow> base_params;  ///< resolved parameters of the scenario with the fixed overrides (units, ranges)
  std::vector<PlannedRun> runs;  ///< the selected runs, canonical order, with keys
};

/// Validates every fixed and varied key and value against the scenario (each
/// grid value, each range's ends), then plans the selected runs and computes
/// their keys (in parallel on `threads`).  `with_keys` false: the keys are left empty (a sweep
/// with design = true keys its runs once their designs are applied: design_runs(), runner.cpp).
/// @throws InputError naming the sweep file and the key (e.g. "grid.contact.friction").
SweepPlan make_plan(const SweepSpec& spec, const std::string& code_version, const Engine& engine,
                    const std::vector<std::uint64_t>& selected, int threads, bool with_keys = true);

/// Computes the keys of `runs` (in parallel on `threads`).  @throws InputError naming the sweep file and run
void key_runs(const SweepPlan& plan, const Engine& engine, std::vector<PlannedRun>& runs, int threads);

/// Recomputes the planned runs of a stored sweep (verify / replay) from its text.
std::vector<std::vector<double>> unit_samples_of(const SweepSpec& spec);

}  // namespace hexclimb::runner
