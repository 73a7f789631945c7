// The runner loop, store, resume, verify and merge with the fake engine (no physics).
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>

#include "experiments/runner/merge.hpp"
#include "experiments/runner/runner.hpp"
#include "experiments/runner/store.hpp"
#include "experiments/runner/verify.hpp"
#include "fake_engine.hpp"
#include "runner_helpers.hpp"

using namespace hexclimb;
using namespace hexclimb::runner;
using namespace hexclimb::test;
namespace fs = std::filesystem;

TEST(Runner, ThreadCountDoesNotChangeRows) {
  TempDir d;
  const auto f = write_sweep(d.path, kBody);
  auto a = sweep(f, (d.path / "a.sqlite").string(), 1);
  auto b = sweep(f, (d.path / "b.sqlite").string(), 4);
  EXPECT_EQ(a.executed, 27u);
  EXPECT_EQ(b.executed, 27u);
  const auto da = dump((d.path / "a.sqlite").string());
  EXPECT_FALSE(da.empty());
  EXPECT_EQ(da, dump((d.path / "b.sqlite").string()));
}

TEST(Runner, ResumeSkipsStoredRunsAndShardsMergeToTheWhole) {
  TempDir d;
  const auto f = write_sweep(d.path, kBody);
  const auto whole = (d.path / "whole.sqlite").string(), part = (d.path / "part.sqlite").string();
  sweep(f, whole, 2);
  auto first = sweep(f, part, 2, test::fake_engine(), 10);
  EXPECT_EQ(first.executed, 10u);
  auto rest = sweep(f, part, 2);
  EXPECT_EQ(rest.skipped, 10u);
  EXPECT_EQ(rest.executed, 17u);
  EXPECT_EQ(dump(whole), dump(part));
  std::vector<std::string> shards;
  for (std::uint64_t k = 0; k < 4; ++k) {
    shards.push_back((d.path / ("s" + std::to_string(k) + ".sqlite")).string());
    sweep(f, shards.back(), 1, test::fake_engine(), std::nullopt, {k, 4});
  }
  const auto merged = (d.path / "merged.sqlite").string();
  auto m = merge_databases(merged, shards);
  EXPECT_EQ(m.runs_added, 27u);
  EXPECT_EQ(dump(whole), dump(merged));
}

TEST(Runner, ErrorsAreRecordedAbortedRunsRetried) {
  TempDir d;
  const auto f = write_sweep(d.path, std::string("[set]\n\"fake.mode\" = \"throw\"\n") + kBody);
  const auto db = (d.path / "e.sqlite").string();
  auto o = sweep(f, db, 2);
  EXPECT_GT(o.errors, 0u);
  {
    Db r = open_store_read_only(db);
    EXPECT_EQ(r.scalar_int("SELECT count(*) FROM runs WHERE status = 'error' AND failure_mode = 'error' AND "
                           "error LIKE 'fake failure at a = %'"), std::int64_t(o.errors));
  }
  EXPECT_EQ(sweep(f, db, 2).executed, 0u);  // errors are results: not retried

  const auto f2 = write_sweep(d.path, std::string("[set]\n\"fake.mode\" = \"abort\"\n") + kBody);
  const auto db2 = (d.path / "a.sqlite").string();
  auto a = sweep(f2, db2, 2);
  EXPECT_GT(a.aborted, 0u);
  auto again = sweep(f2, db2, 2);
  EXPECT_EQ(again.executed, a.aborted);  // aborted runs are redone on resume
}

TEST(Runner, RefusesChangedSweepOrCodeVersion) {
  TempDir d;
  const auto f = write_sweep(d.path, kBody);
  const auto db = (d.path / "r.sqlite").string();
  sweep(f, db, 1, test::fake_engine(), 3);
  std::ofstream(f, std::ios::app) << "# a comment changes the text\n";
  try {
    sweep(f, db, 1);
    FAIL() << "resume with a changed file was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("the sweep file changed"), std::string::npos) << e.what();
  }
  SweepOptions o;
  o.sweep_path = write_sweep(d.path, kBody);
  o.db_path = db;
  std::atomic<int> stop{0};
  std::ostringstream progress;
  CodeVersion other = test_code();
  other.source_sha256 = "0000000000000000";
  try {
    run_sweep(o, test::fake_engine(), other, stop, progress);
    FAIL() << "resume with another code version was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("the code version changed"), std::string::npos) << e.what();
  }
}

