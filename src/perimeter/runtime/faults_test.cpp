// SPDX-License-Identifier: MIT
// The seeded loss/delay/jitter line of our transport layer.
#include "perimeter/runtime/faults.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "perimeter/core/error.hpp"

namespace perimeter::runtime {
namespace {

TEST(FaultSpec, ParsesEveryKeyAndTopic) {
  FaultConfig c;
  parse_fault_spec("pose:loss=0.25,delay=0.02,jitter=0.01", c);
  parse_fault_spec("cmd:delay=0.5", c);
  parse_fault_spec("status:loss=0", c);
  EXPECT_EQ(c.pose.loss, 0.25);
  EXPECT_EQ(c.pose.delay, 0.02);
  EXPECT_EQ(c.pose.jitter, 0.01);
  EXPECT_EQ(c.cmd.delay, 0.5);
  EXPECT_EQ(c.cmd.loss, 0.0);
  EXPECT_FALSE(c.status.active());
}

TEST(FaultSpec, BadInputNamesTheProblem) {
  FaultConfig c;
  auto message = [&](const std::string& spec) {
    try {
      parse_fault_spec(spec, c);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("pose").find("missing ':'"), std::string::npos);
  EXPECT_NE(message("odom:loss=0.1").find("unknown topic 'odom'"), std::string::npos);
  EXPECT_NE(message("pose:loss=1").find("probability in [0, 1)"), std::string::npos);
  EXPECT_NE(message("pose:delay=-1").find("seconds >= 0"), std::string::npos);
  EXPECT_NE(message("pose:loss=abc").find("expected a number, got 'abc'"), std::string::npos);
  EXPECT_NE(message("pose:rate=3").find("unknown key 'rate'"), std::string::npos);
  EXPECT_NE(message("pose:loss=nan").find("expected a number"), std::string::npos);
}

TEST(FaultLine, NoFaultsDeliversAtOnceInOrder) {
  FaultLine<int> line(LinkFaults{}, 1);
  for (int k = 0; k < 5; ++k) EXPECT_TRUE(line.push(k, 1.0));
  int v = -1;
  for (int k = 0; k < 5; ++k) {
    ASSERT_TRUE(line.pop(1.0, v));
    EXPECT_EQ(v, k);
  }
  EXPECT_FALSE(line.pop(1.0, v));
}

TEST(FaultLine, DelayAndJitterBoundDeliveryTimes) {
  // Given delay 0.05 and jitter 0.02, every sample pushed at t is due in
  // [t + 0.05, t + 0.07], and comes out in delivery order.
  FaultLine<double> line(LinkFaults{0.0, 0.05, 0.02}, 7);
  for (int k = 0; k < 200; ++k) line.push(0.001 * k, 0.001 * k);
  double last_due = -1;
  int delivered = 0;
  for (double now = 0; now < 1.0; now += 0.0005) {
    double pushed;
    while (line.pop(now, pushed)) {
      EXPECT_GE(now + 1e-12, pushed + 0.05);
      EXPECT_LE(now, pushed + 0.07 + 0.0005 + 1e-12);
      EXPECT_GE(now, last_due);
      last_due = now;
      ++delivered;
    }
  }
  EXPECT_EQ(delivered, 200);
}

TEST(FaultLine, LossRateMatchesWithinFiveSigmaAndIsSeeded) {
  // Binomial(n = 20000, p = 0.3): sigma = sqrt(n p (1 - p)) = 64.8; 5 sigma = 324.
  auto run = [](std::uint64_t seed) {
    FaultLine<int> line(LinkFaults{0.3, 0.0, 0.0}, seed);
    std::vector<bool> kept;
    for (int k = 0; k < 20000; ++k) kept.push_back(line.push(k, 0.0));
    return std::make_pair(line.dropped(), kept);
  };
  const auto a = run(3), b = run(3), c = run(4);
  EXPECT_NEAR(static_cast<double>(a.first), 6000.0, 324.0);
  EXPECT_EQ(a.second, b.second);  // same seed, same drops
  EXPECT_NE(a.second, c.second);
}

}  // namespace
}  // namespace perimeter::runtime
