// SPDX-License-Identifier: MIT
#pragma once

#include <atomic>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "perimeter/control/controller.hpp"
#include "perimeter/control/spacing.hpp"
#include "perimeter/io/scenario.hpp"
#include "perimeter/runtime/faults.hpp"
#include "perimeter/runtime/flight_ops.hpp"
#include "perimeter/runtime/profiles.hpp"
#include "perimeter/runtime/transport.hpp"
#include "perimeter/sensing/sensor.hpp"

namespace perimeter::runtime {

/// Watchdog timeouts, in world time [s] (docs/runtime.md).
struct AgentTimeouts {
  double own_pose = 0.25;   ///< no own pose for this long: command 0 (hover)
  double neighbour = 0.25;  ///< a neighbour silent this long counts as stale (kept as an obstacle)
  double startup = 2.0;     ///< wait this long (wall) to hear every robot before the first command
  /// With flight operations, the scenario's flight.failsafe.pose_timeout
  /// and neighbour_timeout apply unless these are set (--pose-timeout,
  /// --neighbour-timeout given).
  bool own_pose_given = false;
  bool neighbour_given = false;
};

/// Robot K's controller without any middleware: poses in, commands out.
///
/// Every pose sample passes a gate first (docs/flying.md, "Bad input"): not
/// finite, from a robot not in the scenario, or (with flight operations)
/// stamped far ahead of or behind the source clock's estimate (SourceClock):
/// refused and counted in the status, never seen by the controller; the
/// robot then simply is not heard, and the watchdogs act.
///
/// With a `flight:` section the agent runs flight operations (FlightOps:
/// idle, takeoff, go to start, perimeter, land, failsafes, emergency stop)
/// driven by on_operator(); without one it flies the perimeter from the
/// first pose, as before.
///
/// A command is computed when an own pose arrives whose stamp reaches the
/// next control instant k dt (the world stamps poses with its time), with
/// exactly control::Controller and the last known positions of every other
/// robot (the controller keeps those within R_K, Def. 1). A neighbour never
/// heard from is unknown; one heard from and then silent stays where it was
/// last seen (conservative: a silent robot may still be there).
///
/// A scenario with a `sensing:` section (docs/sensing.md) is applied here,
/// between what arrives on the network and the controller, exactly as the
/// simulators apply it: a sensing::Sensor over the robots in scenario order,
/// recorded once per control step k (k = round((stamp - t0) / dt) of the own
/// pose, t0 the first control stamp: any clock origin;
/// steps skipped while no own pose arrived are recorded with the positions
/// known then), detections from the neighbours within R_K measured from
/// their positions delay_steps() steps earlier, noise and dropout drawn from
/// (seed, k, i, j) alone, so the same as `perimeter run` draws. On hardware,
/// where detections are real, leave the section out.
class AgentCore {
 public:
  /// Throws perimeter::InputError when `id` is not a robot of the scenario.
  AgentCore(const io::Scenario& scenario, int id, const AgentTimeouts& timeouts, double speed);

  /// A pose sample of robot `robot` (any robot of the scenario; others are ignored).
  /// `wall`: receive time [s] on the caller's monotonic clock.
  /// Returns false when the sample was refused by the gate (counted).
  bool on_pose(int robot, double stamp, const Vec3& q, double wall);

  /// An operator command (OperatorMsg) received at `wall`; `receipt_system`:
  /// the system clock then (with the command's stamp, the reaction time).
  /// Ignored when addressed to another robot or without flight operations.
  void on_operator(const OperatorMsg& m, double wall, double receipt_system);
  /// An operator heartbeat received at `wall`.
  void on_heartbeat(double wall);

  /// Even spacing (a scenario's `spacing: {enabled: true}`, docs/spacing.md):
  /// another robot's phase message (perimeter_msgs/RobotPhase). Refused
  /// (false): the own id or one not in the scenario, values not finite, a
  /// loop length other than this robot's, s outside [0, L); older than the
  /// one kept (out of order): ignored. Without spacing: ignored (false).
  bool on_phase(const PhaseMsg& m);
  bool spacing() const noexcept { return spacing_.has_value(); }
  /// The spacing law's state after the last control step (spacing only).
  struct SpacingView {
    double s = 0.0;        ///< [m] own phase s_i
    double target = 0.0;   ///< sigma_i [m/s] (control::spacing_speed)
    double comp = 1.0;     ///< c_i (control::compensation_step)
    double kappa = 1.0;    ///< the speed factor handed to Controller::compute
    control::RingNeighbours ring;
  };
  std::optional<SpacingView> spacing_view() const;

  bool flight_ops() const noexcept { return ops_.has_value(); }
  const FlightOps* ops() const noexcept { return ops_ ? &*ops_ : nullptr; }

  struct Step {
    bool publish = false;  ///< a command (cmd) is to be published now
    CmdMsg cmd;
    StatusMsg status;  ///< always filled
    bool status_changed = false;  ///< mode or message differ from the last step
    bool publish_phase = false;   ///< spacing: a phase (phase) is to be published now
    PhaseMsg phase;
  };
  /// Decides what to publish at wall time `wall`.
  Step step(double wall);

