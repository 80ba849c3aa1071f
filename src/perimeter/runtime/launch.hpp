// SPDX-License-Identifier: MIT
#pragma once

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "perimeter/io/scenario.hpp"

namespace perimeter::runtime {

/// A scheduled fault of `perimeter launch`: at world time t, kill (SIGKILL)
/// or restart robot id's agent.
struct AgentEvent {
  enum class Kind { kill, restart } kind = Kind::kill;
  int id = 0;
  double t = 0.0;  ///< world time [s]
};

/// Parses "K@T" (robot K at world time T). Throws perimeter::InputError.
AgentEvent parse_agent_event(const std::string& text, AgentEvent::Kind kind, const std::string& flag);

/// A scheduled operator command of `perimeter launch` (--op CMD[:ID]@T):
/// sent on rt/perimeter/fleet/command at world time t.
struct OperatorEvent {
  std::uint8_t command = 0;  ///< runtime::OperatorCommand
  int target = -1;           ///< robot id, -1: every robot
  double t = 0.0;            ///< world time [s]
};

/// Parses "takeoff@1", "stop:2@12.5". Throws perimeter::InputError naming `flag`.
OperatorEvent parse_operator_event(const std::string& text, const std::string& flag);

struct LaunchConfig {
  std::string scenario_path;        ///< passed to the children
  std::filesystem::path out;        ///< run folder
  int domain = 0;
  bool loopback = true;             ///< children use the loopback-only Cyclone config
  std::filesystem::path security;   ///< DDS Security folder (empty: none), passed to every child
  double speed = 1.0;
  std::vector<std::string> world_args;  ///< extra arguments for `perimeter world`
  std::vector<std::string> agent_args;  ///< extra arguments for every `perimeter agent`
  std::vector<AgentEvent> events;
  std::vector<OperatorEvent> operator_events;
  /// [s] world time: send operator heartbeats (10 Hz wall) from the start
  /// until then (< 0: none; +inf: to the end).
  double heartbeat_until = -1.0;
  double stamp_offset = 0.0;   ///< the world's --stamp-offset (subtracted from stamps to follow world time)
  bool system_clock = false;   ///< the world's --clock system (then nothing can be scheduled)
  /// Follow the world time on robot 0's status stamps (the pose stamp its
  /// agent used) instead of its pose topic: with a profile other than
  /// perimeter, whose pose topics and types are the vehicle stack's.
  bool follow_status = false;
  double stop_timeout = 3.0;        ///< [s] wall: SIGTERM, then SIGKILL after this
  bool quiet = false;
};

/// Starts the world and one agent per robot as separate processes (this same
/// binary, `exe`), supervises them, applies the scheduled kills/restarts,
/// and stops everything when the world finishes (SIGTERM, wait, SIGKILL).
/// Children die with the launcher (PR_SET_PDEATHSIG). Returns the world's
/// exit status.
int run_launch(const io::Scenario& scenario, const LaunchConfig& config, const std::string& exe,
               const std::atomic<bool>& stop);

}  // namespace perimeter::runtime
