// Schema migration (analysis/SCHEMA.md "Versions"): databases of every earlier schema version — the
// fixtures of versions 1 to 3 (tests/data/v1-v3: the runs of the version 4 fixtures in the tables
// those versions had), 4 (tests/data/v4, written by that code) and 6 (tests/data/v6, written by
// that code) — are migrated in place through the one chain, with a backup; a sweep resumes into
// them and merge merges them and their shards, without running or storing a stored run again.
// A resume whose run keys were computed otherwise maps the stored runs of the same parameters or is
// refused naming the change.  And the compact form's own guarantees: every stored run rebuilds its
// whole result, and the cheap check on open rejects a truncated file.  And the `executions` rows:
// one left 'running' is shown stale and closed by the next writer, an interrupted sweep's ends with
// the signal (disk full and a lost lock: tests/faults.test.sh).
#include <gtest/gtest.h>

#include <atomic>
#include <csignal>
#include <filesystem>
#include <fstream>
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

const fs::path kData = fs::path(HEXCLIMB_SOURCE_DIR) / "tests/data";
const fs::path kFixtures = kData / "v4";

// A fixture of one schema version: a database of two sweeps (6 of the 12 synthetic runs of its
// sweep file, 2 walks), a shard of the synthetic sweep (its odd runs), and the sweep file.
struct Fixture {
  int version;
  fs::path dir;
  std::string db, shard;
  fs::path sweep;  // the synthetic sweep file
};
const std::vector<Fixture>& fixtures() {
  static const std::vector<Fixture> f{
      {1, kData / "v1-v3", "v1.sqlite", "v1_shard.sqlite", kData / "v4/fixture_synthetic.toml"},
      {2, kData / "v1-v3", "v2.sqlite", "v2_shard.sqlite", kData / "v4/fixture_synthetic.toml"},
      {3, kData / "v1-v3", "v3.sqlite", "v3_shard.sqlite", kData / "v4/fixture_synthetic.toml"},
      {4, kData / "v4", "v4.sqlite", "v4_shard.sqlite", kData / "v4/fixture_synthetic.toml"},
      {6, kData / "v6", "v6.sqlite", "v6_shard.sqlite", kData / "v6/fixture_synthetic.toml"}};
  return f;
}
const Fixture& fixture(int version) {
  for (const auto& f : fixtures())
    if (f.version == version) return f;
  throw std::logic_error("no fixture of schema version " + std::to_string(version));
}

// The code version that wrote a fixture (its sweeps' code_version), so that its run keys are this build's.
CodeVersion fixture_code(const fs::path& db_path = kFixtures / "v4.sqlite") {
  Db db = open_store_read_only(db_path.string());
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
  if (schema_version(db) >= 3)
    s.stage_metrics = db.rows("SELECT key, stage_index, stage, metric, value FROM stage_metrics ORDER BY key, stage_index, metric");
  if (db.scalar_int("SELECT count(*) FROM sqlite_schema WHERE name = 'stage_statics'") > 0)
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

std::string copy_fixture(const TempDir& d, const fs::path& from) {
  const auto to = (d.path / from.filename()).string();
  fs::copy_file(from, to);
  return to;
}
std::string copy_fixture(const TempDir& d, const char* name) { return copy_fixture(d, kFixtures / name); }

SweepOutcome resume_sweep(const fs::path& sweep, const std::string& db, const CodeVersion& code, std::ostream& progress) {
  SweepOptions o;
  o.sweep_path = sweep.string();
  o.db_path = db;
  o.threads = 1;
  o.wall_limit_s = 0;
  std::atomic<int> stop{0};
  return run_sweep(o, real_engine(), code, stop, progress);
}
SweepOutcome resume_fixture_sweep(const std::string& db, const CodeVersion& code, std::ostream& progress) {
  return resume_sweep(kFixtures / "fixture_synthetic.toml", db, code, progress);
}

// Every column of every run by name (runs rebuilt by a migration have their columns in the fixed order).
std::map<std::string, std::map<std::string, std::string>> run_rows(const std::string& path) {
  std::map<std::string, std::map<std::string, std::string>> out;
  Db db = open_store_read_only(path);
  Stmt s = db.prepare("SELECT * FROM runs");
  while (s.step())
    for (int i = 0; i < s.columns(); ++i) out[s.column_str(0)][s.column_name(i)] = sql_text(s.column(i));
  return out;
}

class Migration : public ::testing::TestWithParam<int> {};

}  // namespace

