// `hexclimb margin` on the real walk (experiments/margin/margin.hpp): the friction margin
// against a plain friction sweep, the push margin of the standing robot against the
// Coulomb capacity k_f·m·g, the refusals, and determinism over thread counts.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/model/robot.hpp"
#include "experiments/margin/margin.hpp"
#include "experiments/runner/runner.hpp"
#include "experiments/runner/store.hpp"
#include "experiments/scenario.hpp"
#include "tests/runner/runner_helpers.hpp"

namespace hexclimb::margin {
namespace {

namespace fs = std::filesystem;
using test::TempDir;

std::string walk_sweep(const fs::path& dir, const std::string& name, const std::string& set, const std::string& grid) {
  const std::string p = (dir / (name + ".toml")).string();
  std::ofstream(p) << "name = \"" << name << "\"\nscenario = \"" << fs::absolute("configs/scenarios/walk.toml").string()
                   << "\"\nseed = 7\nreplicates = 1\n[set]\n" << set << "[grid]\n" << grid;
  return p;
}

void run_sweep(const std::string& file, const std::string& db) { test::sweep(file, db, 2, runner::real_engine()); }

MarginOutcome margins(const std::string& db, const std::string& kind, int threads = 2,
                      std::function<void(MarginOptions&)> more = {}) {
  MarginOptions o;
  o.db_path = db;
  o.kind = kind;
  o.threads = threads;
  if (more) more(o);
  std::ostringstream progress;
  return run_margins(o, runner::real_engine(), test::test_code(), progress);
}

const char* kShortWalk = "\"walk.distance\" = 0.3\n";

TEST(Margin, FrictionMarginAgreesWithAPlainFrictionSweepAtKf1) {
  TempDir t;
  const std::string db = (t.path / "m.sqlite").string();
  run_sweep(walk_sweep(t.path, "one", kShortWalk, "\"contact.friction\" = [1.0]\n"), db);
  const auto m = margins(db, "friction");
  ASSERT_EQ(m.rows.size(), 1u);
  const MarginRow& r = m.rows[0];
  ASSERT_EQ(r.status, "margin");
  ASSERT_TRUE(r.value && r.tolerance);
  EXPECT_LE(*r.tolerance, 0.01);

  // The plain sweep: k_f from 0.05 to 1.0 in steps of 0.05; its threshold lies between the
  // largest failing and the smallest succeeding value (checked to be one step apart).
  const double step = 0.05;
  const std::string db2 = (t.path / "plain.sqlite").string();
  run_sweep(walk_sweep(t.path, "plain", kShortWalk, "\"contact.friction\" = { start = 0.05, stop = 1.0, count = 20 }\n"), db2);
  runner::Db d = runner::open_store_read_only(db2);
  const double ok_min = std::get<double>(d.rows("SELECT min(p_contact_friction) FROM runs WHERE success = 1")[0][0]);
  const double fail_max = std::get<double>(d.rows("SELECT max(p_contact_friction) FROM runs WHERE success = 0")[0][0]);
  ASSERT_NEAR(ok_min - fail_max, step, 1e-9) << "the plain sweep's outcomes are not monotone in k_f";
  const double threshold = (ok_min + fail_max) / 2;
  EXPECT_LE(std::fabs(*r.value - threshold), std::max(*r.tolerance, step))
      << "margin " << *r.value << " ± " << *r.tolerance << ", sweep threshold in (" << fail_max << ", " << ok_min << "]";
  // The bracketing runs are stored, linked to their parent, in a sweep of kind margin.
  runner::Db md = runner::open_store_read_only(db);
  EXPECT_EQ(md.scalar_int("SELECT count(*) FROM runs WHERE parent = ?1", {r.key}), r.evaluations);
  EXPECT_EQ(md.scalar_int("SELECT count(*) FROM runs WHERE key = ?1 AND parent = ?2 AND success = 0", {r.fail_key, r.key}), 1);
  EXPECT_EQ(md.scalar_int("SELECT count(*) FROM margin_sweeps WHERE sweep = ?1 AND kind = 'friction'", {m.margin_sweep}), 1);
}

TEST(Margin, PushMarginOfTheStandingRobotIsTheCoulombCapacity) {
  TempDir t;
  const std::string db = (t.path / "m.sqlite").string();
  run_sweep(walk_sweep(t.path, "stand", "\"walk.distance\" = 0.01\n\"walk.hold_time\" = 3.0\n",
                       "\"contact.friction\" = [0.5, 1.0]\n"),
            db);
  const auto m = margins(db, "push", 2, [](MarginOptions& o) {
    o.duration_s = 1.5;
    o.stage = "hold";
  });
  ASSERT_EQ(m.rows.size(), 2u);
  runner::Db d = runner::open_store_read_only(db);
  std::map<double, double> by_kf;
  for (const auto& r : m.rows) {
    ASSERT_EQ(r.status, "margin") << r.key;
    EXPECT_EQ(r.stage, "hold");
    by_kf[std::get<double>(d.rows("SELECT p_contact_friction FROM runs WHERE key = ?1", {r.key})[0][0])] = *r.value;
  }
  ASSERT_EQ(by_kf.size(), 2u);
  const double at05 = by_kf.at(0.5), at10 = by_kf.at(1.0);
  EXPECT_NEAR(at10 / at05, 2.0, 0.3) << "push margins " << at05 << " and " << at10 << " m*g";
  EXPECT_GE(at05 / 0.5, 0.7);
  EXPECT_LE(at05 / 0.5, 1.05);
  EXPECT_GE(at10 / 1.0, 0.7);
  EXPECT_LE(at10 / 1.0, 1.05);
}

TEST(Margin, RefusesAFailedRunAndAnotherCodeVersion) {
  TempDir t;
  const std::string db = (t.path / "m.sqlite").string();
  run_sweep(walk_sweep(t.path, "two", kShortWalk, "\"contact.friction\" = [0.02, 1.0]\n"), db);
  std::string failed;
  {
    runner::Db d = runner::open_store_read_only(db);
    failed = std::get<std::string>(d.rows("SELECT key FROM runs WHERE success = 0")[0][0]);
  }
  try {
    margins(db, "friction", 1, [&](MarginOptions& o) { o.run = failed.substr(0, 10); });
    FAIL() << "a failed run was given a margin";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("did not succeed"), std::string::npos) << e.what();
  }
  MarginOptions o;
  o.db_path = db;
  o.kind = "friction";
  runner::CodeVersion other = test::test_code();
  other.source_sha256 = "0000beef00000000";
  std::ostringstream progress;
  try {
    run_margins(o, runner::real_engine(), other, progress);
    FAIL() << "runs of another code version were perturbed";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("code version"), std::string::npos) << e.what();
  }
  // Bad options name the option and what is expected.
  EXPECT_THROW(margins(db, "friction", 1, [](MarginOptions& o) { o.stage = "hold"; }), InputError);
  EXPECT_THROW(margins(db, "push", 1, [](MarginOptions& o) { o.stage = "no_such_stage"; }), InputError);
  EXPECT_THROW(margins(db, "push", 1, [](MarginOptions& o) { o.directions = 5; }), InputError);
}