TEST(Runner, VerifyCatchesTamperingAndPassesOtherwise) {
  TempDir d;
  const auto f = write_sweep(d.path, kBody);
  const auto db = (d.path / "v.sqlite").string();
  sweep(f, db, 2);
  {
    Db r = open_store_read_only(db);
    auto keys = verifiable_keys(r, std::nullopt);
    auto ok = verify_runs(r, test::fake_engine(), test_code(), keys, 2, "");
    EXPECT_EQ(ok.checked, 27u);
    EXPECT_TRUE(ok.mismatches.empty()) << ok.mismatches[0].what;
  }
  {
    Db w(db, Db::Mode::ReadWrite);
    w.exec("UPDATE runs SET slip_total_m = slip_total_m + 1e-12 WHERE run_index = 4");
    w.exec("UPDATE torque_peaks SET peak_nm = 0 WHERE joint = 7 AND key = (SELECT key FROM runs WHERE run_index = 5)");
  }
  Db r = open_store_read_only(db);
  auto bad = verify_runs(r, test::fake_engine(), test_code(), verifiable_keys(r, std::nullopt), 1, "");
  ASSERT_EQ(bad.mismatches.size(), 2u);
  std::set<std::string> what{bad.mismatches[0].what, bad.mismatches[1].what};
  EXPECT_TRUE(what.count("slip_total_m"));
  EXPECT_TRUE(what.count("torque_peaks[joint 7].peak_nm"));
}

TEST(Runner, KillNineLeavesAConsistentResumableDatabase) {
  TempDir d;
  const auto f = write_sweep(d.path, kBody);
  const auto db = (d.path / "k.sqlite").string();
  Engine slow = test::fake_engine();
  auto fast_run = slow.run;
  slow.run = [fast_run](const RunRequest& r) {
    std::this_thread::sleep_for(std::chrono::milliseconds(40));
    return fast_run(r);
  };
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    // One thread: libgomp's thread pool of the parent does not survive fork().
    try { sweep(f, db, 1, slow); } catch (...) {}
    _exit(0);
  }
  for (int i = 0; i < 500; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    if (!fs::exists(db)) continue;
    Db r = open_store_read_only(db);
    if (r.scalar_int("SELECT count(*) FROM runs") >= 6) break;
  }
  kill(child, SIGKILL);
  int status = 0;
  waitpid(child, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the sweep finished before it was killed";
  {
    Db r = open_store_read_only(db);
    EXPECT_EQ(sql_text(r.rows("PRAGMA integrity_check")[0][0]), "ok");
    EXPECT_LT(r.scalar_int("SELECT count(*) FROM runs"), 27);
  }
  auto resumed = sweep(f, db, 2);
  EXPECT_EQ(resumed.skipped + resumed.executed, 27u);
  const auto ref = (d.path / "ref.sqlite").string();
  sweep(f, ref, 1);
  EXPECT_EQ(dump(ref), dump(db));
}

