// SPDX-License-Identifier: MIT
// The `perimeter` command line: run a scenario, compute one control step.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "perimeter/core/error.hpp"
#include "perimeter/io/positions_csv.hpp"
#include "perimeter/io/run_writer.hpp"
#include "perimeter/io/scenario.hpp"
#include "perimeter/sim/simulation.hpp"

namespace {

using namespace perimeter;

io::Scenario load(const std::string& path) {
  if (path.empty()) return io::parse_scenario(io::default_scenario_yaml(), "<default scenario>");
  return io::load_scenario_file(path);
}

void print_warnings(const io::Scenario& sc) {
  for (const auto& w : sc.warnings) std::fprintf(stderr, "warning: %s: %s\n", sc.source.c_str(), w.c_str());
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

int cmd_run(const std::string& scenario_path, std::string out_dir, std::size_t log_every, bool quiet) {
  const io::Scenario sc = load(scenario_path);
  print_warnings(sc);
  const std::filesystem::path dir = out_dir.empty() ? default_out_dir(sc.name) : std::filesystem::path(out_dir);
  sim::KinematicSwarm swarm(control::Controller(sc.curve, sc.team), sc.robots);
  io::RunWriter writer(dir, sc, log_every);
  const bool tty = !quiet && isatty(STDOUT_FILENO);
  writer.set_progress(tty);
  const std::size_t steps = sc.simulation.steps();
  if (!quiet) {
    std::printf("perimeter run: %s (%zu robots, %s, %zu steps of %g s)\n", sc.name.c_str(), sc.robots.size(),
                sc.model.c_str(), steps, sc.simulation.dt);
  }
  const auto t0 = std::chrono::steady_clock::now();
  const metrics::RunSummary s = sim::run_kinematic(swarm, sc.simulation, &writer);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  writer.commit(s, wall);
  if (!quiet) {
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
    std::printf("  min clearance  %.4f m (min distance %.4f m at t = %.2f s), collisions: %zu\n",
                s.min_clearance, s.min_distance, s.min_distance_time, s.collisions);
    std::printf("  deadlock       %s\n",
                s.deadlock ? "YES: the team stopped off the curve (too many robots for it? Lemma 2)" : "no");
    std::printf("  wall time      %.3f s, %.3g robot-steps/s\n", wall, rate);
    std::printf("wrote %s/ (trajectory.csv, metrics.csv, summary.json, scenario.yaml)\n", dir.string().c_str());
  }
  return 0;
}

int cmd_control(const std::string& scenario_path, const std::string& positions_path) {
  const io::Scenario sc = load(scenario_path);
  const std::vector<sim::RobotSpec> robots = io::read_positions_csv(positions_path, sc);
  const control::Controller controller(sc.curve, sc.team);
  std::vector<Vec3> positions(robots.size());
  for (std::size_t i = 0; i < robots.size(); ++i) positions[i] = robots[i].position;
  std::vector<Vec3> others;
  others.reserve(robots.size());
  std::string out = "id,ux,uy,uz,phi,lambda,rho,vx,vy,vz\n";
  char buf[64];
  for (std::size_t i = 0; i < robots.size(); ++i) {
    // Robot i is handed every other robot; the controller keeps those within
    // R_i (Def. 1), as its sensing would.
    others.clear();
    for (std::size_t j = 0; j < robots.size(); ++j) {
      if (j != i) others.push_back(positions[j]);
    }
    control::ControlOutput o;
    controller.compute(positions[i], robots[i].params, others, o);
    if (!o.finite()) {
      throw InputError(positions_path + ": robot " + std::to_string(robots[i].id) +
                       ": the curve is not finite at its position (the expressions are undefined there)");
    }
    out += std::to_string(robots[i].id);
    for (const double v : {o.u.x(), o.u.y(), o.u.z(), o.phi, o.lambda, o.rho, o.v.x(), o.v.y(), o.v.z()}) {
      std::snprintf(buf, sizeof buf, ",%.17g", v);
      out += buf;
    }
    out += '\n';
  }
  std::fwrite(out.data(), 1, out.size(), stdout);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "perimeter: a team of aerial robots converges to and circulates along a closed 3D curve,\n"
      "with decentralized collision avoidance (Pimenta et al., Advanced Robotics 2013).\n\n"
      "  perimeter run                          the built-in scenario: the paper's curve, six robots\n"
      "  perimeter run scenarios/paper_4.yaml   a scenario file (see README: 'Writing a scenario')\n"
      "  perimeter control --scenario S --positions P.csv   one control step, as CSV\n\n"
      "Exit status: 0 success, 2 bad input (the message names the file, line and field)."};
  app.name("perimeter");
  app.require_subcommand(1);

  std::string run_scenario, out_dir;
  std::size_t log_every = 1;
  bool quiet = false;
  CLI::App* run = app.add_subcommand("run", "Simulate a scenario and write a run folder");
  run->add_option("scenario", run_scenario, "Scenario file (YAML); default: the built-in six-robot scenario");
  run->add_option("--out,-o", out_dir, "Output folder (default: runs/<name>-<date>-<time>)");
  run->add_option("--log-every", log_every,
                  "Write trajectory and metrics rows every K steps (and the last); summary.json always uses every step")
      ->check(CLI::PositiveNumber);
  run->add_flag("--quiet,-q", quiet, "Print nothing but warnings and errors");
  run->footer(
      "\nWrites DIR/trajectory.csv (t,id,x,y,z,vx,vy,vz,alpha1,alpha2,phi,lambda,rho),\n"
      "DIR/metrics.csv (t,W,min_distance,min_clearance,sum_speed), DIR/summary.json and\n"
      "DIR/scenario.yaml (the resolved scenario, to repeat the run exactly).");

  std::string ctl_scenario, ctl_positions;
  CLI::App* ctl = app.add_subcommand("control", "Compute one control step (eq. 4-5) for given positions");
  ctl->add_option("--scenario,-s", ctl_scenario, "Scenario file (YAML): curve, team and control parameters")->required();
  ctl->add_option("--positions,-p", ctl_positions, "CSV with header id,x,y,z: one row per robot of the scenario")
      ->required();
  ctl->footer(
      "\nPrints CSV: id,ux,uy,uz,phi,lambda,rho,vx,vy,vz, where u is eq. (4) before the\n"
      "velocity limit, phi/lambda/rho the modulation of eq. (5), v the limited command (%.17g).");

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;
  }

  try {
    if (*run) return cmd_run(run_scenario, out_dir, log_every, quiet);
    if (*ctl) return cmd_control(ctl_scenario, ctl_positions);
  } catch (const InputError& e) {
    std::fflush(stdout);
    std::fprintf(stderr, "\nerror: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "\ninternal error: %s\n", e.what());
    return 1;
  }
  return 0;
}
