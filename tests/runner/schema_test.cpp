// The result schema does not depend on the order in which runs finish: the columns
// of `runs` are a fixed list (experiments/runner/columns.hpp), the same for -j 1,
// -j 2 and merged shards, whichever run happens to be committed first.
#include <chrono>
#include <fstream>
#include <functional>
#include <set>
#include <thread>

#include <gtest/gtest.h>

#include "experiments/runner/merge.hpp"
#include "experiments/runner/plan.hpp"
#include "experiments/runner/sweep_spec.hpp"
#include "experiments/runner/verify.hpp"
#include "runner_helpers.hpp"

using namespace hexclimb;
using namespace hexclimb::runner;
using namespace hexclimb::test;

namespace {

// PRAGMA table_info(runs), one "cid|name|type|notnull|default|pk" line per column.
std::string table_info(const std::string& path, const std::string& table = "runs") {
  Db db = open_store_read_only(path);
  std::string out;
  for (const auto& row : db.rows("PRAGMA table_info(" + table + ")")) {
    std::string line;
    for (const auto& v : row) line += (line.empty() ? "" : "|") + sql_text(v);
    out += line + "\n";
  }
  return out;
}

// The fake engine, with canonical run 0 held back so that on two threads other runs are
// committed before it: the order of completion then differs from -j 1.
Engine run_zero_last(const std::string& sweep_file) {
  const SweepSpec spec = load_sweep_file(sweep_file);
  const std::uint64_t seed0 = plan_run(spec, unit_samples_of(spec), 0).seed;
  Engine e = fake_engine();
  auto run = e.run;
  e.run = [run, seed0](const RunRequest& r) {
    if (r.seed == seed0) std::this_thread::sleep_for(std::chrono::milliseconds(150));
    return run(r);
  };
  return e;
}

struct OrderCase {
  const char* name;
  const char* body;
  const char* first_status;  // of canonical run 0
  int first_success;
};
// Run 0 throws (an error: no metrics at all), run 1 succeeds.
const OrderCase kErrorFirst{"error_first",
                            "[set]\n\"fake.mode\" = \"throw\"\n[grid]\n\"fake.b\" = [1.0, 8.0]\n\"fake.a\" = [2.0, 0.25]\n",
                            "error", 0};
// Run 0 fails (no body_final/tracking, two stages), run 1 succeeds.
const OrderCase kFailureFirst{"failure_first", "[grid]\n\"fake.b\" = [1.0, 8.0]\n\"fake.a\" = [2.0, 0.25]\n", "done", 0};
// Run 0 succeeds (every metric), run 1 fails.
const OrderCase kSuccessFirst{"success_first", "[grid]\n\"fake.a\" = [0.25, 2.0]\n\"fake.b\" = [1.0, 8.0]\n", "done", 1};

void expect_order_independent(const OrderCase& c) {
  SCOPED_TRACE(c.name);
  TempDir d;
  const auto f = write_sweep(d.path, c.body);
  const auto j1 = (d.path / "j1.sqlite").string(), j2 = (d.path / "j2.sqlite").string();
  EXPECT_EQ(sweep(f, j1, 1).executed, 4u);
  EXPECT_EQ(sweep(f, j2, 2, run_zero_last(f)).executed, 4u);
  {
    Db db = open_store_read_only(j1);
    auto rows = db.rows("SELECT status, success FROM runs WHERE run_index = 0");
    ASSERT_EQ(rows.size(), 1u);
    EXPECT_EQ(sql_text(rows[0][0]), c.first_status);
    EXPECT_EQ(sql_text(rows[0][1]), std::to_string(c.first_success));
    // On two threads run 0 was committed last (else this case tests nothing).
    Db db2 = open_store_read_only(j2);
    EXPECT_EQ(db2.scalar_int("SELECT run_index FROM runs ORDER BY rowid DESC LIMIT 1"), 0);
  }
  const auto info = table_info(j1);
  EXPECT_EQ(info, table_info(j2));
  EXPECT_EQ(dump(j1), dump(j2));

  // Shards, merged with the shard that holds run 0 last.
  std::vector<std::string> shards;
  for (std::uint64_t k = 0; k < 2; ++k) {
    shards.push_back((d.path / ("s" + std::to_string(k) + ".sqlite")).string());
    sweep(f, shards.back(), 1, fake_engine(), std::nullopt, {k, 2});
  }
  const auto merged = (d.path / "merged.sqlite").string();
  EXPECT_EQ(merge_databases(merged, {shards[1], shards[0]}).runs_added, 4u);
  EXPECT_EQ(info, table_info(merged));
  EXPECT_EQ(dump(j1), dump(merged));
  for (const auto& s : shards) EXPECT_EQ(info, table_info(s));
}

}  // namespace

