#pragma once
// The compact form of a run's result in the database (schema version 5 on, analysis/SCHEMA.md
// "Compact storage"): the parts of a result that repeat from run to run are stored once and
// the run's row keeps a placeholder where they were:
//   - `params` (the full parameter set, the onto-top plan included): once per sweep in
//     `param_bases`, each run's difference from it (a JSON patch) in `run_parts.params_patch`;
//   - the per-stage keys (`stage_*`): their shape, the stage and metric names, once per shape in
//     `stage_layouts`, the run's values as REALs in rows of table `stage_values` (versions 5
//     and 6: one JSON array in `run_parts.stage_values`);
//   - `statics.per_stage` (a function of the programme): once per digest in `programme_statics`.
// `runs.result_json` is the result with those placeholders; join_result() rebuilds the full
// result, and the writer stores a run compactly only if the rebuilt text is the original.
#include <cstddef>
#include <optional>
#include <string>

#include "experiments/run.hpp"

namespace hexclimb::runner {

/// Placeholders in `runs.result_json` for the parts stored elsewhere.
inline constexpr const char* kParamsHole = "@params";    ///< the value of `params`
inline constexpr const char* kStageHole = "@stage";      ///< the value of a per-stage key
inline constexpr const char* kStaticsHole = "@statics";  ///< the value of `statics.per_stage`

struct ResultParts {
  RunJson residual;                           ///< the result with placeholders
  std::optional<RunJson> params;              ///< the result's `params`, if holed out
  std::optional<RunJson> stage_skeleton;      ///< the per-stage keys in result order, every leaf null
  RunJson stage_values = RunJson::array();    ///< their leaves in document order
  std::optional<RunJson> statics_per_stage;   ///< `statics.per_stage`, if holed out
};

/// Splits a result (its physical part, as stored) into the parts above.
ResultParts split_result(const RunJson& phys);

/// The result rebuilt from its residual: each placeholder replaced by its part.
/// @throws InputError (naming `what`) if a placeholder's part is missing or the values do not fit the skeleton.
RunJson join_result(RunJson residual, const RunJson* params, const RunJson* stage_skeleton, const RunJson* stage_values,
                    const RunJson* statics_per_stage, const std::string& what);

/// The residual with its per-stage placeholders replaced by the values (in document order) fitted
/// to the skeleton; the other placeholders are left.  @throws InputError (naming `what`) as join_result()
RunJson put_back_stage_values(RunJson residual, const RunJson& stage_skeleton, const RunJson& stage_values,
                              const std::string& what);

/// Leaves of a skeleton (the number of values it takes).
std::size_t skeleton_leaves(const RunJson& skeleton);

}  // namespace hexclimb::runner
