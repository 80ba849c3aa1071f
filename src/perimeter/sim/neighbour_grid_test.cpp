// SPDX-License-Identifier: MIT
#include "perimeter/sim/neighbour_grid.hpp"

#include <gtest/gtest.h>

#include <random>

namespace perimeter::sim {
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

}  // namespace
}  // namespace perimeter::sim
