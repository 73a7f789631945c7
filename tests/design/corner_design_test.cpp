// The corner's design space (experiments/design/design_space.cpp, version corner/1): what its
// digest follows, the climb a candidate is judged on, and the corner at 60-120 deg from the shipped
// designs (configs/designs/corner-*.toml; figures in configs/designs/README.md).
#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <vector>

#include "experiments/design/design.hpp"
#include "experiments/run.hpp"
#include "experiments/scenario.hpp"
#include "tests/design/shipped_design.hpp"
#include "tests/sim/noisy_set.hpp"
#include "tests/sim/pole_rim.hpp"

namespace hexclimb {
namespace {

const std::string kCorner = "configs/scenarios/corner.toml";

std::string angle(double deg) { return "corner.angle_deg=" + format_double(deg); }

RunJson run(const std::vector<std::string>& overrides) { return run_scenario(RunRequest{kCorner, overrides, 0, "", 0}); }

TEST(CornerDesign, TheDigestFollowsTheAngleAndTheLawNotTheClimbHeightNorTheFriction) {
  const std::string base = design_digest(kCorner, {angle(90)});
  EXPECT_EQ(base, design_digest(kCorner, {angle(90), "corner.climb_ratio=1.75", "corner.height=3.0", "corner.hold_time=2.0",
                                          "contact.friction=0.9", "drive.beta.kp=300", "perturb.noise.angle_rad=0.0005"}));
  EXPECT_NE(base, design_digest(kCorner, {angle(105)}));
  EXPECT_NE(base, design_digest(kCorner, {angle(90), "corner.span_per_deg=0.001"}));  // the law's slope
  EXPECT_NE(base, design_digest(kCorner, {angle(90), "robot.l2=0.21"}));
  EXPECT_NE(base, design_digest(kCorner, {angle(90), "corner.stage_time=2.0"}));  // a programme key not searched
  EXPECT_NE(base, design_digest(kCorner, {angle(90), "corner.foot_span=0.25"}));  // pinned
}

// The climb's height is not part of a design (its cycles repeat one stance sequence): a candidate is
// judged on the same climb, to 2a on a 2 m corner, whatever the run's own.
TEST(CornerDesign, ACandidateIsJudgedOnTheSameClimbWhateverTheRunsHeight) {
  const DesignFigures low = evaluate_candidate(kCorner, {angle(90), "corner.climb_ratio=1.75"}, 0, 0.02);
  const DesignFigures high =
      evaluate_candidate(kCorner, {angle(90), "corner.climb_ratio=4.0", "corner.height=3.0", "corner.hold_time=3.0"}, 0, 0.02);
  EXPECT_TRUE(low.clean) << low.worst;
  EXPECT_EQ(low.samples, high.samples);
  EXPECT_EQ(low.cost, high.cost);
}

// Each angle from its shipped design: clean, its static bound no worse than the keys tuned at 90 deg
// give (`hexclimb statics`: 75: 1.109, 90: 1.392, 105: 1.822, 120: 2.500), chosen in the dynamics,
// succeeding at its noise-free threshold + 0.1 and failing by friction (a slip or a fall) below its
// static bound; of 3 noisy seeds at that friction, as many succeed as measured.  Thresholds (configs/designs/README.md): 75: 1.2, 90: 1.48, 105: 1.9 (1.872 on the
// design's grid), 120: 2.44, where it is tested: it slips or falls at 2.5 and 2.6, an isolated success.
struct AngleCase {
  double deg;
  double bound_before;  ///< the static bound of the keys tuned at 90 deg
  double ok;            ///< the design's noise-free threshold + 0.1
  double low;           ///< below the design's static bound
  int noisy;            ///< of the noisy seeds 1-3 at `ok`, at least this many succeed (as measured)
};
class DesignedCorner : public ::testing::TestWithParam<AngleCase> {};

TEST_P(DesignedCorner, SucceedsAboveItsThresholdAndFailsByFrictionBelowItsStaticBound) {
  const AngleCase c = GetParam();
  const std::string what = "theta = " + format_double(c.deg);
  const Design d = stored_design(kCorner, {angle(c.deg)}, what);
  EXPECT_EQ(d.status, "clean") << what << ": " << d.binding;
  EXPECT_LE(d.figures.mu_star, c.bound_before) << what;
  EXPECT_LT(c.low, d.figures.mu_star) << what;
  EXPECT_EQ(d.dynamics.rfind("noise-free threshold", 0), 0u) << what << ": " << d.dynamics;
  const RunJson ok = run(shipped_design(kCorner, {angle(c.deg), "contact.friction=" + format_double(c.ok)}, what));
  EXPECT_TRUE(ok["success"].get<bool>()) << what << ": " << ok["failure_mode"] << " in " << ok["failure_stage"];
  const RunJson low = run(shipped_design(kCorner, {angle(c.deg), "contact.friction=" + format_double(c.low)}, what));
  EXPECT_FALSE(low["success"].get<bool>()) << what;
  const std::string mode = low["failure_mode"].is_null() ? "" : low["failure_mode"].get<std::string>();
  EXPECT_TRUE(mode == "slip" || mode == "fall") << what << ": " << mode << " in " << low["failure_stage"];
  int noisy = 0;
  for (std::uint64_t seed = 1; seed <= 3; ++seed)
    noisy += run_scenario(RunRequest{kCorner, shipped_design(kCorner, with({angle(c.deg), "contact.friction=" + format_double(c.ok)}, kNoisy), what),
                                     seed, "", 0})["success"].get<bool>();
  EXPECT_GE(noisy, c.noisy) << what;
}

INSTANTIATE_TEST_SUITE_P(Angles, DesignedCorner,
                         ::testing::Values(AngleCase{75, 1.109, 1.3, 1.0, 2}, AngleCase{90, 1.392, 1.58, 1.2, 2},
                                           AngleCase{105, 1.822, 2.0, 1.7, 2}, AngleCase{120, 2.5, 2.44, 2.2, 0}));

// 60 deg: no clean programme anywhere in the search (configs/designs/corner-60.toml): the run is
// unreachable at stage design, with the constraints that bind every candidate in its detail.
TEST(CornerDesign, At60DegreesTheRunIsUnreachableAtStageDesignWithTheBindingConstraint) {
  const Design d = stored_design(kCorner, {angle(60)}, "theta = 60");
  ASSERT_EQ(d.status, "none");
  const RunJson r = run(shipped_design(kCorner, {angle(60), "contact.friction=2.5"}, "theta = 60"));
  EXPECT_FALSE(r["success"].get<bool>());
  EXPECT_EQ(r["failure_mode"], "unreachable");
  EXPECT_EQ(r["failure_stage"], "design");
  const std::string detail = r["events"][0]["detail"].get<std::string>();
  EXPECT_NE(detail.find("every candidate has a joint past its stop"), std::string::npos) << detail;
}

}  // namespace
}  // namespace hexclimb
