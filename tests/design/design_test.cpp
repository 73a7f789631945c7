// hexclimb design (experiments/design/design.hpp): the search, its file, where designs live, and
// the rim climb over the pole's radius from the shipped designs (configs/designs/).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "experiments/design/design.hpp"
#include "experiments/run.hpp"
#include "experiments/scenario.hpp"
#include "tests/design/shipped_design.hpp"
#include "tests/sim/pole_rim.hpp"

namespace hexclimb {
namespace {

const std::string kPole = "configs/scenarios/pole_climb.toml";

std::string radius(double r) { return "pole.radius=" + format_double(r); }

// A short pole (h/a 1.6: one climbing cycle): a candidate's dry run and statics take a fraction of a second.
std::vector<std::string> short_rim(double r, const std::vector<std::string>& sets = {}) {
  return rim_climb(with({radius(r), "pole.height=0.96"}, sets));
}

RunJson run(const std::vector<std::string>& overrides, std::uint64_t seed = 0) {
  return run_scenario(RunRequest{kPole, overrides, seed, "", 0});
}

// The overrides of a rim climb at radius r from its shipped design.
std::vector<std::string> designed_rim(double r, const std::vector<std::string>& sets = {}) {
  return shipped_design(kPole, rim_climb(with({radius(r)}, sets)), "r = " + format_double(r));
}

TEST(Design, TheSearchIsTheSameOnOneAndTwoThreadsAndItsFileReadsBack) {
  DesignOptions o;
  o.budget = 17;  // the start and two generations
  o.threads = 1;
  const Design one = design_programme(kPole, short_rim(0.24), o);
  o.threads = 2;
  const Design two = design_programme(kPole, short_rim(0.24), o);
  EXPECT_EQ(one.canonical(), two.canonical());
  EXPECT_EQ(one.evaluations, 17);
  EXPECT_EQ(one.status, "clean") << one.binding;  // it starts from the keys tuned for r = 0.24
  // The chosen candidate is what the file says: evaluating its keys gives its figures.
  std::vector<std::string> keys;
  for (const auto& [k, v] : one.keys) keys.push_back(k + "=" + format_double(v));
  const DesignFigures again = evaluate_candidate(kPole, with(short_rim(0.24), keys), 0, o.sample_s);
  EXPECT_EQ(again.cost, one.figures.cost);
  EXPECT_EQ(again.clean, one.figures.clean);
  const Design back = parse_design(one.toml(), "test");
  EXPECT_EQ(back.canonical(), one.canonical());
  EXPECT_EQ(back.overlay(), one.overlay());
  // No clean candidate has a larger cost than an unclean one.
  if (one.figures.clean) EXPECT_LT(one.figures.cost, kUncleanCost);
}

TEST(Design, TheDigestFollowsTheGeometryAndPinnedKeysNotTheDrivesNorTheFriction) {
  const std::string base = design_digest(kPole, rim_climb({radius(0.30)}));
  EXPECT_EQ(base, design_digest(kPole, rim_climb({radius(0.30), "contact.friction=0.7", "drive.beta.kp=300",
                                                  "perturb.noise.angle_rad=0.0005", "pole.until=\"top\""})));
  EXPECT_NE(base, design_digest(kPole, rim_climb({radius(0.33)})));
  EXPECT_NE(base, design_digest(kPole, rim_climb({radius(0.30), "robot.l2=0.21"})));
  EXPECT_NE(base, design_digest(kPole, rim_climb({radius(0.30), "pole.belly_clearance=0.04"})));  // pinned
  EXPECT_NE(base, design_digest(kPole, rim_climb({radius(0.30), "control.stance_press_share=1.0"})));  // torque share
  // A pinned free key is not searched.
  DesignOptions o;
  o.budget = 1;
  const Design d = design_programme(kPole, short_rim(0.30, {"pole.belly_clearance=0.04"}), o);
  EXPECT_TRUE(std::none_of(d.keys.begin(), d.keys.end(), [](const auto& kv) { return kv.first == "pole.belly_clearance"; }));
  EXPECT_FALSE(d.keys.empty());
}

// A pole thinner than the hips are wide (b/2 + hip offset = 0.18 m): every foothold on it lies
// inboard of its hip, so alpha passes its stop (1.4 rad) wherever the search puts it.
TEST(Design, APoleThinnerThanTheLegsCanGraspIsUnreachableAtStageDesign) {
  DesignOptions o;
  o.budget = 9;
  const Design d = design_programme(kPole, short_rim(0.12), o);
  ASSERT_EQ(d.status, "none") << d.binding;
  EXPECT_NE(d.binding.find("every candidate has a joint past its stop"), std::string::npos) << d.binding;
  const RunJson r = run(with(short_rim(0.12, {"contact.friction=1.5"}), d.overlay()));
  EXPECT_FALSE(r["success"].get<bool>());
  EXPECT_EQ(r["failure_mode"], "unreachable");
  EXPECT_EQ(r["failure_stage"], "design");
  EXPECT_EQ(r["failure_time_s"].get<double>(), 0.0);
  const std::string detail = r["events"][0]["detail"].get<std::string>();
  EXPECT_NE(detail.find("joint past its stop"), std::string::npos) << detail;
}

TEST(Design, AStoredDesignIsFoundByItsDigestAndARunWithoutOneKeepsItsKeys) {
  const std::vector<std::string> ov = rim_climb({radius(0.30)});
  const std::string digest = design_digest(kPole, ov);
  std::string path;
  const auto d = find_design(kPole, digest, &path);
  ASSERT_TRUE(d.has_value()) << "no shipped design of digest " << digest;
  EXPECT_EQ(d->status, "clean");
  EXPECT_NE(path.find("configs/designs/"), std::string::npos) << path;
  // The overlay comes before the run's own overrides, and sets the design's digest.
  const auto with_design = designed_overrides(kPole, with(ov, {"contact.friction=0.8"}), false, DesignOptions{});
  ASSERT_TRUE(with_design.has_value());
  EXPECT_EQ(with_design->back(), "contact.friction=0.8");
  const ParamSet p = load_params(kPole, *with_design).params;
  for (const auto& [k, v] : d->keys) EXPECT_EQ(p.real(k), v) << k;
  EXPECT_EQ(p.string("design.digest"), digest);
  // A free key the run gives pins it: another design (none stored for it).
  EXPECT_FALSE(designed_overrides(kPole, with(ov, {"pole.step_height=0.05"}), false, DesignOptions{}).has_value());
  // A geometry with no stored design: nullopt, and a note that says so.
  std::string note;
  EXPECT_FALSE(designed_overrides(kPole, rim_climb({radius(0.31)}), false, DesignOptions{}, &note).has_value());
  EXPECT_NE(note.find("no stored design"), std::string::npos) << note;
}

// The rim climb over the pole's radius, each radius from its shipped design: it succeeds at its
// noise-free threshold + 0.1 and fails by a slip below its static bound (mu* at the presses' torque
// share 0.7; configs/designs/README.md gives both figures of each radius).
struct RadiusCase {
  double r;
  double ok;   ///< the noise-free threshold + 0.1
  double low;  ///< below the design's static bound
};
class DesignedRim : public ::testing::TestWithParam<RadiusCase> {};

TEST_P(DesignedRim, SucceedsAboveItsThresholdAndSlipsBelowItsStaticBound) {
  const RadiusCase c = GetParam();
  const RunJson ok = run(designed_rim(c.r, {"contact.friction=" + format_double(c.ok)}));
  EXPECT_TRUE(ok["success"].get<bool>()) << "r = " << c.r << ": " << ok["failure_mode"] << " in " << ok["failure_stage"];
  const RunJson low = run(designed_rim(c.r, {"contact.friction=" + format_double(c.low)}));
  EXPECT_FALSE(low["success"].get<bool>()) << "r = " << c.r;
  EXPECT_EQ(low["failure_mode"], "slip") << "r = " << c.r << " in " << low["failure_stage"];
}

// r/a 0.4 ... 0.6; threshold / bound: 0.24: 0.5 / 0.434, 0.27: 0.6 / 0.494, 0.30: 0.7 / 0.641,
// 0.33: 1.0 / 0.917, 0.36: 1.0 / 0.924.
INSTANTIATE_TEST_SUITE_P(Radii, DesignedRim,
                         ::testing::Values(RadiusCase{0.24, 0.6, 0.4}, RadiusCase{0.27, 0.7, 0.4},
                                           RadiusCase{0.30, 0.8, 0.6}, RadiusCase{0.33, 1.1, 0.8},
                                           RadiusCase{0.36, 1.1, 0.9}));

// r/a 0.3 and 0.35: no clean programme (configs/designs/pole_climb-rim-r0.18.toml, -r0.21.toml), so
// the runs are unreachable at stage design with the constraint that binds every candidate.
TEST(Design, TheShippedThinPolesAreUnreachableAtStageDesign) {
  for (double r : {0.18, 0.21}) {
    const RunJson j = run(designed_rim(r, {"contact.friction=1.5"}));
    EXPECT_EQ(j["failure_mode"], "unreachable") << "r = " << r;
    EXPECT_EQ(j["failure_stage"], "design") << "r = " << r;
    const std::string detail = j["events"][0]["detail"].get<std::string>();
    EXPECT_NE(detail.find("every candidate has a joint past its stop"), std::string::npos) << "r = " << r << ": " << detail;
  }
}

}  // namespace
}  // namespace hexclimb
