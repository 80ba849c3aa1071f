// SPDX-License-Identifier: MIT
#include "perimeter/metrics/run_metrics.hpp"

#include <gtest/gtest.h>

namespace perimeter::metrics {
namespace {

StepMetrics step(double t, double W, double maxV, double speed, double dist = 2.0) {
  StepMetrics m;
  m.t = t;
  m.W = W;
  m.max_V = maxV;
  m.sum_speed = speed;
  m.min_distance = dist;
  m.min_clearance = dist - 0.6;
  return m;
}

// 3 robots, v_max = 0.2: the deadlock threshold is 1e-3 * 3 * 0.2 = 6e-4.
// 100 steps: the last 10% are steps 90..100.
TEST(RunMetrics, ConvergedRun) {
  RunMetrics r(3, 100, 0.2, 1e-4);
  for (std::size_t k = 0; k <= 100; ++k) {
    const double V = k < 50 ? 1.0 : 1e-5;  // below tolerance from step 50 (t = 5)
    r.record(k, step(0.1 * k, 3 * V, V, 0.6), {});
  }
  const RunSummary s = r.summary();
  EXPECT_TRUE(s.converged);
  EXPECT_FALSE(s.deadlock);
  EXPECT_DOUBLE_EQ(s.initial_W, 3.0);
  EXPECT_DOUBLE_EQ(s.final_W, 3e-5);
  ASSERT_TRUE(s.converged_time);
  EXPECT_DOUBLE_EQ(*s.converged_time, 5.0);
}

TEST(RunMetrics, DeadlockNeedsTheWholeTailStill) {
  RunMetrics stuck(3, 100, 0.2, 1e-4), moving(3, 100, 0.2, 1e-4);
  for (std::size_t k = 0; k <= 100; ++k) {
    stuck.record(k, step(0.1 * k, 1.0, 0.5, k >= 90 ? 5e-4 : 0.6), {});
    // One step of the tail above 6e-4: not a deadlock (slow circulation).
    moving.record(k, step(0.1 * k, 1.0, 0.5, k == 95 ? 7e-4 : 5e-4), {});
  }
  EXPECT_TRUE(stuck.summary().deadlock);
  EXPECT_FALSE(stuck.summary().converged);
  EXPECT_FALSE(moving.summary().deadlock);
}

TEST(RunMetrics, CollisionsCountPairsOnce) {
  RunMetrics r(4, 10, 0.2, 1e-4);
  for (std::size_t k = 0; k <= 10; ++k) {
    std::vector<RobotPair> touch;
    if (k >= 3 && k <= 5) touch.push_back({0, 2});
    if (k == 7) touch.push_back({1, 3});
    r.record(k, step(k, 1, 1, 1, k == 4 ? 0.5 : 2.0), touch);
  }
  const RunSummary s = r.summary();
  EXPECT_EQ(s.collisions, 2u);
  EXPECT_DOUBLE_EQ(s.min_distance, 0.5);
  EXPECT_DOUBLE_EQ(s.min_distance_time, 4.0);
  EXPECT_NEAR(s.min_clearance, -0.1, 1e-15);
}

}  // namespace
}  // namespace perimeter::metrics
