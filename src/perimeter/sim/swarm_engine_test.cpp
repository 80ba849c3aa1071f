// SPDX-License-Identifier: MIT
#include "perimeter/sim/swarm_engine.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "perimeter/curve/expression_function.hpp"
#include "perimeter/sim/reference_swarm.hpp"

namespace perimeter::sim {
namespace {

control::TeamParams team() {
  control::TeamParams t;
  t.augmented_radius = 0.61;
  t.epsilon = 0.1;
  t.v_max = 0.25;
  return t;
}

// A dense heterogeneous cloud around the paper's curve: every robot has
// neighbours, every branch of the modulation runs.
std::vector<RobotSpec> cloud(std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(-3.5, 3.5), Z(-3.5, -0.5), R(1.3, 2.0), r(0.12, 0.3);
  std::vector<RobotSpec> robots;
  while (robots.size() < n) {
    RobotSpec s{static_cast<int>(1000 + 3 * robots.size()), Vec3(U(rng), U(rng), Z(rng)), {r(rng), R(rng)}};
    bool ok = true;
    for (const auto& o : robots) ok &= (o.position - s.position).norm() > 0.61;
    if (ok) robots.push_back(s);
  }
  return robots;
}

// The engine (cell-ordered storage, Verlet lists, chunks on threads) moves
// every robot exactly as the reference simulator does (whose commands equal
// handing each robot every other robot): bit for bit, step after step.
TEST(SwarmEngine, BitIdenticalToReferenceSimulator) {
  const auto robots = cloud(260, 4);
  const control::Controller c(curve::make_paper_curve(), team());
  ReferenceSwarm ref(c, robots);
  EngineOptions opt;
  opt.threads = 2;
  opt.chunk = 37;  // many chunks, uneven last one
  SwarmEngine eng(c, robots, opt);
  std::vector<metrics::RobotPair> t1, t2;
  for (int k = 0; k < 400; ++k) {
    const auto m1 = ref.compute_commands(0.02 * k, t1);
    const auto m2 = eng.compute_commands(0.02 * k, t2);
    for (std::size_t i = 0; i < robots.size(); ++i) {
      ASSERT_EQ(ref.outputs()[i].v, eng.command(i).v) << "step " << k << " robot " << i;
      ASSERT_EQ(ref.outputs()[i].phi, eng.command(i).phi);
      ASSERT_EQ(ref.outputs()[i].rho, eng.command(i).rho);
    }
    EXPECT_NEAR(m1.W, m2.W, 1e-12 * m1.W);  // sums in another order
    EXPECT_EQ(m1.min_distance, m2.min_distance);
    EXPECT_EQ(m1.min_clearance, m2.min_clearance);
    ref.advance(0.02);
    eng.advance(0.02);
  }
  for (std::size_t i = 0; i < robots.size(); ++i) {
    EXPECT_EQ(ref.positions()[i], eng.position(i));
    EXPECT_EQ(eng.id(i), robots[i].id);
  }
  EXPECT_GT(eng.list_rebuilds(), 3u);  // lists were reused and rebuilt
}

// Same scenario on 1, 2 and 3 threads: the same bytes (metrics included).
TEST(SwarmEngine, ThreadCountDoesNotChangeAnyBit) {
  const auto robots = cloud(300, 8);
  const control::Controller c(curve::Curve(curve::make_expression_function("x^2/4 + y^2/2 - 2 + 0.1*sin(x*y)"),
                                           curve::make_expression_function("0.3*x - 2"), 1.0),
                              team());
  std::vector<std::vector<double>> traces;
  for (const unsigned threads : {1u, 2u, 3u}) {
    EngineOptions opt;
    opt.threads = threads;
    opt.chunk = 64;
    SwarmEngine eng(c, robots, opt);
    std::vector<double> trace;
    std::vector<metrics::RobotPair> touch;
    for (int k = 0; k < 150; ++k) {
      const auto m = eng.compute_commands(0.02 * k, touch);
      trace.insert(trace.end(), {m.W, m.max_V, m.sum_speed, m.min_distance, m.min_clearance});
      eng.advance(0.02);
    }
    for (std::size_t i = 0; i < robots.size(); ++i) {
      trace.insert(trace.end(), {eng.position(i).x(), eng.position(i).y(), eng.position(i).z()});
    }
    traces.push_back(trace);
  }
  EXPECT_EQ(traces[0], traces[1]);
  EXPECT_EQ(traces[0], traces[2]);
}

// A sparse team (every pair farther than any sensing range): both
// simulators fall back to all pairs and report the exact smallest distance.
TEST(SwarmEngine, SparseTeamMinimumDistanceIsExact) {
  const control::Controller c(curve::make_paper_curve(), team());
  const std::vector<RobotSpec> robots = {{0, Vec3(2.2, 0, -1), {0.3, 1.4}},
                                         {1, Vec3(0, 2.2, -1), {0.3, 1.4}},
                                         {2, Vec3(-2.2, 0.3, -1), {0.3, 1.4}}};
  // Hand values: |0-1| = 2.2 sqrt(2) = 3.111, |1-2| = sqrt(2.2^2 + 1.9^2) = sqrt(8.45) = 2.907,
  // |0-2| = sqrt(4.4^2 + 0.3^2) = 4.410: the smallest is sqrt(8.45).
  ReferenceSwarm ref(c, robots);
  SwarmEngine eng(c, robots);
  std::vector<metrics::RobotPair> touch;
  EXPECT_DOUBLE_EQ(ref.compute_commands(0, touch).min_distance, std::sqrt(8.45));
  EXPECT_DOUBLE_EQ(eng.compute_commands(0, touch).min_distance, std::sqrt(8.45));
}

// The Verlet skin is a cost, not a behaviour: a narrow, a wide and the
// engine's own choice give the same commands and positions bit for bit. The
// choice (EngineOptions::skin = 0): the wide skin, and the narrow one from
// the next rebuild on for a team in cache whose lists grow with it (a
// dense cloud), not for one whose lists do not (a ring of robots 1.45 m
// apart with R = 1.4: two neighbours at either skin) nor for a team of
// 16384 robots. W and the sum of speeds are summed in cell order: equal to
// rounding.
TEST(SwarmEngine, SkinChangesNoCommandAndIsChosenFromTheLists) {
  // A ring of 200 robots on a circle of radius rho, 1.45 m apart.
  const double rho = 1.45 / (2.0 * std::sin(M_PI / 200.0));
  const control::Controller ring_c(
      curve::Curve(curve::make_expression_function("x^2 + y^2 - " + std::to_string(rho * rho)),
                   curve::make_expression_function("0"), 1.0),
      team());
  const control::Controller cloud_c(curve::make_paper_curve(), team());
  std::vector<RobotSpec> ring;
  for (int i = 0; i < 200; ++i) {
    const double a = 2.0 * M_PI * i / 200.0;
    ring.push_back({i, Vec3(rho * std::cos(a), rho * std::sin(a), 0.0), {0.3, 1.4}});
  }
  struct Case {
    const control::Controller* c;
    std::vector<RobotSpec> robots;
    double base;     // max_i max(R_i, r_i + max_j r_j)
    bool narrowed;   // the engine's choice goes narrow
  };
  const auto dense = cloud(260, 4);  // BitIdenticalToReferenceSimulator's: it moves
  double dense_base = 0.0, r_max = 0.0;
  for (const auto& r : dense) r_max = std::max(r_max, r.params.radius);
  for (const auto& r : dense) dense_base = std::max({dense_base, r.params.sensing_radius, r.params.radius + r_max});
  for (const Case& k : {Case{&cloud_c, dense, dense_base, true}, Case{&ring_c, ring, 1.4, false}}) {
    std::vector<std::vector<double>> traces;
    std::vector<double> sums;  // W and the sum of speeds
    for (const double skin : {EngineOptions::kNarrowSkin * k.base, EngineOptions::kWideSkin * k.base, 0.0}) {
      EngineOptions opt;
      opt.threads = 2;
      opt.chunk = 64;
      opt.skin = skin;
      SwarmEngine eng(*k.c, k.robots, opt);
      if (skin == 0.0) EXPECT_DOUBLE_EQ(eng.list_radius(), k.base * (1.0 + EngineOptions::kWideSkin));
      std::vector<double> trace;
      std::vector<metrics::RobotPair> touch;
      for (int step = 0; step < 400; ++step) {
        const auto m = eng.compute_commands(0.02 * step, touch);
        if (skin == 0.0 && step == 0) {  // chosen at the first build, for the next
          EXPECT_DOUBLE_EQ(eng.list_radius(),
                           k.base * (1.0 + (k.narrowed ? EngineOptions::kNarrowSkin : EngineOptions::kWideSkin)));
        }
        sums.insert(sums.end(), {m.W, m.sum_speed});
        trace.insert(trace.end(), {m.max_V, m.min_distance, m.min_clearance});
        for (std::size_t i = 0; i < k.robots.size(); ++i) {
          trace.insert(trace.end(), {eng.command(i).v.x(), eng.command(i).v.y(), eng.command(i).v.z(), eng.command(i).phi,
                                     eng.command(i).lambda, eng.command(i).rho});
        }
        eng.advance(0.02);
      }
      EXPECT_GT(eng.list_rebuilds(), 2u);
      traces.push_back(std::move(trace));
    }
    EXPECT_EQ(traces[0], traces[1]);
    EXPECT_EQ(traces[0], traces[2]);
    const std::size_t n = sums.size() / 3;
    for (std::size_t s = 0; s < n; ++s) {
      EXPECT_NEAR(sums[s], sums[n + s], 1e-12 * sums[s]);
      EXPECT_NEAR(sums[s], sums[2 * n + s], 1e-12 * sums[s]);
    }
  }
  // A team of 16384 (not in cache: rebuilds cost more than longer lists)
  // keeps the wide skin even where its lists grow: a lattice spaced 0.8 m.
  std::vector<RobotSpec> lattice;
  for (int i = 0; i < 32; ++i)
    for (int j = 0; j < 32; ++j)
      for (int l = 0; l < 16; ++l)
        lattice.push_back({static_cast<int>(lattice.size()), Vec3(0.8 * i - 12.0, 0.8 * j - 12.0, -0.8 * l - 0.5), {0.3, 1.4}});
  ASSERT_EQ(lattice.size(), EngineOptions::kCachedTeam);
  SwarmEngine big(cloud_c, lattice);
  std::vector<metrics::RobotPair> touch;
  for (int step = 0; step < 3; ++step) {
    big.compute_commands(0.02 * step, touch);
    big.advance(0.02);
  }
  EXPECT_DOUBLE_EQ(big.list_radius(), 1.4 * (1.0 + EngineOptions::kWideSkin));
  lattice.pop_back();  // one fewer: in cache, and its lists grow, so narrow
  SwarmEngine cached(cloud_c, lattice);
  for (int step = 0; step < 3; ++step) {
    cached.compute_commands(0.02 * step, touch);
    cached.advance(0.02);
  }
  EXPECT_DOUBLE_EQ(cached.list_radius(), 1.4 * (1.0 + EngineOptions::kNarrowSkin));
}

TEST(SwarmEngine, ReportsTouchingPairsAndNonFinite) {
  const control::Controller c(curve::make_paper_curve(), team());
  SwarmEngine eng(c, {{0, Vec3(2, 0, -1), {0.3, 1.4}}, {1, Vec3(2.5, 0, -1), {0.25, 1.4}}, {2, Vec3(-2, 0, -1), {0.3, 1.4}}});
  std::vector<metrics::RobotPair> touch;
  const auto m = eng.compute_commands(0, touch);
  ASSERT_EQ(touch.size(), 1u);
  EXPECT_EQ(touch[0], metrics::RobotPair(0, 1));
  EXPECT_NEAR(m.min_clearance, -0.05, 1e-12);
  EXPECT_FALSE(eng.first_non_finite());
  const control::Controller bad(curve::Curve(curve::make_expression_function("x^2 + y^2 - 9"),
                                             curve::make_expression_function("log(x)"), 1.0),
                                team());
  SwarmEngine eng2(bad, {{0, Vec3(2, 0, -1), {0.3, 1.4}}, {7, Vec3(-2, 0, -1), {0.3, 1.4}}});
  eng2.compute_commands(0, touch);
  ASSERT_TRUE(eng2.first_non_finite());
  EXPECT_EQ(*eng2.first_non_finite(), 1u);
}


// Issue 14: robots far out (beyond the cell grid's 2^21 cells per axis, so in
// clamped boundary cells) at the start of a chunk left that chunk's cursors
// unset and the list build read out of bounds (a segfault). The engine must
// match the reference simulator (every pair examined) bit for bit, with far
// robots in every boundary row and pairs of close robots far out.
TEST(SwarmEngine, FarRobotsInBoundaryCellsMatchReference) {
  auto robots = cloud(40, 11);
  const std::vector<Vec3> far = {Vec3(0, 0, -1e7),       Vec3(0.5, 0, -1e7),    Vec3(2.2, 0, 1e7),
                                 Vec3(0, -3e6, -1),      Vec3(0, 3e6, -1),      Vec3(-1e7, 0, -1),
                                 Vec3(1e7, 1e7, 1e7),    Vec3(1e7, 1e7, 1e7 + 0.7), Vec3(-2e6, -2e6, -2e6)};
  for (std::size_t k = 0; k < far.size(); ++k) robots.push_back({static_cast<int>(5000 + k), far[k], {0.3, 1.4}});
  const control::Controller c(curve::make_paper_curve(), team());
  ReferenceSwarm ref(c, robots);
  for (const std::size_t chunk : {2u, 3u, 7u}) {
    EngineOptions opt;
    opt.threads = 2;
    opt.chunk = chunk;
    SwarmEngine eng(c, robots, opt);
    std::vector<metrics::RobotPair> t1, t2;
    const auto m1 = ref.compute_commands(0, t1);
    const auto m2 = eng.compute_commands(0, t2);
    for (std::size_t i = 0; i < robots.size(); ++i) {
      ASSERT_EQ(ref.outputs()[i].v, eng.command(i).v) << "chunk " << chunk << " robot " << i;
      ASSERT_EQ(ref.outputs()[i].rho, eng.command(i).rho) << "chunk " << chunk << " robot " << i;
    }
    EXPECT_EQ(m1.min_distance, m2.min_distance);
  }
}

// Coordinates anywhere in the finite range (and inf, NaN: a robot that has
// already gone bad) map to a cell: the lists still hold exactly the close
// pairs. Hand count: two pairs of coincident robots at +-1e300, each robot
// one neighbour; the robots at inf and NaN none: 4 entries over 6 robots.
TEST(SwarmEngine, AnyCoordinateMapsToACell) {
  const double inf = std::numeric_limits<double>::infinity();
  const std::vector<RobotSpec> robots = {{0, Vec3(1e300, -1e300, 1e300), {0.3, 1.4}},
                                         {1, Vec3(1e300, -1e300, 1e300), {0.3, 1.4}},
                                         {2, Vec3(-1e300, 1e300, -1e300), {0.3, 1.4}},
                                         {3, Vec3(-1e300, 1e300, -1e300), {0.3, 1.4}},
                                         {4, Vec3(inf, 0, -inf), {0.3, 1.4}},
                                         {5, Vec3(std::nan(""), 0, 0), {0.3, 1.4}}};
  const control::Controller c(curve::make_paper_curve(), team());
  EngineOptions opt;
  opt.chunk = 2;
  SwarmEngine eng(c, robots, opt);
  std::vector<metrics::RobotPair> touch;
  eng.compute_commands(0, touch);
  EXPECT_DOUBLE_EQ(eng.mean_list_length(), 4.0 / 6.0);
  EXPECT_TRUE(eng.first_non_finite());
}

}  // namespace
}  // namespace perimeter::sim
