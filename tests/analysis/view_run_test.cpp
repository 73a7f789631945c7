// A run with its frames for a view (run_scenario_with_frames): one simulation gives the
// result and the frames, the result bit-identical to a run without them.
#include <gtest/gtest.h>

#include "analysis/view_replay.hpp"
#include "experiments/run.hpp"

using namespace hexclimb;

namespace {
RunRequest noisy_walk() {
  RunRequest req;
  req.scenario_path = HEXCLIMB_SOURCE_DIR "/configs/scenarios/walk.toml";
  req.overrides = {"walk.distance=0.2", "perturb.noise.angle_rad=0.004"};
  req.seed = 5;
  return req;
}
}  // namespace

TEST(ViewRun, TheResultWithFramesIsBitIdenticalToTheResultWithout) {
  const RunRequest req = noisy_walk();
  const RunJson plain = run_scenario(req);
  ViewRun v;
  const RunJson viewed = run_scenario_with_frames(req, v);
  EXPECT_EQ(physical_part(plain).dump(), physical_part(viewed).dump());
  // And the frames are those of that very run: one at t = 0 and one after each step.
  ASSERT_FALSE(v.frames.empty());
  EXPECT_EQ(std::int64_t(v.frames.size()), viewed["steps"].get<std::int64_t>() + 1);
  EXPECT_EQ(v.frames.front().t, 0.0);
  EXPECT_EQ(v.frames.front().body_p, v.result.body_initial);
  EXPECT_LT((v.frames.back().body_p - v.result.body_final).norm(), 1e-3);
  EXPECT_EQ(v.result.steps, viewed["steps"].get<std::int64_t>());
  EXPECT_EQ(v.scenario.manoeuvre, viewed["manoeuvre"].get<std::string>());
}

TEST(ViewRun, RunWithFramesReturnsTheRunsOwnJson) {
  const RunRequest req = noisy_walk();
  const RunWithFrames r = run_with_frames(req);
  EXPECT_EQ(physical_part(r.json).dump(), physical_part(run_scenario(req)).dump());
  EXPECT_EQ(r.view.result.body_final.x(), r.json["body_final"]["x"].get<double>());
}
