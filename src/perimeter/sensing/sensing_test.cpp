// SPDX-License-Identifier: MIT
#include "perimeter/sensing/sensor.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <utility>
#include <vector>

#include "perimeter/core/error.hpp"
#include "perimeter/sensing/registry.hpp"

namespace perimeter::sensing {
namespace {

config::SensingConfig cfg() {
  config::SensingConfig c;
  c.seed = 3;
  return c;
}

// Detections of robot 0 at the origin among `pos` (all candidates).
std::vector<Detection> detect0(Sensor& s, const std::vector<Vec3>& pos, double R) {
  s.record([&](std::size_t j) { return pos[j]; });
  s.detect(0, pos[0], R, pos.size() - 1, [&](std::size_t k) { return std::pair<std::uint32_t, Vec3>(k + 1, pos[k + 1]); });
  const auto d = s.detections(0);
  return {d.begin(), d.end()};
}

TEST(Sensing, DefaultIsInactiveAndSeedAloneKeepsIt) {
  EXPECT_FALSE(Sensor(cfg(), 0.02, 4).active());
  EXPECT_FALSE(Sensor().active());
  auto c = cfg();
  c.rate = 1000.0;
  EXPECT_TRUE(Sensor(c, 0.02, 4).active());
}

TEST(Sensing, RangeOnCurrentPositionsAndExactReportsWithoutNoise) {
  auto c = cfg();
  c.rate = 50.0;  // active, every step, no noise, no loss
  Sensor s(c, 0.02, 3);
  const std::vector<Vec3> pos{{0, 0, 0}, {1.0, 0, 0}, {0, 1.5000001, 0}};
  const auto d = detect0(s, pos, 1.5);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].index, 1u);
  EXPECT_EQ(d[0].position, pos[1]);
}

TEST(Sensing, DropoutOneLosesEverythingZeroKeepsEverything) {
  auto c = cfg();
  c.dropout = 1.0;
  Sensor all_lost(c, 0.02, 3);
  const std::vector<Vec3> pos{{0, 0, 0}, {1.0, 0, 0}, {0, 1.0, 0}};
  EXPECT_TRUE(detect0(all_lost, pos, 1.5).empty());
  c.dropout = 0.25;
  Sensor some(c, 0.02, 2);
  int kept = 0;
  const int trials = 20000;
  const std::vector<Vec3> two{{0, 0, 0}, {1.0, 0, 0}};
  for (int k = 0; k < trials; ++k) kept += static_cast<int>(detect0(some, two, 1.5).size());
  // Binomial(20000, 0.75): std dev 61; 5 sigma.
  EXPECT_NEAR(kept, 0.75 * trials, 310);
}

TEST(Sensing, NoiseHasZeroMeanAndTheGivenStdDev) {
  auto c = cfg();
  c.noise = 0.02;
  Sensor s(c, 0.02, 2);
  const std::vector<Vec3> pos{{0, 0, 0}, {0.5, -0.25, 0.125}};
  const int trials = 40000;
  Vec3 sum = Vec3::Zero(), sq = Vec3::Zero();
  for (int k = 0; k < trials; ++k) {
    const auto d = detect0(s, pos, 1.5);
    ASSERT_EQ(d.size(), 1u);
    const Vec3 e = d[0].position - pos[1];
    sum += e;
    sq += e.cwiseProduct(e);
  }
  for (int a = 0; a < 3; ++a) {
    const double mean = sum[a] / trials, sd = std::sqrt(sq[a] / trials - mean * mean);
    EXPECT_NEAR(mean, 0.0, 5 * 0.02 / std::sqrt(trials)) << "axis " << a;  // 5 standard errors
    EXPECT_NEAR(sd, 0.02, 5 * 0.02 / std::sqrt(2.0 * trials)) << "axis " << a;
  }
}

