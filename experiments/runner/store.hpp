#pragma once
// The result database (schema: analysis/SCHEMA.md): opening/creating it, sweep
// and execution rows, the batched run writer, and reading stored runs back.
#include <cstdint>
#include <map>
#include <optional>
#include <ostream>
#include <string>
#include <unordered_map>
#include <vector>

#include "experiments/design/design.hpp"
#include "experiments/runner/code_version.hpp"
#include "experiments/runner/db.hpp"
#include "experiments/runner/record.hpp"

namespace hexclimb::runner {

/// PRAGMA user_version of the databases this build writes.  Bump it with every change
/// of the schema (a table, a column of columns.hpp) and say in analysis/SCHEMA.md
/// "Versions" what the change is and what an older database does.
inline constexpr int kSchemaVersion = 7;
inline constexpr int kOldestReadableSchema = 1;  ///< older versions this build reads, and migrates when it writes into them
/// Per-stage values per row of table `stage_values` (schema version 7: analysis/SCHEMA.md "Compact storage").
inline constexpr int kStageChunk = 32;

/// Opens a result database for writing, creating it (atomically: written under a
/// temporary name, then renamed) if it does not exist.  WAL mode, busy timeout.
/// @throws InputError if the file is not a hexclimb database, or is of a newer schema version.
///         A database of an older version is migrated first (migrate_store()), its old
///         file kept as PATH.vN.bak, with a line on `notes`.
Db open_store_for_writing(const std::string& path, std::ostream* notes = nullptr);
/// Whether migrate_store() upgrades a database of this version to kSchemaVersion (every older version from 1 on).
bool can_migrate(int version);
/// Upgrades an open database of an older version to kSchemaVersion in place, through the one
/// chain of steps (store.cpp), in one transaction, after copying it to `backup` (none if "");
/// a line on `notes`.  A database of another version is left as it is.  @throws InputError
void migrate_store(Db& db, const std::string& backup, std::ostream* notes);
/// Opens an existing result database read-only (schema kOldestReadableSchema … kSchemaVersion).
/// @throws InputError
Db open_store_read_only(const std::string& path);
/// PRAGMA user_version of an open result database.
int schema_version(Db& db);
/// @throws InputError (saying the database is older, what is refused and `advice`) unless
///         the database is of kSchemaVersion; `what` names the refused action ("writing into it").
void require_current_schema(Db& db, const std::string& what, const std::string& advice);

struct SweepRow {
  std::int64_t id = 0;
  std::string name, sweep_path, base_dir, sweep_text, sweep_hash, scenario, scenario_hash;
  std::string code_version, git_commit;
  bool git_dirty = false;
  std::string source_hash, hexclimb_version, compiler, flags, host;
  std::int64_t threads = 0, total_runs = 0;
  std::string created_at, finished_at;
};

/// One varied parameter of a sweep (table `sweep_params`): what the report needs to
/// label and scale its axes without the scenario file.
struct SweepParamRow {
  std::string key;                ///< as in the sweep file, e.g. "contact.friction"
  std::int64_t position = 0;      ///< index in SweepSpec::varied_keys() (grid axes, then sampled ranges)
  std::string kind;               ///< "grid" (explicit list), "grid-range" (start/stop/count) or "sample"
  std::string unit;               ///< of the parameter set ("-" dimensionless; "" unknown)
  std::optional<double> lo, hi;   ///< the parameter's allowed range (`hexclimb params`); none: unbounded or not numeric
  std::string scale;              ///< "linear" | "log": the grid axis' or sampled range's scale
  std::string doc;                ///< one line of documentation of the parameter
};
/// Rows of every varied key of `spec`, units/ranges/doc from `resolved` (list_params of the
/// scenario with the fixed overrides); a key missing from it gets unit "" and no range.
std::vector<SweepParamRow> sweep_params_of(const SweepSpec& spec, const std::vector<ParamRow>& resolved);
/// Parses a `hexclimb params` range text "[lo, hi]"; nullopt for anything else (choices, none).
std::optional<std::pair<double, double>> parse_range_text(const std::string& text);
/// Inserts the rows of a sweep (existing rows of the same key are kept).
void insert_sweep_params(Db& db, std::int64_t sweep, const std::vector<SweepParamRow>& rows);
/// The rows of a sweep in position order; nullopt if the database has no `sweep_params`
/// table (schema version 1), empty if the sweep has no rows.
std::optional<std::vector<SweepParamRow>> load_sweep_params(Db& db, std::int64_t sweep);

/// Sets the row's build facts (code_version, git_commit, git_dirty, source_hash,
/// hexclimb_version, compiler, flags) from `code`.
void stamp_code_version(SweepRow& row, const CodeVersion& code);

std::vector<SweepRow> load_sweeps(Db& db);
std::optional<SweepRow> latest_sweep_named(Db& db, const std::string& name);
std::optional<SweepRow> sweep_by_id(Db& db, std::int64_t id);
std::int64_t insert_sweep(Db& db, const SweepRow& row);  ///< returns the new id
void mark_sweep_finished(Db& db, std::int64_t sweep, const std::string& at);

struct ExecutionRow {
  std::int64_t sweep = 0;
  std::string started_at, host, shard, command;
  std::int64_t threads = 0, planned = 0;
  std::optional<std::int64_t> max_runs;
};
std::int64_t begin_execution(Db& db, const ExecutionRow& row);
void end_execution(Db& db, std::int64_t id, const std::string& finished_at, std::int64_t completed,
                   const std::string& outcome, const std::string& reason = "");
/// The executions still marked 'running', one line each (id, start, pid, host, command); none before version 5.
std::vector<std::string> running_executions(Db& db);
/// A reader's notes (one per execution) on executions still 'running' while no live writer
/// holds the database's lock: their process was killed or its machine stopped.
std::vector<std::string> stale_executions(Db& db);
/// Called by a writer holding the lock: every execution still 'running' was left so by a process
/// that ended without closing it: each is said on `notes` and marked interrupted (reason "stale: …").
void close_stale_executions(Db& db, std::ostream& notes);

/// A row of table `designs` (schema version 6): the design of one geometry of a sweep with
/// `design = true` (docs/design-sweeps.md).
struct StoredDesign {
  Design design;                       ///< parse_design(toml)
  std::string toml;                    ///< the design file, as `hexclimb design` writes it
  std::string origin;                  ///< "designed" (by the sweep), "shipped: PATH" or "cache: PATH"
  std::optional<std::int64_t> sweep;   ///< the sweep that stored it
  std::vector<std::string> overrides;  ///< the scenario overrides it was made from (--redesign re-derives it from them)
};
/// Inserts a design (a row of its digest already stored is kept: designs are keyed by their inputs).
/// @throws InputError for a design of status other than clean or none (an interrupted one)
void insert_design(Db& db, const Design& d, const std::string& origin, std::optional<std::int64_t> sweep,
                   const std::vector<std::string>& overrides);
/// The stored design of `digest`; nullopt if none (or the database predates the table).
/// @throws InputError naming the database and digest if its toml does not parse
std::optional<StoredDesign> load_design(Db& db, const std::string& digest);
/// Every stored design, by digest (empty before schema version 6).
std::vector<StoredDesign> load_designs(Db& db);
/// Whether the database has the table `designs` (schema version 6 on).
bool has_designs_table(Db& db);

/// Status of every stored run (key → "done" | "error" | "aborted").
std::unordered_map<std::string, std::string> stored_statuses(Db& db);

/// Membership of runs in a sweep (a run computed by one sweep may belong to another
/// started with --force-new when its key is identical).
void add_memberships(Db& db, std::int64_t sweep, const std::vector<std::pair<std::uint64_t, std::string>>& index_key);

/// Adds the p_* columns of a sweep that `runs` lacks (param_columns(): sorted by name),
/// each indexed.  Called when the sweep is created (and by merge), before any run is written.
void ensure_param_columns(Db& db, const SweepSpec& spec);

/// Tables with rows per run (column `key`), replaced with the run.
const std::vector<std::string>& run_child_tables();

/// Writes the compact parts of runs (compact.hpp): the row of run_parts, its per-stage values and
/// the shared rows it refers to (param_bases, stage_layouts, programme_statics), created once.
/// The values go where the database keeps them: rows of REALs in table stage_values (schema
/// version 7), else a JSON array in run_parts.stage_values (versions 5 and 6: migrate_4_to_5).
class PartsWriter {
 public:
  explicit PartsWriter(Db& db);
  /// Stores the parts of run `key` of `sweep` from its result `phys` (whose text is `full`),
  /// replacing its rows, and returns the text for runs.result_json: the residual with
  /// placeholders; with the per-stage keys in it if their stored values would not rebuild them
  /// exactly (an integer, -0.0); `full` if the parts would not rebuild it exactly.
  std::string write(const std::string& key, std::int64_t sweep, const RunJson& phys, const std::string& full,
                    const std::vector<StageMetricRow>& leaves, const std::vector<StageStaticRow>& statics);
  void erase(const std::string& key);  ///< a run without result (error)
  /// Replaces the rows of stage_values of run `key` (schema version 7) with `values` (document
  /// order) and returns them as a reader gets them back (REAL or NULL: a JSON array).
  RunJson write_stage_values(const std::string& key, const std::vector<SqlValue>& values);

