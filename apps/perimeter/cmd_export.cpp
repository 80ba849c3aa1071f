// SPDX-License-Identifier: MIT
// perimeter export RUN_DIR --mcap FILE [--stride K]
#include <cstdio>

#include "apps/perimeter/command.hpp"
#include "perimeter/report/mcap_export.hpp"

namespace perimeter::cli {
namespace {

struct ExportOptions {
  std::string run_dir;
  std::string mcap;
  std::size_t stride = 0;
  std::size_t per_robot_topics = report::kPerRobotTopicsUpTo;
  bool quiet = false;
};

int export_cmd(const ExportOptions& o) {
  report::McapExportOptions eo;
  eo.stride = o.stride;
  eo.per_robot_topics = o.per_robot_topics;
  const report::McapExportInfo info = report::export_mcap(o.run_dir, o.mcap, eo);
  if (!o.quiet) {
    std::printf("wrote %s: %zu robots, %zu of %zu frames (every %zu), %zu messages on /robots, /robots/poses, /robots/state%s, "
                "/curve, /metrics/W, /metrics/min_distance, /metrics/sum_speed%s\n",
                o.mcap.c_str(), info.robots, info.frames_written, info.frames, info.stride, info.messages,
                info.per_robot ? ", /tf, /robot_<id>/pose, /robot_<id>/state" : "",
                info.attitude ? " (orientations: the vehicles' attitudes)" : "");
  }
  return 0;
}

void add_export(CLI::App& app, Action& action) {
  auto o = std::make_shared<ExportOptions>();
  CLI::App* cmd = app.add_subcommand("export", "Write a run folder as an MCAP file (Foxglove, Lichtblick)");
  cmd->add_option("run_dir", o->run_dir, "Run folder written by `perimeter run`")->required();
  cmd->add_option("--mcap", o->mcap, "MCAP file to write")->required();
  cmd->add_option("--stride", o->stride,
                  "Export every K-th trajectory frame (default: all, or fewer so that frames x robots <= 2e6)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--per-robot-topics", o->per_robot_topics,
                  "Largest team that gets /tf, /robot_<id>/pose and /robot_<id>/state (default 200; 0: none). "
                  "/robots/state has every robot's phi, lambda, rho, V and state at any size");
  cmd->add_flag("--quiet,-q", o->quiet, "Print nothing but errors");
  cmd->footer(
      "\nChannels (json messages, jsonschema schemas): /robots and /curve (foxglove.SceneUpdate: robots as\n"
      "spheres of their body diameter coloured free/yielding/emergency stop, quadrotors also as oriented\n"
      "bodies (rotor arms, thrust arrow); Gamma as a line strip), /robots/poses (foxglove.PosesInFrame:\n"
      "positions and attitudes), /robots/state (perimeter.RobotStates: every robot's phi, lambda, rho, V and\n"
      "state code as arrays, any team size), for teams up to --per-robot-topics (200): /tf (foxglove.FrameTransforms: world -> robot_<id>),\n"
      "/robot_<id>/pose (foxglove.PoseInFrame) and\n"
      "/robot_<id>/state (perimeter.RobotState: phi, lambda, rho, state, alpha1, alpha2, V; quadrotors: attitude,\n"
      "thrusts, v_cmd, tracking errors, tilt), /metrics/W, /metrics/min_distance [m], /metrics/sum_speed [m/s]\n"
      "({t, value}). Times in ns from t.");
  cmd->callback([o, &action] { action = [o] { return export_cmd(*o); }; });
}

}  // namespace

PERIMETER_COMMAND("export", add_export);

}  // namespace perimeter::cli
