// SPDX-License-Identifier: MIT
#include "perimeter/metrics/surveillance.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <vector>

#include "perimeter/core/error.hpp"

namespace perimeter::metrics {
namespace {

// A circle of radius 2 at z = 1 as a regular 4096-gon: the polyline is the
// curve, so a robot placed at arc.point_at(s) projects back to s exactly (to
// rounding) and the oracles below are exact, not "up to the trace".
curve::ArcLength circle() {
  curve::GammaLoop loop;
  constexpr int n = 4096;
  for (int k = 0; k < n; ++k) {
    const double a = -2.0 * std::numbers::pi * k / n;  // clockwise, as the circulation of x^2 + y^2 - 4
    loop.points.emplace_back(2.0 * std::cos(a), 2.0 * std::sin(a), 1.0);
  }
  return curve::ArcLength(loop);
}

SurveillanceParams params(std::size_t bins, std::optional<double> from = 0.0) {
  SurveillanceParams p;
  p.bins = bins;
  p.watch_distance = 0.5;
  p.from = from;
  return p;
}

// Flies robots at phases s_i(t) = s_i0 + v_i t along the polyline (moved
// `offset` m off it along +z), recording every dt up to `duration`.
struct Flight {
  std::vector<double> s0;
  std::vector<double> v;
  double dt = 0.02;
  double duration = 10.0;
  double offset = 0.0;
};

SurveillanceAccumulator fly(const Flight& f, std::size_t bins, std::optional<double> from = 0.0) {
  const curve::ArcLength arc = circle();
  SurveillanceAccumulator acc(arc, f.s0.size(), params(bins, from));
  std::vector<Vec3> q(f.s0.size());
  const auto steps = static_cast<std::size_t>(std::llround(f.duration / f.dt));
  for (std::size_t k = 0; k <= steps; ++k) {
    const double t = static_cast<double>(k) * f.dt;
    for (std::size_t i = 0; i < q.size(); ++i) q[i] = arc.point_at(f.s0[i] + f.v[i] * t) + Vec3(0, 0, f.offset);
    acc.record(t, q, true);
  }
  return acc;
}

TEST(Surveillance, OneRobotAtConstantSpeedIdlesLOverVInEveryBin) {
  // Given one robot going round at v = 0.2 m/s for 2.5 laps (L = 4 pi: 62.8 s a lap)
  const double L = circle().length(), v = 0.2;
  Flight f{{0.3}, {v}, 0.02, 2.5 * L / v};
  // When its passes are recorded in 100 bins
  const SurveillanceSummary s = fly(f, 100).summary();
  // Then every centre is passed every L / v: the crossing times are
  // interpolated along the step, so exactly (to rounding), for any bin count
  ASSERT_EQ(s.open_bins, 0u);
  for (std::size_t b = 0; b < 100; ++b) {
    ASSERT_TRUE(s.bin_max_idle[b]) << b;
    EXPECT_NEAR(*s.bin_max_idle[b], L / v, 1e-9) << b;
    EXPECT_NEAR(*s.bin_mean_idle[b], L / v, 1e-9) << b;
  }
  EXPECT_NEAR(*s.max_idle, L / v, 1e-9);
  EXPECT_NEAR(*s.mean_idle, L / v, 1e-9);
  EXPECT_NEAR(*s.mean_speed, v, 1e-12);
  EXPECT_NEAR(*s.ideal_idle, L / v, 1e-9);  // N = 1
  EXPECT_DOUBLE_EQ(*s.gap_max_ratio, 1.0);  // one robot: its gap is L = L / 1
  EXPECT_DOUBLE_EQ(*s.gap_min_ratio, 1.0);
  EXPECT_NEAR(s.length, L, 1e-12);
}

TEST(Surveillance, TwoEvenlySpacedRobotsHalveTheIdleTime) {
  const double L = circle().length(), v = 0.2;
  Flight f{{0.0, 0.5 * L}, {v, v}, 0.02, 1.6 * L / v};
  const SurveillanceSummary s = fly(f, 37).summary();
  ASSERT_EQ(s.open_bins, 0u);
  EXPECT_NEAR(*s.max_idle, L / (2 * v), 1e-9);
  EXPECT_NEAR(*s.mean_idle, L / (2 * v), 1e-9);
  EXPECT_NEAR(*s.ideal_idle, L / (2 * v), 1e-9);
  EXPECT_NEAR(*s.gap_max_ratio, 1.0, 1e-12);
  EXPECT_NEAR(*s.gap_min_ratio, 1.0, 1e-12);
  EXPECT_NEAR(*s.worst_gap_max_ratio, 1.0, 1e-12);
}

TEST(Surveillance, UnevenTeamGapsAndWorstIdle) {
  // Given three robots at phases 0, 0.2 L, 0.5 L moving together: the gaps
  // along Gamma are 0.2 L, 0.3 L, 0.5 L, i.e. 0.6, 0.9 and 1.5 x L / 3
  const double L = circle().length(), v = 0.2;
  Flight f{{0.0, 0.2 * L, 0.5 * L}, {v, v, v}, 0.02, 2.2 * L / v};
  const SurveillanceSummary s = fly(f, 50).summary();
  EXPECT_NEAR(*s.gap_max_ratio, 1.5, 1e-9);
  EXPECT_NEAR(*s.gap_min_ratio, 0.6, 1e-9);
  EXPECT_NEAR(*s.worst_gap_max_ratio, 1.5, 1e-9);
  EXPECT_NEAR(*s.worst_gap_min_ratio, 0.6, 1e-9);
  // Then the worst idle is the widest gap's travel time, 0.5 L / v, while
  // even spacing would give L / (3 v)
  EXPECT_NEAR(*s.max_idle, 0.5 * L / v, 1e-9);
  EXPECT_NEAR(*s.ideal_idle, L / (3 * v), 1e-9);
  for (std::size_t b = 0; b < 50; ++b) EXPECT_NEAR(*s.bin_max_idle[b], 0.5 * L / v, 1e-9) << b;
}

TEST(Surveillance, BigStepsSweepEveryBinBetweenProjections) {
  // A robot covering 7.3 bins per recorded step (v dt = 7.3 L / B) still
  // visits every centre, at the interpolated crossing time: idle L / v.
  const double L = circle().length();
  const std::size_t B = 400;
  const double dt = 0.5, v = 7.3 * (L / B) / dt;
  Flight f{{0.01}, {v}, dt, 3.0 * L / v};
  const SurveillanceSummary s = fly(f, B).summary();
  ASSERT_EQ(s.open_bins, 0u);
  EXPECT_NEAR(*s.max_idle, L / v, 1e-9);
  EXPECT_NEAR(*s.mean_idle, L / v, 1e-9);
}

TEST(Surveillance, BackwardsAndThroughTheSeam) {
  // Against the circulation, through s = 0 many times: the same L / |v|;
  // the measured circulation speed is negative, so no ideal figure.
  const double L = circle().length(), v = -0.3;
  Flight f{{0.2}, {v}, 0.02, 2.2 * L / 0.3};
  const SurveillanceSummary s = fly(f, 64).summary();
  ASSERT_EQ(s.open_bins, 0u);
  EXPECT_NEAR(*s.max_idle, L / 0.3, 1e-9);
  EXPECT_NEAR(*s.mean_speed, v, 1e-12);
  EXPECT_FALSE(s.ideal_idle);
}

TEST(Surveillance, AStoppedRobotLeavesTheOtherBinsOpen) {
  // Given a robot that goes round once (v = 0.5 m/s) and then stops for good
  const curve::ArcLength arc = circle();
  const double L = arc.length(), v = 0.5, dt = 0.02;
  const std::size_t B = 40;
  SurveillanceAccumulator acc(arc, 1, params(B));
  const double t_stop = 1.3 * L / v, T = 3.0 * L / v;
  for (std::size_t k = 0; static_cast<double>(k) * dt <= T; ++k) {
    const double t = static_cast<double>(k) * dt;
    const std::vector<Vec3> q{arc.point_at(v * std::min(t, t_stop))};
    acc.record(t, q, true);
  }
  const SurveillanceSummary s = acc.summary();
  // Then only 30% of the bins were passed twice before it stopped, and the
  // bin it stopped in is watched at every step (idle dt); every other bin
  // is open, not NaN or infinite
  const double s_stop = std::fmod(v * t_stop, L);
  const auto own = static_cast<std::size_t>(s_stop / (L / B));
  std::size_t with = 0;
  for (std::size_t b = 0; b < B; ++b) with += s.bin_max_idle[b] ? 1 : 0;
  EXPECT_EQ(s.open_bins, B - with);
  EXPECT_NEAR(static_cast<double>(with), 0.3 * B + 1, 1.0);
  // (its gaps: one lap, L / v, then dt at every step for 1.7 laps: their mean
  // is the 2.7 laps from its first pass over their count)
  ASSERT_TRUE(s.bin_max_idle[own]);
  EXPECT_NEAR(*s.bin_max_idle[own], L / v, L / B / v + dt);
  const double gaps = 1.0 + std::floor((T - t_stop) / dt);
  EXPECT_NEAR(*s.bin_mean_idle[own], 2.7 * L / v / gaps, 2.0 * dt / gaps + 1e-3);
  // The longest open interval: the bin passed just after s_stop's last pass,
  // L / v before t_stop, waits to the end
  ASSERT_TRUE(s.max_open_idle);
  EXPECT_NEAR(*s.max_open_idle, T - (t_stop - L / v), L / B / v + dt);
  // metrics.csv's max_idle grows with time once it stopped
  EXPECT_NEAR(acc.step().max_idle, *s.max_open_idle, L / B / v + dt);
}

TEST(Surveillance, WindowIsTheLastConvergedStretch) {
  const curve::ArcLength arc = circle();
  const double v = 0.2;
  SurveillanceAccumulator acc(arc, 1, params(10, std::nullopt));
  for (int k = 0; k <= 1000; ++k) {
    const double t = 0.02 * k;
    const bool converged = (t >= 5.0 && t < 7.0) || t >= 8.0;  // converges, leaves, converges again
    const std::vector<Vec3> q{arc.point_at(v * t)};
    acc.record(t, q, converged);
  }
  const SurveillanceSummary s = acc.summary();
  ASSERT_TRUE(s.from);
  EXPECT_NEAR(*s.from, 8.0, 1e-12);
  EXPECT_NEAR(s.to, 20.0, 1e-12);
  // never converged at the end: no window
  SurveillanceAccumulator never(arc, 1, params(10, std::nullopt));
  never.record(0.0, std::vector<Vec3>{arc.point_at(0)}, false);
  EXPECT_FALSE(never.summary().from);
  EXPECT_EQ(never.summary().open_bins, 10u);
}

TEST(Surveillance, RobotsOffWatchAndNaNPositionsGiveNoFiguresAndNoNaN) {
  const double L = circle().length(), v = 0.2;
  // 0.6 m off the curve, beyond the 0.5 m watch distance: nothing is watched
  Flight far{{0.0}, {v}, 0.02, 1.5 * L / v, 0.6};
  const SurveillanceAccumulator a = fly(far, 20);
  EXPECT_EQ(a.summary().open_bins, 20u);
  EXPECT_FALSE(a.summary().max_idle);
  EXPECT_FALSE(a.step().gap_max_ratio);
  EXPECT_EQ(a.step().on_watch, 0u);
  // 0.4 m off: on watch, the same figures as on the curve
  Flight near{{0.0}, {v}, 0.02, 2.2 * L / v, 0.4};
  EXPECT_NEAR(*fly(near, 20).summary().max_idle, L / v, 1e-9);

  // A robot whose position is NaN for a while: off watch then, never NaN out
  const curve::ArcLength arc = circle();
  SurveillanceAccumulator acc(arc, 2, params(16));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int k = 0; k <= 6000; ++k) {
    const double t = 0.02 * k;
    std::vector<Vec3> q{arc.point_at(v * t), arc.point_at(0.5 * L + v * t)};
    if (k % 7 == 0 || (k > 2000 && k < 2500)) q[1] = Vec3(nan, 0, 1);
    if (k == 100) q[0] = Vec3(0, std::numeric_limits<double>::infinity(), 0);
    acc.record(t, q, true);
    const SurveillanceStep st = acc.step();
    ASSERT_TRUE(std::isfinite(st.max_idle));
    if (st.gap_max_ratio) {
      ASSERT_TRUE(std::isfinite(*st.gap_max_ratio) && std::isfinite(*st.gap_min_ratio));
    }
  }
  const SurveillanceSummary s = acc.summary();
  for (const auto* x : {&s.max_idle, &s.mean_idle, &s.mean_speed, &s.ideal_idle, &s.max_open_idle, &s.gap_max_ratio,
                        &s.gap_min_ratio, &s.worst_gap_max_ratio, &s.worst_gap_min_ratio}) {
    ASSERT_TRUE(*x);
    EXPECT_TRUE(std::isfinite(**x));
  }
  // the two robots half a lap apart: no bin waits longer than a lap
  EXPECT_LE(*s.max_idle, L / v + 0.1);
}

TEST(Surveillance, RejectsBadParameters) {
  const curve::ArcLength arc = circle();
  SurveillanceParams p;
  p.bins = 0;
  EXPECT_THROW(SurveillanceAccumulator(arc, 1, p), InputError);
  p.bins = 10;
  p.watch_distance = 0.0;
  EXPECT_THROW(SurveillanceAccumulator(arc, 1, p), InputError);
  p.watch_distance = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(SurveillanceAccumulator(arc, 1, p), InputError);
  p.watch_distance = 1.0;
  p.from = std::numeric_limits<double>::infinity();
  EXPECT_THROW(SurveillanceAccumulator(arc, 1, p), InputError);
}


TEST(Surveillance, GapsOfALargeTeamListedOutOfOrderAreExactAndQuick) {
  // Given 2 10^5 robots on the circle at random phases, listed in no order
  // along Gamma (a random cloud's first record; the insertion sort from the
  // last order alone was quadratic there: ~10^10 moves, minutes)
  const curve::ArcLength arc = circle();
  const double L = arc.length();
  constexpr std::size_t n = 200'000;
  std::vector<double> s(n);
  std::uint64_t x = 0x9E3779B97F4A7C15ull;
  for (double& si : s) {  // xorshift64: phases in [0, L)
    x ^= x << 13;
    x ^= x >> 7;
    x ^= x << 17;
    si = L * static_cast<double>(x >> 11) * 0x1.0p-53;
  }
  std::vector<Vec3> q(n);
  for (std::size_t i = 0; i < n; ++i) q[i] = arc.point_at(s[i]);
  SurveillanceAccumulator acc(arc, n, params(64));
  // When one record is taken
  acc.record(0.0, q, true);
  const SurveillanceStep st = acc.step();
  // Then the gaps are those of the sorted phases (the oracle: std::sort of
  // the phases themselves), all robots on watch
  std::vector<double> sorted = s;
  std::sort(sorted.begin(), sorted.end());
  double gmax = 0.0, gmin = L;
  for (std::size_t k = 0; k < n; ++k) {
    const double g = k + 1 < n ? sorted[k + 1] - sorted[k] : sorted[0] + L - sorted[k];
    gmax = std::max(gmax, g);
    gmin = std::min(gmin, g);
  }
  ASSERT_EQ(st.on_watch, n);
  ASSERT_TRUE(st.gap_max_ratio && st.gap_min_ratio);
  EXPECT_NEAR(*st.gap_max_ratio, gmax / (L / n), 1e-6);
  EXPECT_NEAR(*st.gap_min_ratio, gmin / (L / n), 1e-6);
}

TEST(Surveillance, ProjectionsOnAPoolGiveTheSameFigures) {
  // Given 1500 robots at various speeds, some drifting off watch and back,
  // some NaN for a while, one jumping half a lap (a full projection), recorded
  // by an accumulator alone and by one whose projections run on 2 threads
  const curve::ArcLength arc = circle();
  const double L = arc.length();
  constexpr std::size_t n = 1500;
  ThreadPool pool(2);
  SurveillanceAccumulator serial(arc, n, params(97, std::nullopt)), parallel(arc, n, params(97, std::nullopt));
  std::vector<Vec3> q(n);
  for (int k = 0; k <= 400; ++k) {
    const double t = 0.05 * k;
    for (std::size_t i = 0; i < n; ++i) {
      const double s = L * static_cast<double>(i) / n + (0.1 + 0.002 * static_cast<double>(i % 37)) * t;
      const double off = i % 5 == 0 ? 0.7 * std::sin(0.05 * t + static_cast<double>(i)) : 0.0;  // in and out of d_w
      q[i] = arc.point_at(s) + Vec3(0, 0, off);
      if (i % 11 == 0 && k % 9 == 4) q[i] = Vec3(std::numeric_limits<double>::quiet_NaN(), 0, 1);
      if (i == 7 && k >= 200) q[i] = arc.point_at(s + 0.5 * L);
    }
    const bool converged = k >= 40;  // the window starts after a while
    serial.record(t, q, converged);
    parallel.record(t, q, converged, &pool);
    // Then every record's figures are the same bits
    const SurveillanceStep a = serial.step(), b = parallel.step();
    ASSERT_EQ(a.max_idle, b.max_idle) << k;
    ASSERT_EQ(a.gap_max_ratio, b.gap_max_ratio) << k;
    ASSERT_EQ(a.gap_min_ratio, b.gap_min_ratio) << k;
    ASSERT_EQ(a.on_watch, b.on_watch) << k;
  }
  // and so is the summary, bin by bin
  const SurveillanceSummary a = serial.summary(), b = parallel.summary();
  EXPECT_TRUE(a == b);
  EXPECT_TRUE(a.max_idle.has_value());
}

}  // namespace
}  // namespace perimeter::metrics
