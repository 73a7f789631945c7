// analysis/feasibility: exact ends of the Wilson interval and the labels of sampled-range bins.
#include <gtest/gtest.h>

#include "analysis/feasibility.hpp"
#include "experiments/runner/sweep_spec.hpp"

using namespace hexclimb;

TEST(Wilson, EndsAreExactlyZeroAndOneAtTheExtremes) {
  // centre − half is 0 only up to rounding for k = 0 (5.55e-17 at some n), and
  // centre + half is 1 only up to rounding for k = n: both ends must be exact.
  for (std::uint64_t n = 1; n <= 2000; ++n) {
    const auto none = analysis::wilson_interval(0, n);
    ASSERT_EQ(none.lo, 0.0) << "k = 0, n = " << n;
    ASSERT_LT(none.hi, 1.0) << "k = 0, n = " << n;
    const auto all = analysis::wilson_interval(n, n);
    ASSERT_EQ(all.hi, 1.0) << "k = n = " << n;
    ASSERT_GT(all.lo, 0.0) << "k = n = " << n;
    // Symmetry: [lo, hi](k, n) = 1 − [hi, lo](n − k, n).
    EXPECT_NEAR(none.hi, 1.0 - all.lo, 1e-12) << n;
  }
  const auto z = analysis::wilson_interval(0, 7), w = analysis::wilson_interval(7, 7);
  EXPECT_EQ(z.lo, 0.0);
  EXPECT_EQ(w.hi, 1.0);
  // Interior values are untouched.
  const auto mid = analysis::wilson_interval(1, 7);
  EXPECT_GT(mid.lo, 0.0);
  EXPECT_LT(mid.hi, 1.0);
}

TEST(Binning, LastBinOfASampledRangeIsClosedBecauseItHoldsHi) {
  const auto spec = runner::parse_sweep_text(R"(name = "b"
scenario = "s.toml"
seed = 1
[sample]
method = "random"
count = 4
[sample.ranges]
"fake.a" = { lo = 0.0, hi = 1.0, bins = 4 }
"fake.c" = { lo = 1.0, hi = 100.0, scale = "log", bins = 2 }
)", "b.toml");
  const auto a = analysis::binning_for(spec, "fake.a");
  EXPECT_EQ(a.bin_of(1.0), 3);  // v == hi belongs to the last bin ...
  EXPECT_EQ(a.label(3), "[0.75, 1]");  // ... so its label closes it
  EXPECT_EQ(a.label(0), "[0, 0.25)");
  EXPECT_EQ(a.label(2), "[0.5, 0.75)");
  EXPECT_EQ(a.bin_of(1.0000001), -1);
  const auto c = analysis::binning_for(spec, "fake.c");
  EXPECT_EQ(c.bin_of(100.0), 1);
  EXPECT_EQ(c.label(0), "[1, 10)");
  EXPECT_EQ(c.label(1), "[10, 100]");
}
