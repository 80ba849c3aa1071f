// SPDX-License-Identifier: MIT
// perimeter agent --scenario S --id K [--domain D] [--speed F] [--loopback]
//   robot K's controller as its own process, over Cyclone DDS (docs/runtime.md).
#ifdef PERIMETER_HAVE_RUNTIME
#include <cstdio>
#include <cstdlib>

#include "apps/perimeter/command.hpp"
#include "perimeter/runtime/agent.hpp"

namespace perimeter::cli {
namespace {

struct AgentOptions {
  std::string scenario;
  runtime::AgentConfig cfg;
  bool loopback = false;
  std::string security;
  std::vector<std::string> faults;
  CLI::Option* pose_timeout_opt = nullptr;
  CLI::Option* neighbour_timeout_opt = nullptr;
  std::string profile = "perimeter";
  std::string px4_msgs = "1.15";
};

int agent(AgentOptions& o) {
  const io::Scenario sc = load_scenario(o.scenario);
  o.cfg.timeouts.own_pose_given = o.pose_timeout_opt != nullptr && o.pose_timeout_opt->count() > 0;
  o.cfg.timeouts.neighbour_given = o.neighbour_timeout_opt != nullptr && o.neighbour_timeout_opt->count() > 0;
  for (const auto& f : o.faults) runtime::parse_fault_spec(f, o.cfg.faults);
  o.cfg.profile.profile = runtime::parse_profile(o.profile, "--profile");
  o.cfg.profile.px4_msgs = runtime::parse_px4_msgs(o.px4_msgs, "--px4-msgs");
  if (o.cfg.profile.profile != runtime::Profile::perimeter) {
    for (const auto& r : sc.robots) runtime::vehicle_name(o.cfg.profile, r.id);  // exit 2 on a bad pattern
  }
  if (o.loopback) o.cfg.dds_config = runtime::loopback_config();
  if (!o.security.empty()) o.cfg.security = runtime::verify_security(o.security, runtime::robot_identity(o.cfg.id));
  const auto& stop = runtime::install_stop_signals();
  const int rc = runtime::run_agent(sc, o.cfg, stop);
  // With DDS Security, skip Cyclone's exit-time cleanup: Debian's Cyclone
  // 0.10.2 sometimes crashes deleting a secure participant (docs/runtime.md,
  // "Known defect"); everything of ours is written and flushed by now.
  if (o.cfg.security) {
    std::fflush(nullptr);
    std::_Exit(rc);
  }
  return rc;
}

void add_agent(CLI::App& app, Action& action) {
  auto o = std::make_shared<AgentOptions>();
  CLI::App* cmd = app.add_subcommand("agent", "Run one robot's controller as its own process (Cyclone DDS)");
  cmd->add_option("--scenario,-s", o->scenario, "Scenario file (YAML)")->required();
  cmd->add_option("--id", o->cfg.id, "Robot id (as in the scenario)")->required();
  cmd->add_option("--domain", o->cfg.domain, "DDS domain id (default 0)");
  cmd->add_option("--speed", o->cfg.speed, "World speed factor (world time / wall time; default 1)")
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--loopback", o->loopback, "Use the loopback interface only (127.0.0.1, no multicast)");
  cmd->add_option("--security", o->security,
                  "DDS Security folder (`perimeter security init`): use DIR/robot_<id>/ credentials; bad files: exit 2");
  o->pose_timeout_opt = cmd->add_option("--pose-timeout", o->cfg.timeouts.own_pose,
                                        "[s] no own pose this long: command 0 (default 0.25; with flight: the scenario's "
                                        "flight.failsafe.pose_timeout)")
                             ->check(CLI::PositiveNumber);
  o->neighbour_timeout_opt = cmd->add_option("--neighbour-timeout", o->cfg.timeouts.neighbour,
                                             "[s] a silent neighbour counts as stale (kept at its last position; default 0.25; "
                                             "with flight: hover, then land, after flight.failsafe.neighbour_timeout)")
                                  ->check(CLI::PositiveNumber);
  cmd->add_option("--fault", o->faults, "Inject faults on received topics: pose or phase:loss=P,delay=S,jitter=S (repeatable)");
  cmd->add_option("--fault-seed", o->cfg.faults.seed, "Seed of the injected faults (default 1)");
  cmd->add_option("--profile", o->profile, "Vehicle stack: perimeter (default: rt/perimeter/robot_<id>/pose, cmd_vel), crazyswarm2, px4 or mocap (docs/flying.md, Profiles)")
      ->check(CLI::IsMember({"perimeter", "crazyswarm2", "px4", "mocap"}));
  cmd->add_option("--px4-msgs", o->px4_msgs,
                  "px4: the px4_msgs version the vehicles run: 1.15 (default), 1.16, 1.17 (fmu/out/vehicle_status_v1), 1.18 or main (vehicle_status_v4, vehicle_command_ack_v1)");
  cmd->add_option("--vehicle-name", o->cfg.profile.name_pattern,
                  "Vehicle name / namespace, {id} = robot id (default cf{id} crazyswarm2, px4_{id} px4)");
  cmd->add_option("--mocap-topic", o->cfg.profile.mocap_topic, "mocap: the PoseArray topic (default mocap/poses)");
  cmd->add_option("--cf-pose-source", o->cfg.profile.cf_pose_source,
                  "crazyswarm2: poses (motion_capture_tracking's /poses, default) or pose (each vehicle's /<name>/pose)")
      ->check(CLI::IsMember({"poses", "pose"}));
  cmd->add_option("--mocap-frame", o->cfg.profile.mocap_frame, "mocap: its header.frame_id (default world)");
  cmd->footer(
      "\nSubscribes to rt/perimeter/robot_<j>/pose of every robot of the scenario, computes\n"
      "its command at each control instant k dt of the world's clock with the library's\n"
      "controller, publishes rt/perimeter/robot_<K>/cmd_vel and .../status. SIGINT/SIGTERM\n"
      "stop it cleanly.");
  cmd->callback([o, &action] { action = [o] { return agent(*o); }; });
}

}  // namespace

PERIMETER_COMMAND("agent", add_agent);

}  // namespace perimeter::cli
#endif