TEST_P(Migration, ADatabaseIsMigratedInPlaceWithABackupAndReadsTheSame) {
  const Fixture& f = fixture(GetParam());
  TempDir d;
  const auto db = copy_fixture(d, f.dir / f.db);
  const Stored before = stored(db);
  // Versions 1 and 2 have no stage_metrics, version 3 no stage_statics: those of the same runs
  // in the version 4 fixture, from which the older ones were made.
  const Stored reference = f.version < 4 ? stored((kFixtures / "v4.sqlite").string()) : before;
  ASSERT_EQ(before.digest.size(), 8u);
  ASSERT_EQ(before.result.size(), 8u);
  ASSERT_FALSE(reference.stage_metrics.empty());
  ASSERT_FALSE(reference.stage_statics.empty());
  std::ostringstream notes;
  {
    Db w = open_store_for_writing(db, &notes);
    EXPECT_EQ(schema_version(w), kSchemaVersion);
  }
  const std::string v = std::to_string(f.version);
  EXPECT_NE(notes.str().find("migrated from schema version " + v + " to " + std::to_string(kSchemaVersion)), std::string::npos)
      << notes.str();
  EXPECT_NE(notes.str().find(db + ".v" + v + ".bak"), std::string::npos) << notes.str();
  {
    Db backup = open_store_read_only(db + ".v" + v + ".bak");  // the old file, as it was
    EXPECT_EQ(schema_version(backup), f.version);
    EXPECT_EQ(backup.scalar_int("SELECT count(*) FROM runs"), 8);
  }
  const Stored after = stored(db);
  EXPECT_EQ(after.digest, before.digest);
  EXPECT_EQ(after.result, before.result);  // every run's whole result, rebuilt from the compact form
  for (const auto& [key, text] : after.result) EXPECT_EQ(sha1_hex(text), after.digest.at(key)) << key;
  expect_same_rows(reference.stage_metrics, after.stage_metrics, "stage_metrics");
  expect_same_rows(reference.stage_statics, after.stage_statics, "stage_statics");
  Db r = open_store_read_only(db);
  EXPECT_EQ(r.scalar_int("SELECT count(*) FROM sqlite_schema WHERE type = 'view' AND name IN ('stage_metrics', 'stage_statics')"), 2);
  // `runs` rebuilt with the fixed list, the metric columns (runs.design among them), then the
  // sweeps' p_* columns, as a database created by this version; its indexes kept; no designs.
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
  // The per-stage values are REALs in rows of stage_values; the results keep placeholders for them.
  EXPECT_GT(r.scalar_int("SELECT count(*) FROM stage_values"), 0);
  EXPECT_EQ(r.scalar_int("SELECT count(*) FROM runs WHERE manoeuvre = 'walk' AND result_json LIKE '%\"@stage\"%'"), 2);
  if (f.version < 4) {
    // The same runs, column for column, as the version 4 fixture migrated: the columns versions 1 to
    // 3 lacked (collision_checks, static_reason, …) filled from the stored results.
    TempDir d4;
    const auto v4 = copy_fixture(d4, "v4.sqlite");
    { Db w = open_store_for_writing(v4); }
    EXPECT_EQ(run_rows(db), run_rows(v4));
  }
}

TEST_P(Migration, ASweepResumesIntoAMigratedDatabaseRunningOnlyTheMissingRuns) {
  const Fixture& f = fixture(GetParam());
  TempDir d;
  const auto db = copy_fixture(d, f.dir / f.db);
  const Stored before = stored(db);
  std::ostringstream progress;
  const auto out = resume_sweep(f.sweep, db, fixture_code(f.dir / f.db), progress);
  EXPECT_NE(progress.str().find("migrated from schema version " + std::to_string(f.version)), std::string::npos)
      << progress.str();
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
  const auto out2 = resume_sweep(f.sweep, db, fixture_code(f.dir / f.db), again);
  EXPECT_EQ(out2.executed, 0u);
  EXPECT_EQ(out2.skipped, 12u);
}

