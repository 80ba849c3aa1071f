// SPDX-License-Identifier: MIT
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <set>
#include <utility>
#include <vector>

#include "perimeter/metrics/surveillance.hpp"

namespace perimeter::metrics {

/// The team's figures at one step (Sec. 4 and Fig. 8).
struct StepMetrics {
  double t = 0.0;          ///< [s]
  double W = 0.0;          ///< eq. (6): sum over robots of V_i = alpha1^2 + alpha2^2
  double max_V = 0.0;      ///< largest V_i
  double min_distance = std::numeric_limits<double>::infinity();   ///< min Delta_ij [m]
  double min_clearance = std::numeric_limits<double>::infinity();  ///< min Delta_ij - r_i - r_j [m]
  double sum_speed = 0.0;  ///< sum of |v_i| [m/s] (Fig. 8c)
  // Surveillance (metrics/surveillance.hpp, SurveillanceStep), when measured:
  std::optional<double> max_idle;       ///< [s] the longest any bin centre has gone unwatched as of t
  std::optional<double> gap_max_ratio;  ///< largest gap between consecutive robots on watch / (L / n)
  std::optional<double> gap_min_ratio;  ///< smallest gap / (L / n)
};

/// Pair of robot indices (i < j) whose bodies touched.
using RobotPair = std::pair<std::uint32_t, std::uint32_t>;

/// What a whole run amounts to (summary.json).
struct RunSummary {
  std::size_t robots = 0;
  std::size_t steps = 0;
  double initial_W = 0.0;
  double final_W = 0.0;
  double final_max_V = 0.0;
  double min_distance = std::numeric_limits<double>::infinity();
  double min_clearance = std::numeric_limits<double>::infinity();
  double min_distance_time = 0.0;  ///< [s] when min_distance was reached
  std::size_t collisions = 0;      ///< pairs that ever touched
  std::vector<RobotPair> collision_pairs;
  bool converged = false;          ///< every V_i <= tolerance at the end
  bool deadlock = false;
  std::optional<double> converged_time;  ///< first t from which every V_i stayed <= tolerance
  double tail_max_sum_speed = 0.0;       ///< max sum of speeds over the last 10% of the run
  std::optional<SurveillanceSummary> surveillance;  ///< when measured (sim::run with an accumulator)
};

/// Accumulates StepMetrics over a run of `total_steps` steps (steps 0 ..
/// total_steps, inclusive: total_steps + 1 states) and decides
/// convergence and deadlock.
///
/// converged: every V_i <= tolerance at the last state.
/// deadlock: over the last 10% of the run the sum of speeds stays below
/// 1e-3 N v_max while some V_i > tolerance (Lemma 2: N >= N_max).
class RunMetrics {
 public:
  RunMetrics(std::size_t robots, std::size_t total_steps, double v_max, double tolerance);

  /// Records the state of step k (0 <= k <= total_steps), in order, with the
  /// pairs that touched at that step.
  void record(std::size_t k, const StepMetrics& m, const std::vector<RobotPair>& touching);

  RunSummary summary() const;

  double tolerance() const noexcept { return tolerance_; }

 private:
  std::size_t robots_;
  std::size_t total_steps_;
  std::size_t tail_start_;
  double v_max_;
  double tolerance_;
  RunSummary s_;
  std::set<RobotPair> pairs_;
  std::optional<double> below_since_;
};

}  // namespace perimeter::metrics
