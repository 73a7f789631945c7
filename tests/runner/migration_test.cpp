// Schema migration (analysis/SCHEMA.md "Versions"): databases written by the hexclimb of schema
// version 4 (the fixtures of tests/data/v4, written by that code) are migrated in place to the
// compact form, with a backup; a sweep resumes into them and merge merges them and their shards,
// without running or storing a stored run again.  And the compact form's own guarantees: every
// stored run rebuilds its whole result, and the cheap check on open rejects a truncated file.
// And the `executions` rows: one left 'running' is shown stale and closed by the next writer, an
// interrupted sweep's ends with the signal (disk full and a lost lock: tests/faults.test.sh).
#include <gtest/gtest.h>

#include <atomic>
#include <csignal>
#include <filesystem>
#include <map>
#include <sstream>

#include "experiments/runner/columns.hpp"
#include "experiments/runner/compact.hpp"
#include "experiments/runner/hash.hpp"
#include "experiments/runner/merge.hpp"
#include "experiments/runner/plan.hpp"
#include "runner_helpers.hpp"

using namespace hexclimb;
using namespace hexclimb::runner;
using test::TempDir;
namespace fs = std::filesystem;

namespace {

const fs::path kFixtures = fs::path(HEXCLIMB_SOURCE_DIR) / "tests/data/v4";

// The code version that wrote the fixtures (their sweeps' code_version), so that their run keys are this build's.
CodeVersion fixture_code() {
  Db db = open_store_read_only((kFixtures / "v4.sqlite").string());
  const auto row = db.rows("SELECT hexclimb_version, source_hash, git_commit FROM sweeps LIMIT 1").at(0);
  CodeVersion c{sql_text(row[2]), false, sql_text(row[1]), sql_text(row[0]), "c++", "-O2"};
  EXPECT_EQ(c.id(), sql_text(db.rows("SELECT code_version FROM sweeps LIMIT 1").at(0)[0]));
  return c;
}

// What a database holds of its runs, read as the version that wrote it reads them.
struct Stored {
  std::map<std::string, std::string> result, digest;                 // key → result_json (whole), digest
  std::vector<std::vector<SqlValue>> stage_metrics, stage_statics;   // every row, by key and index
};
Stored stored(const std::string& path) {
  Stored s;
  Db db = open_store_read_only(path);
  for (const auto& r : db.rows("SELECT key, digest FROM runs ORDER BY key")) {
    const std::string key = sql_text(r[0]);
    s.digest[key] = sql_text(r[1]);
    if (auto run = load_run(db, key); run && std::holds_alternative<std::string>(run->columns.at("result_json")))
      s.result[key] = std::get<std::string>(run->columns.at("result_json"));
  }
  s.stage_metrics = db.rows("SELECT key, stage_index, stage, metric, value FROM stage_metrics ORDER BY key, stage_index, metric");
  s.stage_statics = db.rows("SELECT key, stage_index, stage, min_friction, time_s, binding FROM stage_statics ORDER BY key, stage_index");
  return s;
}

void expect_same_rows(const std::vector<std::vector<SqlValue>>& a, const std::vector<std::vector<SqlValue>>& b,
                      const std::string& what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  for (std::size_t i = 0; i < a.size(); ++i)
    for (std::size_t c = 0; c < a[i].size(); ++c)
      EXPECT_TRUE(same_value(a[i][c], b[i][c])) << what << " row " << i << " column " << c << ": "
                                                 << sql_text(a[i][c]) << " vs " << sql_text(b[i][c]);
}

std::string copy_fixture(const TempDir& d, const std::string& name) {
  const auto to = (d.path / name).string();
  fs::copy_file(kFixtures / name, to);
  return to;
}

SweepOutcome resume_fixture_sweep(const std::string& db, const CodeVersion& code, std::ostream& progress) {
  SweepOptions o;
  o.sweep_path = (kFixtures / "fixture_synthetic.toml").string();
  o.db_path = db;
  o.threads = 1;
  o.wall_limit_s = 0;
  std::atomic<int> stop{0};
  return run_sweep(o, real_engine(), code, stop, progress);
}

}  // namespace

