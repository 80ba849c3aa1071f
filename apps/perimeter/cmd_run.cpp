// SPDX-License-Identifier: MIT
// perimeter run [SCENARIO] [--out DIR] [--log-every K] [--trajectory csv|binary|none] [--quiet]
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <memory>
#include <optional>
#include <vector>

#include "apps/perimeter/command.hpp"
#include "apps/perimeter/plot_runner.hpp"
#include "perimeter/core/error.hpp"
#include "perimeter/io/output_estimate.hpp"
#include "perimeter/io/run_folder.hpp"
#include "perimeter/sim/body_registry.hpp"
#include "perimeter/sim/simulation.hpp"
#include "perimeter/io/scenario_run.hpp"

namespace perimeter::cli {
namespace {

struct RunOptions {
  std::string scenario;
  std::string out_dir;
  std::size_t log_every = 1;
  std::string trajectory = "csv";  ///< --trajectory: csv | binary | none
  bool quiet = false;
  bool plot = false;  ///< --plot: draw the figures right after the run
  unsigned threads = 0;  ///< --threads: 0 = all cores (results do not depend on it)
  std::string max_output = "1G";  ///< --max-output: refuse a run folder expected to be larger
  std::vector<std::string> hide_warnings;  ///< --hide-warning FIELD: not printed (still in summary.json)
};

/// Refuses, before anything is written, a run whose per-step files are
/// expected to exceed --max-output, naming what would fit (issue 18;
/// io::check_output_limit); announces an estimate above 100 MB.
void check_output_size(const io::Scenario& sc, const RunOptions& o, io::TrajectoryFormat format, double limit) {
  const io::OutputEstimate e = io::check_output_limit("perimeter run", sc.source, sc.robots.size(), sc.simulation.steps(),
                                                      o.log_every, format, limit, o.max_output, {},
                                                      sc.model == config::Model::quadrotor);  // vehicle_state.csv too
  if (!o.quiet && e.total() > 1e8) {
    std::printf("perimeter run: expect about %s of output (%llu logged steps x %zu robots)\n",
                io::human_bytes(e.total()).c_str(), static_cast<unsigned long long>(e.logged_steps), sc.robots.size());
  }
}

std::filesystem::path default_out_dir(const std::string& name) {
  const std::time_t now = std::time(nullptr);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", std::localtime(&now));
  std::filesystem::path base = std::filesystem::path("runs") / (name + "-" + stamp);
  std::filesystem::path p = base;
  for (int k = 2; std::filesystem::exists(p); ++k) p = base.string() + "-" + std::to_string(k);
  return p;
}

void print_summary(const io::Scenario& sc, const metrics::RunSummary& s, double wall,
                   const std::filesystem::path& dir, const std::vector<sim::VehicleTracking>& tracking,
                   io::TrajectoryFormat format) {
  const double rate = wall > 0 ? static_cast<double>(s.robots) * static_cast<double>(s.steps) / wall : 0.0;
  if (s.converged) {
    std::printf("  converged      yes: every V_i <= %g", sc.simulation.convergence_tolerance);
    if (s.converged_time) std::printf(" from t = %.2f s", *s.converged_time);
    std::printf("\n");
  } else {
    std::printf("  converged      no: max V_i = %.3g > %g at the end\n", s.final_max_V,
                sc.simulation.convergence_tolerance);
  }
  std::printf("  W              %.6g -> %.6g\n", s.initial_W, s.final_W);
  std::printf("  min clearance  %.4f m (min distance %.4f m at t = %.2f s), collisions: %zu\n", s.min_clearance,
              s.min_distance, s.min_distance_time, s.collisions);
  std::printf("  deadlock       %s\n",
              s.deadlock ? "YES: the team stopped off the curve (too many robots for it? Lemma 2)" : "no");
  const std::size_t stuck = s.non_converged_count.value_or(0);
  if (stuck > 0) {  // which robots, and why (issue 18)
    std::printf("  not converged  %zu robot%s (V_i > %g at the end)\n", stuck, stuck == 1 ? "" : "s",
                sc.simulation.convergence_tolerance);
    constexpr std::size_t shown = 5;
    for (std::size_t i = 0; i < std::min(shown, s.non_converged.size()); ++i) {
      const metrics::NonConvergedRobot& r = s.non_converged[i];
      std::printf("    robot %d at (%.3g, %.3g, %.3g), V_i = %.3g, |v| = %.3g m/s: %s\n", r.id, r.position.x(),
                  r.position.y(), r.position.z(), r.V, r.speed, metrics::describe(r.reason));
    }
    if (stuck > shown) {
      std::printf("    ... and %zu more (summary.json: non_converged)\n", stuck - shown);
    }
  }
  if (s.surveillance) {  // metrics/surveillance.hpp; README "Watching the perimeter"
    const metrics::SurveillanceSummary& w = *s.surveillance;
    if (!w.from) {
      std::printf("  idle time      not measured: the team never converged\n");
    } else if (!w.max_idle) {
      std::printf("  idle time      none yet from t = %.2f s (no bin visited twice)\n", *w.from);
    } else {
      std::printf("  idle time      max %.2f s, mean %.2f s from t = %.2f s", *w.max_idle, *w.mean_idle, *w.from);
      if (w.ideal_idle) std::printf(" (even spacing: %.2f s)", *w.ideal_idle);
      if (w.open_bins > 0) std::printf(", %zu of %zu bins open", w.open_bins, w.bins);
      std::printf("\n");
    }
    if (w.gap_max_ratio && w.gap_min_ratio) {
      std::printf("  spacing        gaps %.2f to %.2f x L/n along Gamma at the end (L = %.4g m)\n", *w.gap_min_ratio,
                  *w.gap_max_ratio, w.length);
    }
  }
  if (sc.model == config::Model::quadrotor) {
    double rms = 0.0, tilt = 0.0, sat = 0.0;
    for (const auto& v : tracking) {
      rms = std::max(rms, v.rms_velocity_error);
      tilt = std::max(tilt, v.max_tilt_deg);
      sat = std::max(sat, v.saturation_time);
    }
    std::printf("  tracking       worst RMS |v_cmd - qdot| %.4f m/s, max tilt %.2f deg, rotor saturation %.3f s\n", rms,
                tilt, sat);
    const double vehicle_rate = rate * static_cast<double>(sc.pipeline.ticks_per_control());
    std::printf("  wall time      %.3f s, %.3g robot-steps/s, %.3g vehicle physics steps/s\n", wall, rate, vehicle_rate);
  } else {
    std::printf("  wall time      %.3f s, %.3g robot-steps/s\n", wall, rate);
  }
  std::string traj = io::trajectory_file_name(format);
  if (!traj.empty() && sc.model == config::Model::quadrotor) traj += ", " + std::string(io::run_folder::kVehicleStateCsv);
  std::printf("wrote %s/ (%smetrics.csv, summary.json, scenario.yaml)\n", dir.string().c_str(),
              traj.empty() ? "" : (traj + ", ").c_str());
}

int run(const RunOptions& o) {
  const io::TrajectoryFormat format = io::parse_trajectory_format(o.trajectory, "--trajectory");
  const double max_output = io::parse_byte_size(o.max_output, "--max-output");
  const io::Scenario sc = load_scenario(o.scenario);
  for (const std::string& w : sc.warnings) {
    const bool hidden = std::any_of(o.hide_warnings.begin(), o.hide_warnings.end(), [&](const std::string& f) {
      return w.compare(0, f.size(), f) == 0 && (w.size() == f.size() || w[f.size()] == ':');
    });
    if (!hidden) std::fprintf(stderr, "warning: %s: %s\n", sc.source.c_str(), w.c_str());
  }
  if (!o.quiet) {
    for (const std::string& n : sc.notes) std::fprintf(stderr, "note: %s: %s\n", sc.source.c_str(), n.c_str());
  }
  check_output_size(sc, o, format, max_output);
  const std::filesystem::path dir = o.out_dir.empty() ? default_out_dir(sc.name) : std::filesystem::path(o.out_dir);
  io::RunWriter writer(dir, sc, o.log_every, format);
  writer.set_progress(!o.quiet && isatty(STDOUT_FILENO));
  if (!o.quiet) {
    std::printf("perimeter run: %s (%zu robots, %s, %zu steps of %g s)\n", sc.name.c_str(), sc.robots.size(),
                std::string(config::to_string(sc.model)).c_str(), sc.simulation.steps(), sc.simulation.dt);
  }
  // The run Python's perimeter.run makes too (io/scenario_run.hpp).
  const io::ScenarioRun result = io::run_scenario(sc, &writer, writer.view_every(), o.threads);
  const metrics::RunSummary& s = result.summary;
  const std::vector<sim::VehicleTracking>& tracking = result.tracking;
  const double wall = result.wall_seconds;
  writer.commit(s, wall, tracking);
  if (!o.quiet) print_summary(sc, s, wall, dir, tracking, format);
  if (o.plot) {  // the figures of `perimeter plot DIR`
    PlotRequest r;
    r.run_dir = dir.string();
    r.quiet = o.quiet;
    return plot_run(r);
  }
  return 0;
}

void add_run(CLI::App& app, Action& action) {
  auto o = std::make_shared<RunOptions>();
  CLI::App* cmd = app.add_subcommand("run", "Simulate a scenario and write a run folder");
  cmd->add_option("scenario", o->scenario, "Scenario file (YAML); default: the built-in six-robot scenario");
  cmd->add_option("--out,-o", o->out_dir, "Output folder (default: runs/<name>-<date>-<time>)");
  cmd->add_option("--log-every", o->log_every,
                  "Write trajectory and metrics rows every K steps (and the last); summary.json always uses every step")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--trajectory", o->trajectory,
                  "Trajectory file: csv (default: trajectory.csv), binary (trajectory.bin: the same float64 values, "
                  "bit-exact, 39% of the CSV's size, 5-8x cheaper to write; docs/run_folder.md) or none (no trajectory file)");
  cmd->add_flag("--quiet,-q", o->quiet, "Print nothing but warnings and errors");
  cmd->add_option("--threads,-j", o->threads,
                  "Worker threads (default 0: all cores; the results are the same bytes on any count)");
  cmd->add_option("--max-output", o->max_output,
                  "Refuse to start when the run folder is expected to exceed SIZE (K, M, G, T: decimal; none: no "
                  "limit); the message says which --trajectory or --log-every fits")
      ->default_str("1G");
  cmd->add_option("--hide-warning", o->hide_warnings,
                  "Do not print the scenario warnings about FIELD (the name each warning starts with, e.g. "
                  "team.augmented_radius for the default scenario's r~ = r_i + max_j r_j); they stay in summary.json")
      ->type_name("FIELD")
      ->take_all()
      ->allow_extra_args(false);
  cmd->add_flag("--plot", o->plot, "Then draw the figures into the run folder, as `perimeter plot DIR`");
  cmd->footer(
      "\nWrites DIR/trajectory.csv (t,id,x,y,z,vx,vy,vz,alpha1,alpha2,phi,lambda,rho; v is the\n"
      "command for kinematic robots, the true velocity for quadrotors),\n"
      "DIR/metrics.csv (t,W,min_distance,min_clearance,sum_speed), DIR/summary.json and\n"
      "DIR/scenario.yaml (the resolved scenario, to repeat the run exactly).\n"
      "--trajectory binary writes DIR/trajectory.bin instead of trajectory.csv (same content; read it\n"
      "with perimeter.read_trajectory in Python, or numpy alone: docs/run_folder.md); plot, export and\n"
      "view read either.");
  cmd->callback([o, &action] { action = [o] { return run(*o); }; });
}

}  // namespace

PERIMETER_COMMAND("run", add_run);

}  // namespace perimeter::cli