  int id() const noexcept { return id_; }
  /// The last own position that passed the gate (none yet: empty).
  std::optional<Vec3> own_position() const;
  AgentMode mode() const noexcept { return mode_; }
  std::uint32_t commands() const noexcept { return commands_; }

 private:
  struct Known {
    double stamp = 0.0;
    Vec3 q{0, 0, 0};
    double wall = 0.0;  ///< when it arrived
  };
  Step step_flight(double wall);
  FlightInput flight_input(double wall);
  void fill_status(Step& s, AgentMode mode, const std::string& message, int stale);
  control::Controller controller_;
  control::RobotParams self_;
  int id_;
  double dt_;
  double speed_;
  AgentTimeouts timeouts_;
  std::vector<int> ids_;          ///< every robot of the scenario, by id
  std::map<int, Known> known_;    ///< last pose heard of each robot
  std::optional<double> own_wall_;  ///< wall time of the last own pose
  std::optional<double> first_wall_;
  double next_control_ = 0.0;     ///< world time of the next control instant
  double last_publish_wall_ = -1e300;
  bool own_new_ = false;
  CmdMsg last_cmd_;
  StatusMsg last_status_;
  AgentMode mode_ = AgentMode::waiting;
  std::string message_;
  std::string running_message_;  ///< what the last control step said
  std::uint32_t commands_ = 0;
  std::vector<Vec3> neighbours_;
  std::vector<control::RobotId> neighbour_ids_;  ///< neighbours_[k]'s id (Def. 6's ties)

  /// The neighbours handed to the controller at control step k: every other
  /// known robot at its last known position (exact sensing), or the
  /// Sensor's detections (a `sensing:` section).
  void gather_neighbours(double t);
  /// The controller's figures of a command into the next status.
  void report_control(const control::ControlOutput& out) noexcept;
  /// Even spacing at the control instant t from the own position q: the
  /// phase, the ring over the messages heard, sigma_i, c_i and kappa_i,
  /// exactly as sim::SpacingRing::update and the simulators do for robot i;
  /// fills s.phase. Returns kappa_i (1 without spacing).
  double spacing_step(double t, const Vec3& q, Step& s);
  struct Spacing {
    control::SpacingParams params;
    curve::ArcLength arc;
    std::vector<control::PhaseMessage> heard;  ///< by scenario index (stamp -inf: never heard)
    control::SpacingTrack track;  ///< s_i, its time, c_i, sigma_i
    double kappa = 1.0;
    control::RingNeighbours ring;
  };
  std::optional<Spacing> spacing_;
  sensing::Sensor sensor_;          ///< inactive for exact sensing
  std::optional<double> sensing_t0_;  ///< stamp of the Sensor's step 0 (the first control step)
  std::uint32_t own_index_ = 0;     ///< this robot's index in ids_ (the Sensor's i)
  std::vector<Vec3> seen_;          ///< last known position of each robot, by index (Sensor input)
  std::vector<std::int64_t> known_since_;  ///< first step at which each robot was known (-1: never)
  std::vector<std::uint32_t> candidates_;  ///< scratch: the Sensor's candidates
  // Flight operations and the input gate.
  std::optional<FlightOps> ops_;
  std::optional<SourceClock> clock_;
  std::vector<int> order_;                      ///< scenario order -> id
  std::vector<std::optional<Vec3>> in_pos_;     ///< flight_input()'s storage
  std::vector<double> in_age_;
  std::optional<double> heartbeat_wall_;
  StatusMsg counters_;                          ///< rejected_* and operator_commands
  std::optional<double> pending_issue_lag_;     ///< [s] issued -> received, of a command not yet acted on
  double pending_wall_ = 0.0;
  double reaction_ = -1.0;
  FlightState published_state_ = FlightState::idle;
};

struct AgentConfig {
  int id = 0;
  int domain = 0;
  std::string dds_config;  ///< Cyclone XML (empty: CYCLONEDDS_URI)
  std::optional<SecurityFiles> security;  ///< DDS Security (verified), or none
  double speed = 1.0;
  AgentTimeouts timeouts;
  FaultConfig faults;      ///< applied to what this agent receives
  /// The vehicle stack's topics and types (runtime/profiles.hpp; default:
  /// perimeter's own, unchanged). Every profile but perimeter and mocap
  /// needs a `flight:` section (the vehicle's arming, takeoff and landing).
  ProfileConfig profile;
  bool verbose = false;
};

/// Runs robot K's controller over DDS until `stop` becomes true.
/// Returns the process exit status.
int run_agent(const io::Scenario& scenario, const AgentConfig& config, const std::atomic<bool>& stop);

/// Installs SIGINT/SIGTERM handlers that set the returned flag.
const std::atomic<bool>& install_stop_signals();

/// Monotonic wall clock [s].
double wall_seconds();

}  // namespace perimeter::runtime
