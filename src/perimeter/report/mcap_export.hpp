// SPDX-License-Identifier: MIT
#pragma once
// A run folder as an MCAP file for Foxglove / Lichtblick (mcap_writer.hpp).
//
// Channels (message encoding json, schema encoding jsonschema):
//   /robots               foxglove.SceneUpdate, one per exported frame: entity
//                         "robots", a sphere of diameter 2 r_i per robot, coloured
//                         by state (free green, yielding orange, emergency stop
//                         red); for teams up to 200 robots also entity
//                         "augmented", translucent spheres of diameter 2 r~.
//                         Quadrotor runs (vehicle_state.csv): the spheres carry the
//                         vehicle's attitude, and entity "bodies" shows each vehicle
//                         oriented: two crossed rotor arms (cubes 2 d long) and an
//                         arrow along b3 of 0.3 m per m g of collective thrust.
//   /robots/poses         foxglove.PosesInFrame, one per exported frame: every
//                         robot's position and orientation (quadrotors: the
//                         attitude quaternion; kinematic robots: identity).
//   /robots/state         perimeter.RobotStates, one per exported frame, for
//                         any team size: ids, phi, lambda, rho (eq. (5)), V and
//                         state_code (0 free, 1 yielding, 2 emergency stop) as
//                         arrays in row order, and state_source.
//   /robot_<id>/pose      foxglove.PoseInFrame, per robot (teams of at most
//                         McapExportOptions::per_robot_topics robots, default
//                         kPerRobotTopicsUpTo).
//   /tf                   foxglove.FrameTransforms (same teams), one per frame:
//                         world -> robot_<id> at the robot, turned by its attitude.
//   /robot_<id>/state     perimeter.RobotState, per robot (same teams): t, id,
//                         position, velocity, alpha1, alpha2, V, phi, lambda, rho
//                         (eq. (5)), state (free/yielding/emergency, state_code
//                         0/1/2, state_source recorded/re-derived) and for
//                         quadrotors attitude, omega, thrust, rotor_thrusts,
//                         v_cmd, velocity_error, position_error, tilt_deg.
//   /curve                foxglove.SceneUpdate, once at the first time: entity
//                         "curve", Gamma as LINE_STRIPs (curve_trace.hpp), amber
//                         (visible on dark and light backgrounds).
//   /metrics/W            perimeter.Scalar {"t", "value"}: W of eq. (6)
//   /metrics/min_distance perimeter.Scalar [m] (rows where it is set)
//   /metrics/sum_speed    perimeter.Scalar [m/s]
// Times: log_time = publish_time = round(t * 1e9) ns from the run's t; the
// SceneEntity timestamps hold the same time. Frame "world" (z up, metres).

#include <cstddef>
#include <filesystem>

namespace perimeter::report {

/// Teams up to this size get the per-robot topics /tf, /robot_<id>/pose and
/// /state by default (McapExportOptions::per_robot_topics).
inline constexpr std::size_t kPerRobotTopicsUpTo = 200;

struct McapExportOptions {
  std::size_t stride = 0;               ///< export every stride-th frame (0: choose from max_spheres)
  std::size_t max_spheres = 2'000'000;  ///< with stride 0: frames * robots stays below this
  /// Teams of at most this many robots get /tf, /robot_<id>/pose and
  /// /robot_<id>/state (a channel each: a large team's file is mostly channel
  /// records and a viewer's topic list is unusable). /robots/state carries
  /// every robot's modulation for any team size.
  std::size_t per_robot_topics = kPerRobotTopicsUpTo;
};

struct McapExportInfo {
  std::size_t robots = 0;
  std::size_t frames = 0;           ///< frames in trajectory.csv
  std::size_t frames_written = 0;   ///< /robots messages
  bool per_robot = false;           ///< /robot_<id>/pose and /state written
  bool attitude = false;            ///< orientations from vehicle_state.csv
  std::size_t stride = 1;
  std::size_t messages = 0;         ///< all channels
};

/// Colour of each state in /robots (RGBA in [0, 1]).
struct StateColours {
  static constexpr double free[4] = {0.20, 0.75, 0.30, 1.0};
  static constexpr double yielding[4] = {1.00, 0.60, 0.00, 1.0};
  static constexpr double emergency[4] = {0.90, 0.10, 0.10, 1.0};
};

/// Reads RUN_DIR (scenario.yaml, metrics.csv, trajectory.csv) and writes
/// `file`. Throws perimeter::InputError for a bad run folder or an
/// unwritable file.
McapExportInfo export_mcap(const std::filesystem::path& run_dir, const std::filesystem::path& file,
                           const McapExportOptions& options = {});

}  // namespace perimeter::report
