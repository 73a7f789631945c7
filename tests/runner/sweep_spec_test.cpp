#include <set>

#include <gtest/gtest.h>

#include "analysis/feasibility.hpp"
#include "experiments/runner/hash.hpp"
#include "experiments/runner/plan.hpp"
#include "experiments/runner/samplers.hpp"
#include "experiments/runner/sweep_spec.hpp"
#include "fake_engine.hpp"

using namespace hexclimb;
using namespace hexclimb::runner;

namespace {
const char* kGrid = R"(
name = "g"
scenario = "s.toml"
seed = 3
replicates = 2
[set]
"fake.mode" = "ok"
[grid]
"fake.b" = { start = 1.0, stop = 100.0, count = 3, scale = "log" }
fake.a = [0.1, 0.2]
)";

std::string expect_error(const std::string& text) {
  try {
    parse_sweep_text(text, "bad.toml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "<no error>";
}
}  // namespace

TEST(SweepSpec, GridAxesInFileOrderWithExpandedRanges) {
  SweepSpec s = parse_sweep_text(kGrid, "g.toml");
  ASSERT_EQ(s.grid.size(), 2u);
  EXPECT_EQ(s.grid[0].key, "fake.b");  // file order, not toml++'s sorted order
  EXPECT_EQ(s.grid[1].key, "fake.a");  // unquoted dotted key
  ASSERT_EQ(s.grid[0].values.size(), 3u);
  EXPECT_EQ(std::get<double>(s.grid[0].values[0]), 1.0);
  EXPECT_NEAR(std::get<double>(s.grid[0].values[1]), 10.0, 1e-12);
  EXPECT_EQ(std::get<double>(s.grid[0].values[2]), 100.0);  // endpoints exact
  EXPECT_EQ(s.point_count(), 6u);
  EXPECT_EQ(s.run_count(), 12u);
  EXPECT_EQ(s.fixed_overrides, std::vector<std::string>{"fake.mode=\"ok\""});
}

TEST(SweepSpec, ErrorsNameTheKey) {
  const std::string head = "name = \"x\"\nscenario = \"s.toml\"\nseed = 1\n";
  EXPECT_NE(expect_error(head + "replicate = 2").find("key 'replicate': unknown key"), std::string::npos);
  EXPECT_NE(expect_error(head + "[grid]\n\"fake.a\" = []").find("key 'grid.fake.a': empty list"), std::string::npos);
  EXPECT_NE(expect_error(head + "[grid]\n\"fake.a\" = { start = 1, stop = 1, count = 2 }").find("key 'grid.fake.a'"),
            std::string::npos);
  EXPECT_NE(expect_error(head + "[grid]\n\"fake.a\" = { start = 0, stop = 1, count = 2, scale = \"log\" }")
                .find("key 'grid.fake.a.scale'"), std::string::npos);
  EXPECT_NE(expect_error(head + "[sample]\nmethod = \"halton\"\ncount = 2\n[sample.ranges]\n\"fake.a\" = { lo = 0, hi = 1 }")
                .find("key 'sample.method': unknown sampler \"halton\""), std::string::npos);
  EXPECT_NE(expect_error(head + "[sample]\nmethod = \"lhs\"\ncount = 2\n[sample.ranges]\n\"fake.a\" = { lo = 1, hi = 1 }")
                .find("key 'sample.ranges.fake.a': empty range"), std::string::npos);
  EXPECT_NE(expect_error("name = \"x\"\nscenario = \"s.toml\"\nseed = -1").find("key 'seed'"), std::string::npos);
  EXPECT_NE(expect_error(head + "[set]\n\"fake.a\" = 1\n[grid]\n\"fake.a\" = [1]").find("key 'fake.a': given more than once"),
            std::string::npos);
  EXPECT_NE(expect_error(head + "[grid\n").find("bad.toml:4"), std::string::npos);  // malformed TOML: file and line
}

TEST(Seeds, CounterBasedPureAndDistinct) {
  EXPECT_EQ(derive_run_seed(1, 2, 3), derive_run_seed(1, 2, 3));
  EXPECT_NE(derive_run_seed(1, 2, 3), derive_run_seed(1, 3, 2));
  EXPECT_NE(derive_run_seed(1, 2, 3), derive_run_seed(2, 2, 3));
  std::set<std::uint64_t> seen;
  for (std::uint64_t p = 0; p < 200; ++p)
    for (std::uint64_t r = 0; r < 5; ++r) {
      const auto s = derive_run_seed(42, p, r);
      EXPECT_LT(s, std::uint64_t(1) << 63);
      seen.insert(s);
    }
  EXPECT_EQ(seen.size(), 1000u);
  EXPECT_EQ(sha1_hex("abc"), "a9993e364706816aba3e25717850c26c9cd0d89d");
}

TEST(Samplers, LatinHypercubeHitsEveryStratumOnce) {
  const std::uint64_t n = 37;
  auto u = sample_unit_cube(SamplerKind::Lhs, 9, 3, n);
  for (std::size_t d = 0; d < 3; ++d) {
    std::set<int> strata;
    for (const auto& row : u) {
      ASSERT_GE(row[d], 0.0);
      ASSERT_LT(row[d], 1.0);
      strata.insert(int(row[d] * double(n)));
    }
    EXPECT_EQ(strata.size(), n);
  }
  EXPECT_EQ(u, sample_unit_cube(SamplerKind::Lhs, 9, 3, n));
  EXPECT_NE(u, sample_unit_cube(SamplerKind::Lhs, 10, 3, n));
}

TEST(Samplers, SobolIsBoostsSequenceAndRandomIsSeeded) {
  auto s = sample_unit_cube(SamplerKind::Sobol, 0, 2, 4);
  EXPECT_EQ(s[0], (std::vector<double>{0.5, 0.5}));
  EXPECT_EQ(s[1], (std::vector<double>{0.75, 0.25}));
  EXPECT_EQ(s[2], (std::vector<double>{0.25, 0.75}));
  auto r1 = sample_unit_cube(SamplerKind::Random, 5, 2, 100), r2 = sample_unit_cube(SamplerKind::Random, 6, 2, 100);
  EXPECT_NE(r1, r2);
  double mean = 0;
  for (auto& row : r1) mean += row[0] / 100;
  EXPECT_NEAR(mean, 0.5, 0.1);
  SampledRange lg{"k", 1.0, 100.0, AxisScale::Log, 4};
  EXPECT_NEAR(map_to_range(lg, 0.5), 10.0, 1e-12);
  EXPECT_LT(map_to_range(lg, std::nextafter(1.0, 0.0)), 100.0);
}

TEST(Plan, CanonicalOrderMaxRunsAndShardsPartition) {
  SweepSpec s = parse_sweep_text(kGrid, "g.toml");
  PlannedRun r3 = plan_run(s, {}, 3);  // point 1, replicate 1
  EXPECT_EQ(r3.point, 1u);
  EXPECT_EQ(r3.replicate, 1u);
  EXPECT_EQ(r3.overrides.back(), "fake.a=0.2");  // last axis fastest
  EXPECT_EQ(r3.seed, derive_run_seed(3, 1, 1));
  auto first = select_runs(12, 5, {});
  EXPECT_EQ(first, (std::vector<std::uint64_t>{0, 1, 2, 3, 4}));
  std::vector<std::uint64_t> all;
  for (std::uint64_t k = 0; k < 3; ++k)
    for (auto i : select_runs(12, 11, {k, 3})) all.push_back(i);
  std::sort(all.begin(), all.end());
  EXPECT_EQ(all, select_runs(12, 11, {}));
  EXPECT_THROW(parse_shard("3/3"), InputError);
  EXPECT_THROW(parse_shard("1"), InputError);
  EXPECT_EQ(parse_shard("2/5").index, 2u);
}

TEST(Plan, KeysDependOnParametersSeedAndCodeVersion) {
  auto e = test::fake_engine();
  auto rows = e.resolve("s", {"fake.a=0.1"});
  const auto k = run_key("v1", "abc", rows, 1);
  EXPECT_EQ(k, run_key("v1", "abc", rows, 1));
  EXPECT_NE(k, run_key("v2", "abc", rows, 1));
  EXPECT_NE(k, run_key("v1", "abd", rows, 1));
  EXPECT_NE(k, run_key("v1", "abc", rows, 2));
  EXPECT_NE(k, run_key("v1", "abc", e.resolve("s", {"fake.a=0.2"}), 1));
}

TEST(Feasibility, WilsonIntervalKnownValues) {
  auto a = analysis::wilson_interval(5, 10);
  EXPECT_NEAR(a.lo, 0.2366, 1e-4);
  EXPECT_NEAR(a.hi, 0.7634, 1e-4);
  auto b = analysis::wilson_interval(0, 10);
  EXPECT_EQ(b.lo, 0.0);
  EXPECT_NEAR(b.hi, 0.2775, 1e-4);
  auto c = analysis::wilson_interval(0, 0);
  EXPECT_EQ(c.lo, 0.0);
  EXPECT_EQ(c.hi, 1.0);
}

TEST(Feasibility, BinningExactForGridEqualWidthForRanges) {
  SweepSpec s = parse_sweep_text(std::string(kGrid) + "[sample]\nmethod = \"random\"\ncount = 3\n[sample.ranges]\n"
                                 "\"fake.c\" = { lo = 1.0, hi = 100.0, scale = \"log\", bins = 2 }\n", "g.toml");
  auto g = analysis::binning_for(s, "fake.a");
  EXPECT_TRUE(g.exact);
  EXPECT_EQ(g.bin_of(0.2), 1);
  EXPECT_EQ(g.bin_of(0.3), -1);
  auto r = analysis::binning_for(s, "p_fake_c");
  EXPECT_FALSE(r.exact);
  EXPECT_EQ(r.bin_of(9.99), 0);
  EXPECT_EQ(r.bin_of(10.01), 1);
  EXPECT_EQ(r.bin_of(100.0), 1);
  EXPECT_NEAR(r.bin_center(0), std::sqrt(10.0), 1e-12);
  EXPECT_THROW(analysis::binning_for(s, "fake.mode"), InputError);
}

TEST(SweepSpec, GridAxesKeepTheirScale) {
  SweepSpec s = parse_sweep_text(kGrid, "g.toml");
  ASSERT_EQ(s.grid.size(), 2u);
  EXPECT_EQ(s.grid[0].key, "fake.b");
  EXPECT_EQ(s.grid[0].scale, AxisScale::Log);  // { start, stop, count, scale = "log" }
  EXPECT_TRUE(s.grid[0].expanded);
  EXPECT_EQ(s.grid[1].scale, AxisScale::Linear);  // an explicit list
  EXPECT_FALSE(s.grid[1].expanded);
  // A list may say how it is drawn; log needs positive numbers.
  SweepSpec l = parse_sweep_text("name = \"l\"\nscenario = \"s\"\nseed = 1\n[grid]\n"
                                 "\"fake.b\" = { values = [1.0, 3, 100.0], scale = \"log\" }\n", "l.toml");
  EXPECT_EQ(l.grid[0].scale, AxisScale::Log);
  EXPECT_FALSE(l.grid[0].expanded);
  EXPECT_EQ(l.grid[0].values.size(), 3u);
  const std::string e = expect_error("name = \"l\"\nscenario = \"s\"\nseed = 1\n[grid]\n"
                                     "\"fake.b\" = { values = [1.0, 0.0], scale = \"log\" }\n");
  EXPECT_NE(e.find("key 'grid.fake.b.scale': log scale expects every value to be a number > 0"), std::string::npos) << e;
  // The feasibility binning keeps it too (cells stay one per grid value).
  const auto b = analysis::binning_for(s, "fake.b");
  EXPECT_EQ(b.scale, AxisScale::Log);
  EXPECT_EQ(b.bin_count(), 3);
}
