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
std::string phase_topic(int id);    ///< rt/perimeter/robot_<id>/phase   perimeter_msgs/RobotPhase (spacing only)
/// The operator's topics (docs/flying.md), perimeter_msgs/FleetCommand:
/// rt/perimeter/fleet/command (reliable, keep last 32) and
/// rt/perimeter/fleet/heartbeat (best effort, keep last 1).
std::string fleet_command_topic();
std::string fleet_heartbeat_topic();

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
  // Appended for flight operations (docs/flying.md); 0 / "" without them.
  std::uint8_t flight_state = 0;   ///< runtime::FlightState
  std::string flight_reason;       ///< why the last transition happened
  std::uint32_t transitions = 0;
  std::uint32_t rejected_nan = 0;      ///< pose samples refused: not finite
  std::uint32_t rejected_unknown = 0;  ///< from a robot not in the scenario
  std::uint32_t rejected_future = 0;   ///< stamp ahead of the source clock's estimate
  std::uint32_t rejected_stale = 0;    ///< stamp behind it
  double clock_offset = 0.0;       ///< [s] stamp minus the agent's clock (world time scale)
  double reaction = -1.0;          ///< [s] wall: last operator command, issued -> first command after it (-1: none)
  std::uint32_t operator_commands = 0;
};

/// perimeter_msgs/RobotPhase: robot id's phase along Gamma's loop (even
/// spacing, docs/spacing.md), what control::PhaseMessage carries.
struct PhaseMsg {
  int id = 0;
  double stamp = 0.0;   ///< [s] source-clock stamp of the own pose it was measured from
  double s = 0.0;       ///< [m] arc length in [0, length)
  double length = 0.0;  ///< [m] the loop's length L
};

/// perimeter_msgs/FleetCommand: an operator's command to one robot or all.
struct OperatorMsg {
  int target = -1;              ///< robot id, or -1: every robot
  std::uint8_t command = 0;     ///< runtime::OperatorCommand
  std::uint32_t sequence = 0;
  double stamp = 0.0;           ///< [s] the operator's system clock (CLOCK_REALTIME) at issue
  std::string source;           ///< who sent it ("perimeter fleet", "launch")
};

/// CLOCK_REALTIME [s] (the stamps of operator commands; and of poses with --clock system).
double system_seconds();

/// Timing of a world-time stamp as builtin_interfaces/Time (sec, nanosec).
void to_time(double t, std::int32_t& sec, std::uint32_t& nanosec) noexcept;
double from_time(std::int32_t sec, std::uint32_t nanosec) noexcept;

/// Cyclone DDS configuration restricted to the loopback interface, unicast
/// discovery on 127.0.0.1 (no multicast).
std::string loopback_config();

/// One DDS participant with the writers and readers of one process.
/// QoS (docs/runtime.md): pose best-effort keep-last 1 with a deadline;
/// cmd_vel reliable keep-last 1; status reliable transient-local keep-last 1;
/// phase (even spacing) best-effort keep-last 1.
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
  void add_operator_writer();   ///< fleet/command and fleet/heartbeat
  void add_phase_writer(int id);  ///< even spacing: best effort, keep last 1
  void add_phase_reader(int id);
  void add_operator_reader();

  void publish(const PoseMsg& m);  ///< needs add_pose_writer(m.id)
  void publish(const CmdMsg& m);
  void publish(const StatusMsg& m);
  void publish(const OperatorMsg& m, bool heartbeat);  ///< needs add_operator_writer()
  void publish(const PhaseMsg& m);  ///< needs add_phase_writer(m.id)

  /// Appends every sample received since the last call.
  void take(std::vector<PoseMsg>& out);
  void take(std::vector<CmdMsg>& out);
  void take(std::vector<StatusMsg>& out);
  void take(std::vector<PhaseMsg>& out);
  /// Operator commands; heartbeats are counted into `heartbeats` (not appended).
  void take(std::vector<OperatorMsg>& out, std::uint64_t& heartbeats);

  /// Readers matched by the operator command writer (a one-shot operator waits for them).
  std::uint32_t operator_readers_matched();
  /// Blocks until every matched reliable reader acknowledged the operator commands, or `seconds` pass.
  bool wait_operator_acks(double seconds);

  /// Blocks until data is available on any reader or `seconds` (wall) pass.
  void wait(double seconds);

  /// Deadline-missed events seen on pose readers so far.
  std::uint64_t pose_deadline_missed();

  /// The DDS participant (a dds_entity_t), for a profile's own readers and
  /// writers (runtime/profiles.hpp); attach() adds such a reader to wait().
  std::int32_t participant() const noexcept;
  void attach(std::int32_t reader);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace perimeter::runtime
