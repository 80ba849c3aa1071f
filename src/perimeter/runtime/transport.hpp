// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "perimeter/core/types.hpp"
#include "perimeter/runtime/security.hpp"

namespace perimeter::runtime {

/// ROS 2 topic names (the `rt/` prefix is how ROS 2 maps topic /a/b to DDS).
std::string pose_topic(int id);     ///< rt/perimeter/robot_<id>/pose    geometry_msgs/PoseStamped
std::string cmd_topic(int id);      ///< rt/perimeter/robot_<id>/cmd_vel geometry_msgs/TwistStamped
std::string status_topic(int id);   ///< rt/perimeter/robot_<id>/status  perimeter_msgs/RobotStatus

/// A robot's pose as the world publishes it (frame "world"). stamp: world time [s].
struct PoseMsg {
  int id = 0;
  double stamp = 0.0;
  Vec3 position{0, 0, 0};
  double qw = 1.0, qx = 0.0, qy = 0.0, qz = 0.0;  ///< body-to-world attitude (identity: kinematic bodies)
};

/// A velocity command (twist.linear, world frame). stamp: world time of the
/// own pose it was computed from (so the receiver can measure latency).
struct CmdMsg {
  int id = 0;
  double stamp = 0.0;
  Vec3 v{0, 0, 0};
};

enum class AgentMode : std::uint8_t { running = 0, waiting = 1, hover = 2, stopping = 3 };
const char* to_string(AgentMode m) noexcept;

/// perimeter_msgs/RobotStatus.
struct StatusMsg {
  int id = 0;
  double stamp = 0.0;
  AgentMode mode = AgentMode::waiting;
  bool own_pose_fresh = false;
  int detected = 0;
  int stale_neighbours = 0;
  double phi = 1.0, lambda = 1.0, rho = 1.0;
  double alpha1 = 0.0, alpha2 = 0.0;
  std::uint32_t commands = 0;
  std::string message;
  /// The controller's ModulationState of the last command (0 free, 1
  /// yielding, 2 emergency: control::ModulationState's values), written by
  /// the world as modulation_state.csv.
  std::uint8_t modulation_state = 0;
};

/// Timing of a world-time stamp as builtin_interfaces/Time (sec, nanosec).
void to_time(double t, std::int32_t& sec, std::uint32_t& nanosec) noexcept;
double from_time(std::int32_t sec, std::uint32_t nanosec) noexcept;

/// Cyclone DDS configuration restricted to the loopback interface, unicast
/// discovery on 127.0.0.1 (no multicast).
std::string loopback_config();

/// One DDS participant with the writers and readers of one process.
/// QoS (docs/runtime.md): pose best-effort keep-last 1 with a deadline;
/// cmd_vel reliable keep-last 1; status reliable transient-local keep-last 1.
/// Throws perimeter::InputError when DDS cannot be set up.
class Transport {
 public:
  /// `config`: Cyclone XML to use for `domain` (empty: CYCLONEDDS_URI / defaults).
  /// `security`: DDS Security for this participant (verified files, see
  /// verify_security()); when given, DDS failing to create the secure
  /// participant is an error (InputError), never an insecure fallback.
  Transport(int domain, const std::string& config, const SecurityFiles* security = nullptr);
  ~Transport();
  Transport(const Transport&) = delete;
  Transport& operator=(const Transport&) = delete;

  void add_pose_writer(int id);
  void add_cmd_writer(int id);
  void add_status_writer(int id);
  void add_pose_reader(int id);
  void add_cmd_reader(int id);
  void add_status_reader(int id);

  void publish(const PoseMsg& m);  ///< needs add_pose_writer(m.id)
  void publish(const CmdMsg& m);
  void publish(const StatusMsg& m);

  /// Appends every sample received since the last call.
  void take(std::vector<PoseMsg>& out);
  void take(std::vector<CmdMsg>& out);
  void take(std::vector<StatusMsg>& out);

  /// Blocks until data is available on any reader or `seconds` (wall) pass.
  void wait(double seconds);

  /// Deadline-missed events seen on pose readers so far.
  std::uint64_t pose_deadline_missed();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace perimeter::runtime