TEST(Migration, AVersion4DatabaseIsMigratedInPlaceWithABackupAndReadsTheSame) {
  TempDir d;
  const auto db = copy_fixture(d, "v4.sqlite");
  const Stored before = stored(db);
  ASSERT_EQ(before.digest.size(), 8u);
  ASSERT_EQ(before.result.size(), 8u);
  ASSERT_FALSE(before.stage_metrics.empty());
  ASSERT_FALSE(before.stage_statics.empty());
  std::ostringstream notes;
  {
    Db w = open_store_for_writing(db, &notes);
    EXPECT_EQ(schema_version(w), kSchemaVersion);
  }
  EXPECT_NE(notes.str().find("migrated from schema version 4 to " + std::to_string(kSchemaVersion)), std::string::npos)
      << notes.str();
  EXPECT_NE(notes.str().find(db + ".v4.bak"), std::string::npos) << notes.str();
  {
    Db backup = open_store_read_only(db + ".v4.bak");  // the old file, as it was
    EXPECT_EQ(schema_version(backup), 4);
    EXPECT_EQ(backup.scalar_int("SELECT count(*) FROM runs"), 8);
  }
  const Stored after = stored(db);
  EXPECT_EQ(after.digest, before.digest);
  EXPECT_EQ(after.result, before.result);  // every run's whole result, rebuilt from the compact form
  for (const auto& [key, text] : after.result) EXPECT_EQ(sha1_hex(text), after.digest.at(key)) << key;
  expect_same_rows(before.stage_metrics, after.stage_metrics, "stage_metrics");
  expect_same_rows(before.stage_statics, after.stage_statics, "stage_statics");
  Db r = open_store_read_only(db);
  EXPECT_EQ(r.scalar_int("SELECT count(*) FROM sqlite_schema WHERE type = 'view' AND name IN ('stage_metrics', 'stage_statics')"), 2);
  // 4 → 5 → 6: `runs` rebuilt with the fixed list, the metric columns (runs.design among them), then
  // the sweeps' p_* columns, as a database created by this version; its indexes kept; no designs.
  std::vector<std::string> want;
  for (const auto* list : {&fixed_columns(), &metric_columns()})
    for (const auto& c : *list) want.push_back(c.name);
  const std::vector<std::string> cols = run_columns(r);
  ASSERT_GT(cols.size(), want.size());
  EXPECT_EQ(std::vector<std::string>(cols.begin(), cols.begin() + std::ptrdiff_t(want.size())), want);
  for (std::size_t i = want.size(); i < cols.size(); ++i) EXPECT_EQ(cols[i].rfind("p_", 0), 0u) << cols[i];
  EXPECT_EQ(r.scalar_int("SELECT count(*) FROM sqlite_schema WHERE type = 'index' AND tbl_name = 'runs' AND name IN "
                         "('runs_by_sweep', 'runs_by_status', 'runs_by_failure_mode', 'runs_by_parent')"), 4);
  EXPECT_EQ(r.scalar_int("SELECT count(*) FROM designs"), 0);
  EXPECT_EQ(r.scalar_int("SELECT count(*) FROM runs WHERE design IS NOT NULL"), 0);
  // The walks' parameters are stored once: the runs hold only their difference from the base.
  EXPECT_EQ(r.scalar_int("SELECT count(*) FROM run_parts WHERE params_base IS NOT NULL"), 8);
  EXPECT_EQ(r.scalar_int("SELECT count(*) FROM runs WHERE result_json LIKE '%\"params\":\"@params\"%'"), 8);
}

