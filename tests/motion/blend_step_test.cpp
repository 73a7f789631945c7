#include <cmath>

#include <gtest/gtest.h>

#include "core/motion/blend.hpp"
#include "core/motion/step_cycle.hpp"

using namespace hexclimb;

TEST(Blend, ReachesOneAtNinetyEightPercentAndIsC1) {
  const double t0 = 2.0, T = 0.8;
  EXPECT_DOUBLE_EQ(blend(t0, t0, T).lambda, 0.0);
  EXPECT_NEAR(blend(t0 + 0.98 * T, t0, T).lambda, 1.0, 1e-12);
  EXPECT_DOUBLE_EQ(blend(t0 + T, t0, T).lambda_dot, 0.0);
  const double h = 1e-7;
  double max_jump = 0, max_fd_err = 0;
  for (double t = t0 - 0.1; t < t0 + T + 0.1; t += 1e-4) {
    const Blend a = blend(t, t0, T), b = blend(t + h, t0, T);
    max_jump = std::max(max_jump, std::fabs(b.lambda - a.lambda) + std::fabs(b.lambda_dot - a.lambda_dot) * h);
    const double fd = (b.lambda - blend(t - h, t0, T).lambda) / (2 * h);
    max_fd_err = std::max(max_fd_err, std::fabs(fd - a.lambda_dot));
    // λ̇ itself has no jump (continuity of the first derivative).
    EXPECT_LT(std::fabs(b.lambda_dot - a.lambda_dot), 1e-4) << "t = " << t;
  }
  EXPECT_LT(max_fd_err, 1e-5);
  EXPECT_LT(max_jump, 1e-5);
}

TEST(StepCycle, ContinuousAndAtRestAtLiftOffAndTouchDown) {
  StepCycle c{Eigen::Vector3d(0.1, 0.3, 0.0), Eigen::Vector3d(0.35, 0.32, 0.0), Eigen::Vector3d(0, 0, 1), 0.05};
  const double t0 = 1.0, T = 0.5;
  PointMotion a = step_cycle(c, t0, t0, T), b = step_cycle(c, t0 + T, t0, T);
  EXPECT_LT((a.p - c.A).norm(), 1e-12);
  EXPECT_LT((b.p - c.B).norm(), 1e-9);
  EXPECT_LT(a.v.norm(), 1e-12);
  EXPECT_LT(b.v.norm(), 1e-12);
  const double h = 1e-7;
  double apex = 0;
  for (double t = t0; t < t0 + T; t += 1e-3) {
    const PointMotion m = step_cycle(c, t, t0, T);
    const Eigen::Vector3d fd = (step_cycle(c, t + h, t0, T).p - step_cycle(c, t - h, t0, T).p) / (2 * h);
    EXPECT_LT((fd - m.v).norm(), 1e-5) << "t = " << t;
    EXPECT_LT((step_cycle(c, t + 1e-6, t0, T).v - m.v).norm(), 1e-3);
    apex = std::max(apex, m.p.z());
  }
  EXPECT_NEAR(apex, 0.05, 1e-4);
}
