#pragma once
// One run's result as database rows: the `runs` row (fixed columns, varied
// parameters p_*, every scalar metric of the result), its torque peaks and events.
// The same conversion serves the sweep writer and `verify`, so a re-simulated run
// is compared with exactly what was stored.
#include <cstdint>
#include <string>
#include <variant>
#include <vector>

#include "experiments/run.hpp"
#include "experiments/runner/plan.hpp"

namespace hexclimb::runner {

/// A SQLite value: NULL, INTEGER, REAL or TEXT.
using SqlValue = std::variant<std::monostate, std::int64_t, double, std::string>;
std::string sql_text(const SqlValue& v);  ///< for messages and tables; reals in shortest round-trip form
/// Bit-for-bit equality; an INTEGER equals a REAL holding the same number (column affinity).
bool same_value(const SqlValue& a, const SqlValue& b);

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

enum class RunStatus { Done, Error, Aborted };
std::string to_string(RunStatus s);

struct RunRecord {
  std::string key;
  RunStatus status = RunStatus::Done;
  std::vector<Column> columns;  ///< every `runs` column but key, sweep and finished_at, in a fixed order
  std::vector<TorquePeakRow> torque_peaks;
  std::vector<EventRow> events;
  double wall_time_s = 0;
  bool success = false;
  std::string failure_mode;     ///< "" on success
};

/// Column name of a varied parameter: "p_" + key with every non-alphanumeric as '_'.
std::string param_column(const std::string& key);

/// Names of the fixed leading columns of `runs` (see analysis/SCHEMA.md).
const std::vector<std::string>& fixed_run_columns();
/// Columns that depend on how a sweep was executed and are excluded from comparisons.
bool is_execution_column(const std::string& name);

/// Row of a run that completed (`result` as run_scenario returned it).
RunRecord record_from_result(const PlannedRun& run, const std::string& scenario, const RunJson& result);
/// Row of a run whose run function threw.
RunRecord record_from_error(const PlannedRun& run, const std::string& scenario, const std::string& message,
                            double wall_time_s);

/// Runs one planned run through the engine, catching exceptions (status error).
RunRecord execute_run(const Engine& engine, const std::string& scenario_path, const std::string& scenario,
                      const PlannedRun& run, double wall_limit_s, const std::string& trace_path = "");

}  // namespace hexclimb::runner
