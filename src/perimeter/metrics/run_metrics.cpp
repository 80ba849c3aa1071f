// SPDX-License-Identifier: MIT
#include "perimeter/metrics/run_metrics.hpp"

#include <algorithm>

namespace perimeter::metrics {

const char* to_string(NonConvergedRobot::Reason r) noexcept {
  switch (r) {
    case NonConvergedRobot::Reason::critical_point: return "critical_point";
    case NonConvergedRobot::Reason::blocked: return "blocked";
    case NonConvergedRobot::Reason::approaching: return "approaching";
    case NonConvergedRobot::Reason::not_approaching: return "not_approaching";
  }
  return "?";
}

const char* describe(NonConvergedRobot::Reason r) noexcept {
  switch (r) {
    case NonConvergedRobot::Reason::critical_point:
      return "stopped off Gamma with no neighbour in the way: the field of eq. (4) vanishes there (a critical point, "
             "Assumption 2)";
    case NonConvergedRobot::Reason::blocked:
      return "stopped off Gamma, held by neighbours (emergency stop or yielding, Defs 4-6)";
    case NonConvergedRobot::Reason::approaching:
      return "still approaching Gamma (V_i fell over the last 10% of the run: a longer run may converge)";
    case NonConvergedRobot::Reason::not_approaching:
      return "moving but not approaching Gamma (V_i did not fall over the last 10% of the run)";
  }
  return "?";
}

NonConvergedRobot::Reason classify_non_converged(double speed, double v_max, bool modulated, double V,
                                                 double tail_V) noexcept {
  using R = NonConvergedRobot::Reason;
  if (speed < 1e-3 * v_max) return modulated ? R::blocked : R::critical_point;
  return V < tail_V ? R::approaching : R::not_approaching;
}

RunMetrics::RunMetrics(std::size_t robots, std::size_t total_steps, double v_max, double tolerance)
    : robots_(robots),
      total_steps_(total_steps),
      // The last 10% of the run: steps ceil(0.9 T) .. T (at least the last one).
      tail_start_(total_steps - total_steps / 10),
      v_max_(v_max),
      tolerance_(tolerance) {
  s_.robots = robots;
  s_.steps = total_steps;
}

void RunMetrics::record(std::size_t k, const StepMetrics& m, const std::vector<RobotPair>& touching) {
  if (k == 0) s_.initial_W = m.W;
  s_.final_W = m.W;
  s_.final_max_V = m.max_V;
  if (m.min_distance < s_.min_distance) {
    s_.min_distance = m.min_distance;
    s_.min_distance_time = m.t;
  }
  s_.min_clearance = std::min(s_.min_clearance, m.min_clearance);
  pairs_.insert(touching.begin(), touching.end());
  if (k >= tail_start_) s_.tail_max_sum_speed = std::max(s_.tail_max_sum_speed, m.sum_speed);
  if (m.max_V <= tolerance_) {
    if (!below_since_) below_since_ = m.t;
  } else {
    below_since_.reset();
  }
}

RunSummary RunMetrics::summary() const {
  RunSummary s = s_;
  s.collision_pairs.assign(pairs_.begin(), pairs_.end());
  s.collisions = s.collision_pairs.size();
  s.converged = s.final_max_V <= tolerance_;
  s.converged_time = below_since_;
  const double still = 1e-3 * static_cast<double>(robots_) * v_max_;
  s.deadlock = !s.converged && s.tail_max_sum_speed < still;
  return s;
}

}  // namespace perimeter::metrics