TEST_P(Migration, MergeMigratesItsOutputAndMergesAShardOfTheVersion) {
  const Fixture& f = fixture(GetParam());
  TempDir d;
  const auto out = copy_fixture(d, f.dir / f.db);
  const auto shard = copy_fixture(d, f.dir / f.shard);
  const Stored shard_before = stored(shard);
  std::ostringstream notes;
  const auto res = merge_databases(out, {shard}, notes);
  EXPECT_EQ(res.runs_added, 3u);   // runs 7, 9, 11 (1, 3, 5 are stored)
  EXPECT_EQ(res.duplicates, 3u);
  EXPECT_EQ(res.digest_conflicts, 0u);
  const std::string v = std::to_string(f.version);
  EXPECT_NE(notes.str().find("is of schema version " + v + ": merged from a copy migrated to"), std::string::npos)
      << notes.str();
  {
    Db s = open_store_read_only(shard);  // the shard is left as it is
    EXPECT_EQ(schema_version(s), f.version);
  }
  const Stored merged = stored(out);
  EXPECT_EQ(merged.digest.size(), 11u);
  for (const auto& [key, text] : shard_before.result) {
    ASSERT_TRUE(merged.result.count(key)) << key;
    EXPECT_EQ(merged.result.at(key), text) << key;
  }
  EXPECT_FALSE(fs::exists(out + ".shard-v" + v + ".tmp"));
}

INSTANTIATE_TEST_SUITE_P(EverySchemaVersion, Migration, ::testing::Values(1, 2, 3, 4, 6),
                         [](const ::testing::TestParamInfo<int>& i) { return "v" + std::to_string(i.param); });

TEST(MigrationKeys, AResumeWhoseRunKeysChangedIsRefusedNamingTheChange) {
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

namespace {
// A database whose runs an older hexclimb keyed (the same code version id): it computed the points
// of { start = 0.3, stop = 1.2, count = 4 } as 0.3 + i (1.2 - 0.3) / 3 without rounding them to
// decimals (0.8999999999999999, not 0.9: before grid_decimal(), experiments/runner/sweep_spec.cpp).
// Made by sweeping those values as a list, then storing the range's text as the sweep's.
std::string with_old_grid_keys(const TempDir& d, const std::string& range) {
  const std::string db = (d.path / "old.sqlite").string();
  const auto list = test::write_sweep(d.path, "[grid]\n\"fake.a\" = [0.3, 0.6, 0.8999999999999999, 1.2]\n\"fake.b\" = [0.5]\n");
  EXPECT_EQ(test::sweep(list, db, 1).executed, 4u);
  const std::string text = "name = \"fake\"\nscenario = \"scenario.toml\"\nseed = 5\n[grid]\n\"fake.a\" = " + range +
                           "\n\"fake.b\" = [0.5]\n";
  std::ofstream(d.path / "sweep.toml") << text;
  Db w(db, Db::Mode::ReadWrite);
  w.rows("UPDATE sweeps SET sweep_text = ?1, sweep_hash = ?2", {text, sha1_hex(text)});
  return db;
}
}  // namespace

TEST(MigrationKeys, AResumeMapsAStoredRunKeyedOtherwiseToItsPointOfTheSameParameters) {
  TempDir d;
  const auto db = with_old_grid_keys(d, "{ start = 0.3, stop = 1.2, count = 4 }");
  const auto before = stored(db);
  SweepOptions o;
  o.sweep_path = (d.path / "sweep.toml").string();
  o.db_path = db;
  o.wall_limit_s = 0;
  std::atomic<int> stop{0};
  std::ostringstream progress;
  const auto out = run_sweep(o, test::fake_engine(), test::test_code(), stop, progress);
  EXPECT_EQ(out.planned, 4u);
  EXPECT_EQ(out.skipped, 4u);   // the point 0.9 is the stored 0.8999999999999999: not run again ...
  EXPECT_EQ(out.executed, 0u);
  EXPECT_NE(progress.str().find("sweep fake: 1 stored run(s) were keyed otherwise (the run keys changed"), std::string::npos)
      << progress.str();
  EXPECT_NE(progress.str().find("run 2 (point 2, replicate 0) is stored as key"), std::string::npos) << progress.str();
  EXPECT_NE(progress.str().find("(fake.a 0.8999999999999999 stored, 0.9 now)"), std::string::npos) << progress.str();
  Db r = open_store_read_only(db);
  EXPECT_EQ(r.scalar_int("SELECT count(*) FROM runs"), 4);  // ... nor stored twice
  EXPECT_EQ(r.scalar_int("SELECT count(*) FROM sweep_runs WHERE sweep = 1"), 4);
  EXPECT_EQ(stored(db).digest, before.digest);  // under their keys, as they were
}

TEST(MigrationKeys, AResumeWhoseStoredRunsHaveOtherParametersIsRefusedNamingThem) {
  TempDir d;
  const auto db = with_old_grid_keys(d, "{ start = 0.3, stop = 1.5, count = 4 }");  // 0.3, 0.7, 1.1, 1.5
  SweepOptions o;
  o.sweep_path = (d.path / "sweep.toml").string();
  o.db_path = db;
  o.wall_limit_s = 0;
  std::atomic<int> stop{0};
  std::ostringstream progress;
  try {
    run_sweep(o, test::fake_engine(), test::test_code(), stop, progress);
    FAIL() << "a resume whose stored runs have other parameters was accepted";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("refusing to resume sweep 'fake' (id 1, created "), std::string::npos) << what;
    EXPECT_NE(what.find("the run keys changed: 3 stored run(s) were keyed otherwise"), std::string::npos) << what;
    EXPECT_NE(what.find("run 1 (point 1, replicate 0) is stored as key"), std::string::npos) << what;
    EXPECT_NE(what.find(": fake.a 0.6 stored, 0.7 now"), std::string::npos) << what;
    EXPECT_NE(what.find("pass --force-new"), std::string::npos) << what;
  }
  Db r = open_store_read_only(db);
  EXPECT_EQ(r.scalar_int("SELECT count(*) FROM runs"), 4);  // nothing run, nothing stored twice
}

