// SPDX-License-Identifier: MIT
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <set>
#include <utility>
#include <vector>

#include "perimeter/core/types.hpp"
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

/// A robot whose V_i is above the convergence tolerance at the end of a
/// run, and why (issue 18: `deadlock` is a team verdict and stays false
/// when one robot is stuck while the others circulate).
struct NonConvergedRobot {
  enum class Reason : std::uint8_t {
    /// Still (|v_i| < 1e-3 v_max) with no neighbour modulating it: the field
    /// of eq. (4) itself vanishes there, a critical point of alpha1 off
    /// Gamma (Assumption 2) or a point where both terms cancel.
    critical_point,
    /// Still, in emergency stop or yielding (Defs 4-6): held by neighbours
    /// (a deadlock of some robots, Lemma 2).
    blocked,
    /// Moving and V_i fell over the last 10% of the run: still converging
    /// (a longer run may converge).
    approaching,
    /// Moving but V_i did not fall over the last 10% of the run.
    not_approaching,
  };
  int id = 0;
  Reason reason = Reason::approaching;
  double V = 0.0;       ///< V_i = alpha1^2 + alpha2^2 at the end (Lemma 1)
  double tail_V = 0.0;  ///< V_i at the start of the last 10% of the run
  double speed = 0.0;   ///< |v_i| at the end [m/s]
  Vec3 position{0, 0, 0};  ///< q_i at the end [m]
};

/// "critical_point", "blocked", "approaching", "not_approaching".
const char* to_string(NonConvergedRobot::Reason r) noexcept;
/// A sentence for people: what the reason means.
const char* describe(NonConvergedRobot::Reason r) noexcept;

/// The reason for a robot with V_i > tolerance at the end: `speed` [m/s]
/// against 1e-3 v_max (the per-robot share of the deadlock threshold),
/// `modulated` (emergency stop or yielding at the end), V_i now and at the
/// start of the tail.
NonConvergedRobot::Reason classify_non_converged(double speed, double v_max, bool modulated, double V,
                                                 double tail_V) noexcept;

/// One robot at the end of a run, as list_non_converged needs it.
struct RobotEnd {
  int id = 0;
  double V = 0.0;          ///< V_i = alpha1^2 + alpha2^2 (Lemma 1)
  double speed = 0.0;      ///< |v_i| [m/s]
  Vec3 position{0, 0, 0};  ///< q_i [m]
  bool modulated = false;  ///< emergency stop or yielding (Defs 4-6)
};

/// The robots with V_i > tolerance at the end of a run and why
/// (classify_non_converged): returns how many, and appends the first
/// `max_listed` of them, in team order, to `out`. end_of(i) -> RobotEnd for
/// i < n; tail_V[i]: V_i at the start of the deadlock window (V_i now when
/// tail_V has no entry i). One rule for sim::run and the fleet runtime's world.
template <class EndOf>
std::size_t list_non_converged(std::size_t n, EndOf&& end_of, const std::vector<double>& tail_V, double tolerance,
                               double v_max, std::vector<NonConvergedRobot>& out, std::size_t max_listed) {
  std::size_t count = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const RobotEnd r = end_of(i);
    if (r.V <= tolerance) continue;
    ++count;
    if (out.size() >= max_listed) continue;
    NonConvergedRobot nc;
    nc.id = r.id;
    nc.V = r.V;
    nc.tail_V = i < tail_V.size() ? tail_V[i] : r.V;
    nc.speed = r.speed;
    nc.position = r.position;
    nc.reason = classify_non_converged(nc.speed, v_max, r.modulated, nc.V, nc.tail_V);
    out.push_back(nc);
  }
  return count;
}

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
  /// Robots with V_i > tolerance at the end (list_non_converged; sim::run
  /// and the fleet runtime's world; empty optional: not measured): how
  /// many, and the first kMaxListedNonConverged of them in team order.
  std::optional<std::size_t> non_converged_count;
  std::vector<NonConvergedRobot> non_converged;
  static constexpr std::size_t kMaxListedNonConverged = 100;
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
  /// The first step of the last 10% of the run (the deadlock window).
  std::size_t tail_start() const noexcept { return tail_start_; }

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
