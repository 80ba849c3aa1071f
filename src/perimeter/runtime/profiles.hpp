// SPDX-License-Identifier: MIT
// Agent profiles (docs/flying.md, "Profiles"): the topic names, message
// types and frames of a vehicle stack, at the agent's transport boundary
// around an unchanged AgentCore (poses in ENU, a world-frame velocity out),
// and the same stack's vehicles as the world's stand-in.
//
//   perimeter    rt/perimeter/robot_<id>/pose (PoseStamped), .../cmd_vel (TwistStamped): the default, unchanged
//   crazyswarm2  rt/poses (motion_capture_tracking's NamedPoseArray, by vehicle name; or rt/<name>/pose,
//                PoseStamped, as crazyflie_server publishes it), rt/<name>/cmd_velocity_world
//                (crazyflie_interfaces/VelocityWorld), services <name>/takeoff, /land, /notify_setpoints_stop
//   px4          rt/<ns>/fmu/out/vehicle_odometry in; rt/<ns>/fmu/in/offboard_control_mode,
//                .../trajectory_setpoint, .../vehicle_command out (px4_msgs, NED/FRD, microsecond stamps)
//   mocap        rt/mocap/poses (geometry_msgs/PoseArray, the scenario's robots in order) in; cmd_vel as perimeter
//
// Status and operator topics (perimeter_msgs) are the same in every profile.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "perimeter/io/scenario.hpp"
#include "perimeter/runtime/flight_ops.hpp"
#include "perimeter/runtime/transport.hpp"

namespace perimeter::runtime {

enum class Profile : std::uint8_t { perimeter = 0, crazyswarm2 = 1, px4 = 2, mocap = 3 };
const char* to_string(Profile p) noexcept;
/// "px4" -> Profile::px4. Throws perimeter::InputError naming `flag`.
Profile parse_profile(const std::string& text, const std::string& flag);

/// px4: which px4_msgs the vehicles run. From PX4 1.16 on a message with
/// MESSAGE_VERSION N > 0 is published as <topic>_vN; of the messages the
/// profile uses, VehicleStatus changed its fields (1.16: version 1, 1.18:
/// version 4) and VehicleCommandAck is version 1 from 1.18 on (the same
/// fields). Everything else is version 0 and unchanged since 1.15.
enum class Px4Msgs : std::uint8_t { v1_15, v1_16, v1_18 };
/// "1.15"; "1.16" or "1.17" -> v1_16; "1.18" or "main" -> v1_18. Throws
/// perimeter::InputError naming `flag`.
Px4Msgs parse_px4_msgs(const std::string& text, const std::string& flag);
/// "1.15", "1.16", "1.18".
const char* to_string(Px4Msgs m) noexcept;
/// The topics that follow the version (without rt/<ns>/).
const char* px4_status_topic(Px4Msgs m) noexcept;
const char* px4_ack_topic(Px4Msgs m) noexcept;

struct ProfileConfig {
  Profile profile = Profile::perimeter;
  Px4Msgs px4_msgs = Px4Msgs::v1_15;  ///< px4 only
  /// Vehicle name / namespace of robot id: "{id}" is replaced by the id
  /// (empty: the profile's default, crazyswarm2 "cf{id}", px4 "px4_{id}").
  std::string name_pattern;
  std::string mocap_topic = "mocap/poses";  ///< the mocap profile's PoseArray (without rt/)
  std::string mocap_frame = "world";        ///< its header.frame_id (anything else: malformed)
  /// crazyswarm2: where the agent reads poses: "poses" (motion_capture_tracking's
  /// NamedPoseArray on /poses, the motion capture itself) or "pose" (each
  /// vehicle's /<name>/pose, its on-board estimate logged back by crazyflie_server).
  std::string cf_pose_source = "poses";
};

/// Robot id's vehicle name ("cf3", "px4_3"). Throws InputError when the
/// pattern gives a name that is not a ROS 2 name (letters, digits, _ and /).
std::string vehicle_name(const ProfileConfig& c, int id);
/// px4: the MAVLink system id of robot id's vehicle (MAV_SYS_ID = instance + 1 in PX4's multi-vehicle SITL).
inline std::uint8_t px4_system_id(int id) noexcept { return static_cast<std::uint8_t>(id + 1); }

/// Refused before the gate of AgentCore (which counts NaN, unknown robot,
/// future and stale stamps): a sample that decodes but violates the
/// profile's contract (a frame other than the expected one, a PoseArray of
/// the wrong length, a zero quaternion, a PX4 odometry in an unknown frame).
struct LinkCounters {
  std::uint32_t malformed = 0;
  std::uint32_t samples = 0;          ///< pose samples decoded and handed on
  std::uint32_t setpoints = 0;        ///< velocity setpoints sent
  std::uint32_t vehicle_commands = 0; ///< px4 VehicleCommand / crazyswarm2 service requests sent
  std::uint32_t acks_accepted = 0;    ///< px4 VehicleCommandAck: accepted; crazyswarm2: service replies
  std::uint32_t unanswered = 0;       ///< crazyswarm2: requests with no reply 1 s (world time) after they were sent
  std::uint32_t acks_refused = 0;     ///< px4 VehicleCommandAck: any other result
  std::uint32_t retries = 0;          ///< px4: mode / arm commands sent again (the vehicle's status did not follow)
  /// The vehicle's own state as it reports it (px4: VehicleStatus, e.g.
  /// "armed, offboard"; the last refused command), for the agent's status
  /// message; empty when the stack reports none.
  std::string vehicle_state;
};

/// The agent's side: poses in (ENU, seconds), commands out, in the profile's
/// types. Not used for Profile::perimeter (run_agent keeps its own path).
class AgentLink {
 public:
  virtual ~AgentLink() = default;
  /// Appends the pose samples received since the last call, decoded to ENU
  /// and seconds; a sample of no robot of the scenario gets id -1 (AgentCore
  /// counts it as unknown); malformed ones are counted and dropped.
  virtual void take(std::vector<PoseMsg>& out) = 0;
  /// The agent's command of this step (AgentCore::Step::cmd), flight state `s`.
  virtual void command(const CmdMsg& c, FlightState s) = 0;
  /// Every loop: the state's entry actions (arm, offboard, takeoff, land
  /// requests) and the heartbeats the stack needs between commands.
  virtual void tick(FlightState s, const std::optional<Vec3>& own, double wall) = 0;
  const LinkCounters& counters() const noexcept { return counters_; }

