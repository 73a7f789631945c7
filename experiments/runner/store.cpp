#include "experiments/runner/store.hpp"

#include "experiments/runner/compact.hpp"
#include "experiments/runner/hash.hpp"
#include "experiments/runner/writer_lock.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <sstream>
#include <stdexcept>

namespace hexclimb::runner {

namespace {

bool has_table(Db& db, const std::string& name) {
  return db.scalar_int("SELECT count(*) FROM sqlite_schema WHERE type = 'table' AND name = ?1", {name}) > 0;
}

// The per-stage values of run `key` as a reader gets them back, a JSON array of `count` values:
// rows of table stage_values (schema version 7), else the JSON array run_parts.stage_values
// (versions 5 and 6); nullopt if the run has none (a layout without places takes none: []).
std::optional<RunJson> read_stage_values(Db& db, const std::string& key, std::size_t count) {
  if (!has_table(db, "stage_values")) {
    auto rows = db.rows("SELECT stage_values FROM run_parts WHERE key = ?1", {key});
    if (rows.empty() || !std::holds_alternative<std::string>(rows[0][0])) return std::nullopt;
    return RunJson::parse(std::get<std::string>(rows[0][0]));
  }
  std::string sql = "SELECT chunk";
  for (int i = 0; i < kStageChunk; ++i) sql += ", v" + std::to_string(i);
  Stmt s = db.prepare(sql + " FROM stage_values WHERE key = ?1 ORDER BY chunk");
  s.bind(1, key);
  RunJson values = RunJson::array();
  bool any = false;
  while (s.step()) {
    any = true;
    const std::size_t at = std::size_t(s.column_int(0)) * kStageChunk;
    for (int i = 0; i < kStageChunk && at + std::size_t(i) < count; ++i) {
      const SqlValue v = s.column(i + 1);
      if (values.size() != at + std::size_t(i))
        throw InputError(db.path() + ": run " + key + ": its rows of stage_values skip chunk " + std::to_string(at / kStageChunk));
      if (auto d = std::get_if<double>(&v)) values.push_back(*d);
      else if (auto n = std::get_if<std::int64_t>(&v)) values.push_back(double(*n));
      else values.push_back(nullptr);
    }
  }
  if (!any && count > 0) return std::nullopt;
  return values;
}

// Added in schema version 2.
const char* kSweepParamsSql = R"SQL(
CREATE TABLE sweep_params (
  sweep    INTEGER NOT NULL REFERENCES sweeps(id),
  key      TEXT NOT NULL,
  position INTEGER NOT NULL,
  kind     TEXT NOT NULL CHECK (kind IN ('grid', 'grid-range', 'sample')),
  unit     TEXT NOT NULL,
  lo       REAL,
  hi       REAL,
  scale    TEXT NOT NULL CHECK (scale IN ('linear', 'log')),
  doc      TEXT NOT NULL,
  PRIMARY KEY (sweep, key)
) WITHOUT ROWID;
)SQL";

// Added in schema version 5: the compact parts of the results (compact.hpp, analysis/SCHEMA.md
// "Compact storage") that every run shares: the parameter bases, the stage layouts, the statics
// per programme.
const char* kSharedPartsSql = R"SQL(
CREATE TABLE param_bases (
  id     INTEGER PRIMARY KEY,
  digest TEXT NOT NULL UNIQUE,
  params TEXT NOT NULL
);
CREATE TABLE stage_layouts (
  id       INTEGER PRIMARY KEY,
  digest   TEXT NOT NULL UNIQUE,
  skeleton TEXT NOT NULL
);
CREATE TABLE stage_layout_rows (
  layout      INTEGER NOT NULL REFERENCES stage_layouts(id),
  pos         INTEGER NOT NULL,
  stage_index INTEGER NOT NULL,
  stage       TEXT NOT NULL,
  metric      TEXT NOT NULL,
  PRIMARY KEY (layout, pos)
) WITHOUT ROWID;
CREATE TABLE programme_statics (
  digest    TEXT PRIMARY KEY,
  per_stage TEXT NOT NULL
);
CREATE TABLE statics_stages (
  digest       TEXT NOT NULL REFERENCES programme_statics(digest),
  stage_index  INTEGER NOT NULL,
  stage        TEXT NOT NULL,
  min_friction REAL,
  time_s       REAL,
  binding      TEXT,
  PRIMARY KEY (digest, stage_index)
) WITHOUT ROWID;
)SQL";

// The programme's statics per stage of each run (a view since version 5, unchanged since).
const char* kStageStaticsViewSql = R"SQL(
CREATE VIEW stage_statics (key, stage_index, stage, min_friction, time_s, binding) AS
  SELECT p.key, s.stage_index, s.stage, s.min_friction, s.time_s, s.binding
    FROM run_parts p JOIN statics_stages s ON s.digest = p.statics;
)SQL";

// Each run's parts as schema versions 5 and 6 stored them (migrate_4_to_5): its per-stage values
// as a JSON array (run_parts.stage_values), and the views over them.
const char* kRunPartsV5Sql = R"SQL(
CREATE TABLE run_parts (
  key          TEXT PRIMARY KEY REFERENCES runs(key),
  params_base  INTEGER REFERENCES param_bases(id),
  params_patch TEXT,
  statics      TEXT REFERENCES programme_statics(digest),
  stage_layout INTEGER REFERENCES stage_layouts(id),
  stage_values TEXT
);
CREATE VIEW stage_metrics (key, stage_index, stage, metric, value) AS
  SELECT p.key, l.stage_index, l.stage, l.metric, CAST(j.value AS REAL)
    FROM run_parts p JOIN json_each(p.stage_values) j
    JOIN stage_layout_rows l ON l.layout = p.stage_layout AND l.pos = j.key
   WHERE p.stage_values IS NOT NULL;
)SQL";

// Schema version 7: each run's parts, its per-stage values as REALs in rows of kStageChunk
// (table stage_values: value `pos` of the layout is column v<pos % kStageChunk> of chunk
// pos / kStageChunk), and the views over them.
std::string run_parts_sql() {
  std::string cols, cases;
  for (int i = 0; i < kStageChunk; ++i) {
    cols += "  v" + std::to_string(i) + " REAL,\n";
    cases += " WHEN " + std::to_string(i) + " THEN v.v" + std::to_string(i);
  }
  const std::string w = std::to_string(kStageChunk);
  return R"SQL(
CREATE TABLE run_parts (
  key          TEXT PRIMARY KEY REFERENCES runs(key),
  params_base  INTEGER REFERENCES param_bases(id),
  params_patch TEXT,
  statics      TEXT REFERENCES programme_statics(digest),
  stage_layout INTEGER REFERENCES stage_layouts(id)
);
CREATE TABLE stage_values (
  key   TEXT NOT NULL REFERENCES runs(key),
  chunk INTEGER NOT NULL,
)SQL" + cols + R"SQL(  PRIMARY KEY (key, chunk)
) WITHOUT ROWID;
CREATE VIEW stage_metrics (key, stage_index, stage, metric, value) AS
  SELECT p.key, l.stage_index, l.stage, l.metric, CASE l.pos % )SQL" + w + cases + R"SQL( END
    FROM run_parts p JOIN stage_values v ON v.key = p.key
    JOIN stage_layout_rows l ON l.layout = p.stage_layout AND l.pos >= v.chunk * )SQL" + w +
         " AND l.pos < (v.chunk + 1) * " + w + R"SQL(;
)SQL" + kStageStaticsViewSql;
}

// Added in schema version 6: the designs of a sweep's geometries (`design = true`, docs/design-sweeps.md).
const char* kDesignsSql = R"SQL(
CREATE TABLE designs (
  digest          TEXT PRIMARY KEY,
  manoeuvre       TEXT NOT NULL,
  version         TEXT NOT NULL,
  status          TEXT NOT NULL CHECK (status IN ('clean', 'none')),
  mu_star         REAL,
  min_clearance_m REAL,
  cost            REAL,
  binding         TEXT,
  keys_json       TEXT NOT NULL,
  geometry_json   TEXT NOT NULL,
  evaluations     INTEGER NOT NULL,
  wall_s          REAL,
  origin          TEXT NOT NULL,
  sweep           INTEGER REFERENCES sweeps(id),
  overrides       TEXT NOT NULL,
  toml            TEXT NOT NULL
);
)SQL";