namespace {
// One sweep_params row as text: key|position|kind|unit|lo|hi|scale|doc.
std::vector<std::string> sweep_params_text(const std::string& path, std::int64_t sweep) {
  Db db = open_store_read_only(path);
  std::vector<std::string> out;
  for (const auto& r : db.rows("SELECT key, position, kind, unit, lo, hi, scale, doc FROM sweep_params WHERE sweep = ?1 "
                               "ORDER BY position",
                               {sweep})) {
    std::string s;
    for (const auto& v : r) s += (s.empty() ? "" : "|") + sql_text(v);
    out.push_back(s);
  }
  return out;
}
const char* kLogBody =
    "[grid]\n\"fake.b\" = { start = 0.01, stop = 1.0, count = 3, scale = \"log\" }\n\"fake.a\" = [0.5, 2.0]\n"
    "[sample]\nmethod = \"lhs\"\ncount = 2\n[sample.ranges]\n\"fake.c\" = { lo = 1.0, hi = 2.0 }\n";
Engine engine_with_c() {  // the fake engine plus a sampled key fake.c (unit "s", range [0.5, 5])
  Engine e = test::fake_engine();
  auto resolve = e.resolve;
  auto strip = [](std::vector<std::string> o) {
    o.erase(std::remove_if(o.begin(), o.end(), [](const std::string& s) { return s.rfind("fake.c=", 0) == 0; }), o.end());
    return o;
  };
  e.resolve = [resolve, strip](const std::string& s, const std::vector<std::string>& o) {
    auto rows = resolve(s, strip(o));
    std::string c = "1";
    for (const auto& x : o)
      if (x.rfind("fake.c=", 0) == 0) c = x.substr(7);
    rows.push_back({"fake.c", c, "s", "[0.5, 5]", "c"});
    return rows;
  };
  auto run = e.run;
  e.run = [run, strip](const RunRequest& r) {
    RunRequest q = r;
    q.overrides = strip(r.overrides);
    return run(q);
  };
  return e;
}
}  // namespace

TEST(SweepParams, UnitsRangesAndScalesAreStoredWithTheSweepAndMerged) {
  TempDir d;
  const auto f = write_sweep(d.path, kLogBody);
  const auto db = (d.path / "p.sqlite").string();
  const auto out = sweep(f, db, 2, engine_with_c());
  EXPECT_EQ(out.executed, 12u);
  const std::vector<std::string> want{"fake.b|0|grid-range|m|0.001|100.0|log|b", "fake.a|1|grid|-|0.0|10.0|linear|a",
                                      "fake.c|2|sample|s|0.5|5.0|linear|c"};
  EXPECT_EQ(sweep_params_text(db, out.sweep_id), want);
  {
    Db r = open_store_read_only(db);
    EXPECT_EQ(schema_version(r), kSchemaVersion);
    EXPECT_EQ(kSchemaVersion, 7);
    auto rows = load_sweep_params(r, out.sweep_id);
    ASSERT_TRUE(rows);
    ASSERT_EQ(rows->size(), 3u);
    EXPECT_EQ((*rows)[0].scale, "log");
    EXPECT_EQ(*(*rows)[0].lo, 0.001);
  }
  // Shards merged: the output carries the table (one set of rows for the merged sweep).
  std::vector<std::string> shards;
  for (std::uint64_t k = 0; k < 3; ++k) {
    shards.push_back((d.path / ("s" + std::to_string(k) + ".sqlite")).string());
    sweep(f, shards.back(), 1, engine_with_c(), std::nullopt, {k, 3});
  }
  const auto merged = (d.path / "m.sqlite").string();
  merge_databases(merged, shards);
  EXPECT_EQ(sweep_params_text(merged, 1), want);
  {
    Db m = open_store_read_only(merged);
    EXPECT_EQ(m.scalar_int("SELECT count(*) FROM sweep_params"), 3);
    EXPECT_EQ(m.scalar_int("SELECT count(*) FROM executions"), 3);
  }
  // Merging the same shards again adds nothing: no run, no parameter row, no execution row.
  const auto again = merge_databases(merged, shards);
  EXPECT_EQ(again.runs_added, 0u);
  EXPECT_EQ(again.duplicates, 12u);
  Db m = open_store_read_only(merged);
  EXPECT_EQ(m.scalar_int("SELECT count(*) FROM sweep_params"), 3);
  EXPECT_EQ(m.scalar_int("SELECT count(*) FROM executions"), 3);
  EXPECT_EQ(m.scalar_int("SELECT count(*) FROM runs"), 12);
}

TEST(SweepParams, RangeTextParsing) {
  EXPECT_EQ(parse_range_text("[0.5, 5]"), std::make_pair(0.5, 5.0));
  EXPECT_EQ(parse_range_text("[-1e+300, 1e+300]"), std::make_pair(-1e300, 1e300));
  EXPECT_FALSE(parse_range_text("ok|throw|abort"));
  EXPECT_FALSE(parse_range_text(""));
  EXPECT_FALSE(parse_range_text("[1, 2] extra"));
  // The parameter set's "unbounded" (±1e300) is stored as NULL.
  const auto spec = parse_sweep_text("name = \"n\"\nscenario = \"s\"\nseed = 1\n[grid]\n\"k\" = [1.0]\n", "n.toml");
  const auto rows = sweep_params_of(spec, {{"k", "1", "m", "[0, 1e+300]", "doc"}});
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].lo, 0.0);
  EXPECT_FALSE(rows[0].hi);
}