 protected:
  LinkCounters counters_;
};

/// `net` must outlive the link. Throws InputError for Profile::perimeter.
std::unique_ptr<AgentLink> make_agent_link(const ProfileConfig& c, Transport& net, const io::Scenario& sc, int id,
                                           double speed);

/// The world's side: the vehicles and their bridges as the stack's own
/// would behave (docs/flying.md, "Stand-ins"): poses out in the profile's
/// types and frames, commands in, and each vehicle's own modes (armed,
/// offboard, high-level takeoff and landing, setpoint timeouts).
class WorldLink {
 public:
  virtual ~WorldLink() = default;
  /// Robot index i's pose at stamp [s] (ENU, body-to-world attitude).
  virtual void publish(std::size_t i, double stamp, const Vec3& q, const Eigen::Quaterniond& att) = 0;
  /// Robot index i lost by the motion capture at this tick (a blackout):
  /// nothing is published for it (mocap: NaN in its slot of the array).
  virtual void lost(std::size_t, double) {}
  /// A deliberately bad sample of robot index i (tests, world --bad-pose):
  /// kind "nan", "future", "stale", "unknown", "malformed".
  virtual void publish_bad(std::size_t i, double stamp, const Vec3& q, const std::string& kind) = 0;
  /// Takes what arrived; velocity setpoints are appended to `cmds` (ENU,
  /// stamp [s]) for the world's bookkeeping, everything else changes the
  /// vehicles' modes at world time `now`.
  virtual void take(std::vector<CmdMsg>& cmds, double now, const std::vector<Vec3>& q) = 0;
  /// The velocity vehicle i flies at world time t from q, given its latest
  /// velocity setpoint `setpoint` received at world time `setpoint_t`.
  virtual Vec3 velocity(std::size_t i, double t, const Vec3& q, const Vec3& setpoint, double setpoint_t) = 0;
  /// Motors off (disarmed, or a Crazyflie that stopped): the body rests on the floor.
  virtual bool motors_off(std::size_t i) const = 0;
  /// Mode changes since the last call ("armed", "offboard", "hl_takeoff" ...), for events.csv.
  virtual std::vector<std::pair<std::size_t, std::string>> events() = 0;
};

std::unique_ptr<WorldLink> make_world_link(const ProfileConfig& c, Transport& net, const io::Scenario& sc);

}  // namespace perimeter::runtime
