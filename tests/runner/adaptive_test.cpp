// Adaptive sweeps against the synthetic test engine (experiments/runner/synthetic_engine.hpp),
// through run_sweep and a result database exactly as a real sweep: success has probability
// p = logistic((y - f(x)) / s), f(x) = 0.5 + 0.2 sin(2 pi x) (z = 0.5).
#include <gtest/gtest.h>

#include <cmath>

#include "analysis/adaptive_report.hpp"
#include "experiments/runner/synthetic_engine.hpp"
#include "runner_helpers.hpp"

namespace hexclimb::runner {
namespace {

using test::TempDir;

std::string synthetic_sweep(const std::filesystem::path& dir, const std::string& name, std::uint64_t seed,
                            const std::string& adaptive, double width) {
  std::ofstream(dir / "synthetic.toml") << "engine = \"synthetic\"\n[synthetic]\nwidth = 0.0\n";
  const auto p = (dir / (name + ".toml")).string();
  std::ofstream(p) << "name = \"" << name << "\"\nscenario = \"synthetic.toml\"\nseed = " << seed
                   << "\nsampler = \"adaptive\"\n[set]\n\"synthetic.width\" = " << format_double(width) << "\n[adaptive]\n"
                   << adaptive << "[adaptive.ranges]\n\"synthetic.x\" = { lo = 0.0, hi = 1.0, slices = 8 }\n"
                   << "\"synthetic.y\" = { lo = 0.0, hi = 1.0 }\n";
  return p;
}

analysis::AdaptiveResult result_of(const std::string& db) {
  Db d = open_store_read_only(db);
  return analysis::load_adaptive(d, *latest_sweep_named(d, load_sweeps(d).back().name));
}

// Noise-free (s = 0): the boundary within delta at K = 8 slices, with at most a third of the
// runs of a grid of step delta over y in [0, 1] with one replicate per point.
TEST(Adaptive, NoiseFreeBoundaryWithinDeltaWithAThirdOfTheGridRuns) {
  TempDir d;
  const double delta = 0.02;  // resolution: band half-width <= delta / 2, so |estimate - f| <= delta / 2
  const auto f = synthetic_sweep(d.path, "noisefree", 7,
                                 "initial = \"sobol\"\ninitial_count = 16\nbudget = 400\nbatch = 8\n"
                                 "boundary_axis = \"synthetic.y\"\nresolution = 0.01\n", 0.0);
  const auto db = (d.path / "a.sqlite").string();
  test::sweep(f, db, 2, real_engine());
  const auto r = result_of(db);
  const std::size_t grid_runs = 8 * (std::size_t(std::lround(1.0 / delta)) + 1);  // 8 slices x 51 points = 408
  std::cout << "noise-free: adaptive " << r.runs.size() << " runs, grid of step " << delta << ": " << grid_runs
            << " runs, " << r.rounds << " rounds\n";
  EXPECT_TRUE(r.estimate.target_met);
  EXPECT_LE(3 * r.runs.size(), grid_runs);
  ASSERT_EQ(r.estimate.slices.size(), 8u);
  for (const auto& s : r.estimate.slices) {
    const double truth = synthetic_boundary(s.slice_values[0], 0.5);
    EXPECT_LE(std::abs(s.estimate - truth), delta / 2 + 1e-9) << "slice x = " << s.slice_values[0];
    EXPECT_LE(s.band_lo, truth);
    EXPECT_GE(s.band_hi, truth);
  }
}

// With noise (s = 0.05): over 20 seeds pooled, the true f lies inside the reported 95 % band in
// at least 90 % of all slices.
TEST(Adaptive, CoverageOfThe95PercentBandOver20Seeds) {
  TempDir d;
  int inside = 0, total = 0;
  std::size_t runs = 0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const auto f = synthetic_sweep(d.path, "cov" + std::to_string(seed), seed,
                                   "initial = \"lhs\"\ninitial_count = 32\nbudget = 240\nbatch = 16\n"
                                   "boundary_axis = \"synthetic.y\"\nresolution = 0.05\n", 0.05);
    const auto db = (d.path / ("cov" + std::to_string(seed) + ".sqlite")).string();
    test::sweep(f, db, 2, real_engine());
    const auto r = result_of(db);
    runs += r.runs.size();
    for (const auto& s : r.estimate.slices) {
      const double truth = synthetic_boundary(s.slice_values[0], 0.5);
      inside += s.band_lo <= truth && truth <= s.band_hi;
      ++total;
    }
  }
  std::cout << "coverage: true f inside the 95 % band in " << inside << " of " << total << " slices ("
            << 100.0 * inside / total << " %), " << double(runs) / 20 << " runs per sweep on average\n";
  EXPECT_EQ(total, 160);
  EXPECT_GE(inside, int(std::ceil(0.9 * total)));
}

// The same file at 1 and 2 threads, and resumed after a --max-runs stop part-way through
// round 3, gives identical rows; adaptive_round counts the rounds.
TEST(Adaptive, DeterministicAtAnyThreadCountAndAfterResume) {
  TempDir d;
  const auto f = synthetic_sweep(d.path, "det", 3,
                                 "initial = \"grid\"\ninitial_count = 16\nbudget = 80\nbatch = 6\n"
                                 "boundary_axis = \"synthetic.y\"\nresolution = 0.02\n", 0.05);
  const auto a = (d.path / "a.sqlite").string(), b = (d.path / "b.sqlite").string(), c = (d.path / "c.sqlite").string();
  test::sweep(f, a, 1, real_engine());
  test::sweep(f, b, 2, real_engine());
  EXPECT_EQ(test::dump(a), test::dump(b));
  test::sweep(f, c, 2, real_engine(), 16 + 6 + 6 + 2);  // stops inside round 3
  {
    Db db = open_store_read_only(c);
    EXPECT_EQ(db.scalar_int("SELECT count(*) FROM runs"), 30);
    EXPECT_EQ(db.scalar_int("SELECT max(adaptive_round) FROM runs"), 3);
  }
  test::sweep(f, c, 1, real_engine());
  EXPECT_EQ(test::dump(a), test::dump(c));
  Db db = open_store_read_only(a);
  EXPECT_EQ(db.scalar_int("SELECT count(*) FROM runs WHERE adaptive_round = 0"), 16);
  EXPECT_EQ(db.scalar_int("SELECT count(*) FROM runs WHERE adaptive_round IS NULL"), 0);
}

// A bad [adaptive] table names the file and the key, and says what was expected.
TEST(Adaptive, BadInputNamesTheKey) {
  const std::string head = "name = \"n\"\nscenario = \"s.toml\"\nseed = 1\nsampler = \"adaptive\"\n";
  const std::string ranges = "[adaptive.ranges]\n\"a\" = { lo = 0.0, hi = 1.0 }\n\"b\" = { lo = 0.0, hi = 1.0, slices = 4 }\n";
  auto refused = [&](const std::string& adaptive, const std::string& want, const std::string& extra = "") {
    try {
      parse_sweep_text(head + extra + "[adaptive]\n" + adaptive + (extra.find("[grid]") != std::string::npos ? "" : ranges), "bad.toml");
      ADD_FAILURE() << "accepted: " << adaptive;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(want), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("bad.toml"), std::string::npos) << e.what();
    }
  };
  const std::string ok = "initial_count = 8\nbudget = 40\nbatch = 4\nboundary_axis = \"a\"\n";
  refused(ok + "resolution = 0.01\n" + "initial = \"halton\"\n",
          "key 'adaptive.initial': unknown initial design \"halton\" (expected one of \"sobol\", \"lhs\", \"grid\")");
  refused("initial_count = 8\nbudget = 4\nbatch = 4\nboundary_axis = \"a\"\nresolution = 0.01\n",
          "key 'adaptive.budget': expected at least the initial design's 8 runs");
  refused(ok + "resolution = 0.0\n", "key 'adaptive.resolution': expected a positive number, got 0");
  refused(ok + "resolution = -0.1\n", "key 'adaptive.resolution': expected a positive number, got -0.1");
  refused(ok + "wilson_half_width = 0\n", "key 'adaptive.wilson_half_width': expected a positive number");
  refused(ok, "key 'adaptive.resolution': missing: give a target");
  refused("initial_count = 8\nbudget = 40\nbatch = 0\nboundary_axis = \"a\"\nresolution = 0.01\n",
          "key 'adaptive.batch': expected an integer >= 1, got 0");
  refused("initial_count = 8\nbudget = 40\nbatch = 4\nboundary_axis = \"c\"\nresolution = 0.01\n",
          "key 'adaptive.boundary_axis': expected one of the [adaptive.ranges] keys (a, b), got \"c\"");
  refused(ok + "resolution = 0.01\n", "key 'grid.ledge.variant': a categorical axis is not supported by the adaptive sampler",
          "[grid]\n\"ledge.variant\" = [\"a\", \"b\"]\n");
  refused(ok + "resolution = 0.01\ninitial = \"grid\"\ninitial_count = 6\n", "");  // duplicate key: TOML error, named
  refused("initial = \"grid\"\ninitial_count = 6\nbudget = 40\nbatch = 4\nboundary_axis = \"a\"\nresolution = 0.01\n",
          "key 'adaptive.initial_count': a grid initial design puts the same number of points on each of the 4 slices");
}

}  // namespace
}  // namespace hexclimb::runner
