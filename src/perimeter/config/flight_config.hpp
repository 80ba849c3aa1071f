// SPDX-License-Identifier: MIT
// The scenario's `flight:` section as plain data (docs/flying.md): where the
// robots stand before takeoff, how high they take off, how they reach their
// starts, the geofence and the failsafe timings. No middleware here: the
// agent's state machine (runtime/flight_ops.hpp), the scenario reader and
// `perimeter check` share it.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "perimeter/config/run_config.hpp"
#include "perimeter/core/types.hpp"

namespace perimeter::config {

/// A prism: a simple polygon in x, y (world frame, ENU, z up) between a floor
/// and a ceiling [m]. A box is a polygon of four corners.
struct Geofence {
  std::vector<std::pair<double, double>> polygon;  ///< vertices in order (>= 3), either orientation
  double floor = 0.0;    ///< [m] lowest z allowed while flying (takeoff and landing cross it)
  double ceiling = 2.5;  ///< [m] highest z allowed
  double margin = 0.3;   ///< [m] a robot's centre must stay this far inside every face
  double lookahead = 0.5;  ///< [s] "about to leave": q + lookahead v outside the shrunk fence

  /// Signed distance from (x, y) to the polygon's boundary in the plane:
  /// > 0 inside, < 0 outside [m].
  double horizontal_depth(double x, double y) const noexcept;
  /// min(horizontal depth, z - floor, ceiling - z): > 0 inside [m].
  double depth(const Vec3& q) const noexcept;
  /// depth(q) >= margin (floor ignored when `check_floor` is false).
  bool allows(const Vec3& q, bool check_floor = true) const noexcept;
  /// The face nearest to q outside the margin, in words ("x > 2.2", "ceiling"), for reasons.
  std::string violated_face(const Vec3& q, bool check_floor = true) const;
};

/// How robots reach their starts (only `sequential` for now: one at a time,
/// in id order, on a straight segment that flight validation has checked
/// clear of every robot standing still at that moment).
enum class GotoMode { sequential };

/// Failsafe timings [s] of world time (docs/flying.md).
struct FailsafeConfig {
  double pose_timeout = 0.25;       ///< no own pose this long: hover (then land after hover_time)
  double neighbour_timeout = 1.0;   ///< a neighbour's pose this old: hover (then land)
  double operator_timeout = 0.0;    ///< no operator heartbeat this long: hover (then land); 0: not required
  double hover_time = 2.0;          ///< a failsafe hover lasting this long becomes a landing
  double stop_hover_time = 1.0;     ///< emergency stop: zero velocity at once, landing after this
  double future_stamp = 0.1;        ///< a stamp this far ahead of the source clock's estimate is refused
  double stale_stamp = 0.5;         ///< a stamp this far behind it is refused
};

struct FlightConfig {
  bool enabled = false;              ///< a `flight:` section was given
  double ground = 0.0;               ///< [m] z of the floor (the pads)
  double takeoff_height = 1.0;       ///< [m] above the ground
  double takeoff_speed = 0.5;        ///< [m/s] climb
  double land_speed = 0.3;           ///< [m/s] descent
  double goto_speed = 0.5;           ///< [m/s] transit to the start
  double arrive_tolerance = 0.05;    ///< [m] at a target when this close
  double clearance = 0.1;            ///< [m] planned gap between bodies (beyond r_i + r_j)
  GotoMode goto_mode = GotoMode::sequential;
  /// Take-off pads (x, y), one per robot in the scenario's order; empty:
  /// under each robot's start.
  std::vector<std::pair<double, double>> pads;
  std::optional<Geofence> geofence;
  FailsafeConfig failsafe;

  /// Robot i's pad (x, y, ground).
  Vec3 pad(const std::vector<RobotSpec>& robots, std::size_t i) const;
  /// Where robot i hovers after takeoff: its pad at ground + takeoff_height.
  Vec3 hover_point(const std::vector<RobotSpec>& robots, std::size_t i) const;

  /// Throws perimeter::InputError naming `flight.<field>` and what was
  /// expected: numbers out of range, a pad count that is not the team's,
  /// a polygon that is not simple or has < 3 vertices, floor >= ceiling.
  void validate(std::size_t robots) const;

  /// What makes this flight plan unsafe for `robots` ("" when nothing):
  /// two pads closer than r_i + r_j + clearance; a start or a hover point
  /// outside the geofence (with its margin) or above the ceiling; robot
  /// k's straight transit from its hover point to its start passing within
  /// r_k + r_j + clearance of robot j standing still (j < k at its start,
  /// j > k at its hover point). Names the robots and the distance.
  std::string plan_problem(const std::vector<RobotSpec>& robots) const;
};

/// Distance from point p to the segment [a, b] [m].
double segment_distance(const Vec3& p, const Vec3& a, const Vec3& b) noexcept;

}  // namespace perimeter::config
