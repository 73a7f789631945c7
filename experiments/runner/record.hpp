#pragma once
// One run's result as database rows: the `runs` row (fixed columns, the metric
// columns of columns.hpp, varied parameters p_*), its torque peaks, events and
// per-stage metrics.
// The same conversion serves the sweep writer and `verify`, so a re-simulated run
// is compared with exactly what was stored.
#include <cstdint>
#include <memory>
#include <string>
#include <variant>
#include <vector>

#include "experiments/run.hpp"
#include "experiments/runner/columns.hpp"
#include "experiments/runner/plan.hpp"

namespace hexclimb::runner {

/// A SQLite value: NULL, INTEGER, REAL or TEXT.
using SqlValue = std::variant<std::monostate, std::int64_t, double, std::string>;
std::string sql_text(const SqlValue& v);  ///< for messages and tables; reals in shortest round-trip form
/// Bit-for-bit equality; an INTEGER equals a REAL holding the same number (column affinity).
bool same_value(const SqlValue& a, const SqlValue& b);
/// A JSON scalar as an SQL value (booleans as 0/1; an array or object as its text).
SqlValue from_json(const RunJson& j);

struct Column {
  std::string name;
  SqlValue value;
};

struct TorquePeakRow {
  std::int64_t joint;  ///< 3·(leg−1) + k, k = 0 α, 1 β, 2 γ (SPEC §7)
  SqlValue peak_nm, peak_norm, saturation_s;
};
struct EventRow {
  SqlValue t, kind, stage, leg, link, detail;
};
/// One value of a per-stage result key (table stage_metrics).
struct StageMetricRow {
  std::int64_t stage_index;  ///< 0-based order of first appearance of the stage name in the result
  std::string stage;         ///< stage name, e.g. "step.3"
  std::string metric;        ///< e.g. "stance_slip_max_m" (stage_stance_slip_max_m), "torque_peak_norm_alpha"
  SqlValue value;
};

/// One stage of the programme's statics (table stage_statics; the result's statics.per_stage).
struct StageStaticRow {
  std::int64_t stage_index;  ///< position in statics.per_stage: the programme's stage number
  std::string stage;         ///< stage name
  SqlValue min_friction;     ///< the stage's largest μ* (NULL: infinite) [-]
  SqlValue time_s;           ///< when it occurs [s]
  SqlValue binding;          ///< the binding constraints there
};

enum class RunStatus { Done, Error, Aborted };
std::string to_string(RunStatus s);

struct RunRecord {
  std::string key;
  RunStatus status = RunStatus::Done;
  std::vector<Column> columns;  ///< every `runs` column but key, sweep and finished_at: fixed, metrics (NULL where
                                ///< the result lacks one), p_* in the sweep's varied-key order
  std::vector<TorquePeakRow> torque_peaks;
  std::vector<EventRow> events;
  std::vector<StageMetricRow> stage_metrics;  ///< ordered by (stage_index, metric)
  std::vector<StageMetricRow> stage_leaves;   ///< the same rows in document order (the leaves of the per-stage keys)
  std::shared_ptr<const RunJson> result;      ///< the stored result (physical part) of a run that completed
  std::vector<StageStaticRow> stage_statics;  ///< ordered by stage_index
  /// Result values the schema has no place for (a metric missing from metric_columns(),
  /// a value of the wrong type, a per-stage value that is not a number): a bug; the
  /// writer refuses the record, verify reports it.
  std::vector<std::string> schema_violations;
  double wall_time_s = 0;
  bool success = false;
  std::string failure_mode;     ///< "" on success
};

/// Columns that depend on how a sweep was executed and are excluded from comparisons.
bool is_execution_column(const std::string& name);

/// Row of a run that completed (`result` as run_scenario returned it).
RunRecord record_from_result(const PlannedRun& run, const std::string& scenario, const RunJson& result);
/// Row of a run whose run function threw.
RunRecord record_from_error(const PlannedRun& run, const std::string& scenario, const std::string& message,
                            double wall_time_s);

/// Rows of table stage_metrics of a result (its physical part), in document order (the
/// order of the leaves of its per-stage keys); values the schema has no place for go to `violations`.
void stage_metric_leaves(const RunJson& phys, std::vector<StageMetricRow>& rows, std::vector<std::string>& violations);
/// The rows ordered by (stage_index, metric), as table stage_metrics is read.
std::vector<StageMetricRow> sorted_stage_metrics(std::vector<StageMetricRow> rows);
/// Rows of stage_statics of a result (its statics.per_stage).
std::vector<StageStaticRow> stage_static_rows(const RunJson& phys);
/// The values of the metric columns (metric_columns(), in its order) of a result, NULL where it has
/// none; values the schema has no place for are left out.
std::vector<SqlValue> metric_values(const RunJson& phys);

/// Runs one planned run through the engine, catching exceptions (status error).
RunRecord execute_run(const Engine& engine, const std::string& scenario_path, const std::string& scenario,
                      const PlannedRun& run, double wall_limit_s, const std::string& trace_path = "");

}  // namespace hexclimb::runner