// Added in schema version 4: margins (hexclimb margin).
const char* kMarginsSql = R"SQL(
CREATE TABLE margin_sweeps (
  sweep        INTEGER PRIMARY KEY REFERENCES sweeps(id),
  kind         TEXT NOT NULL CHECK (kind IN ('friction', 'push', 'umax', 'noise')),
  parent_sweep INTEGER REFERENCES sweeps(id),
  options      TEXT NOT NULL
);
CREATE TABLE margins (
  margin_sweep INTEGER NOT NULL REFERENCES sweeps(id),
  key          TEXT NOT NULL REFERENCES runs(key),
  position     INTEGER NOT NULL,
  kind         TEXT NOT NULL,
  stage        TEXT NOT NULL,
  status       TEXT NOT NULL CHECK (status IN ('margin', 'non_monotone', 'no_failure', 'budget')),
  value        REAL,
  tolerance    REAL,
  unit         TEXT NOT NULL,
  ok_value     REAL,
  fail_value   REAL,
  ok_key       TEXT,
  fail_key     TEXT,
  failure_mode TEXT,
  failure_stage TEXT,
  direction_deg REAL,
  evaluations  INTEGER NOT NULL,
  sizes        TEXT NOT NULL,
  PRIMARY KEY (margin_sweep, key, stage)
) WITHOUT ROWID;
)SQL";

// Per-stage values and statics as tables of their own, as schema versions 3 and 4 stored them
// (migrate_2_to_3, migrate_3_to_4; version 5 made them views).
const char* kStageMetricsV3Sql = R"SQL(
CREATE TABLE stage_metrics (
  key         TEXT NOT NULL REFERENCES runs(key),
  stage_index INTEGER NOT NULL,
  stage       TEXT NOT NULL,
  metric      TEXT NOT NULL,
  value       REAL,
  PRIMARY KEY (key, stage_index, metric)
) WITHOUT ROWID;
)SQL";
const char* kStageStaticsV4Sql = R"SQL(
CREATE TABLE stage_statics (
  key          TEXT NOT NULL REFERENCES runs(key),
  stage_index  INTEGER NOT NULL,
  stage        TEXT NOT NULL,
  min_friction REAL,
  time_s       REAL,
  binding      TEXT,
  PRIMARY KEY (key, stage_index)
) WITHOUT ROWID;
)SQL";

// Schema version 7 (analysis/SCHEMA.md).  `runs`: the fixed and metric columns of
// columns.hpp; each sweep adds its p_* columns when it is created (ensure_param_columns).
// A new table or column goes here, with a bump of kSchemaVersion (store.hpp).
std::string schema_sql() {
  std::string sql = std::string(R"SQL(
CREATE TABLE sweeps (
  id               INTEGER PRIMARY KEY,
  name             TEXT NOT NULL,
  sweep_path       TEXT NOT NULL,
  base_dir         TEXT NOT NULL,
  sweep_text       TEXT NOT NULL,
  sweep_hash       TEXT NOT NULL,
  scenario         TEXT NOT NULL,
  scenario_hash    TEXT NOT NULL,
  code_version     TEXT NOT NULL,
  git_commit       TEXT NOT NULL,
  git_dirty        INTEGER NOT NULL,
  source_hash      TEXT NOT NULL,
  hexclimb_version TEXT NOT NULL,
  compiler         TEXT NOT NULL,
  flags            TEXT NOT NULL,
  host             TEXT NOT NULL,
  threads          INTEGER NOT NULL,
  total_runs       INTEGER NOT NULL,
  created_at       TEXT NOT NULL,
  finished_at      TEXT
);
CREATE INDEX sweeps_by_name ON sweeps(name);
CREATE TABLE executions (
  id           INTEGER PRIMARY KEY,
  sweep        INTEGER NOT NULL REFERENCES sweeps(id),
  started_at   TEXT NOT NULL,
  finished_at  TEXT,
  host         TEXT NOT NULL,
  threads      INTEGER NOT NULL,
  shard        TEXT NOT NULL,
  max_runs     INTEGER,
  planned      INTEGER NOT NULL,
  completed    INTEGER NOT NULL DEFAULT 0,
  outcome      TEXT NOT NULL DEFAULT 'running',
  command      TEXT NOT NULL,
  reason       TEXT,
  pid          INTEGER
);
)SQL"
    + runs_table_sql() + R"SQL(
CREATE INDEX runs_by_sweep ON runs(sweep, run_index);
CREATE INDEX runs_by_status ON runs(status);
CREATE INDEX runs_by_failure_mode ON runs(failure_mode);
CREATE INDEX runs_by_parent ON runs(parent);
CREATE TABLE sweep_runs (
  sweep     INTEGER NOT NULL REFERENCES sweeps(id),
  run_index INTEGER NOT NULL,
  key       TEXT NOT NULL REFERENCES runs(key),
  PRIMARY KEY (sweep, run_index)
) WITHOUT ROWID;
CREATE INDEX sweep_runs_by_key ON sweep_runs(key);
CREATE TABLE torque_peaks (
  key          TEXT NOT NULL REFERENCES runs(key),
  joint        INTEGER NOT NULL,
  peak_nm      REAL,
  peak_norm    REAL,
  saturation_s REAL,
  PRIMARY KEY (key, joint)
) WITHOUT ROWID;
CREATE TABLE events (
  key    TEXT NOT NULL REFERENCES runs(key),
  t      REAL,
  kind   TEXT,
  stage  TEXT,
  leg    INTEGER,
  link   TEXT,
  detail TEXT
);
CREATE INDEX events_by_key ON events(key);
CREATE INDEX events_by_kind ON events(kind);
)SQL");
  return sql + kSharedPartsSql + run_parts_sql() + kMarginsSql + kDesignsSql;
}

std::string readable_range() { return std::to_string(kOldestReadableSchema) + " to " + std::to_string(kSchemaVersion); }

void check_version(Db& db) {
  const auto v = db.scalar_int("PRAGMA user_version");
  if (v > kSchemaVersion)
    throw InputError(db.path() + ": result database of schema version " + std::to_string(v) +
                     ", newer than this hexclimb reads (" + readable_range() + "): use a newer hexclimb");
  if (v < kOldestReadableSchema)
    throw InputError(db.path() + ": not a hexclimb result database of schema version " + readable_range() +
                     " (PRAGMA user_version = " + std::to_string(v) + ")");
}

void create_schema(Db& db) {
  db.exec(schema_sql());
  db.exec(kSweepParamsSql);
  db.exec("PRAGMA user_version=" + std::to_string(kSchemaVersion));
}

// WAL with synchronous=NORMAL: a commit appends to the WAL without an fsync; the WAL is
// synced at each checkpoint (automatic every ~1000 pages, and when the last connection
// closes).  Every commit is atomic, and after a crash of the process (kill -9) or of the
// machine the database is consistent and holds a prefix of the commits: a process crash
// loses none, a power cut or OS crash may lose those since the last checkpoint, which a
// resumed sweep runs again like any missing run.
void configure_writer(Db& db) {
  db.exec("PRAGMA journal_mode=WAL");
  db.exec("PRAGMA synchronous=NORMAL");
  db.exec("PRAGMA foreign_keys=OFF");
}

std::string sql_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("''") : std::string(1, c);
  return q + "'";
}