TEST(Margin, IdenticalAtOneAndTwoThreadsAndResumesWithoutRedoing) {
  TempDir t;
  const std::string a = (t.path / "a.sqlite").string(), b = (t.path / "b.sqlite").string();
  const std::string file = walk_sweep(t.path, "three", kShortWalk, "\"contact.friction\" = [0.6, 1.0]\n");
  run_sweep(file, a);
  fs::copy_file(a, b);
  const auto ma = margins(a, "umax", 1);
  const auto mb = margins(b, "umax", 2);
  auto table = [](const std::string& path) {
    runner::Db d = runner::open_store_read_only(path);
    std::ostringstream os;
    for (const auto& row : d.rows("SELECT * FROM margins ORDER BY key, stage")) {
      for (const auto& v : row) os << runner::sql_text(v) << "|";
      os << "\n";
    }
    for (const auto& row : d.rows("SELECT key, digest, parent, run_index FROM runs ORDER BY key")) {
      for (const auto& v : row) os << runner::sql_text(v) << "|";
      os << "\n";
    }
    return os.str();
  };
  EXPECT_EQ(table(a), table(b));
  EXPECT_EQ(ma.rows.size(), 2u);
  EXPECT_GT(ma.evaluated, 0u);
  // A second invocation finds every margin stored and simulates nothing.
  const auto again = margins(a, "umax", 2);
  EXPECT_EQ(again.already, 2u);
  EXPECT_EQ(again.evaluated, 0u);
  EXPECT_EQ(table(a), table(b));
}

}  // namespace
}  // namespace hexclimb::margin
