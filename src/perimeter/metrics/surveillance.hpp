// SPDX-License-Identifier: MIT
#pragma once
// Surveillance metrics: how long each part of the perimeter Gamma goes
// unwatched (docs/run_folder.md, "Surveillance").
//
// Gamma (one closed loop, curve::ArcLength, length L) is cut into B bins of
// arc length L / B; bin b = [b L / B, (b + 1) L / B), its centre c_b at
// (b + 1/2) L / B. A robot is *on watch* when its distance to Gamma is at most
// the watch distance d_w. A robot on watch at two consecutive recorded times
// t' < t, its projection (phase) going from s' to s (the shorter way round,
// in either direction), *visits* every bin centre it passes, at the time
// interpolated linearly between t' and t; a robot on watch that moves less
// than 1e-3 min(L / B, d_w) along Gamma between them (stopped) visits the
// centre of its own bin at t. A bin's *idle time* is the time between two consecutive
// visits of its centre by any robot (visits within one recorded step count
// as one: the resolution is the step). Measured at the centres, the figure
// does not depend on B: one robot going round at constant speed v gives
// every bin L / v, N evenly spaced ones L / (N v).
//
// Idle times are counted in a window: from a given time, or from the start
// of the last stretch of recorded times at which the caller says the team
// was converged (sim::run: every V_i <= tolerance, so the window starts at
// summary.json's converged_time). A bin with fewer than two visits in the
// window has no idle time ("open"); its open interval (from its last visit,
// or the window's start, to the end) is reported instead.
//
// Body-model independent: record(t, positions) per recorded step, in time
// order. Allocation-free after construction; deterministic (sequential, in
// robot order).

#include <cstddef>
#include <limits>
#include <optional>
#include <span>
#include <vector>

#include "perimeter/core/thread_pool.hpp"
#include "perimeter/core/types.hpp"
#include "perimeter/curve/arc_length.hpp"

namespace perimeter::metrics {

struct SurveillanceParams {
  std::size_t bins = 200;       ///< B >= 1
  double watch_distance = 0.6;  ///< d_w [m], > 0
  /// [s] count idle times from this time; empty: from convergence (record's
  /// `converged` flag).
  std::optional<double> from;
  /// The caller records every `every` steps (informational: sim::run's
  /// stride, reported in the summary; visits are interpolated in between).
  std::size_t every = 1;
};

/// The figures as of the last recorded time (metrics.csv's columns).
struct SurveillanceStep {
  /// max over bins of (t - the bin centre's last visit, or t - the first
  /// recorded time when never visited) [s]: the longest time any centre has
  /// gone unwatched as of t (window or not).
  double max_idle = 0.0;
  /// The largest and smallest phase gap between consecutive robots on watch
  /// along Gamma, over L / n (n robots on watch); empty when n = 0.
  std::optional<double> gap_max_ratio;
  std::optional<double> gap_min_ratio;
  std::size_t on_watch = 0;  ///< n
};

struct SurveillanceSummary {
  std::size_t bins = 0;
  std::size_t every = 1;        ///< recorded every this many control steps
  double watch_distance = 0.0;  ///< [m]
  double length = 0.0;          ///< L [m]
  std::optional<double> from;   ///< the window's start [s]; empty: it never started
  double to = 0.0;              ///< the last recorded time [s]
  std::optional<double> max_idle;   ///< max over bins of their longest idle time [s]
  std::optional<double> mean_idle;  ///< mean over bins (with one) of their mean idle time [s]
  std::size_t open_bins = 0;        ///< bins with no idle time in the window
  std::optional<double> max_open_idle;  ///< the longest open interval at the end [s] (a lower bound on idle)
  /// v: the mean of ds/dt over every (robot, step) on watch at both ends, in
  /// the window [m/s] (positive along the circulation).
  std::optional<double> mean_speed;
  std::optional<double> ideal_idle;  ///< L / (N v), N the team size [s]; empty unless v > 0
  std::optional<double> gap_max_ratio;        ///< at the last recorded time
  std::optional<double> gap_min_ratio;        ///< at the last recorded time
  std::optional<double> worst_gap_max_ratio;  ///< the largest gap_max_ratio in the window
  std::optional<double> worst_gap_min_ratio;  ///< the smallest gap_min_ratio in the window
  std::vector<std::optional<double>> bin_max_idle;   ///< per bin [s]; empty: open
  std::vector<std::optional<double>> bin_mean_idle;  ///< per bin [s]; empty: open
  /// Field by field, bit for bit (two runs that must give the same figures).
  bool operator==(const SurveillanceSummary&) const = default;
};

class SurveillanceAccumulator {
 public:
  /// Throws perimeter::InputError for bins = 0 or > 10^7, a watch distance
  /// not finite and > 0, or a non-finite `from`.
  SurveillanceAccumulator(curve::ArcLength arc, std::size_t robots, const SurveillanceParams& params);

