// SPDX-License-Identifier: MIT
// perimeter launch S [--out DIR] [--speed F] [--duration T]: the world and one
// agent per robot as separate processes (docs/runtime.md).
#ifdef PERIMETER_HAVE_RUNTIME
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <limits>

#include "apps/perimeter/command.hpp"
#include "perimeter/core/error.hpp"
#include "perimeter/core/format.hpp"
#include "perimeter/runtime/agent.hpp"
#include "perimeter/runtime/launch.hpp"
#include "perimeter/runtime/world.hpp"

namespace perimeter::cli {
namespace {

struct LaunchOptions {
  std::string scenario;
  std::string out;
  runtime::LaunchConfig cfg;
  double duration = 0;
  bool network = false;
  std::string security;
  std::vector<std::string> kills, restarts, faults, blackouts;
  std::string fault_seed;
  std::string cmd_timeout, pose_timeout, pose_rate, on_watchdog;
  std::vector<std::string> ops;
  std::string clock, stamp_offset, stamp_jitter, heartbeat;
  std::string profile, vehicle_name, cf_pose_source, px4_msgs;
  std::vector<std::string> gusts, bad_poses;
};

int launch(LaunchOptions& o) {
  const io::Scenario sc = load_scenario(o.scenario);
  print_warnings(sc);
  if (o.out.empty()) {
    const std::time_t now = std::time(nullptr);
    char stamp[32];
    std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", std::localtime(&now));
    o.out = "runs/" + sc.name + "-fleet-" + stamp;
  }
  o.cfg.out = o.out;
  o.cfg.scenario_path = std::filesystem::absolute(o.scenario).string();
  o.cfg.loopback = !o.network;
  if (!o.security.empty()) o.cfg.security = std::filesystem::absolute(o.security);
  for (const auto& k : o.kills) o.cfg.events.push_back(runtime::parse_agent_event(k, runtime::AgentEvent::Kind::kill, "--kill"));
  for (const auto& k : o.restarts) {
    o.cfg.events.push_back(runtime::parse_agent_event(k, runtime::AgentEvent::Kind::restart, "--restart"));
  }
  if (o.duration > 0) {
    o.cfg.world_args.insert(o.cfg.world_args.end(), {"--duration", format::general(o.duration, 17)});
  }
  runtime::FaultConfig check;  // validate here: exit 2 before any process starts
  for (const auto& f : o.faults) {
    runtime::parse_fault_spec(f, check);
    // pose and phase faults act in the agents (they receive poses and the
    // others' phases); cmd/status in the world.
    const bool in_agents = f.rfind("pose:", 0) == 0 || f.rfind("phase:", 0) == 0;
    std::vector<std::string>& args = in_agents ? o.cfg.agent_args : o.cfg.world_args;
    args.insert(args.end(), {"--fault", f});
  }
  if (!o.fault_seed.empty()) {
    o.cfg.agent_args.insert(o.cfg.agent_args.end(), {"--fault-seed", o.fault_seed});
    o.cfg.world_args.insert(o.cfg.world_args.end(), {"--fault-seed", o.fault_seed});
  }
  for (const auto& b : o.blackouts) {
    runtime::parse_blackout(b, "--blackout");
    o.cfg.world_args.insert(o.cfg.world_args.end(), {"--blackout", b});
  }
  if (!o.cmd_timeout.empty()) o.cfg.world_args.insert(o.cfg.world_args.end(), {"--cmd-timeout", o.cmd_timeout});
  if (!o.on_watchdog.empty()) o.cfg.world_args.insert(o.cfg.world_args.end(), {"--on-watchdog", o.on_watchdog});
  if (!o.pose_rate.empty()) o.cfg.world_args.insert(o.cfg.world_args.end(), {"--pose-rate", o.pose_rate});
  if (!o.pose_timeout.empty()) o.cfg.agent_args.insert(o.cfg.agent_args.end(), {"--pose-timeout", o.pose_timeout});
  for (const auto& e : o.ops) o.cfg.operator_events.push_back(runtime::parse_operator_event(e, "--op"));
  if (!o.heartbeat.empty()) {
    o.cfg.heartbeat_until = o.heartbeat == "end" ? std::numeric_limits<double>::infinity() : std::stod(o.heartbeat);
  }
  if (!o.clock.empty()) {
    o.cfg.world_args.insert(o.cfg.world_args.end(), {"--clock", o.clock});
    o.cfg.system_clock = o.clock == "system";
  }
  if (!o.stamp_offset.empty()) {
    o.cfg.world_args.insert(o.cfg.world_args.end(), {"--stamp-offset", o.stamp_offset});
    o.cfg.stamp_offset = std::stod(o.stamp_offset);
  }
  if (!o.stamp_jitter.empty()) o.cfg.world_args.insert(o.cfg.world_args.end(), {"--stamp-jitter", o.stamp_jitter});
  if (!o.profile.empty()) {
    runtime::ProfileConfig pc;
    pc.profile = runtime::parse_profile(o.profile, "--profile");
    pc.name_pattern = o.vehicle_name;
    if (!o.px4_msgs.empty()) pc.px4_msgs = runtime::parse_px4_msgs(o.px4_msgs, "--px4-msgs");  // exit 2 before any process starts
    for (const auto& r : sc.robots) runtime::vehicle_name(pc, r.id);  // exit 2 before any process starts
    o.cfg.follow_status = pc.profile != runtime::Profile::perimeter;
    for (auto* args : {&o.cfg.world_args, &o.cfg.agent_args}) {
      args->insert(args->end(), {"--profile", o.profile});
      if (!o.vehicle_name.empty()) args->insert(args->end(), {"--vehicle-name", o.vehicle_name});
      if (!o.px4_msgs.empty()) args->insert(args->end(), {"--px4-msgs", o.px4_msgs});
    }
    if (!o.cf_pose_source.empty()) o.cfg.agent_args.insert(o.cfg.agent_args.end(), {"--cf-pose-source", o.cf_pose_source});
  }
  auto listed = [&](int id, const char* flag) {
    for (const auto& r : sc.robots) {
      if (r.id == id) return;
    }
    throw InputError(std::string(flag) + ": robot " + std::to_string(id) + " is not in the scenario");
  };
  for (const auto& g : o.gusts) {
    listed(runtime::parse_gust(g, "--gust").id, "--gust");
    o.cfg.world_args.insert(o.cfg.world_args.end(), {"--gust", g});
  }
  for (const auto& b : o.bad_poses) {
    listed(runtime::parse_bad_pose(b, "--bad-pose").id, "--bad-pose");
    o.cfg.world_args.insert(o.cfg.world_args.end(), {"--bad-pose", b});
  }
  char exe[4096];
  const ssize_t len = readlink("/proc/self/exe", exe, sizeof exe - 1);
  if (len <= 0) throw std::runtime_error("cannot find the perimeter executable (/proc/self/exe)");
  exe[len] = '\0';
  const auto& stop = runtime::install_stop_signals();
  const int rc = runtime::run_launch(sc, o.cfg, exe, stop);
  // With DDS Security, skip Cyclone's exit-time cleanup: Debian's Cyclone
  // 0.10.2 sometimes crashes deleting a secure participant (docs/runtime.md,
  // "Known defect"); everything of ours is written and flushed by now.
  if (!o.cfg.security.empty()) {
    std::fflush(nullptr);
    std::_Exit(rc);
  }
  return rc;
}

void add_launch(CLI::App& app, Action& action) {
  auto o = std::make_shared<LaunchOptions>();
  CLI::App* cmd = app.add_subcommand("launch", "Run the world and one agent process per robot, record a run folder");
  cmd->add_option("scenario", o->scenario, "Scenario file (YAML)")->required();
  cmd->add_option("--out,-o", o->out, "Run folder (default: runs/<name>-fleet-<date>-<time>)");
  cmd->add_option("--speed", o->cfg.speed, "World time / wall time (default 1: real time)")->check(CLI::PositiveNumber);
  cmd->add_option("--duration", o->duration, "[s] world time to run (default: the scenario's)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--domain", o->cfg.domain, "DDS domain id (default 0)");
  cmd->add_flag("--network", o->network,
                "Use Cyclone's default network configuration (CYCLONEDDS_URI) instead of loopback only");
  cmd->add_option("--security", o->security,
                  "DDS Security folder (`perimeter security init`): authentication, access control, encryption");
  cmd->add_option("--kill", o->kills, "ID@T: kill robot ID's agent (SIGKILL) at world time T [s] (repeatable)")
      ->type_name("ID@T");
  cmd->add_option("--restart", o->restarts, "ID@T: restart robot ID's agent at world time T [s] (repeatable)")
      ->type_name("ID@T");
  cmd->add_option("--fault", o->faults,
                  "TOPIC:loss=P,delay=S,jitter=S with TOPIC pose|cmd|status|phase: injected loss/delay (repeatable)")
      ->type_name("TOPIC:SPEC");
  cmd->add_option("--blackout", o->blackouts,
                  "ID@T0:T1: motion capture loses robot ID from world time T0 to T1 [s] (repeatable)")
      ->type_name("ID@T0:T1");
  // Forwarded as text to the world and agent processes: checked here so
  // that a bad value is refused before any process starts.
  cmd->add_option("--fault-seed", o->fault_seed, "Seed of the injected faults")
      ->type_name("UINT")
      ->check(number_validator(true));
  cmd->add_option("--cmd-timeout", o->cmd_timeout, "[s] world watchdog (default 0.25)")
      ->type_name("SECONDS")
      ->check(number_validator());
  cmd->add_option("--on-watchdog", o->on_watchdog, "hold|land: the world's --on-watchdog (default hold)")
      ->check(CLI::IsMember({"hold", "land"}));
  cmd->add_option("--pose-timeout", o->pose_timeout, "[s] agents' own-pose watchdog (default 0.25)")
      ->type_name("SECONDS")
      ->check(number_validator());
  cmd->add_option("--pose-rate", o->pose_rate, "[Hz] motion-capture rate (default: 150 kinematic, pipeline.mocap_rate quadrotor)")
      ->type_name("HZ")
      ->check(number_validator());
  cmd->add_option("--op", o->ops,
                  "CMD@T or CMD:ID@T: send operator command CMD (takeoff start hold resume land stop reset) to every "
                  "robot or robot ID at world time T [s] (repeatable; docs/flying.md)")
      ->type_name("CMD[:ID]@T");
  cmd->add_option("--heartbeat", o->heartbeat,
                  "T|end: send operator heartbeats (10 Hz) until world time T (flight.failsafe.operator_timeout)")
      ->type_name("T|end")
      ->check(CLI::Validator(
          [](std::string& t) -> std::string {
            if (t == "end") return "";
            try {
              std::size_t used = 0;
              const double v = std::stod(t, &used);
              if (used == t.size() && std::isfinite(v) && v >= 0) return "";
            } catch (const std::exception&) {
            }
            return "expected a world time >= 0 [s] or 'end', got '" + t + "'";
          },
          "T|end"));
  cmd->add_option("--clock", o->clock, "Pose stamps: world (default) or system (passed to the world)")
      ->check(CLI::IsMember({"world", "system"}));
  cmd->add_option("--stamp-offset", o->stamp_offset, "[s] the world adds this to every pose stamp")
      ->type_name("SECONDS")
      ->check(CLI::Validator(
          [](std::string& t) -> std::string {
            try {
              std::size_t used = 0;
              const double v = std::stod(t, &used);
              if (used == t.size() && std::isfinite(v)) return "";
            } catch (const std::exception&) {
            }
            return "expected a finite number [s], got '" + t + "'";
          },
          "SECONDS"));
  cmd->add_option("--profile", o->profile, "Vehicle stack: perimeter (default: rt/perimeter/robot_<id>/pose, cmd_vel), crazyswarm2, px4 or mocap (docs/flying.md, Profiles)")
      ->check(CLI::IsMember({"perimeter", "crazyswarm2", "px4", "mocap"}));
  cmd->add_option("--vehicle-name", o->vehicle_name, "Vehicle name pattern, {id} = robot id (default cf{id} crazyswarm2, px4_{id} px4)");
  cmd->add_option("--px4-msgs", o->px4_msgs, "px4: the px4_msgs version the vehicles run: 1.15 (default), 1.16, 1.17 (fmu/out/vehicle_status_v1), 1.18 or main (vehicle_status_v4, vehicle_command_ack_v1)");
  cmd->add_option("--cf-pose-source", o->cf_pose_source, "crazyswarm2: the agents read poses (/poses, default) or pose (/<name>/pose)")
      ->check(CLI::IsMember({"poses", "pose"}));
  cmd->add_option("--gust", o->gusts, "ID@T0:T1:SPEED: the world pushes robot ID away from the z axis (repeatable)");
  cmd->add_option("--bad-pose", o->bad_poses, "KIND:ID@T0:T1: the world also publishes bad samples of robot ID (repeatable)");
  cmd->add_option("--stamp-jitter", o->stamp_jitter, "[s] the world jitters every pose stamp by U(-J, J)")
      ->type_name("SECONDS")
      ->check(number_validator(true));
  cmd->add_flag("--quiet,-q", o->cfg.quiet, "Print only warnings and errors (the world's output goes to DIR/logs)");
  cmd->footer(
      "\nWrites DIR/ as `perimeter run` does (trajectory.csv, metrics.csv, summary.json with a\n"
      "\"runtime\" section, scenario.yaml) plus events.csv and logs/ (one log per process).");
  cmd->callback([o, &action] { action = [o] { return launch(*o); }; });
}

}  // namespace

PERIMETER_COMMAND("launch", add_launch);

}  // namespace perimeter::cli
#endif
