// SPDX-License-Identifier: MIT
// perimeter plot RUN_DIR [RUN_DIR ...] [--out DIR] [--format png,svg,pdf] [--log]
//
// Several runs: their W, smallest distance and sum of speeds overlaid on one
// figure each (the paper's Fig. 8 point: kinematic against dynamic), in DIR.
// Prepares the figures' data in C++ (report/plot_data.hpp: decimation,
// emergency-stop flags, Gamma traced into RUN_DIR/curve.csv), then runs the
// drawing script tools/plot/perimeter_plot.py with Debian's system python3
// (python3-matplotlib, python3-numpy). Figures and figures.json (what each
// figure drew) go into RUN_DIR.
#include "apps/perimeter/plot_runner.hpp"
#include "perimeter/io/run_folder.hpp"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "apps/perimeter/command.hpp"
#include "perimeter/core/error.hpp"
#include "perimeter/report/plot_data.hpp"

extern char** environ;

namespace perimeter::cli {

namespace fs = std::filesystem;

namespace {

fs::path executable_dir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path() : exe.parent_path();
}

// The drawing script: $PERIMETER_PLOT_SCRIPT, else installed beside the
// binary (PREFIX/bin/perimeter -> PREFIX/share/perimeter/), else the source
// tree this binary was built from.
fs::path find_plot_script() {
  if (const char* env = std::getenv("PERIMETER_PLOT_SCRIPT"); env && *env) return env;
  const fs::path installed = executable_dir() / ".." / "share" / "perimeter" / "perimeter_plot.py";
  if (fs::is_regular_file(installed)) return installed;
  const fs::path source = PERIMETER_PLOT_SCRIPT_SOURCE;
  if (fs::is_regular_file(source)) return source;
  throw InputError("perimeter plot: cannot find perimeter_plot.py (looked in " + installed.string() + " and " +
                   source.string() + "; set PERIMETER_PLOT_SCRIPT)");
}

int spawn_wait(const std::vector<std::string>& args) {
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = 0;
  if (posix_spawn(&pid, argv[0], nullptr, nullptr, argv.data(), environ) != 0) return -1;
  int status = 0;
  if (waitpid(pid, &status, 0) != pid) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

struct PlotOptions {
  std::vector<std::string> run_dirs;
  std::string out_dir;
  std::vector<std::string> formats{"png"};
  bool log_w = false;
  std::size_t max_frames = 1500;
  bool quiet = false;
};

int plot_cmd(const PlotOptions& o) {
  PlotRequest r;
  r.run_dir = o.run_dirs.at(0);
  r.more_runs.assign(o.run_dirs.begin() + 1, o.run_dirs.end());
  r.out_dir = o.out_dir;
  r.formats = o.formats;
  r.log_w = o.log_w;
  r.max_frames = o.max_frames;
  r.quiet = o.quiet;
  return plot_run(r);
}

void add_plot(CLI::App& app, Action& action) {
  auto o = std::make_shared<PlotOptions>();
  CLI::App* cmd = app.add_subcommand("plot", "Draw the paper's figures (Fig. 6, Fig. 8, modulation) from a run folder");
  cmd->add_option("run_dir", o->run_dirs, "Run folder(s) written by `perimeter run`; several: overlaid (needs --out)")
      ->required();
  cmd->add_option("--out,-o", o->out_dir, "Folder for the figures (default: the run folder; required for several runs)");
  cmd->add_option("--format,-f", o->formats, "png (default), svg, pdf; several allowed: -f png -f pdf")
      ->check(CLI::IsMember({"png", "svg", "pdf"}))
      ->delimiter(',');
  cmd->add_flag("--log", o->log_w, "W(t) on a logarithmic axis (Fig. 6 d-f)");
  cmd->add_option("--max-frames", o->max_frames, "Trajectory frames drawn at most (evenly strided; default 1500)")
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--quiet,-q", o->quiet, "Print nothing but errors");
  cmd->footer(
      "\nWrites into RUN_DIR: paths3d, W, min_distance, sum_speed, modulation, idle and idle3d\n"
      "(.png 1800x1200 px by default; also .svg/.pdf), curve.csv (points of Gamma) and figures.json\n"
      "(what each figure drew); into --out DIR instead when given. Quadrotor runs also get vehicles\n"
      "(tilt, thrust / m g, velocity and position tracking error per vehicle, from vehicle_state.csv).\n"
      "A run written with --trajectory none gets W, min_distance, sum_speed, idle and idle3d (paths3d\n"
      "and modulation need a trajectory: plot says so). Several runs (plot RUN1 RUN2 ... --out DIR):\n"
      "compare_W, compare_min_distance and compare_sum_speed, one line per run (e.g. kinematic against\n"
      "quadrotor, the paper's Fig. 8). Needs /usr/bin/python3 with python3-matplotlib and python3-numpy\n"
      "(scripts/setup.sh installs them); PERIMETER_PYTHON overrides the interpreter. The files an earlier\n"
      "plot listed in figures.json are removed first, and so are they when a new run is written there.");
  cmd->callback([o, &action] { action = [o] { return plot_cmd(*o); }; });
}

}  // namespace

int plot_run(const PlotRequest& r) {
  const fs::path dir = r.run_dir;
  const bool compare = !r.more_runs.empty();
  if (compare && r.out_dir.empty()) {
    throw InputError("perimeter plot: several run folders are overlaid into --out DIR: give --out");
  }
  const fs::path out = r.out_dir.empty() ? dir : fs::path(r.out_dir);
  const fs::path script = find_plot_script();
  const char* py_env = std::getenv("PERIMETER_PYTHON");
  const std::string python = py_env && *py_env ? py_env : "/usr/bin/python3";
  if (access(python.c_str(), X_OK) != 0) {
    throw InputError("perimeter plot: " + python +
                     " not found (install Debian's python3, python3-matplotlib and python3-numpy: scripts/setup.sh)");
  }
  std::vector<fs::path> runs{dir};
  for (const auto& m : r.more_runs) runs.emplace_back(m);
  for (const auto& run : runs) io::check_run_folder(run);  // every folder before anything is drawn

  char tmpl[] = "/tmp/perimeter-plot-XXXXXX";
  if (!mkdtemp(tmpl)) throw InputError("perimeter plot: cannot create a temporary folder");
  const fs::path data = tmpl;
  struct Cleanup {
    fs::path p;
    ~Cleanup() {
      std::error_code ec;
      fs::remove_all(p, ec);
    }
  } cleanup{data};

  if (!r.out_dir.empty()) {
    std::error_code ec;
    fs::create_directories(out, ec);
    if (!fs::is_directory(out, ec)) throw InputError(out.string() + ": cannot create the --out folder");
  }
  // Figures of an earlier plot go first: one in a format not asked for now
  // would stay beside the new ones (only what figures.json lists).
  if (std::error_code ec; !r.out_dir.empty() || fs::is_regular_file(dir / "summary.json", ec)) {
    io::remove_previous_figures(out);
  }
  std::vector<report::PlotDataInfo> infos;
  std::vector<std::string> args{python, script.string()};
  for (std::size_t k = 0; k < runs.size(); ++k) {
    report::PlotDataOptions po;
    po.max_frames = r.max_frames;
    po.out_dir = out;
    po.metrics_only = compare;
    const fs::path d = compare ? data / ("run" + std::to_string(k)) : data;
    fs::create_directories(d);
    infos.push_back(report::prepare_plot_data(runs[k], d, po));
    args.insert(args.end(), {"--data", d.string()});
  }

  std::string formats;
  for (const auto& f : r.formats) formats += (formats.empty() ? "" : ",") + f;
  args.insert(args.end(), {"--out", out.string(), "--format", formats.empty() ? "png" : formats});
  if (r.log_w) args.emplace_back("--log");
  if (r.quiet) args.emplace_back("--quiet");
  const int code = spawn_wait(args);
  if (code != 0) {
    std::fprintf(stderr, "\nerror: perimeter plot: %s %s failed (exit %d; are python3-matplotlib and python3-numpy "
                 "installed? scripts/setup.sh installs them)\n", python.c_str(), script.string().c_str(), code);
    return 1;
  }
  if (!r.quiet && !compare) {
    const report::PlotDataInfo& info = infos[0];
    if (info.has_trajectory) {
      std::printf("plotted %s/ (%zu robots, %zu of %zu frames, Gamma: %zu points in curve.csv)\n",
                  out.string().c_str(), info.robots, (info.frames + info.frame_stride - 1) / info.frame_stride,
                  info.frames, info.curve_points);
    } else {
      std::printf("plotted %s/ (%zu robots, no trajectory: metrics only)\n", out.string().c_str(), info.robots);
    }
  } else if (!r.quiet) {
    std::printf("plotted %zu runs overlaid into %s/\n", runs.size(), out.string().c_str());
  }
  return 0;
}

PERIMETER_COMMAND("plot", add_plot);

}  // namespace perimeter::cli