TEST(Migration, ASweepResumesIntoAMigratedDatabaseRunningOnlyTheMissingRuns) {
  TempDir d;
  const auto db = copy_fixture(d, "v4.sqlite");
  const Stored before = stored(db);
  std::ostringstream progress;
  const auto out = resume_fixture_sweep(db, fixture_code(), progress);
  EXPECT_NE(progress.str().find("migrated from schema version 4"), std::string::npos) << progress.str();
  EXPECT_EQ(out.planned, 12u);
  EXPECT_EQ(out.skipped, 6u);   // the 6 stored runs are not run again ...
  EXPECT_EQ(out.executed, 6u);  // ... only the 6 missing ones
  Db r = open_store_read_only(db);
  EXPECT_EQ(r.scalar_int("SELECT count(*) FROM runs"), 14);  // 12 + the 2 walks, none twice
  EXPECT_EQ(r.scalar_int("SELECT count(*) FROM sweep_runs WHERE sweep = 1"), 12);
  EXPECT_EQ(r.scalar_int("SELECT count(DISTINCT key) FROM sweep_runs WHERE sweep = 1"), 12);
  const Stored after = stored(db);
  for (const auto& [key, digest] : before.digest) EXPECT_EQ(after.digest.at(key), digest) << key;
  for (const auto& [key, text] : before.result) EXPECT_EQ(after.result.at(key), text) << key;
  // The same command again runs nothing.
  std::ostringstream again;
  const auto out2 = resume_fixture_sweep(db, fixture_code(), again);
  EXPECT_EQ(out2.executed, 0u);
  EXPECT_EQ(out2.skipped, 12u);
}

TEST(Migration, AResumeWhoseRunKeysChangedIsRefusedNamingTheChange) {
  TempDir d;
  const auto db = copy_fixture(d, "v4.sqlite");
  std::ostringstream progress;
  CodeVersion other = fixture_code();
  other.source_sha256 = "0000000000000000" + other.source_sha256.substr(16);  // another build: other run keys
  try {
    resume_fixture_sweep(db, other, progress);
    FAIL() << "a resume under another code version was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("the code version changed"), std::string::npos) << e.what();
  }
  Db r = open_store_read_only(db);
  EXPECT_EQ(r.scalar_int("SELECT count(*) FROM runs"), 8);  // nothing run, nothing stored twice
}

TEST(Migration, MergeMigratesItsOutputAndMergesAVersion4Shard) {
  TempDir d;
  const auto out = copy_fixture(d, "v4.sqlite");
  const auto shard = copy_fixture(d, "v4_shard.sqlite");
  const Stored shard_before = stored(shard);
  std::ostringstream notes;
  const auto res = merge_databases(out, {shard}, notes);
  EXPECT_EQ(res.runs_added, 3u);   // runs 7, 9, 11 (1, 3, 5 are stored)
  EXPECT_EQ(res.duplicates, 3u);
  EXPECT_EQ(res.digest_conflicts, 0u);
  EXPECT_NE(notes.str().find("is of schema version 4: merged from a copy migrated to"), std::string::npos) << notes.str();
  {
    Db s = open_store_read_only(shard);  // the shard is left as it is
    EXPECT_EQ(schema_version(s), 4);
  }
  const Stored merged = stored(out);
  EXPECT_EQ(merged.digest.size(), 11u);
  for (const auto& [key, text] : shard_before.result) {
    ASSERT_TRUE(merged.result.count(key)) << key;
    EXPECT_EQ(merged.result.at(key), text) << key;
  }
  EXPECT_FALSE(fs::exists(out + ".shard-v4.tmp"));
}

TEST(CompactStorage, ARunsResultIsRebuiltWholeFromItsParts) {
  RunJson r = RunJson::parse(R"({"scenario": "s.toml", "params": {"a": 1.5, "plan": [[0.1, 0.2], [0.3, 0.4]], "b": "x"},
    "success": true, "stage_stance_slip_max_m": {"settle": 0.001, "step.1": 0.0021},
    "stage_torque_peak_norm": {"settle": {"alpha": 0.3, "beta": 0.25}, "step.1": {"alpha": 0.5, "beta": null}},
    "statics": {"min_friction": 0.4, "reason": "r", "per_stage": [{"stage": "settle", "min_friction": 0.1}]},
    "events": []})");
  const ResultParts p = split_result(r);
  ASSERT_TRUE(p.params && p.stage_skeleton && p.statics_per_stage);
  EXPECT_EQ(p.stage_values.size(), 6u);
  EXPECT_EQ(skeleton_leaves(*p.stage_skeleton), 6u);
  EXPECT_EQ(p.residual.dump().find("0.0021"), std::string::npos);
  EXPECT_EQ(join_result(p.residual, &*p.params, &*p.stage_skeleton, &p.stage_values, &*p.statics_per_stage, "t").dump(),
            r.dump());
  try {
    join_result(p.residual, nullptr, &*p.stage_skeleton, &p.stage_values, &*p.statics_per_stage, "run k");
    FAIL() << "a result without its parameters was rebuilt";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("run k"), std::string::npos);
  }
}

