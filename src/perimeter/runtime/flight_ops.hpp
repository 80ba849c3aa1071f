// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "perimeter/config/flight_config.hpp"
#include "perimeter/config/run_config.hpp"
#include "perimeter/core/types.hpp"

namespace perimeter::runtime {

/// A robot's flight state (docs/flying.md has the diagram). Values are on
/// the wire (RobotStatus.flight_state): append, never renumber.
enum class FlightState : std::uint8_t {
  idle = 0,            ///< on the ground, command 0 (motors off on a vehicle)
  takeoff = 1,         ///< climbing vertically to ground + takeoff_height
  hover = 2,           ///< holding the point reached by the takeoff
  goto_start = 3,      ///< waiting for its turn, or flying straight to its start
  at_start = 4,        ///< holding its start until every robot is at its own
  perimeter = 5,       ///< the paper's controller (eq. (4), (5))
  hold = 6,            ///< operator hold: holding where it was
  landing = 7,         ///< descending vertically to the ground
  failsafe_hover = 8,  ///< link loss, stale data or geofence: holding, landing after hover_time
  emergency_stop = 9,  ///< operator stop: command 0 at once, landing after stop_hover_time; latched
};
const char* to_string(FlightState s) noexcept;
/// True for every state but idle.
inline bool airborne(FlightState s) noexcept { return s != FlightState::idle; }

/// An operator's command (FleetCommand.command on the wire: append, never renumber).
enum class OperatorCommand : std::uint8_t {
  heartbeat = 0,
  takeoff = 1,
  start = 2,   ///< go to the starts (one at a time), then the perimeter
  hold = 3,
  resume = 4,
  land = 5,
  stop = 6,    ///< emergency stop
  reset = 7,   ///< clears a latched emergency stop (on the ground only)
};
const char* to_string(OperatorCommand c) noexcept;
/// "takeoff" -> OperatorCommand::takeoff; false when unknown.
bool parse_operator_command(const std::string& name, OperatorCommand& out) noexcept;

/// What the state machine knows at one instant. Times are world time [s]
/// (the agent's wall clock x speed): ages, not stamps, so that the source's
/// clock offset never enters.
struct FlightInput {
  double now = 0.0;                  ///< [s] the agent's clock (world time scale)
  std::optional<Vec3> own;           ///< last known own position
  double own_age = std::numeric_limits<double>::infinity();  ///< [s] since the last own pose arrived
  /// Every robot of the scenario in its order: last known position (empty:
  /// never heard) and age [s] (own index: ignored).
  std::span<const std::optional<Vec3>> robots;
  std::span<const double> robot_age;
  double heartbeat_age = std::numeric_limits<double>::infinity();  ///< [s] since the last operator heartbeat
};

/// One transition, for status and logs.
struct FlightTransition {
  double t = 0.0;
  FlightState from = FlightState::idle, to = FlightState::idle;
  std::string reason;
};

/// Robot K's flight operations without any middleware: operator commands
/// and what the robot knows in, the state and a velocity command out
/// (world frame ENU, z up, m/s). The paper's controller is not called here:
/// in `perimeter` the caller computes it and hands its command to vet().
///
/// Go to start, one at a time (docs/flying.md): robot k (scenario order)
/// leaves its hover point when every robot before it holds its start and
/// every robot after it hovers over its pad, and flies the straight segment
/// that FlightConfig::plan_problem() checked clear of all of them. So the
/// transit needs no avoidance, at the cost of N transits in a row.
class FlightOps {
 public:
  /// `index`: robot K's position in `robots`. `v_max`: the team's [m/s].
  FlightOps(const config::FlightConfig& config, std::vector<config::RobotSpec> robots, std::size_t index);

  /// An operator command addressed to this robot (or to all) at `now`.
  /// Returns false when the command is refused in this state (the reason
  /// says why), true otherwise.
  bool command(OperatorCommand c, double now, const FlightInput& in);

  /// Timeouts, arrivals and turns at `in.now`; returns the state after them.
  FlightState update(const FlightInput& in);

  /// True when the paper's controller is to fly the robot now.
  bool wants_controller() const noexcept { return state_ == FlightState::perimeter; }

  /// The command of a state other than perimeter (call after update()).
  Vec3 command_velocity(const FlightInput& in);

  /// The geofence on a proposed command v at q: when q + lookahead v
  /// leaves the fence (with its margin), the robot holds (failsafe_hover,
  /// reason geofence) and 0 is returned; else v. Landing and idle are not
  /// fenced; takeoff is fenced but for the floor.
  Vec3 vet(const std::optional<Vec3>& q, const Vec3& v, double now);

  FlightState state() const noexcept { return state_; }
  const std::string& reason() const noexcept { return reason_; }
  std::uint32_t transitions() const noexcept { return transitions_; }
  bool stop_latched() const noexcept { return latched_; }
  /// Every transition so far, oldest first (tests, logs).
  const std::vector<FlightTransition>& history() const noexcept { return history_; }

 private:
  void go(FlightState to, double now, std::string reason);
  Vec3 hold_at(const std::optional<Vec3>& q, const Vec3& target, double speed) const noexcept;
  std::string link_problem(const FlightInput& in) const;
  bool station_ok(const FlightInput& in, std::size_t j, bool at_start) const noexcept;

  config::FlightConfig cfg_;
  std::vector<config::RobotSpec> robots_;
  std::size_t self_;
  FlightState state_ = FlightState::idle;
  FlightState resume_to_ = FlightState::hover;   ///< where hold / a cleared failsafe return
  std::string reason_ = "on the ground";
  std::uint32_t transitions_ = 0;
  std::vector<FlightTransition> history_;
  double since_ = 0.0;            ///< [s] when the state was entered
  Vec3 target_{0, 0, 0};          ///< hold point, takeoff or landing target
  bool have_target_ = false;
  bool start_pending_ = false;    ///< `start` received during takeoff
  std::vector<bool> seen_at_start_;  ///< robot j seen at its start since `start`
  bool in_transit_ = false;       ///< goto_start: its turn came, it flies (never waits again)
  bool latched_ = false;          ///< emergency stop latched until reset
  bool geofenced_ = false;        ///< the failsafe hover is a geofence one (never resumes)
  bool blind_ = false;            ///< landing without own pose: open loop until land_until_
  double land_until_ = 0.0;
};

/// The source clock seen through received stamps: the offset between a
/// stamp and the receiver's clock (world time scale) is estimated as the
/// median of the last samples, so that a constant offset (another host's
/// clock, a mocap system's epoch) and jitter are tolerated and a stamp far
/// ahead of or behind the source's own recent stamps is recognised.
class SourceClock {
 public:
  enum class Verdict { ok, future, stale, learning };
  /// `future`, `stale` [s]: how far from the estimate a stamp may be.
  SourceClock(double future, double stale) : future_(future), stale_(stale) {}
  /// Judges a stamp received at local time `local` and learns from it.
  Verdict observe(double stamp, double local);
  /// Current estimate of stamp - local [s] (0 until learned).
  double offset() const noexcept { return offset_; }
  std::uint32_t resyncs() const noexcept { return resyncs_; }

 private:
  static constexpr std::size_t kWindow = 31;
  static constexpr int kStepAfter = 10;  ///< this many future/stale in a row: the clock stepped, learn again
  double future_, stale_;
  std::vector<double> window_;
  std::size_t next_ = 0;
  double offset_ = 0.0;
  bool ready_ = false;
  int run_ = 0;
  std::uint32_t resyncs_ = 0;
};

}  // namespace perimeter::runtime