 private:
  Db& db_;
  bool value_rows_ = false;  ///< the values in table stage_values (version 7), not in run_parts
  Stmt ins_parts_, del_parts_, ins_values_, del_values_;
  std::unordered_map<std::int64_t, std::pair<std::int64_t, RunJson>> bases_;  ///< sweep → (param_bases id, params)
  std::unordered_map<std::string, std::int64_t> layouts_;                     ///< skeleton digest → stage_layouts id
  std::unordered_map<std::string, bool> statics_;                              ///< digests stored
  const std::pair<std::int64_t, RunJson>& base_for(std::int64_t sweep, const RunJson& params);
  std::int64_t layout_for(const RunJson& skeleton, const std::vector<StageMetricRow>& leaves);
  std::string statics_for(const RunJson& per_stage, const std::vector<StageStaticRow>& rows);
};

/// Writes run records in one transaction: the `runs` row, its torque peaks, events and
/// stage metrics, and the sweep membership.  Records of a key already stored replace
/// it (aborted or retried runs), child rows included.  The table is not altered: the
/// columns exist before the first run (columns.hpp, ensure_param_columns()).
/// @throws std::logic_error, before writing anything of the batch, for a record with
///         schema violations (a result value the schema has no place for) or a column
///         that `runs` lacks.
///
/// The statements are prepared once and reused for every row and batch.  The `runs`
/// row goes through one INSERT naming every column of the table (in table order),
/// columns a record lacks bound as NULL: the same row as an INSERT naming only the
/// record's columns (`runs` has no column defaults), without a statement per column list.
class RunWriter {
 public:
  RunWriter(Db& db, std::int64_t sweep);
  void write(const std::vector<RunRecord>& records, const std::string& finished_at);