TEST(Schema, RunsColumnsDoNotDependOnCompletionOrderWhenRunZeroIsAnError) { expect_order_independent(kErrorFirst); }
TEST(Schema, RunsColumnsDoNotDependOnCompletionOrderWhenRunZeroFails) { expect_order_independent(kFailureFirst); }
TEST(Schema, RunsColumnsDoNotDependOnCompletionOrderWhenRunZeroSucceeds) { expect_order_independent(kSuccessFirst); }

namespace {
std::vector<std::string> column_names(Db& db, const std::string& table = "runs") {
  std::vector<std::string> out;
  for (const auto& row : db.rows("SELECT name FROM pragma_table_info('" + table + "') ORDER BY cid")) out.push_back(sql_text(row[0]));
  return out;
}
}  // namespace

TEST(Schema, TheColumnsAreTheFixedListThenTheSweepsParametersSorted) {
  std::vector<std::string> listed;
  std::set<std::string> pointers;
  for (const auto* list : {&fixed_columns(), &metric_columns()})
    for (const auto& c : *list) {
      listed.push_back(c.name);
      EXPECT_TRUE(c.type == "INTEGER" || c.type == "REAL" || c.type == "TEXT") << c.name << ": " << c.type;
      EXPECT_NE(c.name.rfind("p_", 0), 0u) << c.name << ": p_ is the prefix of varied parameters";
      EXPECT_NE(c.name.rfind("stage_", 0), 0u) << c.name << ": per-stage values are rows of stage_metrics";
      if (list == &metric_columns()) {
        EXPECT_TRUE(pointers.insert(c.json).second) << c.json;
        EXPECT_EQ(c.json[0], '/') << c.name;
        EXPECT_EQ(metric_column_at(c.json), int(&c - metric_columns().data()));
      }
    }
  EXPECT_EQ(std::set<std::string>(listed.begin(), listed.end()).size(), listed.size()) << "a column is listed twice";

  TempDir d;
  const auto f = write_sweep(d.path, "[grid]\n\"fake.b\" = [1.0, 8.0]\n[sample]\nmethod = \"random\"\ncount = 2\n"
                                     "[sample.ranges]\n\"fake.a\" = { lo = 0.1, hi = 2.0 }\n");
  const auto path = (d.path / "c.sqlite").string();
  {
    Db fresh = open_store_for_writing(path);  // before any sweep: the fixed list
    EXPECT_EQ(column_names(fresh), listed);
  }
  sweep(f, path, 2);
  Db db = open_store_read_only(path);
  auto want = listed;
  want.push_back("p_fake_a");  // sorted, although fake.b is varied first
  want.push_back("p_fake_b");
  EXPECT_EQ(column_names(db), want);
  EXPECT_EQ(sql_text(db.rows("SELECT type FROM pragma_table_info('runs') WHERE name = 'p_fake_a'")[0][0]), "REAL");
  EXPECT_EQ(column_names(db, "stage_metrics"), (std::vector<std::string>{"key", "stage_index", "stage", "metric", "value"}));
  EXPECT_EQ(db.scalar_int("SELECT count(*) FROM sqlite_schema WHERE type = 'index' AND name = 'runs_by_p_fake_a'"), 1);

  // Two varied keys for one column name are refused before anything runs.
  const auto g = write_sweep(d.path, "[grid]\n\"fake.a\" = [1.0]\n[sample]\nmethod = \"random\"\ncount = 1\n"
                                     "[sample.ranges]\n\"fake_a\" = { lo = 0.1, hi = 2.0 }\n");
  EXPECT_THROW(param_columns(load_sweep_file(g)), InputError);
}

