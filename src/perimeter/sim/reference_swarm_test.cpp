// SPDX-License-Identifier: MIT
#include "perimeter/sim/reference_swarm.hpp"

#include <gtest/gtest.h>

#include <random>

#include "perimeter/sim/simulation.hpp"

namespace perimeter::sim {
namespace {

control::TeamParams team() {
  control::TeamParams t;
  t.augmented_radius = 0.61;
  t.epsilon = 0.1;
  t.v_max = 0.2;
  return t;
}

// The simulator's sensing (grid + R_i filter) hands the controller exactly
// what an all-pairs search would: the commands are bit-identical to calling
// the controller with every other robot (in index order).
TEST(ReferenceSwarm, CommandsEqualAllPairsController) {
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> U(-2.5, 2.5), Z(-3, -1), R(1.3, 2.0), r(0.1, 0.3);
  const control::Controller c(curve::make_paper_curve(), team());
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<RobotSpec> robots;
    while (robots.size() < 40) {
      RobotSpec s{static_cast<int>(robots.size()), Vec3(U(rng), U(rng), Z(rng)), {r(rng), R(rng)}};
      bool ok = true;
      for (const auto& o : robots) ok &= (o.position - s.position).norm() > 0.61;
      if (ok) robots.push_back(s);
    }
    ReferenceSwarm swarm(c, robots);
    std::vector<metrics::RobotPair> touch;
    swarm.compute_commands(0.0, touch);
    for (std::size_t i = 0; i < robots.size(); ++i) {
      std::vector<Vec3> others;
      std::vector<control::RobotId> ids;
      for (std::size_t j = 0; j < robots.size(); ++j) {
        if (j != i) {
          others.push_back(robots[j].position);
          ids.push_back(robots[j].id);
        }
      }
      control::ControlOutput o;
      c.compute(robots[i].position, robots[i].id, robots[i].params, others, ids, o);
      EXPECT_EQ(o.u, swarm.outputs()[i].u);
      EXPECT_EQ(o.v, swarm.outputs()[i].v);
      EXPECT_EQ(o.rho, swarm.outputs()[i].rho);
    }
  }
}

// Zero-order hold, eq. (1): q_{k+1} = q_k + dt v_k exactly, and the step
// metrics agree with a direct computation.
TEST(ReferenceSwarm, ZeroOrderHoldAndMetrics) {
  const control::Controller c(curve::make_paper_curve(), team());
  std::vector<RobotSpec> robots = {{0, Vec3(2.0, 0.1, -1.0), {0.3, 1.4}},
                                   {1, Vec3(2.0, 1.2, -1.1), {0.25, 1.5}},
                                   {2, Vec3(-1.0, 1.9, -1.3), {0.3, 1.4}}};
  ReferenceSwarm swarm(c, robots);
  std::vector<metrics::RobotPair> touch;
  for (int k = 0; k < 50; ++k) {
    const std::vector<Vec3> before(swarm.positions().begin(), swarm.positions().end());
    const metrics::StepMetrics m = swarm.compute_commands(0.02 * k, touch);
    double W = 0, speed = 0, dmin = INFINITY;
    for (std::size_t i = 0; i < 3; ++i) {
      W += c.curve().lyapunov(before[i]);
      speed += swarm.outputs()[i].v.norm();
      for (std::size_t j = i + 1; j < 3; ++j) dmin = std::min(dmin, (before[i] - before[j]).norm());
    }
    EXPECT_NEAR(m.W, W, 1e-12 * W);
    EXPECT_NEAR(m.sum_speed, speed, 1e-15);
    EXPECT_EQ(m.min_distance, dmin);
    swarm.advance(0.02);
    for (std::size_t i = 0; i < 3; ++i) {
      const Vec3 expect = before[i] + 0.02 * swarm.outputs()[i].v;
      EXPECT_EQ(swarm.positions()[i], expect);
    }
  }
  EXPECT_TRUE(touch.empty());
}

TEST(ReferenceSwarm, TouchingBodiesAreReported) {
  const control::Controller c(curve::make_paper_curve(), team());
  // 0.5 m apart with radii 0.3 + 0.25: the bodies overlap.
  ReferenceSwarm swarm(c, {{0, Vec3(2, 0, -1), {0.3, 1.4}}, {1, Vec3(2.5, 0, -1), {0.25, 1.4}}});
  std::vector<metrics::RobotPair> touch;
  const metrics::StepMetrics m = swarm.compute_commands(0, touch);
  ASSERT_EQ(touch.size(), 1u);
  EXPECT_EQ(touch[0], metrics::RobotPair(0, 1));
  EXPECT_NEAR(m.min_clearance, -0.05, 1e-12);
}

TEST(SimulationConfig, StepCount) {
  SimulationConfig c;
  c.dt = 0.02;
  c.duration = 60;
  EXPECT_EQ(c.steps(), 3000u);  // 60 / 0.02 = 2999.9999999999995 in doubles
  c.duration = 0.05;
  EXPECT_EQ(c.steps(), 3u);  // rounded up: the run covers the whole duration
}

}  // namespace
}  // namespace perimeter::sim