std::string quote_ident(const std::string& name) {
  std::string q = "\"";
  for (char c : name) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

SweepRow sweep_from(Stmt& s) {
  SweepRow r;
  int i = 0;
  r.id = s.column_int(i++);
  r.name = s.column_str(i++);
  r.sweep_path = s.column_str(i++);
  r.base_dir = s.column_str(i++);
  r.sweep_text = s.column_str(i++);
  r.sweep_hash = s.column_str(i++);
  r.scenario = s.column_str(i++);
  r.scenario_hash = s.column_str(i++);
  r.code_version = s.column_str(i++);
  r.git_commit = s.column_str(i++);
  r.git_dirty = s.column_int(i++) != 0;
  r.source_hash = s.column_str(i++);
  r.hexclimb_version = s.column_str(i++);
  r.compiler = s.column_str(i++);
  r.flags = s.column_str(i++);
  r.host = s.column_str(i++);
  r.threads = s.column_int(i++);
  r.total_runs = s.column_int(i++);
  r.created_at = s.column_str(i++);
  r.finished_at = s.column_str(i++);
  return r;
}
const char* kSweepCols =
    "id, name, sweep_path, base_dir, sweep_text, sweep_hash, scenario, scenario_hash, code_version, git_commit, "
    "git_dirty, source_hash, hexclimb_version, compiler, flags, host, threads, total_runs, created_at, finished_at";

// ---------------------------------------------------------------- migrations
// One chain: each step takes a database of version `from` to `from + 1`, inside the one
// transaction of migrate_store(), from version 1 on.  A step makes what its version was; what a
// later step rebuilds (the order of runs' columns: 5 → 6) it leaves to that step.

// The keys of the runs that have a result, in the order they were stored.
std::vector<std::string> keys_with_results(Db& db) {
  std::vector<std::string> keys;
  Stmt s = db.prepare("SELECT key FROM runs WHERE result_json IS NOT NULL ORDER BY rowid");
  while (s.step()) keys.push_back(s.column_str(0));
  return keys;
}

// Calls f(key, sweep, result_json) for every run with a result, in the order they were stored.
template <class F>
void for_each_result(Db& db, F f) {
  Stmt run = db.prepare("SELECT sweep, result_json FROM runs WHERE key = ?1");
  for (const auto& key : keys_with_results(db)) {  // the keys first: f may rewrite the rows
    run.bind(1, key);
    if (!run.step()) throw std::logic_error(db.path() + ": run " + key + " vanished while migrating");
    const std::int64_t sweep = run.column_int(0);
    const std::string text = run.column_str(1);
    run.reset();
    f(key, sweep, text);
  }
}

// 1 → 2: the table sweep_params, empty: version 1 did not store the units (report takes them
// from the scenario file, as it does for a version 1 database).
void migrate_1_to_2(Db& db) { db.exec(kSweepParamsSql); }

// 2 → 3: the per-stage values move from columns of `runs` (stage_stance_slip_max_m_step_1, …: the
// result's scalars at depth 2) to rows of the table stage_metrics, made from each run's stored
// result as version 3 made them; `runs` keeps the columns of the fixed and metric lists
// (columns.hpp) and the p_* ones: the per-stage columns and the other scalars version 2 gave a
// column of their own (statics_min_friction, …) are dropped.  Their values stay in result_json,
// from which 5 → 6 fills the metric columns.
void migrate_2_to_3(Db& db) {
  db.exec(kStageMetricsV3Sql);
  Stmt ins = db.prepare("INSERT INTO stage_metrics (key, stage_index, stage, metric, value) VALUES (?1, ?2, ?3, ?4, ?5)");
  for_each_result(db, [&](const std::string& key, std::int64_t, const std::string& text) {
    std::vector<StageMetricRow> leaves;
    std::vector<std::string> violations;  // a value version 3 would have refused stays in result_json only
    stage_metric_leaves(RunJson::parse(text), leaves, violations);
    for (const auto& m : sorted_stage_metrics(leaves))
      ins.bind(1, key).bind(2, m.stage_index).bind(3, m.stage).bind(4, m.metric).bind(5, m.value).run();
  });
  std::set<std::string> keep;
  for (const auto* list : {&fixed_columns(), &metric_columns()})
    for (const auto& c : *list) keep.insert(c.name);
  for (const auto& c : run_columns(db))
    if (!keep.count(c) && c.rfind("p_", 0) != 0) db.exec("ALTER TABLE runs DROP COLUMN " + quote_ident(c));
}

// 3 → 4: runs.adaptive_round and runs.parent (NULL: a version 3 sweep is not adaptive, its runs
// have no parent), the tables of margins, and stage_statics (version 3 at first had none) from
// each run's stored result.
void migrate_3_to_4(Db& db) {
  db.exec("ALTER TABLE runs ADD COLUMN adaptive_round INTEGER");
  db.exec("ALTER TABLE runs ADD COLUMN parent TEXT");
  db.exec("CREATE INDEX runs_by_parent ON runs(parent)");
  db.exec(kMarginsSql);
  if (has_table(db, "stage_statics")) return;
  db.exec(kStageStaticsV4Sql);
  Stmt ins = db.prepare("INSERT INTO stage_statics (key, stage_index, stage, min_friction, time_s, binding) "
                        "VALUES (?1, ?2, ?3, ?4, ?5, ?6)");
  for_each_result(db, [&](const std::string& key, std::int64_t, const std::string& text) {
    for (const auto& st : stage_static_rows(RunJson::parse(text)))
      ins.bind(1, key).bind(2, st.stage_index).bind(3, st.stage).bind(4, st.min_friction).bind(5, st.time_s)
          .bind(6, st.binding).run();
  });
}

// 4 → 5: the results in their compact form (compact.hpp).  Every run's parts are written from
// its stored result (result_json), the views stage_metrics and stage_statics replace the tables,
// which must hold exactly the rows the views give before they are dropped.
void migrate_4_to_5(Db& db) {
  db.exec("ALTER TABLE stage_metrics RENAME TO stage_metrics_v4");
  db.exec("ALTER TABLE stage_statics RENAME TO stage_statics_v4");
  db.exec(kSharedPartsSql);
  db.exec(kRunPartsV5Sql);
  db.exec(kStageStaticsViewSql);
  db.exec("ALTER TABLE executions ADD COLUMN reason TEXT");
  db.exec("ALTER TABLE executions ADD COLUMN pid INTEGER");
  PartsWriter parts(db);  // the values in run_parts.stage_values, as version 5 stored them
  Stmt update = db.prepare("UPDATE runs SET result_json = ?2 WHERE key = ?1");
  Stmt old_metrics = db.prepare("SELECT stage_index, stage, metric, value FROM stage_metrics_v4 WHERE key = ?1 "
                                "ORDER BY stage_index, metric");
  Stmt old_statics = db.prepare("SELECT stage_index, stage, min_friction, time_s, binding FROM stage_statics_v4 WHERE "
                                "key = ?1 ORDER BY stage_index");
  auto differ = [&](const std::string& key, const std::string& what) {
    return InputError(db.path() + ": migrating it from schema version 4 to 5 failed: run " + key + ": its " + what +
                      " rows differ from those its stored result gives; the database was left unchanged");
  };
  for_each_result(db, [&](const std::string& key, std::int64_t sweep, const std::string& text) {
    const RunJson phys = RunJson::parse(text);
    std::vector<StageMetricRow> leaves;
    std::vector<std::string> violations;
    stage_metric_leaves(phys, leaves, violations);
    const auto statics = stage_static_rows(phys);
    // The rows the views give (from the parts, which are the result's) are the tables' rows.
    const auto sorted = sorted_stage_metrics(leaves);
    std::size_t i = 0;
    old_metrics.bind(1, key);
    for (; old_metrics.step(); ++i)
      if (i >= sorted.size() || old_metrics.column_int(0) != sorted[i].stage_index ||
          old_metrics.column_str(1) != sorted[i].stage || old_metrics.column_str(2) != sorted[i].metric ||
          !same_value(old_metrics.column(3), sorted[i].value))
        throw differ(key, "stage_metrics");
    old_metrics.reset();
    if (i != sorted.size()) throw differ(key, "stage_metrics");
    i = 0;
    old_statics.bind(1, key);
    for (; old_statics.step(); ++i)
      if (i >= statics.size() || old_statics.column_int(0) != statics[i].stage_index ||
          old_statics.column_str(1) != statics[i].stage || !same_value(old_statics.column(2), statics[i].min_friction) ||
          !same_value(old_statics.column(3), statics[i].time_s) || !same_value(old_statics.column(4), statics[i].binding))
        throw differ(key, "stage_statics");
    old_statics.reset();
    if (i != statics.size()) throw differ(key, "stage_statics");
    update.bind(1, key).bind(2, parts.write(key, sweep, phys, text, leaves, statics)).run();
  });
  db.exec("DROP TABLE stage_metrics_v4");
  db.exec("DROP TABLE stage_statics_v4");
}

// 5 → 6: the table `designs`, and the column runs.design (a metric column, after the others).
// `runs` is rebuilt so that its columns stay the fixed list, then the metric columns, then the
// sweeps' p_* columns in their order (a column added by ALTER TABLE would follow the p_* ones).
void migrate_5_to_6(Db& db) {
  db.exec(kDesignsSql);
  std::vector<std::string> indexes;
  for (const auto& r : db.rows("SELECT sql FROM sqlite_schema WHERE type = 'index' AND tbl_name = 'runs' AND sql IS NOT NULL"))
    indexes.push_back(sql_text(r[0]));
  std::vector<std::pair<std::string, std::string>> params;  // p_* columns: name, declared type
  std::vector<std::string> old_cols;
  for (const auto& r : db.rows("SELECT name, type FROM pragma_table_info('runs') ORDER BY cid")) {
    old_cols.push_back(sql_text(r[0]));
    if (old_cols.back().rfind("p_", 0) == 0) params.emplace_back(old_cols.back(), sql_text(r[1]));
  }
  std::string create = runs_table_sql();
  create.replace(create.find("CREATE TABLE runs ("), 19, "CREATE TABLE runs_v6 (");
  db.exec(create);
  for (const auto& [name, type] : params)
    db.exec("ALTER TABLE runs_v6 ADD COLUMN " + quote_ident(name) + (type.empty() ? "" : " " + type));
  std::string list;
  for (const auto& c : old_cols) list += (list.empty() ? "" : ", ") + quote_ident(c);
  db.exec("INSERT INTO runs_v6 (" + list + ") SELECT " + list + " FROM runs ORDER BY rowid");
  db.exec("DROP TABLE runs");
  db.exec("ALTER TABLE runs_v6 RENAME TO runs");
  for (const auto& sql : indexes) db.exec(sql);
  // The metric columns the old table lacked (runs.design; a database from before version 4 also
  // collision_checks, static_reason, …) from each run's stored result: its residual holds every
  // value a metric column reads (none is in the parts stored apart: params, stage_*, statics.per_stage).
  std::vector<std::size_t> missing;
  for (std::size_t i = 0; i < metric_columns().size(); ++i)
    if (std::find(old_cols.begin(), old_cols.end(), metric_columns()[i].name) == old_cols.end()) missing.push_back(i);
  if (missing.empty()) return;
  std::string set;
  for (std::size_t n = 0; n < missing.size(); ++n)
    set += (n ? ", " : "") + quote_ident(metric_columns()[missing[n]].name) + " = ?" + std::to_string(n + 2);
  Stmt update = db.prepare("UPDATE runs SET " + set + " WHERE key = ?1");
  for_each_result(db, [&](const std::string& key, std::int64_t, const std::string& text) {
    const std::vector<SqlValue> values = metric_values(RunJson::parse(text));
    update.bind(1, key);
    for (std::size_t n = 0; n < missing.size(); ++n) update.bind(int(n + 2), values[missing[n]]);
    update.run();
  });
}

// 6 → 7: the per-stage values move from the JSON array run_parts.stage_values to rows of REALs
// (table stage_values, kStageChunk a row), run_parts loses the column, the views read the rows.
// A run whose values a REAL does not give back as they were (an integer, -0.0) gets its per-stage
// keys back into its result_json (the rows serve the view), so that its result stays exact.
void migrate_6_to_7(Db& db) {
  db.exec("DROP VIEW stage_metrics");
  db.exec("DROP VIEW stage_statics");
  db.exec("ALTER TABLE run_parts RENAME TO run_parts_v6");
  db.exec(run_parts_sql());
  db.exec("INSERT INTO run_parts (key, params_base, params_patch, statics, stage_layout) SELECT key, params_base, "
          "params_patch, statics, stage_layout FROM run_parts_v6 ORDER BY rowid");
  PartsWriter parts(db);
  Stmt residual = db.prepare("SELECT result_json FROM runs WHERE key = ?1");
  Stmt update = db.prepare("UPDATE runs SET result_json = ?2 WHERE key = ?1");
  for (const auto& r : db.rows("SELECT p.key, p.stage_values, l.skeleton FROM run_parts_v6 p JOIN stage_layouts l ON "
                               "l.id = p.stage_layout WHERE p.stage_values IS NOT NULL ORDER BY p.rowid")) {
    const std::string key = sql_text(r[0]);
    const RunJson values = RunJson::parse(sql_text(r[1]));
    std::vector<SqlValue> row;
    for (const auto& v : values) row.push_back(from_json(v));
    if (parts.write_stage_values(key, row).dump() == values.dump()) continue;
    residual.bind(1, key);
    if (!residual.step()) continue;  // parts of a run no longer stored
    const SqlValue text = residual.column(0);
    residual.reset();
    if (!std::holds_alternative<std::string>(text)) continue;
    const std::string what = db.path() + ": run " + key;
    const RunJson whole =
        put_back_stage_values(RunJson::parse(std::get<std::string>(text)), RunJson::parse(sql_text(r[2])), values, what);
    update.bind(1, key).bind(2, whole.dump()).run();
  }
  db.exec("DROP TABLE run_parts_v6");
}

struct Migration {
  int from;
  void (*apply)(Db&);
};
const std::vector<Migration>& migrations() {
  static const std::vector<Migration> m{{1, migrate_1_to_2}, {2, migrate_2_to_3}, {3, migrate_3_to_4},
                                        {4, migrate_4_to_5}, {5, migrate_5_to_6}, {6, migrate_6_to_7}};
  return m;
}

}  // namespace