TEST(Schema, TheListIsTheOneDocumentedInSchemaMd) {
  // analysis/SCHEMA.md, section `runs`: the first cell of each table row names its
  // column(s) in backquotes, in table order.
  std::ifstream in("analysis/SCHEMA.md");
  ASSERT_TRUE(in) << "run from the source root (ctest does)";
  std::string line;
  bool in_runs = false;
  std::vector<std::string> documented;
  while (std::getline(in, line)) {
    if (line.rfind("## ", 0) == 0) in_runs = line.find("`runs`") != std::string::npos;
    if (!in_runs || line.rfind("| `", 0) != 0) continue;
    const std::string cell = line.substr(1, line.find('|', 1) - 1);
    for (std::size_t at = cell.find('`'); at != std::string::npos; at = cell.find('`', cell.find('`', at + 1) + 1))
      documented.push_back(cell.substr(at + 1, cell.find('`', at + 1) - at - 1));
  }
  std::vector<std::string> listed;
  for (const auto* list : {&fixed_columns(), &metric_columns()})
    for (const auto& c : *list) listed.push_back(c.name);
  EXPECT_EQ(documented, listed);
}

TEST(Schema, PerStageValuesAreRowsOfStageMetrics) {
  TempDir d;
  const auto f = write_sweep(d.path, kFailureFirst.body);
  const auto path = (d.path / "s.sqlite").string();
  sweep(f, path, 2);
  Db db = open_store_read_only(path);
  for (const auto& c : column_names(db)) EXPECT_NE(c.rfind("stage_", 0), 0u) << c;
  // Run 0 failed in stage.1: two stages, no final pose; run 1 succeeded: four stages.
  auto rows_of = [&](int run_index) {
    // Each row's value is the one in the run's whole result (result_json with its parts put back).
    const std::string key = sql_text(db.rows("SELECT key FROM runs WHERE run_index = ?1", {std::int64_t(run_index)}).at(0)[0]);
    const RunJson result = RunJson::parse(std::get<std::string>(load_run(db, key)->columns.at("result_json")));
    std::vector<std::string> out;
    for (const auto& r : db.rows("SELECT stage_index, stage, metric, value FROM stage_metrics WHERE key = ?1 "
                                 "ORDER BY stage_index, metric",
                                 {key})) {
      const std::string stage = sql_text(r[1]), metric = sql_text(r[2]);
      const RunJson& v = metric == "stance_slip_max_m" ? result["stage_stance_slip_max_m"][stage]
                                                       : result["stage_torque_peak_norm"][stage][metric.substr(17)];
      out.push_back(sql_text(r[0]) + " " + stage + " " + metric + " " +
                    (v.is_number() && same_value(r[3], v.get<double>()) ? "1" : "0"));
    }
    return out;
  };
  auto expected = [](const std::vector<std::string>& stages) {
    std::vector<std::string> out;
    for (std::size_t i = 0; i < stages.size(); ++i)
      for (const char* m : {"stance_slip_max_m", "torque_peak_norm_alpha", "torque_peak_norm_beta", "torque_peak_norm_gamma"})
        out.push_back(std::to_string(i) + " " + stages[i] + " " + m + " 1");  // 1: equals the value in result_json
    return out;
  };
  EXPECT_EQ(rows_of(0), expected({"settle", "stage.1"}));
  EXPECT_EQ(rows_of(1), expected({"settle", "stage.1", "stage.2", "hold"}));
  EXPECT_EQ(sql_text(db.rows("SELECT body_final_x FROM runs WHERE run_index = 0")[0][0]), "NULL");
  EXPECT_EQ(sql_text(db.rows("SELECT body_final_x FROM runs WHERE run_index = 1")[0][0]), "0.25");
  EXPECT_EQ(sql_text(db.rows("SELECT ledge_variant FROM runs WHERE run_index = 1")[0][0]), "NULL");

  // verify compares them.
  {
    const auto keys = verifiable_keys(db, std::nullopt);
    EXPECT_TRUE(verify_runs(db, fake_engine(), test_code(), keys, 1, "").mismatches.empty());
    const auto copy = (d.path / "tampered.sqlite").string();
    db.exec("VACUUM INTO '" + copy + "'");
    {
      Db w(copy, Db::Mode::ReadWrite);
      // The value is stored once (table stage_values, the view's and the result's): its result changes too.
      for (const auto& r : w.rows("SELECT layout, pos FROM stage_layout_rows WHERE stage = 'stage.2' AND "
                                  "metric = 'torque_peak_norm_beta'")) {
        const auto pos = std::get<std::int64_t>(r[1]);
        const std::string v = "v" + std::to_string(pos % kStageChunk);
        w.exec("UPDATE stage_values SET " + v + " = " + v + " + 1e-9 WHERE chunk = " + std::to_string(pos / kStageChunk) +
               " AND key IN (SELECT key FROM run_parts WHERE stage_layout = " + sql_text(r[0]) + ")");
      }
    }
    Db t = open_store_read_only(copy);
    const auto bad = verify_runs(t, fake_engine(), test_code(), keys, 1, "");
    std::set<std::string> what;
    for (const auto& m : bad.mismatches) what.insert(m.what);
    EXPECT_TRUE(what.count("stage_metrics[2 stage.2 torque_peak_norm_beta]")) << bad.mismatches.size();
    EXPECT_TRUE(what.count("digest (of stored result_json)")) << bad.mismatches.size();
  }
}

