// SPDX-License-Identifier: MIT
// perimeter plot RUN_DIR [--format png,svg,pdf] [--log]
//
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
  std::string run_dir;
  std::vector<std::string> formats{"png"};
  bool log_w = false;
  std::size_t max_frames = 1500;
  bool quiet = false;
};

int plot_cmd(const PlotOptions& o) {
  PlotRequest r;
  r.run_dir = o.run_dir;
  r.formats = o.formats;
  r.log_w = o.log_w;
  r.max_frames = o.max_frames;
  r.quiet = o.quiet;
  return plot_run(r);
}

void add_plot(CLI::App& app, Action& action) {
  auto o = std::make_shared<PlotOptions>();
  CLI::App* cmd = app.add_subcommand("plot", "Draw the paper's figures (Fig. 6, Fig. 8, modulation) from a run folder");
  cmd->add_option("run_dir", o->run_dir, "Run folder written by `perimeter run`")->required();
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
      "(what each figure drew). Needs /usr/bin/python3 with python3-matplotlib and python3-numpy\n"
      "(scripts/setup.sh installs them); PERIMETER_PYTHON overrides the interpreter. The files an earlier\n"
      "plot listed in figures.json are removed first, and so are they when a new run is written there.");
  cmd->callback([o, &action] { action = [o] { return plot_cmd(*o); }; });
}

}  // namespace

int plot_run(const PlotRequest& r) {
  const fs::path dir = r.run_dir;
  const fs::path script = find_plot_script();
  const char* py_env = std::getenv("PERIMETER_PYTHON");
  const std::string python = py_env && *py_env ? py_env : "/usr/bin/python3";
  if (access(python.c_str(), X_OK) != 0) {
    throw InputError("perimeter plot: " + python +
                     " not found (install Debian's python3, python3-matplotlib and python3-numpy: scripts/setup.sh)");
  }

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

  report::PlotDataOptions po;
  po.max_frames = r.max_frames;
  // Figures of an earlier plot go first: one in a format not asked for now
  // would stay beside the new ones (only in a run folder: summary.json).
  if (std::error_code ec; fs::is_regular_file(dir / "summary.json", ec)) io::remove_previous_figures(dir);
  const report::PlotDataInfo info = report::prepare_plot_data(dir, data, po);

  std::string formats;
  for (const auto& f : r.formats) formats += (formats.empty() ? "" : ",") + f;
  std::vector<std::string> args{python, script.string(), "--data", data.string(), "--out", dir.string(),
                                "--format", formats.empty() ? "png" : formats};
  if (r.log_w) args.emplace_back("--log");
  if (r.quiet) args.emplace_back("--quiet");
  const int code = spawn_wait(args);
  if (code != 0) {
    std::fprintf(stderr, "\nerror: perimeter plot: %s %s failed (exit %d; are python3-matplotlib and python3-numpy "
                 "installed? scripts/setup.sh installs them)\n", python.c_str(), script.string().c_str(), code);
    return 1;
  }
  if (!r.quiet) {
    std::printf("plotted %s/ (%zu robots, %zu of %zu frames, Gamma: %zu points in curve.csv)\n", dir.string().c_str(),
                info.robots, (info.frames + info.frame_stride - 1) / info.frame_stride, info.frames,
                info.curve_points);
  }
  return 0;
}

PERIMETER_COMMAND("plot", add_plot);

}  // namespace perimeter::cli
