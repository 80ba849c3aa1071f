// SPDX-License-Identifier: MIT
#include "perimeter/core/spatial_hash.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <random>

#include "perimeter/core/random.hpp"

namespace perimeter::spatial {
namespace {

// Oracle: brute force over all pairs. The grid must return a superset of
// {j : |q_i - q_j| <= h}, sorted, without duplicates, and nothing outside
// the 27 cells (so every candidate is within 2 sqrt(3) h).
TEST(NeighbourGrid, MatchesBruteForceOnRandomClouds) {
  std::mt19937_64 rng(5);
  for (const double spread : {0.5, 3.0, 50.0}) {
    std::uniform_real_distribution<double> U(-spread, spread);
    std::vector<Vec3> p(700);
    for (auto& v : p) v = Vec3(U(rng), U(rng), U(rng));
    // A crowded clump too (robots piling onto a curve).
    for (int k = 0; k < 100; ++k) p[k] = Vec3(0.01 * k, 0.0, 0.0);
    NeighbourGrid g;
    const double h = 1.0;
    g.build(p, h);
    std::vector<std::uint32_t> c;
    for (std::size_t i = 0; i < p.size(); ++i) {
      c.clear();
      g.candidates(i, c);
      EXPECT_TRUE(std::is_sorted(c.begin(), c.end()));
      EXPECT_EQ(std::adjacent_find(c.begin(), c.end()), c.end());
      for (const auto j : c) {
        EXPECT_NE(j, i);
        EXPECT_LE((p[i] - p[j]).norm(), 2.0 * std::sqrt(3.0) * h + 1e-12);
      }
      for (std::size_t j = 0; j < p.size(); ++j) {
        if (j != i && (p[i] - p[j]).norm() <= h) {
          EXPECT_TRUE(std::binary_search(c.begin(), c.end(), static_cast<std::uint32_t>(j)))
              << i << " misses " << j;
        }
      }
    }
  }
}

TEST(NeighbourGrid, FarApartAndHugeCoordinatesStayBounded) {
  // Robots 1e9 m apart: no dense grid, so memory stays O(N).
  std::vector<Vec3> p = {Vec3(0, 0, 0), Vec3(1e9, 0, 0), Vec3(-1e12, 5e11, 3), Vec3(0.5, 0, 0)};
  NeighbourGrid g;
  g.build(p, 1.4);
  std::vector<std::uint32_t> c;
  g.candidates(0, c);
  EXPECT_EQ(c, std::vector<std::uint32_t>({3}));
  EXPECT_LT(g.memory_bytes(), 1024u);
}

TEST(CellCoord, ClampsEveryDoubleIncludingNanAndInfinities) {
  // By hand: floor(v / h) inside the range; the bounds outside; NaN and
  // -inf the lower bound, +inf the upper (no out-of-range cast).
  EXPECT_EQ(cell_coord(2.5, 1.0, -10, 10), 2);
  EXPECT_EQ(cell_coord(-0.1, 1.0, -10, 10), -1);
  EXPECT_EQ(cell_coord(1e300, 1.0, -10, 10), 10);
  EXPECT_EQ(cell_coord(-1e300, 1.0, -10, 10), -10);
  EXPECT_EQ(cell_coord(std::numeric_limits<double>::quiet_NaN(), 1.0, -10, 10), -10);
  EXPECT_EQ(cell_coord(std::numeric_limits<double>::infinity(), 1.0, -10, 10), 10);
  EXPECT_EQ(cell_coord(-std::numeric_limits<double>::infinity(), 1.0, -10, 10), -10);
  const Cell far = cell_of(Vec3(1e300, -1e300, std::numeric_limits<double>::quiet_NaN()), 1.0);
  EXPECT_EQ(far, (Cell{1 << 30, -(1 << 30), -(1 << 30)}));
}

TEST(NeighbourGrid, NonFinitePositionsBuildAndAreNeverNearFiniteOnes) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<Vec3> p = {Vec3(0, 0, 0), Vec3(nan, 0, 0), Vec3(0.3, 0, 0),
                         Vec3(std::numeric_limits<double>::infinity(), 0, 0)};
  NeighbourGrid g;
  g.build(p, 1.0);
  std::vector<std::uint32_t> c;
  g.candidates(0, c);
  EXPECT_EQ(c, std::vector<std::uint32_t>({2}));
}

// Oracle: brute force. Points inserted one by one; any_within(p, d) is true
// exactly when some inserted point lies within d <= h of p.
TEST(PointHash, AnyWithinMatchesBruteForceAsPointsAreInserted) {
  random::Stream rng(11);
  std::vector<Vec3> pts;
  const double h = 0.5;
  PointHash hash(pts, h);
  for (int k = 0; k < 600; ++k) {
    const Vec3 q(4 * rng.uniform() - 2, 4 * rng.uniform() - 2, rng.uniform());
    const double d = h * rng.uniform();
    bool brute = false;
    for (const Vec3& x : pts) brute = brute || (x - q).norm() <= d;
    ASSERT_EQ(hash.any_within(q, d), brute) << k;
    if (k % 2 == 0) {
      pts.push_back(q);
      hash.insert(static_cast<std::uint32_t>(pts.size() - 1));
    }
  }
  // around() visits each inserted point of the 27 cells once.
  std::vector<int> seen(pts.size(), 0);
  hash.around(Vec3(0, 0, 0.5), [&](std::uint32_t j) { ++seen[j]; });
  for (std::size_t j = 0; j < pts.size(); ++j) {
    EXPECT_LE(seen[j], 1);
    if ((pts[j] - Vec3(0, 0, 0.5)).norm() <= h) EXPECT_EQ(seen[j], 1) << j;
  }
}

}  // namespace
}  // namespace perimeter::spatial