TEST(Schema, StageMetricsAreReplacedWithTheirRunOnResumeRetryAndMerge) {
  TempDir d;
  // fake.mode = abort: runs with a > 0.5 are stored as aborted (with their stage rows) and redone on resume.
  const auto f = write_sweep(d.path, std::string("[set]\n\"fake.mode\" = \"abort\"\n") + kBody);
  const auto path = (d.path / "a.sqlite").string();
  const auto first = sweep(f, path, 2);
  ASSERT_GT(first.aborted, 0u);
  auto count = [&](const std::string& p) {
    Db db = open_store_read_only(p);
    return db.scalar_int("SELECT count(*) FROM stage_metrics");
  };
  const auto rows = count(path);
  EXPECT_GT(rows, 0);
  const auto again = sweep(f, path, 2);  // the aborted runs again: their rows replaced, not added
  EXPECT_EQ(again.executed, first.aborted);
  EXPECT_EQ(count(path), rows);
  {
    Db db = open_store_read_only(path);
    EXPECT_EQ(db.scalar_int("SELECT count(*) FROM stage_metrics WHERE key NOT IN (SELECT key FROM runs)"), 0);
  }
  // Merged twice into one output, and over a shard holding the same runs: the same rows.
  const auto merged = (d.path / "m.sqlite").string();
  merge_databases(merged, {path});
  merge_databases(merged, {path});
  EXPECT_EQ(count(merged), rows);
  EXPECT_EQ(dump(path), dump(merged));

  // An error retried (--retry-errors) by a run that now succeeds gets the success's rows.
  const auto e = write_sweep(d.path, "[grid]\n\"fake.a\" = [2.0, 0.25]\n");
  const auto epath = (d.path / "e.sqlite").string();
  Engine failing = fake_engine();
  failing.run = [](const RunRequest&) -> RunJson { throw std::runtime_error("transient"); };
  EXPECT_EQ(sweep(e, epath, 1, failing).errors, 2u);
  EXPECT_EQ(count(epath), 0);
  SweepOptions o;
  o.sweep_path = e;
  o.db_path = epath;
  o.retry_errors = true;
  o.wall_limit_s = 0;
  std::atomic<int> stop{0};
  std::ostringstream progress;
  EXPECT_EQ(run_sweep(o, fake_engine(), test_code(), stop, progress).executed, 2u);
  EXPECT_EQ(count(epath), 8 + 16);  // a = 2 fails (2 stages), a = 0.25 succeeds (4 stages), 4 metrics each
  const auto ref = (d.path / "ref.sqlite").string();
  sweep(e, ref, 1);
  EXPECT_EQ(dump(ref), dump(epath));
}