 private:
  Db& db_;
  std::int64_t sweep_;
  std::vector<std::string> columns_;                   ///< `runs` columns, table order
  std::unordered_map<std::string, int> column_index_;  ///< name → position in columns_
  int key_slot_ = -1, sweep_slot_ = -1, finished_slot_ = -1, run_index_slot_ = -1, result_slot_ = -1;
  Stmt insert_run_;                                    ///< over columns_
  Stmt del_tp_, del_ev_, ins_ev_, ins_member_;
  PartsWriter parts_;
  std::map<std::size_t, Stmt> ins_tp_;                 ///< torque_peaks rows per statement → statement
  std::vector<int> slots_;                             ///< of each record column of a batch: its position in columns_
  int slot_of(const RunRecord& r, const Column& c) const;  ///< @throws std::logic_error if `runs` lacks the column
  void insert_torque_peaks(const RunRecord& r);
};

/// Current columns of `runs` in table order.
std::vector<std::string> run_columns(Db& db);

/// A stored run as its columns (name → value) plus child rows.
struct StoredRun {
  std::string key;
  int schema = 0;  ///< schema version of the database it was read from
  std::map<std::string, SqlValue> columns;
  std::vector<TorquePeakRow> torque_peaks;
  std::vector<EventRow> events;
  std::vector<StageMetricRow> stage_metrics;  ///< by (stage_index, metric); none before schema version 3
  std::vector<StageStaticRow> stage_statics;  ///< by stage_index; none before schema version 3
};
/// The run's stored result, whole: `result_json` (its text as stored) with the parts of
/// version 5's compact form put back (compact.hpp).  @throws InputError if a part is missing
RunJson full_result(Db& db, const std::string& key, const std::string& result_json);
/// The run's result as `hexclimb sim --json` printed it (one line): full_result() with the
/// stored wall_time_s.  @throws InputError for an unknown key or a run without result.
std::string sim_json_of(Db& db, const std::string& key);
/// The run with its columns; `result_json` is the whole result (full_result()).
std::optional<StoredRun> load_run(Db& db, const std::string& key);
/// Keys of stored runs with status 'done' or 'error', optionally of one sweep, in key order.
std::vector<std::string> verifiable_keys(Db& db, std::optional<std::int64_t> sweep);
/// Full key from a unique prefix.  @throws InputError if none or several match.
std::string resolve_key(Db& db, const std::string& prefix);

/// UTC time as ISO-8601 with milliseconds.
std::string utc_now();
std::string host_name();

}  // namespace hexclimb::runner
