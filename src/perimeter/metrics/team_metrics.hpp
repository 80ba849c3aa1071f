// SPDX-License-Identifier: MIT
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "perimeter/core/types.hpp"
#include "perimeter/metrics/run_metrics.hpp"

namespace perimeter::metrics {

/// Robot i's term of eq. (6): V_i = alpha1^2 + alpha2^2 at its position
/// (Lemma 1's Lyapunov function).
constexpr double lyapunov_V(double alpha1, double alpha2) noexcept { return alpha1 * alpha1 + alpha2 * alpha2; }

/// Bodies of radii r_i and r_j at distance Delta_ij touch when the
/// clearance Delta_ij - r_i - r_j is <= 0 (a collision).
constexpr bool touching(double distance, double r_i, double r_j) noexcept { return distance - r_i - r_j <= 0.0; }

/// The largest team for which the all-pairs fallback (add_all_pairs_if_none)
/// runs: O(N^2) pairs, only on steps where the neighbour structure found no
/// pair within reach (a sparse team).
inline constexpr std::size_t kAllPairsFallbackMax = 4096;

/// The team's figures of one step (StepMetrics), accumulated robot by robot
/// (add_robot) and pair by pair (add_pair). The sums are in the order of the
/// calls: feed the robots in index order, or chunk by chunk in slot order and
/// combine() the chunks' accumulators in chunk order, and the bits do not
/// depend on the thread count. Inline and plain data, so that a simulator's
/// inner loop keeps it in registers.
struct TeamAccumulator {
  double W = 0.0;          ///< eq. (6): sum of V_i
  double max_V = 0.0;      ///< largest V_i
  double sum_speed = 0.0;  ///< sum of |v_i| [m/s]
  double min_distance = std::numeric_limits<double>::infinity();   ///< min Delta_ij [m]
  double min_clearance = std::numeric_limits<double>::infinity();  ///< min Delta_ij - r_i - r_j [m]

  /// Robot i: its V_i (lyapunov_V) and its speed |v_i|.
  void add_robot(double V, double speed) noexcept {
    W += V;  // eq. (6)
    max_V = std::max(max_V, V);
    sum_speed += speed;
  }

  /// Pair (i, j) at distance Delta_ij with radii r_i, r_j (each pair once).
  /// Returns whether the bodies touch (touching()).
  bool add_pair(double distance, double r_i, double r_j) noexcept {
    min_distance = std::min(min_distance, distance);
    const double clearance = distance - r_i - r_j;
    min_clearance = std::min(min_clearance, clearance);
    return clearance <= 0.0;  // touching()
  }

  /// add_pair(), appending (i, j) to `touching_pairs` when the bodies touch.
  void add_pair(std::uint32_t i, std::uint32_t j, double distance, double r_i, double r_j,
                std::vector<RobotPair>& touching_pairs) {
    if (add_pair(distance, r_i, r_j)) touching_pairs.emplace_back(i, j);
  }

  /// Appends a chunk's accumulator (chunks in chunk order).
  void combine(const TeamAccumulator& chunk) noexcept {
    W += chunk.W;
    max_V = std::max(max_V, chunk.max_V);
    sum_speed += chunk.sum_speed;
    min_distance = std::min(min_distance, chunk.min_distance);
    min_clearance = std::min(min_clearance, chunk.min_clearance);
  }

  /// The figures at time t [s].
  StepMetrics step(double t) const noexcept {
    StepMetrics m;  // the surveillance fields stay empty: metrics::Surveillance fills them
    m.t = t;
    m.W = W;
    m.max_V = max_V;
    m.min_distance = min_distance;
    m.min_clearance = min_clearance;
    m.sum_speed = sum_speed;
    return m;
  }
};

/// Every pair i < j of `q` in index order into `acc` (distances and
/// clearances only: no touching pairs); radius(i) is r_i.
template <class Radius>
void add_all_pairs(TeamAccumulator& acc, std::span<const Vec3> q, const Radius& radius) {
  const std::size_t n = q.size();
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) acc.add_pair((q[i] - q[j]).norm(), radius(i), radius(j));
  }
}

/// The all-pairs fallback: when no pair was fed (a sparse team: no two robots
/// within the neighbour structure's reach) and 2 <= N <= kAllPairsFallbackMax,
/// the smallest distance and clearance over all pairs (add_all_pairs), so
/// that they are exact rather than a minimum over an arbitrary subset or
/// unknown. Pairs that touch are always within reach: none is missed here.
template <class Radius>
void add_all_pairs_if_none(TeamAccumulator& acc, std::span<const Vec3> q, const Radius& radius) {
  if (!std::isfinite(acc.min_distance) && q.size() >= 2 && q.size() <= kAllPairsFallbackMax) {
    add_all_pairs(acc, q, radius);
  }
}

}  // namespace perimeter::metrics