TEST(Schema, AResultValueOutsideTheListStopsTheSweepBeforeItIsWritten) {
  struct Case {
    const char* what;
    std::function<void(RunJson&)> edit;
    const char* message;
  };
  const std::vector<Case> cases{
      {"a new metric", [](RunJson& r) { r["surprise_m"] = 1.0; },
       "result value at /surprise_m (a real) has no column in table runs: add it to metric_columns() in "
       "experiments/runner/columns.cpp"},
      {"a new member of a metric group", [](RunJson& r) { r["slip"]["median_m"] = 0.5; }, "/slip/median_m"},
      {"a wrong type", [](RunJson& r) { r["slip"]["events"] = 1.5; },
       "result value at /slip/events is a real, but column slip_events is INTEGER"},
      {"text per stage", [](RunJson& r) { r["stage_note"] = {{"settle", "fine"}}; },
       "per-stage result value at /stage_note/settle is a string"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.what);
    TempDir d;
    const auto f = write_sweep(d.path, kBody);
    const auto path = (d.path / "x.sqlite").string();
    Engine e = fake_engine();
    auto run = e.run;
    auto edit = c.edit;
    e.run = [run, edit](const RunRequest& r) {
      RunJson j = run(r);
      edit(j);
      return j;
    };
    try {
      sweep(f, path, 2, e);
      ADD_FAILURE() << "the sweep stored a result the schema has no place for";
    } catch (const std::logic_error& ex) {
      EXPECT_NE(std::string(ex.what()).find(c.message), std::string::npos) << ex.what();
    }
    Db db = open_store_read_only(path);
    EXPECT_EQ(db.scalar_int("SELECT count(*) FROM runs"), 0);
    EXPECT_EQ(column_names(db).size(), fixed_columns().size() + metric_columns().size() + 2);  // no column added
  }
}

TEST(Schema, TheRealResultsFitTheList) {
  const Engine engine = real_engine();
  const std::vector<std::pair<const char*, std::vector<std::string>>> cases = {
      {"configs/scenarios/walk.toml", {}},
      {"configs/scenarios/pole_climb.toml", {"pole.start=\"pole\"", "pole.until=\"cycles\"", "pole.cycles=1"}},
      {"configs/scenarios/pole_ledge.toml", {}}};
  for (const auto& [scenario, overrides] : cases) {
    SCOPED_TRACE(scenario);
    PlannedRun run;
    run.key = "k";
    run.overrides = overrides;
    const RunRecord rec = execute_run(engine, scenario, scenario, run, 0);
    ASSERT_EQ(rec.status, RunStatus::Done);
    EXPECT_TRUE(rec.schema_violations.empty()) << rec.schema_violations[0];
    // Every metric column is filled; the ledge facts only by a ledge manoeuvre.
    const bool ledge = std::string(scenario).find("ledge") != std::string::npos;
    // runs.design: only a run of a designed geometry (design.digest set).
    const std::set<std::string> later = ledge ? std::set<std::string>{"design"}
                                              : std::set<std::string>{"ledge_delta_a", "ledge_variant", "design"};
    std::set<std::string> filled;
    for (const auto& c : rec.columns)
      if (c.value.index() != 0) filled.insert(c.name);
    for (const auto& c : metric_columns()) EXPECT_EQ(filled.count(c.name), later.count(c.name) ? 0u : 1u) << c.name;
    ASSERT_FALSE(rec.stage_metrics.empty());
    EXPECT_EQ(rec.stage_metrics[0].stage, "settle");
    EXPECT_EQ(rec.stage_metrics[0].stage_index, 0);
    std::set<std::string> metrics;
    for (const auto& m : rec.stage_metrics) metrics.insert(m.metric);
    EXPECT_EQ(metrics, (std::set<std::string>{"stance_slip_max_m", "torque_peak_norm_alpha", "torque_peak_norm_beta",
                                              "torque_peak_norm_gamma"}));
    EXPECT_EQ(rec.stage_metrics.back().stage, "hold");
    // The programme's statics per stage: one row per programme stage, in order.
    ASSERT_FALSE(rec.stage_statics.empty());
    EXPECT_EQ(rec.stage_statics[0].stage, "settle");
    EXPECT_EQ(rec.stage_statics.back().stage, "hold");
    for (std::size_t i = 0; i < rec.stage_statics.size(); ++i) EXPECT_EQ(rec.stage_statics[i].stage_index, std::int64_t(i));
  }
}
