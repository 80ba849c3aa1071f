// SPDX-License-Identifier: MIT
#include "perimeter/metrics/team_metrics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace perimeter::metrics {
namespace {

TEST(TeamMetrics, LyapunovAndTouching) {
  EXPECT_EQ(lyapunov_V(3.0, 4.0), 25.0);  // Lemma 1
  EXPECT_TRUE(touching(0.6, 0.3, 0.3));   // clearance 0 touches
  EXPECT_FALSE(touching(0.61, 0.3, 0.3));
}

TEST(TeamMetrics, RobotsAndPairs) {
  TeamAccumulator a;
  a.add_robot(lyapunov_V(1.0, 1.0), 0.5);
  a.add_robot(lyapunov_V(0.0, 3.0), 0.25);
  std::vector<RobotPair> touch;
  a.add_pair(0, 1, 0.5, 0.3, 0.3, touch);
  a.add_pair(0, 2, 2.0, 0.3, 0.3, touch);
  const StepMetrics m = a.step(1.5);
  EXPECT_EQ(m.t, 1.5);
  EXPECT_EQ(m.W, 11.0);  // eq. (6)
  EXPECT_EQ(m.max_V, 9.0);
  EXPECT_EQ(m.sum_speed, 0.75);
  EXPECT_EQ(m.min_distance, 0.5);
  EXPECT_DOUBLE_EQ(m.min_clearance, -0.1);
  ASSERT_EQ(touch.size(), 1u);
  EXPECT_EQ(touch[0], RobotPair(0, 1));
}

// Chunks combined in chunk order: the chunks' partial sums added in order.
TEST(TeamMetrics, ChunksCombineInOrder) {
  TeamAccumulator c1, c2;
  for (int i = 0; i < 100; ++i) {
    TeamAccumulator& c = i < 60 ? c1 : c2;
    c.add_robot(1.0 / (1.0 + i * 0.37), std::sqrt(0.1 * i));
  }
  c2.add_pair(1.25, 0.25, 0.25);
  TeamAccumulator total;
  total.combine(c1);
  total.combine(c2);
  EXPECT_EQ(total.W, 0.0 + c1.W + c2.W);
  EXPECT_EQ(total.sum_speed, 0.0 + c1.sum_speed + c2.sum_speed);
  EXPECT_EQ(total.max_V, 1.0);
  EXPECT_EQ(total.min_distance, 1.25);
  EXPECT_EQ(total.min_clearance, 0.75);
}

TEST(TeamMetrics, AllPairsFallback) {
  const std::vector<Vec3> q = {Vec3(0, 0, 0), Vec3(5, 0, 0), Vec3(0, 3, 0)};
  const auto radius = [](std::size_t i) { return i == 2 ? 0.5 : 0.25; };
  TeamAccumulator a;
  add_all_pairs_if_none(a, q, radius);
  EXPECT_EQ(a.min_distance, 3.0);
  EXPECT_EQ(a.min_clearance, 3.0 - 0.25 - 0.5);
  // A pair already fed: no fallback.
  TeamAccumulator b;
  b.add_pair(4.0, 0.1, 0.1);
  add_all_pairs_if_none(b, q, radius);
  EXPECT_EQ(b.min_distance, 4.0);
  // One robot: nothing to pair.
  TeamAccumulator c;
  add_all_pairs_if_none(c, std::span<const Vec3>(q.data(), 1), radius);
  EXPECT_TRUE(std::isinf(c.min_distance));
}

}  // namespace
}  // namespace perimeter::metrics