bool can_migrate(int version) {
  return version < kSchemaVersion && !migrations().empty() && version >= migrations().front().from;
}

void migrate_store(Db& db, const std::string& backup, std::ostream* notes) {
  const int from = schema_version(db);
  if (!can_migrate(from)) return;
  const auto t0 = std::chrono::steady_clock::now();
  if (!backup.empty()) {
    std::error_code ec;
    std::filesystem::remove(backup, ec);
    db.exec("VACUUM INTO " + sql_quote(backup));
  }
  // The migration is one transaction over the whole file: a page cache of SQLite's default
  // 2 MB would spill it often; 64 MB.
  const auto cache = db.scalar_int("PRAGMA cache_size");
  db.exec("PRAGMA cache_size=-65536");
  {
    Db::Tx tx(db);
    for (const auto& m : migrations()) {
      const int v = schema_version(db);
      if (m.from != v) continue;
      m.apply(db);
      db.exec("PRAGMA user_version=" + std::to_string(v + 1));
    }
    if (schema_version(db) != kSchemaVersion)
      throw std::logic_error(db.path() + ": the migration chain ends at version " + std::to_string(schema_version(db)));
    tx.commit();
  }
  db.exec("PRAGMA cache_size=" + std::to_string(cache));
  db.exec("VACUUM");  // the file shrinks to the compact form
  if (notes) {
    char took[32];
    std::snprintf(took, sizeof took, "%.1f", std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    *notes << db.path() << ": migrated from schema version " << from << " to " << kSchemaVersion << " in " << took << " s"
           << (backup.empty() ? std::string() : "; the version " + std::to_string(from) + " file is kept as " + backup)
           << "\n" << std::flush;
  }
}

Db open_store_for_writing(const std::string& path, std::ostream* notes) {
  namespace fs = std::filesystem;
  if (!fs::exists(path)) {
    const std::string tmp = path + ".creating-" + std::to_string(::getpid());
    std::error_code ec;
    // Created in rollback-journal mode, so that the schema is in the file itself when it
    // is renamed (a WAL whose closing checkpoint failed, on a full disk, would be needed
    // and lost with its temporary name); WAL mode is set once it has its name.
    try {
      Db fresh(tmp, Db::Mode::ReadWrite);
      fresh.exec("PRAGMA journal_mode=DELETE");
      Db::Tx tx(fresh);
      create_schema(fresh);
      tx.commit();
    } catch (...) {
      for (const char* suffix : {"", "-journal", "-wal", "-shm"}) fs::remove(tmp + suffix, ec);
      throw;
    }
    // Readers polling for the file never see it without its schema.
    fs::rename(tmp, path, ec);
    if (ec) throw InputError(path + ": cannot create the database (" + ec.message() + ")");
  }
  Db db(path, Db::Mode::ReadWrite);
  configure_writer(db);
  // An empty database (e.g. created by a reader such as the sqlite3 shell before the sweep started)
  // is initialised in place.
  if (db.scalar_int("PRAGMA user_version") == 0 && db.scalar_int("SELECT count(*) FROM sqlite_schema") == 0) {
    Db::Tx tx(db);
    create_schema(db);
    tx.commit();
  }
  check_version(db);
  migrate_store(db, path + ".v" + std::to_string(schema_version(db)) + ".bak", notes);
  require_current_schema(db, "writing into it", "write into a new database, or use the hexclimb that wrote it");
  return db;
}

int schema_version(Db& db) { return int(db.scalar_int("PRAGMA user_version")); }

void require_current_schema(Db& db, const std::string& what, const std::string& advice) {
  const int v = schema_version(db);
  if (v == kSchemaVersion) return;
  throw InputError(db.path() + ": result database of schema version " + std::to_string(v) +
                   ", written by an older hexclimb; this one reads it but writes only version " +
                   std::to_string(kSchemaVersion) + " (version " + std::to_string(v) +
                   (v < 3 ? " has the columns of table runs in the order runs finished" : " lacks tables or columns") +
                   "), so it refuses " + what + ": " + advice);
}

bool has_designs_table(Db& db) { return has_table(db, "designs"); }

void insert_design(Db& db, const Design& d, const std::string& origin, std::optional<std::int64_t> sweep,
                   const std::vector<std::string>& overrides) {
  if (d.status != "clean" && d.status != "none")
    throw InputError("design " + d.digest + ": a design of status '" + d.status + "' is not stored");
  auto real = [](double x) { return std::isfinite(x) ? SqlValue(x) : SqlValue{}; };
  nlohmann::json keys = nlohmann::json::object(), geometry = nlohmann::json::object();
  for (const auto& [k, v] : d.keys) keys[k] = v;
  for (const auto& [k, v] : d.geometry) geometry[k] = v;
  Stmt s = db.prepare(
      "INSERT OR IGNORE INTO designs (digest, manoeuvre, version, status, mu_star, min_clearance_m, cost, binding, "
      "keys_json, geometry_json, evaluations, wall_s, origin, sweep, overrides, toml) "
      "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15, ?16)");
  s.bind(1, d.digest).bind(2, d.manoeuvre).bind(3, d.version).bind(4, d.status);
  s.bind(5, real(d.figures.mu_star)).bind(6, real(d.figures.min_clearance_m)).bind(7, real(d.figures.cost));
  s.bind(8, d.binding.empty() ? SqlValue{} : SqlValue(d.binding)).bind(9, keys.dump()).bind(10, geometry.dump());
  s.bind(11, std::int64_t(d.evaluations)).bind(12, d.wall_s).bind(13, origin);
  s.bind(14, sweep ? SqlValue(*sweep) : SqlValue{}).bind(15, nlohmann::json(overrides).dump()).bind(16, d.toml());
  s.run();
}

namespace {
StoredDesign design_from(Db& db, Stmt& s) {
  StoredDesign d;
  const std::string digest = s.column_str(0);
  d.toml = s.column_str(1);
  d.origin = s.column_str(2);
  if (const SqlValue v = s.column(3); std::holds_alternative<std::int64_t>(v)) d.sweep = std::get<std::int64_t>(v);
  const std::string where = db.path() + ": table designs, digest " + digest;
  try {
    d.overrides = nlohmann::json::parse(s.column_str(4)).get<std::vector<std::string>>();
  } catch (const std::exception& e) {
    throw InputError(where + ": column overrides is not a JSON array of strings (" + e.what() + ")");
  }
  d.design = parse_design(d.toml, where + " (column toml)");
  if (d.design.digest != digest)
    throw InputError(where + ": its toml names digest " + d.design.digest + " (expected " + digest + ")");
  return d;
}
}  // namespace

std::optional<StoredDesign> load_design(Db& db, const std::string& digest) {
  if (!has_designs_table(db)) return std::nullopt;
  Stmt s = db.prepare("SELECT digest, toml, origin, sweep, overrides FROM designs WHERE digest = ?1");
  s.bind(1, digest);
  if (!s.step()) return std::nullopt;
  return design_from(db, s);
}

std::vector<StoredDesign> load_designs(Db& db) {
  std::vector<StoredDesign> out;
  if (!has_designs_table(db)) return out;
  Stmt s = db.prepare("SELECT digest, toml, origin, sweep, overrides FROM designs ORDER BY digest");
  while (s.step()) out.push_back(design_from(db, s));
  return out;
}

Db open_store_read_only(const std::string& path) {
  if (!std::filesystem::exists(path)) throw InputError(path + ": no such database file");
  require_sound_file(path);
  Db db(path, Db::Mode::ReadOnly);
  check_version(db);
  return db;
}

std::optional<std::pair<double, double>> parse_range_text(const std::string& text) {
  double lo = 0, hi = 0;
  char close = 0;
  int used = 0;
  if (std::sscanf(text.c_str(), " [ %lf , %lf %c%n", &lo, &hi, &close, &used) != 3 || close != ']') return std::nullopt;
  if (text.find_first_not_of(" \t", std::size_t(used)) != std::string::npos) return std::nullopt;
  return std::make_pair(lo, hi);
}

std::vector<SweepParamRow> sweep_params_of(const SweepSpec& spec, const std::vector<ParamRow>& resolved) {
  std::vector<SweepParamRow> out;
  auto fill = [&](SweepParamRow r) {
    r.position = std::int64_t(out.size());
    for (const auto& p : resolved)
      if (p.key == r.key) {
        r.unit = p.unit;
        r.doc = p.doc;
        if (auto range = parse_range_text(p.range)) {  // ±1e300: the parameter set's "unbounded"
          if (range->first > -1e300) r.lo = range->first;
          if (range->second < 1e300) r.hi = range->second;
        }
      }
    out.push_back(std::move(r));
  };
  for (const auto& a : spec.grid) {
    SweepParamRow r;
    r.key = a.key;
    r.kind = a.expanded ? "grid-range" : "grid";
    r.scale = to_string(a.scale);
    fill(std::move(r));
  }
  for (const auto& g : spec.ranges) {
    SweepParamRow r;
    r.key = g.key;
    r.kind = "sample";
    r.scale = to_string(g.scale);
    fill(std::move(r));
  }
  return out;
}

void insert_sweep_params(Db& db, std::int64_t sweep, const std::vector<SweepParamRow>& rows) {
  Stmt s = db.prepare(
      "INSERT OR IGNORE INTO sweep_params (sweep, key, position, kind, unit, lo, hi, scale, doc) "
      "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9)");
  for (const auto& r : rows) {
    s.bind(1, sweep).bind(2, r.key).bind(3, r.position).bind(4, r.kind).bind(5, r.unit);
    s.bind(6, r.lo ? SqlValue(*r.lo) : SqlValue{}).bind(7, r.hi ? SqlValue(*r.hi) : SqlValue{});
    s.bind(8, r.scale).bind(9, r.doc).run();
  }
}

std::optional<std::vector<SweepParamRow>> load_sweep_params(Db& db, std::int64_t sweep) {
  if (!has_table(db, "sweep_params")) return std::nullopt;
  std::vector<SweepParamRow> out;
  Stmt s = db.prepare("SELECT key, position, kind, unit, lo, hi, scale, doc FROM sweep_params WHERE sweep = ?1 "
                      "ORDER BY position");
  s.bind(1, sweep);
  while (s.step()) {
    SweepParamRow r;
    r.key = s.column_str(0);
    r.position = s.column_int(1);
    r.kind = s.column_str(2);
    r.unit = s.column_str(3);
    const SqlValue lo = s.column(4), hi = s.column(5);
    if (auto d = std::get_if<double>(&lo)) r.lo = *d;
    else if (auto i = std::get_if<std::int64_t>(&lo)) r.lo = double(*i);
    if (auto d = std::get_if<double>(&hi)) r.hi = *d;
    else if (auto i = std::get_if<std::int64_t>(&hi)) r.hi = double(*i);
    r.scale = s.column_str(6);
    r.doc = s.column_str(7);
    out.push_back(std::move(r));
  }
  return out;
}

std::vector<SweepRow> load_sweeps(Db& db) {
  Stmt s = db.prepare(std::string("SELECT ") + kSweepCols + " FROM sweeps ORDER BY id");
  std::vector<SweepRow> out;
  while (s.step()) out.push_back(sweep_from(s));
  return out;
}

std::optional<SweepRow> latest_sweep_named(Db& db, const std::string& name) {
  Stmt s = db.prepare(std::string("SELECT ") + kSweepCols + " FROM sweeps WHERE name = ?1 ORDER BY id DESC LIMIT 1");
  s.bind(1, name);
  if (s.step()) return sweep_from(s);
  return std::nullopt;
}

std::optional<SweepRow> sweep_by_id(Db& db, std::int64_t id) {
  Stmt s = db.prepare(std::string("SELECT ") + kSweepCols + " FROM sweeps WHERE id = ?1");
  s.bind(1, id);
  if (s.step()) return sweep_from(s);
  return std::nullopt;
}

void stamp_code_version(SweepRow& row, const CodeVersion& code) {
  row.code_version = code.id();
  row.git_commit = code.git_commit;
  row.git_dirty = code.git_dirty;
  row.source_hash = code.source_sha256;
  row.hexclimb_version = code.hexclimb_version;
  row.compiler = code.compiler;
  row.flags = code.flags;
}

std::int64_t insert_sweep(Db& db, const SweepRow& r) {
  Stmt s = db.prepare(
      "INSERT INTO sweeps (name, sweep_path, base_dir, sweep_text, sweep_hash, scenario, scenario_hash, code_version, "
      "git_commit, git_dirty, source_hash, hexclimb_version, compiler, flags, host, threads, total_runs, created_at) "
      "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15, ?16, ?17, ?18)");
  int i = 1;
  for (const std::string* v : {&r.name, &r.sweep_path, &r.base_dir, &r.sweep_text, &r.sweep_hash, &r.scenario,
                               &r.scenario_hash, &r.code_version, &r.git_commit})
    s.bind(i++, *v);
  s.bind(i++, std::int64_t(r.git_dirty ? 1 : 0));
  for (const std::string* v : {&r.source_hash, &r.hexclimb_version, &r.compiler, &r.flags, &r.host}) s.bind(i++, *v);
  s.bind(16, r.threads).bind(17, r.total_runs).bind(18, r.created_at);
  s.run();
  return db.last_insert_id();
}

void mark_sweep_finished(Db& db, std::int64_t sweep, const std::string& at) {
  Stmt s = db.prepare("UPDATE sweeps SET finished_at = ?2 WHERE id = ?1");
  s.bind(1, sweep).bind(2, at).run();
}

std::int64_t begin_execution(Db& db, const ExecutionRow& r) {
  Stmt s = db.prepare(
      "INSERT INTO executions (sweep, started_at, host, threads, shard, max_runs, planned, command, pid) "
      "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9)");
  s.bind(1, r.sweep).bind(2, r.started_at).bind(3, r.host).bind(4, r.threads).bind(5, r.shard);
  s.bind(6, r.max_runs ? SqlValue(*r.max_runs) : SqlValue{}).bind(7, r.planned).bind(8, r.command);
  s.bind(9, std::int64_t(::getpid()));
  s.run();
  return db.last_insert_id();
}

void end_execution(Db& db, std::int64_t id, const std::string& finished_at, std::int64_t completed,
                   const std::string& outcome, const std::string& reason) {
  Stmt s = db.prepare("UPDATE executions SET finished_at = ?2, completed = ?3, outcome = ?4, reason = ?5 WHERE id = ?1");
  s.bind(1, id).bind(2, finished_at).bind(3, completed).bind(4, outcome);
  s.bind(5, reason.empty() ? SqlValue{} : SqlValue(reason)).run();
}

std::vector<std::string> running_executions(Db& db) {
  std::vector<std::string> out;
  if (schema_version(db) < 5) return out;
  for (const auto& r : db.rows("SELECT id, started_at, pid, host, command FROM executions WHERE outcome = 'running' ORDER BY id"))
    out.push_back("execution " + sql_text(r[0]) + " (started " + sql_text(r[1]) + ", pid " + sql_text(r[2]) + " on host " +
                  sql_text(r[3]) + ": " + sql_text(r[4]) + ")");
  return out;
}

std::vector<std::string> stale_executions(Db& db) {
  const auto running = running_executions(db);
  if (running.empty()) return {};
  if (auto l = read_lock(db.path())) {
    const double now = double(std::chrono::duration_cast<std::chrono::milliseconds>(
                                  std::chrono::system_clock::now().time_since_epoch()).count()) / 1000;
    if (stale_reason(*l, now).empty()) return {};  // a live writer: running indeed
  }
  std::vector<std::string> out;
  for (const auto& e : running)
    out.push_back(db.path() + ": " + e + " is marked 'running' but no writer holds the database: stale (its process was " +
                  "killed or its machine stopped; the next sweep or merge into it closes it)");
  return out;
}

void close_stale_executions(Db& db, std::ostream& notes) {
  const auto stale = running_executions(db);
  if (stale.empty()) return;
  for (const auto& e : stale)
    notes << db.path() << ": " << e << " was left 'running': its process ended without closing it (killed, or its "
          << "machine stopped); marked interrupted (stale)\n";
  db.exec("UPDATE executions SET outcome = 'interrupted', reason = 'stale: the process ended without closing its "
          "execution (killed, or its machine stopped); closed by the next writer' WHERE outcome = 'running'");
}

std::unordered_map<std::string, std::string> stored_statuses(Db& db) {
  std::unordered_map<std::string, std::string> out;
  Stmt s = db.prepare("SELECT key, status FROM runs");
  while (s.step()) out.emplace(s.column_str(0), s.column_str(1));
  return out;
}

void add_memberships(Db& db, std::int64_t sweep, const std::vector<std::pair<std::uint64_t, std::string>>& index_key) {
  if (index_key.empty()) return;
  Db::Tx tx(db);
  Stmt s = db.prepare("INSERT OR IGNORE INTO sweep_runs (sweep, run_index, key) VALUES (?1, ?2, ?3)");
  for (const auto& [i, k] : index_key) s.bind(1, sweep).bind(2, std::int64_t(i)).bind(3, k).run();
  tx.commit();
}

std::vector<std::string> run_columns(Db& db) {
  std::vector<std::string> cols;
  Stmt s = db.prepare("SELECT name FROM pragma_table_info('runs') ORDER BY cid");
  while (s.step()) cols.push_back(s.column_str(0));
  return cols;
}

const std::vector<std::string>& run_child_tables() {
  static const std::vector<std::string> t{"torque_peaks", "events", "run_parts", "stage_values"};
  return t;
}

void ensure_param_columns(Db& db, const SweepSpec& spec) {
  const auto cols = run_columns(db);
  for (const auto& p : param_columns(spec)) {
    if (std::find(cols.begin(), cols.end(), p.name) != cols.end()) continue;
    db.exec("ALTER TABLE runs ADD COLUMN " + quote_ident(p.name) + (p.type.empty() ? "" : " " + p.type));
    db.exec("CREATE INDEX IF NOT EXISTS " + quote_ident("runs_by_" + p.name) + " ON runs(" + quote_ident(p.name) + ")");
  }
}

PartsWriter::PartsWriter(Db& db)
    : db_(db),
      value_rows_(has_table(db, "stage_values")),
      ins_parts_(db.prepare(value_rows_ ? "INSERT OR REPLACE INTO run_parts (key, params_base, params_patch, statics, "
                                          "stage_layout) VALUES (?1, ?2, ?3, ?4, ?5)"
                                        : "INSERT OR REPLACE INTO run_parts (key, params_base, params_patch, statics, "
                                          "stage_layout, stage_values) VALUES (?1, ?2, ?3, ?4, ?5, ?6)")),
      del_parts_(db.prepare("DELETE FROM run_parts WHERE key = ?1")) {
  if (!value_rows_) return;
  std::string cols, params;
  for (int i = 0; i < kStageChunk; ++i) {
    cols += ", v" + std::to_string(i);
    params += ", ?" + std::to_string(i + 3);
  }
  ins_values_ = db.prepare("INSERT INTO stage_values (key, chunk" + cols + ") VALUES (?1, ?2" + params + ")");
  del_values_ = db.prepare("DELETE FROM stage_values WHERE key = ?1");
}

RunJson PartsWriter::write_stage_values(const std::string& key, const std::vector<SqlValue>& values) {
  if (!value_rows_) throw std::logic_error(db_.path() + ": write_stage_values() needs table stage_values (schema version 7)");
  del_values_.bind(1, key).run();
  for (std::size_t at = 0; at < values.size(); at += kStageChunk) {
    ins_values_.bind(1, key).bind(2, std::int64_t(at / kStageChunk));
    for (std::size_t i = at; i < values.size() && i < at + kStageChunk; ++i) ins_values_.bind(int(3 + i - at), values[i]);
    ins_values_.run();
  }
  if (values.empty()) return RunJson::array();
  return *read_stage_values(db_, key, values.size());
}

void PartsWriter::erase(const std::string& key) {
  del_parts_.bind(1, key).run();
  if (value_rows_) del_values_.bind(1, key).run();
}

const std::pair<std::int64_t, RunJson>& PartsWriter::base_for(std::int64_t sweep, const RunJson& params) {
  if (auto it = bases_.find(sweep); it != bases_.end()) return it->second;
  // The base of a sweep: the parameters of the first run it stored (resumed: the one it used).
  auto found = db_.rows("SELECT b.id, b.params FROM run_parts p JOIN runs r ON r.key = p.key JOIN param_bases b ON "
                        "b.id = p.params_base WHERE r.sweep = ?1 LIMIT 1", {sweep});
  if (found.empty()) {
    const std::string text = params.dump();
    const std::string digest = sha1_hex(text);
    db_.rows("INSERT OR IGNORE INTO param_bases (digest, params) VALUES (?1, ?2)", {digest, text});
    found = db_.rows("SELECT id, params FROM param_bases WHERE digest = ?1", {digest});
  }
  return bases_[sweep] = {std::get<std::int64_t>(found.at(0)[0]), RunJson::parse(sql_text(found[0][1]))};
}

std::int64_t PartsWriter::layout_for(const RunJson& skeleton, const std::vector<StageMetricRow>& leaves) {
  const std::string text = skeleton.dump();
  const std::string digest = sha1_hex(text);
  if (auto it = layouts_.find(digest); it != layouts_.end()) return it->second;
  auto found = db_.rows("SELECT id FROM stage_layouts WHERE digest = ?1", {digest});
  if (found.empty()) {
    db_.rows("INSERT INTO stage_layouts (digest, skeleton) VALUES (?1, ?2)", {digest, text});
    const std::int64_t id = db_.last_insert_id();
    Stmt s = db_.prepare("INSERT INTO stage_layout_rows (layout, pos, stage_index, stage, metric) VALUES (?1, ?2, ?3, ?4, ?5)");
    for (std::size_t i = 0; i < leaves.size(); ++i)
      s.bind(1, id).bind(2, std::int64_t(i)).bind(3, leaves[i].stage_index).bind(4, leaves[i].stage).bind(5, leaves[i].metric).run();
    return layouts_[digest] = id;
  }
  return layouts_[digest] = std::get<std::int64_t>(found[0][0]);
}

std::string PartsWriter::statics_for(const RunJson& per_stage, const std::vector<StageStaticRow>& rows) {
  const std::string text = per_stage.dump();
  const std::string digest = sha1_hex(text);
  if (statics_.count(digest)) return digest;
  if (db_.rows("SELECT 1 FROM programme_statics WHERE digest = ?1", {digest}).empty()) {
    db_.rows("INSERT INTO programme_statics (digest, per_stage) VALUES (?1, ?2)", {digest, text});
    Stmt s = db_.prepare("INSERT INTO statics_stages (digest, stage_index, stage, min_friction, time_s, binding) "
                         "VALUES (?1, ?2, ?3, ?4, ?5, ?6)");
    for (const auto& st : rows)
      s.bind(1, digest).bind(2, st.stage_index).bind(3, st.stage).bind(4, st.min_friction).bind(5, st.time_s)
          .bind(6, st.binding).run();
  }
  statics_[digest] = true;
  return digest;
}

std::string PartsWriter::write(const std::string& key, std::int64_t sweep, const RunJson& phys, const std::string& full,
                               const std::vector<StageMetricRow>& leaves, const std::vector<StageStaticRow>& statics) {
  ResultParts parts = split_result(phys);
  SqlValue base_v, patch_v, statics_v, layout_v, values_v;
  RunJson params;
  if (parts.params) {
    const auto& base = base_for(sweep, *parts.params);
    const RunJson patch = RunJson::diff(base.second, *parts.params);
    params = base.second.patch(patch);
    if (params == *parts.params) {
      base_v = base.first;
      if (!patch.empty()) patch_v = patch.dump();
    } else {  // not rebuilt exactly (e.g. keys in another order): kept in the result
      parts.residual["params"] = *parts.params;
    }
  }
  if (parts.stage_skeleton) {
    if (leaves.size() != parts.stage_values.size())
      throw std::logic_error(db_.path() + ": run " + key + ": " + std::to_string(parts.stage_values.size()) +
                             " per-stage values but " + std::to_string(leaves.size()) + " stage_metrics rows");
    layout_v = layout_for(*parts.stage_skeleton, leaves);
    if (!value_rows_) values_v = parts.stage_values.dump();
  }
  if (parts.statics_per_stage) statics_v = statics_for(*parts.statics_per_stage, statics);
  ins_parts_.bind(1, key).bind(2, base_v).bind(3, patch_v).bind(4, statics_v).bind(5, layout_v);
  if (!value_rows_) ins_parts_.bind(6, values_v);
  ins_parts_.run();
  RunJson stored_values = parts.stage_values;  // as a reader gets them back
  if (value_rows_) {
    std::vector<SqlValue> values;
    for (const auto& l : leaves) values.push_back(l.value);
    stored_values = write_stage_values(key, values);
  }
  // Stored compactly only if the parts rebuild the result's text exactly; else the per-stage keys
  // stay in the residual (a value a REAL does not give back: an integer, -0.0), else the whole text
  // (the parts are kept for the views stage_metrics and stage_statics).
  const std::string what = "run " + key;
  const RunJson* params_p = parts.params ? &params : nullptr;
  const RunJson* statics_p = parts.statics_per_stage ? &*parts.statics_per_stage : nullptr;
  const RunJson* skeleton_p = parts.stage_skeleton ? &*parts.stage_skeleton : nullptr;
  if (join_result(parts.residual, params_p, skeleton_p, &stored_values, statics_p, what).dump() == full)
    return parts.residual.dump();
  if (skeleton_p) {
    const RunJson inline_stage = put_back_stage_values(parts.residual, *skeleton_p, parts.stage_values, what);
    if (join_result(inline_stage, params_p, nullptr, nullptr, statics_p, what).dump() == full) return inline_stage.dump();
  }
  return full;
}

RunWriter::RunWriter(Db& db, std::int64_t sweep)
    : db_(db),
      sweep_(sweep),
      del_tp_(db.prepare("DELETE FROM torque_peaks WHERE key = ?1")),
      del_ev_(db.prepare("DELETE FROM events WHERE key = ?1")),
      ins_ev_(db.prepare("INSERT INTO events (key, t, kind, stage, leg, link, detail) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7)")),
      ins_member_(db.prepare("INSERT OR IGNORE INTO sweep_runs (sweep, run_index, key) VALUES (?1, ?2, ?3)")),
      parts_(db) {
  for (auto& c : run_columns(db)) {
    column_index_.emplace(c, int(columns_.size()));
    columns_.push_back(std::move(c));
  }
  auto fixed = [&](const char* name) {
    auto it = column_index_.find(name);
    if (it == column_index_.end()) throw InputError(db.path() + ": table runs has no column " + name);
    return it->second;
  };
  key_slot_ = fixed("key");
  sweep_slot_ = fixed("sweep");
  finished_slot_ = fixed("finished_at");
  run_index_slot_ = fixed("run_index");
  result_slot_ = fixed("result_json");
  std::string sql = "INSERT OR REPLACE INTO runs (";
  for (std::size_t i = 0; i < columns_.size(); ++i) sql += (i ? ", " : "") + quote_ident(columns_[i]);
  sql += ") VALUES (";
  for (std::size_t i = 0; i < columns_.size(); ++i) sql += (i ? ", ?" : "?") + std::to_string(i + 1);
  insert_run_ = db.prepare(sql + ")");
}

int RunWriter::slot_of(const RunRecord& r, const Column& c) const {
  if (auto it = column_index_.find(c.name); it != column_index_.end()) return it->second;
  // The metric columns are created with the table and the p_* columns with the sweep
  // (ensure_param_columns), before any run: a column not there is a bug.
  throw std::logic_error(db_.path() + ": run " + r.key + ": table runs has no column " + c.name +
                         " (the p_* columns are added by ensure_param_columns() when the sweep is created)");
}

// Child rows are inserted with up to kChunk rows per statement (one statement per run
// for the 18 torque peaks, a few for a walk's ~120 stage metrics); prepared statements
// are kept per row count.  `bind4(stmt, first_parameter, row)` binds a row's 4 values.
template <class Row, class Bind4>
void insert_chunked(Db& db, std::map<std::size_t, Stmt>& cache, const std::string& insert_prefix, std::size_t chunk,
                    const std::string& key, const std::vector<Row>& rows, Bind4 bind4) {
  for (std::size_t at = 0; at < rows.size(); at += chunk) {
    const std::size_t n = std::min(chunk, rows.size() - at);
    Stmt& s = cache[n];
    if (!s.prepared()) {
      std::string sql = insert_prefix;
      for (std::size_t i = 0; i < n; ++i) {
        const std::size_t p = 2 + 4 * i;
        sql += (i ? ", (?1, ?" : "(?1, ?") + std::to_string(p) + ", ?" + std::to_string(p + 1) + ", ?" +
               std::to_string(p + 2) + ", ?" + std::to_string(p + 3) + ")";
      }
      s = db.prepare(sql);
    }
    s.bind(1, key);
    for (std::size_t i = 0; i < n; ++i) bind4(s, int(2 + 4 * i), rows[at + i]);
    s.run();
  }
}

void RunWriter::insert_torque_peaks(const RunRecord& r) {
  insert_chunked(db_, ins_tp_, "INSERT INTO torque_peaks (key, joint, peak_nm, peak_norm, saturation_s) VALUES ", 32,
                 r.key, r.torque_peaks, [](Stmt& s, int p, const TorquePeakRow& t) {
                   s.bind(p, t.joint).bind(p + 1, t.peak_nm).bind(p + 2, t.peak_norm).bind(p + 3, t.saturation_s);
                 });
}

void RunWriter::write(const std::vector<RunRecord>& records, const std::string& finished_at) {
  if (records.empty()) return;
  // A result the schema has no place for is refused before anything of the batch is written.
  for (const auto& r : records)
    if (!r.schema_violations.empty()) {
      std::string msg = db_.path() + ": run " + r.key + ": the result does not fit the schema (analysis/SCHEMA.md):";
      for (std::size_t i = 0; i < r.schema_violations.size() && i < 5; ++i) msg += "\n  - " + r.schema_violations[i];
      if (r.schema_violations.size() > 5) msg += "\n  - … " + std::to_string(r.schema_violations.size() - 5) + " more";
      throw std::logic_error(msg);
    }
  slots_.clear();
  for (const auto& r : records)
    for (const auto& c : r.columns) slots_.push_back(slot_of(r, c));
  Db::Tx tx(db_);
  std::size_t next = 0;
  for (const auto& r : records) {
    const int* slot = slots_.data() + next;
    next += r.columns.size();
    // Unbound parameters are NULL (Stmt::reset clears the bindings).  Bound last to
    // first, so a name given twice keeps its first value, as in an INSERT naming it twice.
    for (std::size_t i = r.columns.size(); i-- > 0;) insert_run_.bind(slot[i] + 1, r.columns[i].value);
    insert_run_.bind(key_slot_ + 1, r.key).bind(sweep_slot_ + 1, sweep_).bind(finished_slot_ + 1, finished_at);
    // The result in its compact form (compact.hpp): its parts in run_parts and the shared tables,
    // the residual in result_json.
    if (r.result) {
      std::string full;
      for (std::size_t i = 0; i < r.columns.size(); ++i)
        if (slot[i] == result_slot_) full = sql_text(r.columns[i].value);
      insert_run_.bind(result_slot_ + 1, parts_.write(r.key, sweep_, *r.result, full, r.stage_leaves, r.stage_statics));
    } else {
      parts_.erase(r.key);
    }
    insert_run_.run();
    del_tp_.bind(1, r.key).run();
    del_ev_.bind(1, r.key).run();
    insert_torque_peaks(r);
    for (const auto& e : r.events)
      ins_ev_.bind(1, r.key).bind(2, e.t).bind(3, e.kind).bind(4, e.stage).bind(5, e.leg).bind(6, e.link).bind(7, e.detail).run();
    std::int64_t run_index = 0;
    for (std::size_t i = 0; i < r.columns.size(); ++i)
      if (slot[i] == run_index_slot_) run_index = std::get<std::int64_t>(r.columns[i].value);
    ins_member_.bind(1, sweep_).bind(2, run_index).bind(3, r.key).run();
  }
  tx.commit();
}

RunJson full_result(Db& db, const std::string& key, const std::string& result_json) {
  RunJson residual = RunJson::parse(result_json);
  // Before version 5 (no table run_parts) result_json is the whole result.
  if (!has_table(db, "run_parts")) return residual;
  const std::string what = db.path() + ": run " + key;
  auto parts = db.rows(
      "SELECT b.params, p.params_patch, l.skeleton, s.per_stage FROM run_parts p "
      "LEFT JOIN param_bases b ON b.id = p.params_base LEFT JOIN stage_layouts l ON l.id = p.stage_layout "
      "LEFT JOIN programme_statics s ON s.digest = p.statics WHERE p.key = ?1",
      {key});
  if (parts.empty()) return join_result(std::move(residual), nullptr, nullptr, nullptr, nullptr, what);
  const auto& row = parts[0];
  auto json_of = [](const SqlValue& v) -> std::optional<RunJson> {
    if (!std::holds_alternative<std::string>(v)) return std::nullopt;
    return RunJson::parse(std::get<std::string>(v));
  };
  std::optional<RunJson> params = json_of(row[0]);
  if (params)
    if (auto patch = json_of(row[1])) params = params->patch(*patch);
  const auto skeleton = json_of(row[2]), per_stage = json_of(row[3]);
  const auto values = skeleton ? read_stage_values(db, key, skeleton_leaves(*skeleton)) : std::nullopt;
  return join_result(std::move(residual), params ? &*params : nullptr, skeleton ? &*skeleton : nullptr,
                     values ? &*values : nullptr, per_stage ? &*per_stage : nullptr, what);
}

std::string sim_json_of(Db& db, const std::string& key) {
  auto rows = db.rows("SELECT result_json, wall_time_s FROM runs WHERE key = ?1", {key});
  if (rows.empty()) throw InputError(db.path() + ": no run with key " + key);
  if (!std::holds_alternative<std::string>(rows[0][0]))
    throw InputError(db.path() + ": run " + key + " has no result (status error: its text is in column error)");
  const RunJson full = full_result(db, key, std::get<std::string>(rows[0][0]));
  // `hexclimb sim --json` prints wall_time_s after sim_time_s (experiments/run.cpp).
  RunJson out = RunJson::object();
  for (auto it = full.begin(); it != full.end(); ++it) {
    out[it.key()] = it.value();
    if (it.key() == "sim_time_s" && !full.contains("wall_time_s")) {
      const SqlValue& w = rows[0][1];
      if (auto d = std::get_if<double>(&w)) out["wall_time_s"] = *d;
      else if (auto i = std::get_if<std::int64_t>(&w)) out["wall_time_s"] = double(*i);
      else out["wall_time_s"] = nullptr;
    }
  }
  return out.dump();
}

std::optional<StoredRun> load_run(Db& db, const std::string& key) {
  Stmt s = db.prepare("SELECT * FROM runs WHERE key = ?1");
  s.bind(1, key);
  if (!s.step()) return std::nullopt;
  StoredRun r;
  r.key = key;
  r.schema = schema_version(db);
  for (int i = 0; i < s.columns(); ++i) r.columns[s.column_name(i)] = s.column(i);
  if (auto rj = r.columns.find("result_json"); rj != r.columns.end() && std::holds_alternative<std::string>(rj->second))
    rj->second = full_result(db, key, std::get<std::string>(rj->second)).dump();
  Stmt t = db.prepare("SELECT joint, peak_nm, peak_norm, saturation_s FROM torque_peaks WHERE key = ?1 ORDER BY joint");
  t.bind(1, key);
  while (t.step()) r.torque_peaks.push_back({t.column_int(0), t.column(1), t.column(2), t.column(3)});
  Stmt e = db.prepare("SELECT t, kind, stage, leg, link, detail FROM events WHERE key = ?1 ORDER BY rowid");
  e.bind(1, key);
  while (e.step()) r.events.push_back({e.column(0), e.column(1), e.column(2), e.column(3), e.column(4), e.column(5)});
  if (r.schema >= 3) {  // stage_metrics: since version 3 (before, per-stage values were columns of runs)
    Stmt m = db.prepare("SELECT stage_index, stage, metric, value FROM stage_metrics WHERE key = ?1 "
                        "ORDER BY stage_index, metric");
    m.bind(1, key);
    while (m.step()) r.stage_metrics.push_back({m.column_int(0), m.column_str(1), m.column_str(2), m.column(3)});
    // stage_statics: a table (version 3 at first had none) or, since version 5, a view
    if (db.scalar_int("SELECT count(*) FROM sqlite_schema WHERE name = 'stage_statics'") > 0) {
      Stmt ss = db.prepare("SELECT stage_index, stage, min_friction, time_s, binding FROM stage_statics WHERE key = ?1 "
                           "ORDER BY stage_index");
      ss.bind(1, key);
      while (ss.step()) r.stage_statics.push_back({ss.column_int(0), ss.column_str(1), ss.column(2), ss.column(3), ss.column(4)});
    }
  }
  return r;
}

std::vector<std::string> verifiable_keys(Db& db, std::optional<std::int64_t> sweep) {
  std::vector<std::string> out;
  Stmt s = sweep ? db.prepare("SELECT r.key FROM runs r JOIN sweep_runs m ON m.key = r.key WHERE m.sweep = ?1 "
                              "AND r.status IN ('done', 'error') ORDER BY r.key")
                 : db.prepare("SELECT key FROM runs WHERE status IN ('done', 'error') ORDER BY key");
  if (sweep) s.bind(1, *sweep);
  while (s.step()) out.push_back(s.column_str(0));
  return out;
}

std::string resolve_key(Db& db, const std::string& prefix) {
  Stmt s = db.prepare("SELECT key FROM runs WHERE key >= ?1 AND key < ?1 || 'g' ORDER BY key LIMIT 2");
  s.bind(1, prefix);
  std::vector<std::string> found;
  while (s.step()) found.push_back(s.column_str(0));
  if (found.empty()) throw InputError(db.path() + ": --run: no stored run has a key starting with '" + prefix + "'");
  if (found.size() > 1) throw InputError(db.path() + ": --run: key prefix '" + prefix + "' is ambiguous (give more digits)");
  return found[0];
}

std::string utc_now() {
  const auto now = std::chrono::system_clock::now();
  const std::time_t t = std::chrono::system_clock::to_time_t(now);
  const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count() % 1000;
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[40];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
  char out[48];
  std::snprintf(out, sizeof out, "%s.%03dZ", buf, int(ms));
  return out;
}

std::string host_name() {
  char buf[256] = {0};
  if (gethostname(buf, sizeof buf - 1) != 0) return "unknown";
  return buf;
}

}  // namespace hexclimb::runner
