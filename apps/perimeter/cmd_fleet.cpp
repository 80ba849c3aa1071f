// SPDX-License-Identifier: MIT
// perimeter fleet CMD [--id K] [--domain D] [--scenario S]: the operator's
// commands to a running fleet (docs/flying.md): takeoff, start, hold,
// resume, land, stop (emergency), reset; heartbeat (until SIGINT); status.
#ifdef PERIMETER_HAVE_RUNTIME
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <thread>

#include "apps/perimeter/command.hpp"
#include "perimeter/core/error.hpp"
#include "perimeter/runtime/agent.hpp"
#include "perimeter/runtime/flight_ops.hpp"
#include "perimeter/runtime/transport.hpp"

namespace perimeter::cli {
namespace {

struct FleetOptions {
  std::string command;
  int id = -1;
  int domain = 0;
  bool loopback = false;
  std::string scenario;
  double wait = 3.0;
  double rate = 10.0;
};

int fleet(FleetOptions& o) {
  runtime::OperatorCommand c{};
  const bool status_only = o.command == "status";
  if (!status_only && !runtime::parse_operator_command(o.command, c)) {
    throw InputError("fleet: unknown command '" + o.command + "' (expected takeoff, start, hold, resume, land, stop, reset, heartbeat or status)");
  }
  std::vector<int> ids;
  if (!o.scenario.empty()) {
    const io::Scenario sc = load_scenario(o.scenario);
    for (const auto& r : sc.robots) ids.push_back(r.id);
    if (o.id >= 0 && std::find(ids.begin(), ids.end(), o.id) == ids.end()) {
      throw InputError("--id: robot " + std::to_string(o.id) + " is not in scenario " + o.scenario);
    }
  } else if (o.id >= 0) {
    ids.push_back(o.id);
  }
  if (status_only && ids.empty()) throw InputError("fleet status: give --scenario S (or --id K) to know which robots to read");
  runtime::Transport net(o.domain, o.loopback ? runtime::loopback_config() : std::string());
  net.add_operator_writer();
  for (int i : ids) net.add_status_reader(i);
  const auto& stop = runtime::install_stop_signals();
  const std::size_t expect = o.id >= 0 ? 1 : ids.size();
  // Discovery: wait for the agents' readers (all of them when known), at most --wait.
  const double t0 = runtime::wall_seconds();
  std::uint32_t matched = 0;
  double settled = t0;
  while (runtime::wall_seconds() - t0 < o.wait && !stop.load()) {
    const std::uint32_t m = net.operator_readers_matched();
    if (m != matched) {
      matched = m;
      settled = runtime::wall_seconds();
    }
    if (expect > 0 && matched >= (o.id >= 0 ? 1u : expect)) break;
    if (expect == 0 && matched > 0 && runtime::wall_seconds() - settled > 0.5) break;
    usleep(5000);
  }
  std::vector<runtime::StatusMsg> st;
  if (status_only) {
    std::map<int, runtime::StatusMsg> last;
    const double until = runtime::wall_seconds() + 1.0;
    while (runtime::wall_seconds() < until && last.size() < ids.size()) {
      net.wait(0.05);
      st.clear();
      net.take(st);
      for (const auto& s : st) last[s.id] = s;
    }
    for (int i : ids) {
      const auto it = last.find(i);
      if (it == last.end()) {
        std::printf("robot %d: no status\n", i);
        continue;
      }
      const auto& s = it->second;
      std::printf("robot %d: %s: %s (rejected nan %u unknown %u future %u stale %u, reaction %.3f ms)\n", i,
                  runtime::to_string(static_cast<runtime::FlightState>(s.flight_state)), s.flight_reason.c_str(), s.rejected_nan,
                  s.rejected_unknown, s.rejected_future, s.rejected_stale, 1e3 * s.reaction);
    }
    return last.size() == ids.size() ? 0 : 1;
  }
  if (matched == 0) std::fprintf(stderr, "fleet: warning: no agent matched within %g s; sending anyway\n", o.wait);
  // Discovery is not symmetric: our writer may see a reader before that
  // reader knows our writer (a sample sent then waits for a retransmission,
  // ~0.1-0.2 s): let both sides settle, so that the reaction measured is the
  // fleet's, not discovery's.
  usleep(300000);
  if (c == runtime::OperatorCommand::takeoff && !ids.empty()) {
    // Takeoff needs each robot's own pose: wait (at most --wait) until every
    // target's status says it has one.
    std::map<int, bool> ready;
    const std::vector<int> want = o.id >= 0 ? std::vector<int>{o.id} : ids;
    const double until = runtime::wall_seconds() + o.wait;
    auto all_ready = [&] {
      for (int i : want) {
        if (!ready[i]) return false;
      }
      return true;
    };
    while (!all_ready() && runtime::wall_seconds() < until && !stop.load()) {
      net.wait(0.02);
      st.clear();
      net.take(st);
      for (const auto& s : st) ready[s.id] = s.own_pose_fresh;
    }
    for (int i : want) {
      if (!ready[i]) std::fprintf(stderr, "fleet: warning: robot %d reports no own pose; sending takeoff anyway\n", i);
    }
  }
  std::uint32_t seq = 0;
  if (c == runtime::OperatorCommand::heartbeat) {
    std::fprintf(stderr, "fleet: heartbeats at %g Hz on %s until SIGINT\n", o.rate, runtime::fleet_heartbeat_topic().c_str());
    while (!stop.load()) {
      net.publish(runtime::OperatorMsg{-1, 0, ++seq, runtime::system_seconds(), "perimeter fleet"}, true);
      std::this_thread::sleep_for(std::chrono::duration<double>(1.0 / o.rate));
    }
    return 0;
  }
  const double issued = runtime::system_seconds();
  net.publish(runtime::OperatorMsg{o.id, static_cast<std::uint8_t>(c), ++seq, issued, "perimeter fleet"}, false);
  const bool acked = net.wait_operator_acks(2.0);
  std::printf("fleet: %s sent to %s (%u agent(s) matched, %s)\n", o.command.c_str(),
              o.id < 0 ? "every robot" : ("robot " + std::to_string(o.id)).c_str(), matched,
              acked ? "acknowledged" : "not acknowledged within 2 s");
  // With known robots: wait for each one's status to show the command acted on.
  std::map<int, runtime::StatusMsg> seen;
  const double until = runtime::wall_seconds() + 2.0;
  std::vector<int> targets = o.id >= 0 ? std::vector<int>{o.id} : ids;
  while (!targets.empty() && seen.size() < targets.size() && runtime::wall_seconds() < until && !stop.load()) {
    net.wait(0.02);
    st.clear();
    net.take(st);
    for (const auto& s : st) {
      if (std::find(targets.begin(), targets.end(), s.id) == targets.end() || s.reaction < 0) continue;
      if (c == runtime::OperatorCommand::stop && s.flight_state != static_cast<std::uint8_t>(runtime::FlightState::emergency_stop) &&
          s.flight_state != static_cast<std::uint8_t>(runtime::FlightState::landing) &&
          s.flight_state != static_cast<std::uint8_t>(runtime::FlightState::idle)) {
        continue;
      }
      seen[s.id] = s;
    }
  }
  for (int i : targets) {
    const auto it = seen.find(i);
    if (it == seen.end()) {
      std::printf("robot %d: no status confirming it within 2 s\n", i);
    } else {
      std::printf("robot %d: %s: %s; reaction %.3f ms (issue -> its next command, wall)\n", i,
                  runtime::to_string(static_cast<runtime::FlightState>(it->second.flight_state)),
                  it->second.flight_reason.c_str(), 1e3 * it->second.reaction);
    }
  }
  return acked ? 0 : 1;
}

void add_fleet(CLI::App& app, Action& action) {
  auto o = std::make_shared<FleetOptions>();
  CLI::App* cmd = app.add_subcommand("fleet", "Operator commands to a running fleet: takeoff, start, land, stop, ...");
  cmd->add_option("command", o->command, "takeoff | start | hold | resume | land | stop | reset | heartbeat | status")->required();
  cmd->add_option("--id", o->id, "Only robot K (default: every robot)")->check(CLI::NonNegativeNumber);
  cmd->add_option("--domain", o->domain, "DDS domain id (default 0)");
  cmd->add_flag("--loopback", o->loopback, "Use the loopback interface only (127.0.0.1, no multicast)");
  cmd->add_option("--scenario,-s", o->scenario, "Scenario file: wait for every robot and report each one's state");
  cmd->add_option("--wait", o->wait, "[s] wall: wait this long for the agents to be discovered (default 3)")->check(CLI::PositiveNumber);
  cmd->add_option("--rate", o->rate, "[Hz] heartbeat rate (default 10)")->check(CLI::PositiveNumber);
  cmd->footer(
      "\nPublishes perimeter_msgs/FleetCommand on rt/perimeter/fleet/command (reliable) stamped with the\n"
      "system clock, waits for the agents to acknowledge it and, with --scenario or --id, for their\n"
      "status, and prints each robot's state and reaction time. `heartbeat` publishes on\n"
      "rt/perimeter/fleet/heartbeat until SIGINT (flight.failsafe.operator_timeout). Exit 0 when\n"
      "every matched agent acknowledged, 1 otherwise, 2 for bad input.");
  cmd->callback([o, &action] { action = [o] { return fleet(*o); }; });
}

}  // namespace

PERIMETER_COMMAND("fleet", add_fleet);

}  // namespace perimeter::cli
#endif