  /// The team's positions at time t (robot order fixed for the run; t after
  /// the previous record). `converged`: whether t counts (ignored when
  /// params.from is set: then t >= from counts). A non-finite position is a
  /// robot off watch.
  /// `pool`: the robots' projections onto Gamma run on it (the same bits
  /// as without: each is the robot's own; visits are then added in index
  /// order).
  void record(double t, std::span<const Vec3> positions, bool converged, ThreadPool* pool = nullptr) noexcept;

  /// The figures as of the last record (O(B)).
  SurveillanceStep step() const noexcept;

  SurveillanceSummary summary() const;

  const curve::ArcLength& arc() const noexcept { return arc_; }
  const SurveillanceParams& params() const noexcept { return params_; }
  /// s of bin b's centre [m].
  double bin_center(std::size_t b) const noexcept { return (static_cast<double>(b) + 0.5) * bin_; }

 private:
  /// Robots per work unit of record()'s projections on a pool.
  static constexpr std::size_t kProjectChunk = 256;
  struct Robot {
    Vec3 q{0, 0, 0};      // position at the last projection
    double s = 0.0;       // phase
    double d = 0.0;       // distance to Gamma at the last projection
    double moved = 0.0;   // path since the last exact projection (robots far off)
    std::size_t segment = 0;  // the segment of s (project_near's hint)
    bool valid = false;   // s, d known
    bool on_watch = false;
  };
  void visit(std::size_t b, double time) noexcept;
  void sweep(double s0, double delta, double t0, double t1) noexcept;
  void start_window(double t) noexcept;

  curve::ArcLength arc_;
  SurveillanceParams params_;
  double bin_ = 0.0;    // L / B
  double still_ = 0.0;  // a robot moving less than this along Gamma between records is stopped
  std::vector<Robot> robots_;
  // What record()'s serial part reads of each robot, apart from Robot (which
  // stays with the thread that projects it): its phase on watch (+inf off
  // watch or unknown: the order's key), the phase before, and whether it
  // sweeps from there.
  struct Phase {
    double key = std::numeric_limits<double>::infinity();
    double prev_s = 0.0;
    bool moves_on_watch = false;
  };
  std::vector<Phase> phase_;
  bool started_ = false;     // a first record happened
  double first_t_ = 0.0;
  double last_t_ = 0.0;

  // Any time: the last visit of each centre.
  std::vector<double> last_any_;
  std::vector<unsigned char> visited_any_;
  // The window.
  bool counting_ = false;
  double window_start_ = 0.0;
  bool window_fresh_ = false;  // the record that started the window (its sweeps are before it)
  std::vector<double> last_w_;
  std::vector<unsigned char> visited_w_;
  std::vector<double> max_gap_, sum_gap_;
  std::vector<std::size_t> n_gap_;
  double sum_ds_ = 0.0, sum_dt_ = 0.0;
  std::optional<double> worst_max_, worst_min_;
  // This record's visits: earliest and latest per touched bin.
  std::vector<double> step_min_, step_max_;
  std::vector<unsigned char> touched_mark_;
  std::vector<std::size_t> touched_;
  // Phases of the robots on watch, in order along Gamma (insertion-sorted
  // from the previous record's order: O(N) when the order barely changes).
  std::vector<std::size_t> order_;
  std::optional<double> gap_max_, gap_min_;
  std::size_t on_watch_ = 0;
};

}  // namespace perimeter::metrics
