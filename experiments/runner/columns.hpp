#pragma once
// The columns of table `runs`, in table order, defined in one place so that a
// result database's schema does not depend on which runs happen to finish first
// (analysis/SCHEMA.md, "runs"):
//
//   1. fixed columns (key … finished_at): identity, outcome, provenance;
//   2. metric columns: scalars of the result JSON, each read from a fixed JSON
//      pointer; NULL when a run's result lacks it (an error, a run stopped early);
//   3. the sweep's varied parameters p_*, sorted by column name, added when the sweep
//      is created, before its first run (several sweeps in one database: each
//      sweep's new ones appended in its turn).
//
// Values whose number depends on the programme (top-level result keys stage_*:
// {stage name: value | {name: value}}) are rows of table stage_metrics, not columns.
//
// A result value the list has no place for is a bug of the list, not a new column:
// the record carries a schema violation and the writer refuses it (the sweep stops
// with a message naming the value) rather than altering the table.
#include <set>
#include <string>
#include <vector>

#include "experiments/run.hpp"
#include "experiments/runner/sweep_spec.hpp"

namespace hexclimb::runner {

struct RunColumn {
  std::string name;
  std::string type;         ///< SQL type: INTEGER | REAL | TEXT
  std::string constraints;  ///< fixed columns' constraints ("NOT NULL", …); "" for metrics
  std::string json;         ///< metrics: JSON pointer into the result, e.g. "/slip/total_m"; "" for fixed columns
};

/// key … finished_at, in table order.
const std::vector<RunColumn>& fixed_columns();
/// Scalar metrics, in table order (after the fixed columns).
const std::vector<RunColumn>& metric_columns();
/// Index in metric_columns() of the column read from JSON pointer `pointer`, or -1.
int metric_column_at(const std::string& pointer);
/// CREATE TABLE runs (fixed columns, metric columns) — the p_* columns come with each sweep.
std::string runs_table_sql();

/// Top-level result keys that are not metrics: their own fixed column or table
/// (events), or not stored apart from result_json (params).
const std::set<std::string>& non_metric_keys();
/// A top-level result key holding values per stage (stage_*: an object by stage name),
/// stored in stage_metrics, unless it is listed in stage_keys_with_own_table().
bool is_per_stage_key(const std::string& key, const RunJson& value);
/// Per-stage result keys that have a table of their own and are not stage_metrics rows.
const std::set<std::string>& stage_keys_with_own_table();

/// Column name of a varied parameter: "p_" + key with every non-alphanumeric as '_'.
std::string param_column(const std::string& key);

struct ParamColumn {
  std::string key;   ///< as in the sweep file
  std::string name;  ///< param_column(key)
  std::string type;  ///< SQL type of its values: REAL (sampled ranges; grids of reals, or mixed reals/integers),
                     ///< INTEGER, TEXT (strings, vectors), "" when a grid mixes other types
};
/// The p_* columns of a sweep, sorted by name.
/// @throws InputError (naming the sweep file) if two varied keys map to one column name.
std::vector<ParamColumn> param_columns(const SweepSpec& spec);

}  // namespace hexclimb::runner