TEST(SweepParams, OlderDatabasesAreReadAsTheyAreAndANewerOneIsRefused) {
  TempDir d;
  const auto f = write_sweep(d.path, kBody);
  for (int old : {1, 2}) {
    SCOPED_TRACE("schema version " + std::to_string(old));
    const auto db = (d.path / ("old" + std::to_string(old) + ".sqlite")).string();
    sweep(f, db, 1, test::fake_engine(), 5);
    {  // what hexclimb of that schema version wrote: no stage_metrics (version 2), no sweep_params (1)
      Db w(db, Db::Mode::ReadWrite);
      w.exec("DROP VIEW stage_metrics");
      w.exec("ALTER TABLE runs ADD COLUMN stage_stance_slip_max_m_settle REAL");  // per-stage values were columns
      w.exec("UPDATE runs SET stage_stance_slip_max_m_settle = 0.25");
      if (old == 1) w.exec("DROP TABLE sweep_params");
      w.exec("PRAGMA user_version = " + std::to_string(old));
    }
    {
      Db r = open_store_read_only(db);  // still readable ...
      EXPECT_EQ(schema_version(r), old);
      EXPECT_EQ(bool(load_sweep_params(r, 1)), old == 2);  // ... version 1 without sweep_params
      const auto keys = verifiable_keys(r, std::nullopt);
      ASSERT_EQ(keys.size(), 5u);
      auto run = load_run(r, keys[0]);
      ASSERT_TRUE(run);
      EXPECT_TRUE(run->stage_metrics.empty());
      // verify compares what both layouts have, and says so
      auto v = verify_runs(r, test::fake_engine(), test_code(), keys, 1, "");
      EXPECT_EQ(v.checked, 5u);
      EXPECT_TRUE(v.mismatches.empty()) << v.mismatches[0].what;
      ASSERT_FALSE(v.notes.empty());
      EXPECT_NE(v.notes.back().find("schema version " + std::to_string(old)), std::string::npos) << v.notes.back();
    }
    // Writing into one migrates it (tests/runner/migration_test.cpp, with fixtures of every version).
  }
  const auto db = (d.path / "new.sqlite").string();
  sweep(f, db, 1, test::fake_engine(), 1);
  {
    Db w(db, Db::Mode::ReadWrite);
    w.exec("PRAGMA user_version = " + std::to_string(kSchemaVersion + 1));
  }
  for (int mode = 0; mode < 2; ++mode) {
    try {
      if (mode == 0) open_store_read_only(db);
      else open_store_for_writing(db);
      FAIL() << "a database of a newer schema version was accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("schema version " + std::to_string(kSchemaVersion + 1) +
                                             ", newer than this hexclimb reads (1 to " + std::to_string(kSchemaVersion) + ")"),
                std::string::npos)
          << e.what();
    }
  }
}

TEST(Merge, RefusesAnOutputHoldingTheSweepRunWithAnotherScenarioFile) {
  TempDir d1, d2;
  const auto f1 = write_sweep(d1.path, kBody), f2 = write_sweep(d2.path, kBody);  // same sweep text
  std::ofstream(d2.path / "scenario.toml") << "# another fake scenario\n";
  const auto a = (d1.path / "a.sqlite").string(), b = (d2.path / "b.sqlite").string();
  sweep(f1, a, 1, test::fake_engine(), 3);
  sweep(f2, b, 1, test::fake_engine(), 3);
  const auto out = (d1.path / "out.sqlite").string();
  merge_databases(out, {a});
  try {
    merge_databases(out, {b});
    FAIL() << "merged a shard run with another scenario file into " << out;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("from a different sweep file, scenario file or code version"),
              std::string::npos)
        << e.what();
  }
}
