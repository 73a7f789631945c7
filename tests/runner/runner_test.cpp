// The runner loop, store, resume, verify and merge with the fake engine (no physics).
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>

#include "experiments/runner/merge.hpp"
#include "experiments/runner/runner.hpp"
#include "experiments/runner/store.hpp"
#include "experiments/runner/verify.hpp"
#include "fake_engine.hpp"

using namespace hexclimb;
using namespace hexclimb::runner;
namespace fs = std::filesystem;

namespace {

struct TempDir {
  fs::path path;
  TempDir() {
    char tmpl[] = "/tmp/hexclimb-runner-test-XXXXXX";
    path = mkdtemp(tmpl);
  }
  ~TempDir() { fs::remove_all(path); }
};

CodeVersion test_code() { return CodeVersion{"0123456789abcdef", false, "feedface00000000", "0", "c++", "-O2"}; }

std::string write_sweep(const fs::path& dir, const std::string& body) {
  std::ofstream(dir / "scenario.toml") << "# fake scenario\n";
  const auto p = (dir / "sweep.toml").string();
  std::ofstream(p) << "name = \"fake\"\nscenario = \"scenario.toml\"\nseed = 5\n" << body;
  return p;
}

const char* kBody = "[grid]\n\"fake.a\" = { start = 0.0, stop = 2.0, count = 9 }\n\"fake.b\" = [0.5, 1.0, 2.0]\n";

SweepOutcome sweep(const std::string& file, const std::string& db, int threads, const Engine& e = test::fake_engine(),
                   std::optional<std::uint64_t> max_runs = std::nullopt, Shard shard = {}) {
  SweepOptions o;
  o.sweep_path = file;
  o.db_path = db;
  o.threads = threads;
  o.max_runs = max_runs;
  o.shard = shard;
  o.wall_limit_s = 0;
  o.batch_rows = 4;
  std::atomic<int> stop{0};
  std::ostringstream progress;
  return run_sweep(o, e, test_code(), stop, progress);
}

// Every stored value but execution columns, by key.
std::string dump(const std::string& path) {
  Db db = open_store_read_only(path);
  std::ostringstream os;
  for (const auto& k : verifiable_keys(db, std::nullopt)) {
    auto r = load_run(db, k);
    for (const auto& [c, v] : r->columns)
      if (!is_execution_column(c)) os << c << "=" << sql_text(v) << "|" << v.index() << ";";
    for (const auto& t : r->torque_peaks) os << sql_text(t.peak_nm) << ",";
    for (const auto& e : r->events) os << sql_text(e.kind) << sql_text(e.t) << ",";
    os << "\n";
  }
  return os.str();
}

}  // namespace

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