TEST(CompactStorage, TheCheapCheckOnOpenRejectsATruncatedFile) {
  TempDir d;
  const auto db = copy_fixture(d, "v4.sqlite");
  fs::resize_file(db, fs::file_size(db) / 2);
  try {
    open_store_read_only(db);
    FAIL() << "a truncated database was opened";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(db + ": the database file is damaged (truncated: the file has"), std::string::npos)
        << e.what();
  }
}

TEST(Executions, ARowLeftRunningIsShownStaleAndClosedByTheNextWriter) {
  TempDir d;
  const auto db = copy_fixture(d, "v4.sqlite");
  {  // migrated, then an execution left 'running' as by a writer killed with kill -9 (no lock left)
    Db w = open_store_for_writing(db);
    w.exec("INSERT INTO executions (sweep, started_at, host, threads, shard, planned, command, pid) "
           "VALUES (1, '2026-01-01T00:00:00.000Z', 'elsewhere', 1, '0/1', 12, 'hexclimb sweep x.toml', 4242)");
  }
  {
    Db r = open_store_read_only(db);
    const auto stale = stale_executions(r);
    ASSERT_EQ(stale.size(), 1u);
    EXPECT_NE(stale[0].find("(started 2026-01-01T00:00:00.000Z, pid 4242 on host elsewhere: hexclimb sweep x.toml) is "
                            "marked 'running' but no writer holds the database: stale"),
              std::string::npos)
        << stale[0];
  }
  std::ostringstream progress;
  resume_fixture_sweep(db, fixture_code(), progress);
  EXPECT_NE(progress.str().find("pid 4242 on host elsewhere: hexclimb sweep x.toml) was left 'running'"), std::string::npos)
      << progress.str();
  Db r = open_store_read_only(db);
  EXPECT_TRUE(stale_executions(r).empty());
  const auto rows = r.rows("SELECT outcome, substr(reason, 1, 6) FROM executions WHERE pid = 4242");
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(sql_text(rows[0][0]), "interrupted");
  EXPECT_EQ(sql_text(rows[0][1]), "stale:");
  // The resumed sweep's own row: complete, without a reason.
  const auto last = r.rows("SELECT outcome, reason FROM executions ORDER BY id DESC LIMIT 1");
  EXPECT_EQ(sql_text(last.at(0)[0]), "complete");
  EXPECT_EQ(sql_text(last.at(0)[1]), "NULL");
}

TEST(Executions, AnInterruptedSweepEndsItsRowWithTheSignal) {
  TempDir d;
  const auto db = copy_fixture(d, "v4.sqlite");
  SweepOptions o;
  o.sweep_path = (kFixtures / "fixture_synthetic.toml").string();
  o.db_path = db;
  o.threads = 1;
  o.wall_limit_s = 0;
  std::atomic<int> stop{SIGTERM};  // received before the first run
  std::ostringstream progress;
  const auto out = run_sweep(o, real_engine(), fixture_code(), stop, progress);
  EXPECT_TRUE(out.interrupted);
  Db r = open_store_read_only(db);
  const auto last = r.rows("SELECT outcome, reason FROM executions ORDER BY id DESC LIMIT 1");
  EXPECT_EQ(sql_text(last.at(0)[0]), "interrupted");
  EXPECT_EQ(sql_text(last.at(0)[1]), "SIGTERM");
}
