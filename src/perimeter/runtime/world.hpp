// SPDX-License-Identifier: MIT
#pragma once

#include <atomic>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "perimeter/io/scenario.hpp"
#include "perimeter/runtime/faults.hpp"
#include "perimeter/runtime/profiles.hpp"
#include "perimeter/runtime/security.hpp"

namespace perimeter::runtime {

struct WorldConfig {
  int domain = 0;
  std::string dds_config;     ///< Cyclone XML (empty: CYCLONEDDS_URI)
  std::optional<SecurityFiles> security;  ///< DDS Security (verified), or none
  double speed = 1.0;         ///< world time / wall time
  /// [Hz] motion-capture rate (rounded to a multiple of 1/dt); 0: the
  /// scenario's (kinematic 150, quadrotor pipeline.mocap_rate).
  double pose_rate = 0.0;
  double cmd_timeout = 0.25;  ///< [s] world time: no command this long -> the robot is stopped
  /// What the world watchdog does with a robot whose commands stopped
  /// (--on-watchdog): hold (default) its position, or land: a kinematic
  /// body descends at v_max (a failed vehicle's own failsafe landing it
  /// beneath the perimeter; down to flight.ground when there is one) and
  /// leaves Gamma, so the others (even spacing) re-space for N - 1.
  bool watchdog_land = false;
  double start_timeout = 30;  ///< [s] wall: wait this long for a first command of every robot
  FaultConfig faults;         ///< applied to what the world receives (cmd, status)
  std::filesystem::path out;  ///< run folder (empty: none)
  /// Motion-capture blackouts: robot `id`'s pose is not published during
  /// [t0, t1) world time (its agent's own-pose watchdog then hovers it).
  struct Blackout {
    int id = 0;
    double t0 = 0.0, t1 = 0.0;
  };
  std::vector<Blackout> blackouts;
  bool quiet = false;
  /// Pose stamps (docs/flying.md, "Clocks"): world time t (default), or the
  /// system clock (CLOCK_REALTIME at the start of the world clock + t: the
  /// system time itself at --speed 1); plus a constant offset [s] and a
  /// seeded uniform jitter in [-jitter, jitter] [s] (< half a pose period),
  /// to test that agents tolerate another source's clock.
  bool system_clock = false;
  double stamp_offset = 0.0;
  double stamp_jitter = 0.0;
  /// The vehicles' stack (runtime/profiles.hpp): the world then stands in
  /// for those vehicles and their bridges (default perimeter: unchanged).
  ProfileConfig profile;
  /// A gust: robot `id` is pushed horizontally away from the z axis at
  /// `speed` [m/s] during [t0, t1) world time, on top of its command (tests
  /// the geofence with a disturbance the controller did not command).
  struct Gust {
    int id = 0;
    double t0 = 0.0, t1 = 0.0, speed = 0.0;
  };
  std::vector<Gust> gusts;
  /// Bad input on the wire: during [t0, t1) every pose tick also publishes
  /// one bad sample of robot `id` (kind nan, future, stale, unknown,
  /// malformed; which exist depends on the profile), after the good ones.
  struct BadPose {
    std::string kind;
    int id = 0;
    double t0 = 0.0, t1 = 0.0;
  };
  std::vector<BadPose> bad_poses;
};

/// Parses "ID@T0:T1:SPEED" (--gust). Throws perimeter::InputError naming `flag`.
WorldConfig::Gust parse_gust(const std::string& text, const std::string& flag);
/// Parses "KIND:ID@T0:T1" (--bad-pose). Throws perimeter::InputError naming `flag`.
WorldConfig::BadPose parse_bad_pose(const std::string& text, const std::string& flag);

/// The robots' bodies: kinematic (eq. (1), q += h v with the latest command
/// of each robot, h = dt / m the motion-capture period) or quadrotors
/// (`simulation.model: quadrotor`: each new cmd_vel through eq. (8), the
/// on-board SE(3) controller of eq. (9) and the rigid body at
/// pipeline.physics_rate, on the mocap estimate; poses are the noisy mocap
/// samples with the true attitude), in real time or at a speed factor, publishing every pose each period; a robot whose
/// commands stop arriving for cmd_timeout is stopped (world watchdog). Writes
/// the run folder (trajectory.csv, metrics.csv, summary.json, scenario.yaml,
/// events.csv, latency.csv) when the run reaches its duration; an
/// interrupted run writes nothing. Returns the exit status.
/// Parses "ID@T0:T1". Throws perimeter::InputError naming `flag`.
WorldConfig::Blackout parse_blackout(const std::string& text, const std::string& flag);

int run_world(const io::Scenario& scenario, const WorldConfig& config, const std::atomic<bool>& stop);

}  // namespace perimeter::runtime
