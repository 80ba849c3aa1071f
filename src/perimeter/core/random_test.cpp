// SPDX-License-Identifier: MIT
#include "perimeter/core/random.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <vector>

namespace perimeter::random {
namespace {

// The reference splitmix64 sequence from seed 0 (Vigna's splitmix64.c).
TEST(Random, SplitMix64Reference) {
  Stream s(0);
  EXPECT_EQ(s.next(), 0xE220A8397B1DCDAFull);
  EXPECT_EQ(s.next(), 0x6E789E6AA1B965F4ull);
  EXPECT_EQ(s.next(), 0x06C45D188009454Full);
  EXPECT_EQ(splitmix64(0), 0xE220A8397B1DCDAFull);
}

TEST(Random, UniformAndBelow) {
  Stream s(42);
  for (int k = 0; k < 10000; ++k) {
    const double u = s.uniform();
    EXPECT_GE(u, 0.0);
    EXPECT_LT(u, 1.0);
    const std::size_t i = s.below(7);
    EXPECT_LT(i, 7u);
  }
  EXPECT_EQ(unit_interval(~0ull), 1.0 - 0x1.0p-53);
  Stream a(5), b(5);
  EXPECT_EQ(a.uniform(-1.0, 1.0), -1.0 + 2.0 * b.uniform());
  Stream c(5);
  const Uniform U{2.0, 3.0};
  EXPECT_EQ(U(c), 2.0 + 1.0 * Stream(5).uniform());
}

// derive(seed, index) = splitmix64(seed ^ splitmix64(index)): the streams the
// quadrotor pipeline has used per robot (mocap 2 i, radio 2 i + 1).
TEST(Random, Derive) {
  EXPECT_EQ(Stream::derive(7, 3).state(), splitmix64(7 ^ splitmix64(3)));
  EXPECT_NE(Stream::derive(7, 3).state(), Stream::derive(7, 4).state());
  EXPECT_NE(Stream::derive(7, 3).state(), Stream::derive(8, 3).state());
}

TEST(Random, InUnitBallDrawsZThenYThenX) {
  Stream s(11), t(11);
  const Vec3 p = s.in_unit_ball();
  EXPECT_LE(p.squaredNorm(), 1.0);
  // Replay the first accepted candidate by hand.
  for (;;) {
    const double z = t.uniform(-1, 1);
    const double y = t.uniform(-1, 1);
    const double x = t.uniform(-1, 1);
    if (Vec3(x, y, z).squaredNorm() <= 1.0) {
      EXPECT_EQ(p, Vec3(x, y, z));
      break;
    }
  }
  EXPECT_EQ(s.state(), t.state());
}

TEST(Random, NormalMoments) {
  Stream s(3);
  double sum = 0.0, sum2 = 0.0;
  const int n = 200000;
  for (int k = 0; k < n / 2; ++k) {
    double z0, z1;
    s.normal_pair(z0, z1);
    sum += z0 + z1;
    sum2 += z0 * z0 + z1 * z1;
  }
  EXPECT_NEAR(sum / n, 0.0, 0.01);
  EXPECT_NEAR(sum2 / n, 1.0, 0.01);
  // normal3: x, y from one pair, z from the next (whose second is dropped).
  Stream a(9), b(9);
  double x, y, z, unused;
  b.normal_pair(x, y);
  b.normal_pair(z, unused);
  EXPECT_EQ(a.normal3(), Vec3(x, y, z));
}

TEST(Random, ShuffleIsAPermutationAndRepeats) {
  std::vector<int> v(50), w;
  std::iota(v.begin(), v.end(), 0);
  w = v;
  Stream s(1), t(1);
  shuffle(v.begin(), v.end(), s);
  shuffle(w.begin(), w.end(), t);
  EXPECT_EQ(v, w);
  std::vector<int> sorted = v;
  std::sort(sorted.begin(), sorted.end());
  for (int k = 0; k < 50; ++k) EXPECT_EQ(sorted[static_cast<std::size_t>(k)], k);
  EXPECT_FALSE(std::is_sorted(v.begin(), v.end()));
}

}  // namespace
}  // namespace perimeter::random