TEST(MigrationKeys, MergeTakesAShardsRunKeyedOtherwiseForTheStoredOneOfTheSameParameters) {
  TempDir d;
  const auto db = with_old_grid_keys(d, "{ start = 0.3, stop = 1.2, count = 4 }");
  const auto shard = (d.path / "shard.sqlite").string();
  EXPECT_EQ(test::sweep((d.path / "sweep.toml").string(), shard, 1).executed, 4u);  // 0.9 keyed as this hexclimb keys it
  std::ostringstream notes;
  const auto res = merge_databases(db, {shard}, notes);
  EXPECT_EQ(res.runs_added, 0u);
  EXPECT_EQ(res.duplicates, 4u);  // 3 of the same key, and 0.9 the stored 0.8999999999999999
  EXPECT_NE(notes.str().find(": 1 run(s) keyed otherwise (the run keys changed"), std::string::npos) << notes.str();
  EXPECT_NE(notes.str().find("(fake.a 0.8999999999999999 in " + db + ", 0.9 in the shard)"), std::string::npos) << notes.str();
  Db r = open_store_read_only(db);
  EXPECT_EQ(r.scalar_int("SELECT count(*) FROM runs"), 4);  // not stored twice
  EXPECT_EQ(r.scalar_int("SELECT count(*) FROM sweep_runs"), 4);
}

TEST(MigrationKeys, MergeRefusesAShardWhoseRunsKeyedOtherwiseHaveOtherParameters) {
  TempDir d;
  const auto db = with_old_grid_keys(d, "{ start = 0.3, stop = 1.5, count = 4 }");
  const auto shard = (d.path / "shard.sqlite").string();
  test::sweep((d.path / "sweep.toml").string(), shard, 1);
  std::ostringstream notes;
  try {
    merge_databases(db, {shard}, notes);
    FAIL() << "a shard whose runs take stored places with other parameters was merged";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("merge: " + shard + ": the run keys changed: 3 of its runs take places of the sweep that " + db),
              std::string::npos) << what;
    EXPECT_NE(what.find(": fake.a 0.6 in " + db + ", 0.7 in the shard"), std::string::npos) << what;
    EXPECT_NE(what.find("nothing of this shard was merged"), std::string::npos) << what;
  }
  Db r = open_store_read_only(db);
  EXPECT_EQ(r.scalar_int("SELECT count(*) FROM runs"), 4);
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

