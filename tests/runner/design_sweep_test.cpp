// Sweeps with design = true (docs/design-sweeps.md) over a fake designer: the sweep file's keys,
// each distinct geometry designed once before the first run and stored in table `designs`, the
// runs keyed with their design's overlay, resume skipping stored designs, an interrupted design
// storing nothing, shards + merge equal to one sweep, and merge refusing two designs of one digest.
// (The real designer end to end: tests/runner_designs.test.sh.)
#include <gtest/gtest.h>

#include <atomic>
#include <map>
#include <mutex>
#include <thread>

#include "experiments/runner/merge.hpp"
#include "experiments/runner/sweep_spec.hpp"
#include "runner_helpers.hpp"

using namespace hexclimb;
using namespace hexclimb::runner;
using namespace hexclimb::test;

namespace {

std::string spec_error(const std::string& text) {
  try {
    parse_sweep_text(text, "d.toml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "<no error>";
}

const std::string kHead = "name = \"d\"\nscenario = \"s.toml\"\nseed = 1\n";

// The fake engine's keys plus design.digest / design.unbuildable, which a design's overlay sets.
ParamSet designed_params(const std::vector<std::string>& overrides) {
  std::vector<std::string> fake;
  ParamSet p;
  p.declare({"design.digest", ParamType::String, std::string(), "-", 0, 0, "digest", false, {}});
  p.declare({"design.unbuildable", ParamType::String, std::string(), "-", 0, 0, "why", false, {}});
  for (const auto& o : overrides)
    if (o.rfind("design.", 0) == 0) p.set_from_text(o, "--set");
    else fake.push_back(o);
  ParamSet f = fake_params(fake);
  for (const auto& d : f.all()) p.declare(d);
  return p;
}
std::vector<std::string> without_design(const std::vector<std::string>& overrides) {
  std::vector<std::string> out;
  for (const auto& o : overrides)
    if (o.rfind("design.", 0) != 0) out.push_back(o);
  return out;
}

// A designer whose geometry is fake.a: a > 1 has no clean design.  Counts its searches.
struct FakeDesigner {
  std::atomic<int> searches{0};
  std::atomic<int>* stop_at_search = nullptr;  ///< set: the first search raises this stop and ends interrupted
};

Engine designing_engine(FakeDesigner& fd) {
  Engine e = fake_engine();
  auto run = e.run;
  e.resolve = [](const std::string&, const std::vector<std::string>& overrides) {
    std::vector<ParamRow> rows;
    const ParamSet p = designed_params(overrides);
    for (const auto& d : p.all()) rows.push_back({d.key, to_text(d.value), d.unit, "", d.doc});
    return rows;
  };
  e.run = [run](const RunRequest& r) {
    const ParamSet p = designed_params(r.overrides);
    RunRequest plain = r;
    plain.overrides = without_design(r.overrides);
    RunJson j = run(plain);
    if (!p.string("design.digest").empty()) j["design"] = {{"digest", p.string("design.digest")}};
    return j;
  };
  e.design_digest = [](const std::string&, const std::vector<std::string>& overrides) {
    return "geometry-a-" + format_double(designed_params(overrides).real("fake.a"));
  };
  e.find_design = [](const std::string&, const std::string&, std::string*) { return std::optional<Design>(); };
  e.design = [&fd](const std::string&, const std::vector<std::string>& overrides, const DesignOptions& o) {
    ++fd.searches;
    const double a = designed_params(overrides).real("fake.a");
    Design d;
    d.digest = "geometry-a-" + format_double(a);
    d.manoeuvre = "pole_climb";  // a manoeuvre with a design space (parse_design checks it)
    d.version = "fake";
    d.seed = o.seed;
    d.budget = o.budget;
    d.evaluations = o.budget;
    d.status = a > 1 ? "none" : "clean";
    d.binding = a > 1 ? "no clean programme in " + std::to_string(o.budget) + " candidates: fake a > 1" : "";
    d.figures.clean = a <= 1;
    d.figures.mu_star = a <= 1 ? 0.5 * a : INFINITY;
    d.figures.cost = a <= 1 ? 0.5 * a : kUncleanCost + a;
    d.geometry = {{"fake.a", format_double(a)}};
    if (fd.stop_at_search) {
      fd.stop_at_search->store(2);  // SIGINT arrives while it searches
      for (int i = 0; i < 200 && !(o.stop && o.stop->load()); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(5));
      EXPECT_TRUE(o.stop && o.stop->load()) << "the sweep's stop did not reach the design";
      d.status = "interrupted";
    }
    return d;
  };
  return e;
}

const char* kDesignBody = "design = true\ndesign_budget = 7\n[grid]\n\"fake.a\" = [0.5, 2.0]\n\"fake.b\" = [0.5, 1.0]\n";

SweepOutcome design_sweep(const std::string& f, const std::string& db, int threads, const Engine& e,
                          std::ostream& progress, std::atomic<int>& stop, Shard shard = {}) {
  SweepOptions o;
  o.sweep_path = f;
  o.db_path = db;
  o.threads = threads;
  o.shard = shard;
  o.wall_limit_s = 0;
  return run_sweep(o, e, test_code(), stop, progress);
}

std::vector<std::string> designs_text(const std::string& path) {
  Db db = open_store_read_only(path);
  std::vector<std::string> out;
  for (const auto& d : load_designs(db)) out.push_back(d.design.canonical() + " overrides " + nlohmann::json(d.overrides).dump());
  return out;
}

}  // namespace

TEST(DesignSweepSpec, KeysDefaultsAndErrors) {
  const SweepSpec plain = parse_sweep_text(kHead, "d.toml");
  EXPECT_FALSE(plain.design);
  const SweepSpec s = parse_sweep_text(kHead + "design = true\n", "d.toml");
  EXPECT_TRUE(s.design);
  EXPECT_EQ(s.design_budget, 240);
  EXPECT_EQ(s.design_seed, 1u);
  const SweepSpec t = parse_sweep_text(kHead + "design = true\ndesign_budget = 9\ndesign_seed = 4\n", "d.toml");
  EXPECT_EQ(t.design_budget, 9);
  EXPECT_EQ(t.design_seed, 4u);
  EXPECT_NE(spec_error(kHead + "design = 1\n").find("d.toml: key 'design': expected true or false, got an integer"),
            std::string::npos);
  EXPECT_NE(spec_error(kHead + "design = true\ndesign_budget = 0\n").find("key 'design_budget': expected an integer >= 1, got 0"),
            std::string::npos);
  EXPECT_NE(spec_error(kHead + "design = true\ndesign_seed = -1\n").find("key 'design_seed': expected an integer >= 0"),
            std::string::npos);
  EXPECT_NE(spec_error(kHead + "design_budget = 9\n").find("key 'design_budget': applies only with design = true"),
            std::string::npos);
  const std::string adaptive = kHead + "design = true\nsampler = \"adaptive\"\n[adaptive]\ninitial_count = 4\nbudget = 8\n"
                                       "batch = 2\nboundary_axis = \"fake.a\"\nresolution = 0.1\n[adaptive.ranges]\n"
                                       "\"fake.a\" = { lo = 0.0, hi = 2.0 }\n";
  EXPECT_NE(spec_error(adaptive).find("key 'design': design = true is not supported with sampler = \"adaptive\""),
            std::string::npos)
      << spec_error(adaptive);
}

TEST(DesignSweep, EachGeometryIsDesignedOnceBeforeTheRunsAndResumeSkipsStoredDesigns) {
  TempDir d;
  const auto f = write_sweep(d.path, kDesignBody);
  const auto db = (d.path / "d.sqlite").string();
  FakeDesigner fd;
  const Engine e = designing_engine(fd);
  std::atomic<int> stop{0};
  std::ostringstream progress;
  const SweepOutcome out = design_sweep(f, db, 2, e, progress, stop);
  EXPECT_EQ(out.executed, 4u);
  EXPECT_EQ(fd.searches.load(), 2);  // two geometries (fake.a), four runs
  EXPECT_NE(progress.str().find("design 1/2 geometry-a-0.5 (fake.a = 0.5, fake.b = 0.5): designing (budget 7, seed 1"),
            std::string::npos)
      << progress.str();
  {
    Db r = open_store_read_only(db);
    EXPECT_EQ(r.scalar_int("SELECT count(*) FROM designs"), 2);
    const auto none = r.rows("SELECT status, binding, evaluations, origin, sweep FROM designs WHERE digest = 'geometry-a-2.0'");
    ASSERT_EQ(none.size(), 1u) << progress.str();
    EXPECT_EQ(sql_text(none[0][0]), "none");
    EXPECT_EQ(sql_text(none[0][1]), "no clean programme in 7 candidates: fake a > 1");
    EXPECT_EQ(sql_text(none[0][2]) + " " + sql_text(none[0][3]) + " " + sql_text(none[0][4]), "7 designed 1");
    // Each run names its design and its overrides begin with the overlay.
    for (const auto& row : r.rows("SELECT p_fake_a, design, json_extract(overrides, '$[0]') FROM runs ORDER BY run_index")) {
      const std::string digest = "geometry-a-" + sql_text(row[0]);
      EXPECT_EQ(sql_text(row[1]), digest);
      EXPECT_EQ(sql_text(row[2]), "design.digest=\"" + digest + "\"");
    }
    const auto stored = load_design(r, "geometry-a-0.5");
    ASSERT_TRUE(stored);
    EXPECT_EQ(stored->origin, "designed");
    EXPECT_EQ(stored->overrides, (std::vector<std::string>{"fake.a=0.5", "fake.b=0.5"}));  // the first run's, without design
    EXPECT_EQ(stored->design.status, "clean");
  }
  // The same command again: the designs are stored, nothing is designed or run again.
  std::ostringstream again;
  const SweepOutcome out2 = design_sweep(f, db, 1, e, again, stop);
  EXPECT_EQ(fd.searches.load(), 2);
  EXPECT_EQ(out2.executed, 0u);
  EXPECT_EQ(out2.skipped, 4u);
  EXPECT_NE(again.str().find("design 2/2 geometry-a-2.0 (fake.a = 2.0, fake.b = 0.5): stored in the database (none)"),
            std::string::npos)
      << again.str();
  // -j 1 from scratch: the same rows.
  const auto one = (d.path / "one.sqlite").string();
  std::ostringstream p1;
  design_sweep(f, one, 1, e, p1, stop);
  EXPECT_EQ(dump(db), dump(one));
  EXPECT_EQ(designs_text(db), designs_text(one));
}

TEST(DesignSweep, AnInterruptedDesignStoresNothingAndTheSameCommandResumes) {
  TempDir d;
  const auto f = write_sweep(d.path, kDesignBody);
  const auto db = (d.path / "i.sqlite").string();
  FakeDesigner fd;
  std::atomic<int> stop{0};
  fd.stop_at_search = &stop;
  std::ostringstream progress;
  const SweepOutcome out = design_sweep(f, db, 2, designing_engine(fd), progress, stop);
  EXPECT_TRUE(out.interrupted);
  EXPECT_EQ(out.executed, 0u);
  EXPECT_NE(progress.str().find("interrupted after 7 of 7 candidates (not stored; the same command resumes it from " + db +
                                ".design-geometry-a-0.5.journal)"),
            std::string::npos)
      << progress.str();
  {
    Db r = open_store_read_only(db);
    EXPECT_EQ(r.scalar_int("SELECT count(*) FROM designs"), 0);
    EXPECT_EQ(r.scalar_int("SELECT count(*) FROM runs"), 0);
    const auto ex = r.rows("SELECT outcome || ' ' || reason FROM executions");
    ASSERT_EQ(ex.size(), 1u);
    EXPECT_EQ(sql_text(ex[0][0]), "interrupted SIGINT while designing");
  }
  fd.stop_at_search = nullptr;
  stop = 0;
  std::ostringstream resume;
  const SweepOutcome out2 = design_sweep(f, db, 2, designing_engine(fd), resume, stop);
  EXPECT_FALSE(out2.interrupted);
  EXPECT_EQ(out2.executed, 4u);
  Db r = open_store_read_only(db);
  EXPECT_EQ(r.scalar_int("SELECT count(*) FROM designs"), 2);
  EXPECT_EQ(r.scalar_int("SELECT count(DISTINCT key) FROM runs"), 4);
}

TEST(DesignSweep, ShardsMergedEqualOneSweepAndTwoDesignsOfOneDigestStopTheMerge) {
  TempDir d;
  const auto f = write_sweep(d.path, kDesignBody);
  FakeDesigner fd;
  const Engine e = designing_engine(fd);
  std::atomic<int> stop{0};
  std::ostringstream progress;
  const auto whole = (d.path / "w.sqlite").string();
  design_sweep(f, whole, 2, e, progress, stop);
  std::vector<std::string> shards;
  for (std::uint64_t k = 0; k < 2; ++k) {
    shards.push_back((d.path / ("s" + std::to_string(k) + ".sqlite")).string());
    design_sweep(f, shards.back(), 1, e, progress, stop, {k, 2});
  }
  const auto merged = (d.path / "m.sqlite").string();
  EXPECT_EQ(merge_databases(merged, shards).runs_added, 4u);
  EXPECT_EQ(dump(whole), dump(merged));
  EXPECT_EQ(designs_text(whole), designs_text(merged));
  {
    Db m = open_store_read_only(merged);
    EXPECT_EQ(m.scalar_int("SELECT count(*) FROM designs WHERE sweep = (SELECT id FROM sweeps)"), 2);
  }
  // A shard whose design of a digest differs: the merge stops before writing, naming both.
  {
    Db w(shards[1], Db::Mode::ReadWrite);
    w.exec("UPDATE designs SET toml = replace(toml, 'evaluations = 7', 'evaluations = 6') WHERE digest = 'geometry-a-2.0'");
  }
  const auto out = (d.path / "x.sqlite").string();
  try {
    merge_databases(out, {shards[0], shards[1]});
    FAIL() << "two designs of one digest were merged";
  } catch (const InputError& ex) {
    EXPECT_NE(std::string(ex.what()).find("design geometry-a-2.0 differs between " + shards[0] + " and " + shards[1]),
              std::string::npos)
        << ex.what();
  }
  EXPECT_FALSE(std::filesystem::exists(out));
}