TEST(Sensing, DrawsDependOnlyOnSeedStepAndPair) {
  // The same (seed, step, i, j) gives the same report whatever else was asked.
  auto c = cfg();
  c.noise = 0.1;
  Sensor a(c, 0.02, 3), b(c, 0.02, 3);
  const std::vector<Vec3> pos{{0, 0, 0}, {1.0, 0, 0}, {0, 1.0, 0}};
  a.record([&](std::size_t j) { return pos[j]; });
  b.record([&](std::size_t j) { return pos[j]; });
  auto cand = [&](std::size_t k) { return std::pair<std::uint32_t, Vec3>(k + 1, pos[k + 1]); };
  a.detect(0, pos[0], 1.5, 2, cand);
  a.detect(2, pos[2], 1.5, 1, [&](std::size_t) { return std::pair<std::uint32_t, Vec3>(1, pos[1]); });
  b.detect(2, pos[2], 1.5, 1, [&](std::size_t) { return std::pair<std::uint32_t, Vec3>(1, pos[1]); });
  b.detect(0, pos[0], 1.5, 2, cand);
  ASSERT_EQ(a.detections(0).size(), 2u);
  for (std::uint32_t i : {0u, 2u}) {
    ASSERT_EQ(a.detections(i).size(), b.detections(i).size());
    for (std::size_t k = 0; k < a.detections(i).size(); ++k) {
      EXPECT_EQ(a.detections(i)[k].position, b.detections(i)[k].position);
    }
  }
  // Robot 0's report of 1 differs from robot 2's report of 1 (other pair).
  EXPECT_NE(a.detections(0)[0].position, a.detections(2)[0].position);
  c.seed = 4;
  Sensor other(c, 0.02, 3);
  EXPECT_NE(detect0(other, pos, 1.5)[0].position, a.detections(0)[0].position);
}

TEST(Sensing, DelayReportsPositionsWholeStepsOld) {
  auto c = cfg();
  c.delay = 0.059;  // 2.95 control steps of 0.02 s: rounds to the nearest, 3
  Sensor s(c, 0.02, 2);
  EXPECT_EQ(s.delay_steps(), 3);
  for (int k = 0; k < 10; ++k) {
    const std::vector<Vec3> pos{{0, 0, 0}, {0.1 * k, 0, 0}};
    const auto d = detect0(s, pos, 1.5);
    ASSERT_EQ(d.size(), 1u);
    EXPECT_EQ(d[0].position.x(), 0.1 * std::max(0, k - 3)) << "step " << k;
  }
}

TEST(Sensing, RateHoldsDetectionsBetweenRefreshes) {
  auto c = cfg();
  c.rate = 20.0;  // dt = 0.02 s: k dt rate = 0.4 k, refreshed at k = 0, 3, 5, 8, 10, ...
  Sensor s(c, 0.02, 2);
  std::vector<int> refreshed;
  double held_x = -1.0;
  for (int k = 0; k < 11; ++k) {
    // Robot 1 leaves the range at k = 6: held until the refresh at k = 8.
    const std::vector<Vec3> pos{{0, 0, 0}, {k < 6 ? 0.1 * k : 5.0, 0, 0}};
    const auto d = detect0(s, pos, 1.5);
    if (s.refreshing()) {
      refreshed.push_back(k);
      if (!d.empty()) held_x = pos[1].x();
    }
    if (k < 8) {
      ASSERT_EQ(d.size(), 1u) << "step " << k;
      EXPECT_EQ(d[0].position.x(), held_x) << "step " << k;
    } else {
      EXPECT_TRUE(d.empty()) << "step " << k;
    }
  }
  EXPECT_EQ(refreshed, (std::vector<int>{0, 3, 5, 8, 10}));
}

TEST(Sensing, ValidateNamesTheField) {
  const auto message = [](config::SensingConfig c) {
    try {
      c.validate(0.02);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  auto c = cfg();
  c.noise = -1.0;
  EXPECT_NE(message(c).find("sensing.noise: expected a finite std dev >= 0"), std::string::npos);
  c = cfg();
  c.dropout = 1.5;
  EXPECT_NE(message(c).find("sensing.dropout: expected a probability from 0 to 1"), std::string::npos);
  c = cfg();
  c.delay = NAN;
  EXPECT_NE(message(c).find("sensing.delay"), std::string::npos);
  c = cfg();
  c.rate = 0.0;
  EXPECT_NE(message(c).find("sensing.rate: expected a rate > 0"), std::string::npos);
  c = cfg();
  c.model = "laser";
  EXPECT_THROW((void)make_model(c), InputError);
  EXPECT_TRUE(has_model("gaussian"));
  EXPECT_EQ(message(cfg()), "");
}

}  // namespace
}  // namespace perimeter::sensing
