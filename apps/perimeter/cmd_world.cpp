// SPDX-License-Identifier: MIT
// perimeter world --scenario S [--speed F] [--out DIR]: the robots' bodies
// and motion capture, over Cyclone DDS (docs/runtime.md).
#ifdef PERIMETER_HAVE_RUNTIME
#include <cstdio>
#include <cstdlib>

#include "apps/perimeter/command.hpp"
#include "perimeter/runtime/agent.hpp"
#include "perimeter/runtime/world.hpp"

namespace perimeter::cli {
namespace {

struct WorldOptions {
  std::string scenario;
  runtime::WorldConfig cfg;
  std::string out;
  bool loopback = false;
  std::string security;
  double duration = 0;
  std::vector<std::string> faults;
  std::vector<std::string> blackouts;
  std::string clock = "world";
  std::string on_watchdog = "hold";
  std::string profile = "perimeter";
  std::string px4_msgs = "1.15";
  std::vector<std::string> gusts, bad_poses;
};

int world(WorldOptions& o) {
  io::Scenario sc = load_scenario(o.scenario);
  print_warnings(sc);
  if (o.duration > 0) sc.simulation.duration = o.duration;
  for (const auto& f : o.faults) runtime::parse_fault_spec(f, o.cfg.faults);
  for (const auto& b : o.blackouts) o.cfg.blackouts.push_back(runtime::parse_blackout(b, "--blackout"));
  if (o.loopback) o.cfg.dds_config = runtime::loopback_config();
  if (!o.security.empty()) o.cfg.security = runtime::verify_security(o.security, runtime::kWorldIdentity);
  o.cfg.out = o.out;
  o.cfg.system_clock = o.clock == "system";
  o.cfg.watchdog_land = o.on_watchdog == "land";
  o.cfg.profile.profile = runtime::parse_profile(o.profile, "--profile");
  o.cfg.profile.px4_msgs = runtime::parse_px4_msgs(o.px4_msgs, "--px4-msgs");
  if (o.cfg.profile.profile != runtime::Profile::perimeter) {
    for (const auto& r : sc.robots) runtime::vehicle_name(o.cfg.profile, r.id);
  }
  for (const auto& g : o.gusts) o.cfg.gusts.push_back(runtime::parse_gust(g, "--gust"));
  for (const auto& b : o.bad_poses) o.cfg.bad_poses.push_back(runtime::parse_bad_pose(b, "--bad-pose"));
  const auto& stop = runtime::install_stop_signals();
  const int rc = runtime::run_world(sc, o.cfg, stop);
  // With DDS Security, skip Cyclone's exit-time cleanup: Debian's Cyclone
  // 0.10.2 sometimes crashes deleting a secure participant (docs/runtime.md,
  // "Known defect"); everything of ours is written and flushed by now.
  if (o.cfg.security) {
    std::fflush(nullptr);
    std::_Exit(rc);
  }
  return rc;
}

void add_world(CLI::App& app, Action& action) {
  auto o = std::make_shared<WorldOptions>();
  CLI::App* cmd = app.add_subcommand("world", "Simulate the robots' bodies and motion capture (Cyclone DDS)");
  cmd->add_option("--scenario,-s", o->scenario, "Scenario file (YAML)")->required();
  cmd->add_option("--out,-o", o->out, "Run folder to write (default: none)");
  cmd->add_option("--domain", o->cfg.domain, "DDS domain id (default 0)");
  cmd->add_option("--speed", o->cfg.speed, "World time / wall time (default 1: real time)")->check(CLI::PositiveNumber);
  cmd->add_option("--duration", o->duration, "[s] world time to run (default: the scenario's)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--pose-rate", o->cfg.pose_rate, "[Hz] motion-capture rate (default: 150 kinematic, pipeline.mocap_rate quadrotor)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--cmd-timeout", o->cfg.cmd_timeout, "[s] no command this long: the robot is stopped (default 0.25)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--on-watchdog", o->on_watchdog,
                  "hold|land: a robot whose commands stopped holds its position (default) or, kinematic, descends at "
                  "v_max off Gamma (docs/runtime.md)")
      ->check(CLI::IsMember({"hold", "land"}));
  cmd->add_option("--start-timeout", o->cfg.start_timeout, "[s] wall: wait for every robot's first command (default 30)")
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--loopback", o->loopback, "Use the loopback interface only (127.0.0.1, no multicast)");
  cmd->add_option("--security", o->security,
                  "DDS Security folder (`perimeter security init`): use DIR/world/ credentials; bad files: exit 2");
  cmd->add_flag("--quiet,-q", o->cfg.quiet, "Print only warnings and errors");
  cmd->add_option("--fault", o->faults, "Inject faults on received topics: cmd:loss=P,delay=S,jitter=S (repeatable)");
  cmd->add_option("--fault-seed", o->cfg.faults.seed, "Seed of the injected faults (default 1)");
  cmd->add_option("--blackout", o->blackouts,
                  "ID@T0:T1: motion capture loses robot ID from world time T0 to T1 [s] (repeatable)");
  cmd->add_option("--clock", o->clock, "Pose stamps: world (time from 0, default) or system (CLOCK_REALTIME at the start + world time)")
      ->check(CLI::IsMember({"world", "system"}));
  cmd->add_option("--stamp-offset", o->cfg.stamp_offset, "[s] added to every pose stamp (a foreign clock, for tests)");
  cmd->add_option("--stamp-jitter", o->cfg.stamp_jitter,
                  "[s] uniform jitter in [-J, J] added to every pose stamp (seeded by --fault-seed; J < half a pose period)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--profile", o->profile, "Stand in for this stack's vehicles and bridges: perimeter (default), crazyswarm2, px4 or mocap")
      ->check(CLI::IsMember({"perimeter", "crazyswarm2", "px4", "mocap"}));
  cmd->add_option("--px4-msgs", o->px4_msgs,
                  "px4: the px4_msgs version the vehicles run: 1.15 (default), 1.16, 1.17 (fmu/out/vehicle_status_v1), 1.18 or main (vehicle_status_v4, vehicle_command_ack_v1)");
  cmd->add_option("--vehicle-name", o->cfg.profile.name_pattern,
                  "Vehicle name / namespace, {id} = robot id (default cf{id} crazyswarm2, px4_{id} px4)");
  cmd->add_option("--mocap-topic", o->cfg.profile.mocap_topic, "mocap: the PoseArray topic (default mocap/poses)");
  cmd->add_option("--mocap-frame", o->cfg.profile.mocap_frame, "mocap: its header.frame_id (default world)");
  cmd->add_option("--gust", o->gusts, "ID@T0:T1:SPEED: push robot ID horizontally away from the z axis at SPEED [m/s] (repeatable)");
  cmd->add_option("--bad-pose", o->bad_poses,
                  "KIND:ID@T0:T1: also publish a bad sample of robot ID every pose tick (KIND nan, future, stale, unknown, malformed; repeatable)");
  cmd->callback([o, &action] { action = [o] { return world(*o); }; });
}

}  // namespace

PERIMETER_COMMAND("world", add_world);

}  // namespace perimeter::cli
#endif