TEST(CompactStorage, PerStageValuesAreRowsOfRealsAndOneARealDoesNotGiveBackStaysInTheResult) {
  TempDir d;
  Db db = open_store_for_writing((d.path / "c.sqlite").string());
  PartsWriter parts(db);
  auto write = [&](const std::string& key, const RunJson& r) {
    std::vector<StageMetricRow> leaves;
    std::vector<std::string> violations;
    stage_metric_leaves(r, leaves, violations);
    EXPECT_TRUE(violations.empty());
    return parts.write(key, 1, r, r.dump(), leaves, stage_static_rows(r));
  };
  // 40 stages: two rows of stage_values (32 values, then 8).
  RunJson reals = RunJson::parse(R"({"params": {"a": 1.5}, "stage_stance_slip_max_m": {}})");
  for (int i = 0; i < 40; ++i) reals["stage_stance_slip_max_m"]["s" + std::to_string(i)] = i == 3 ? 0.0 : 0.001 * i + 1e-17 * i;
  const std::string compact = write("k1", reals);
  EXPECT_EQ(compact.find("0.001"), std::string::npos) << compact;  // the values are in the rows, not the text
  EXPECT_EQ(full_result(db, "k1", compact).dump(), reals.dump());
  EXPECT_EQ(db.scalar_int("SELECT count(*) FROM stage_values WHERE key = 'k1'"), 2);
  EXPECT_EQ(db.scalar_int("SELECT count(*) FROM stage_metrics WHERE key = 'k1' AND typeof(value) = 'real'"), 40);
  EXPECT_EQ(sql_text(db.rows("SELECT value FROM stage_metrics WHERE key = 'k1' AND stage = 's39'")[0][0]),
            sql_text(reals["stage_stance_slip_max_m"]["s39"].get<double>()));
  // An integer and -0.0 do not come back from a REAL as they were: the per-stage keys stay in the
  // text (its parameters still stored apart), the rows serve the view.
  RunJson odd = RunJson::parse(R"({"params": {"a": 1.5}, "stage_stance_slip_max_m": {"settle": 2, "hold": -0.0}})");
  const std::string kept = write("k2", odd);
  EXPECT_NE(kept.find(R"("stage_stance_slip_max_m":{"settle":2,"hold":-0.0})"), std::string::npos) << kept;
  EXPECT_NE(kept.find(R"("params":"@params")"), std::string::npos) << kept;
  EXPECT_EQ(full_result(db, "k2", kept).dump(), odd.dump());
  EXPECT_EQ(db.scalar_int("SELECT count(*) FROM stage_metrics WHERE key = 'k2'"), 2);
}

TEST(CompactStorage, Migrating6To7PutsAValueARealDoesNotGiveBackIntoItsResult) {
  TempDir d;
  const auto db = copy_fixture(d, fixture(6).dir / fixture(6).db);
  {  // a walk whose first per-stage value is the integer 2 (version 6 kept it as JSON text)
    Db w(db, Db::Mode::ReadWrite);
    w.exec("UPDATE run_parts SET stage_values = json_set(stage_values, '$[0]', 2) WHERE key = (SELECT min(key) FROM "
           "run_parts WHERE stage_values IS NOT NULL)");
  }
  const Stored before = stored(db);
  { Db w = open_store_for_writing(db); }
  const Stored after = stored(db);
  EXPECT_EQ(after.result, before.result);
  Db r = open_store_read_only(db);
  EXPECT_EQ(r.scalar_int("SELECT count(*) FROM runs WHERE manoeuvre = 'walk' AND result_json LIKE '%\"@stage\"%'"), 1);
  EXPECT_EQ(r.scalar_int("SELECT count(*) FROM stage_metrics m JOIN runs r USING (key) WHERE r.manoeuvre = 'walk'"),
            std::int64_t(before.stage_metrics.size()));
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
