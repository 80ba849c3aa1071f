// SPDX-License-Identifier: MIT
// perimeter view RUN_DIR [--port P] [--no-open]: serves the browser viewer
// (a 3D replay of the run) on 127.0.0.1 until Ctrl-C / SIGTERM.
#include <signal.h>
#include <spawn.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "apps/perimeter/command.hpp"
#include "perimeter/core/error.hpp"
#include "perimeter/io/run_folder.hpp"
#include "perimeter/view/http_server.hpp"
#include "perimeter/view/run_scene.hpp"

extern char** environ;

namespace perimeter::cli {
namespace {

namespace fs = std::filesystem;

std::atomic<bool> g_stop{false};
static_assert(std::atomic<bool>::is_always_lock_free);  // safe in a signal handler
void on_signal(int) { g_stop.store(true); }

struct ViewOptions {
  std::string run_dir;
  int port = 8765;
  bool no_open = false;
  std::string viewer_dir;
  std::size_t max_robot_frames = view::FramesParams{}.max_robot_frames;
};

// The built page: --viewer-dir, $PERIMETER_VIEWER_DIR, then beside the
// executable (build tree: build/viewer) or the installed share/perimeter/viewer.
fs::path find_viewer(const std::string& given) {
  std::vector<fs::path> candidates;
  if (!given.empty()) candidates.emplace_back(given);
  if (const char* env = std::getenv("PERIMETER_VIEWER_DIR"); env && *env) candidates.emplace_back(env);
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    candidates.push_back(exe.parent_path() / "viewer");
    candidates.push_back(exe.parent_path().parent_path() / "share" / "perimeter" / "viewer");
  }
  for (const auto& c : candidates)
    if (fs::is_regular_file(c / "index.html", ec)) return c;
  std::string tried;
  for (const auto& c : candidates) tried += "\n  " + c.string();
  throw InputError("view: the viewer page (index.html) was not found; looked in:" + tried +
                   "\nbuild it with scripts/setup.sh (npm ci in viewer/, then cmake --build), or pass --viewer-dir");
}

void open_browser(const std::string& url) {
  if (!std::getenv("DISPLAY") && !std::getenv("WAYLAND_DISPLAY")) return;
  pid_t pid;
  const char* argv[] = {"xdg-open", url.c_str(), nullptr};
  posix_spawnp(&pid, "xdg-open", nullptr, nullptr, const_cast<char* const*>(argv), environ);
}

int view_run(const ViewOptions& o) {
  const fs::path dir(o.run_dir);
  io::check_run_folder(dir);
  if (o.port < 0 || o.port > 65535) throw InputError("view: --port: expected 0..65535, got " + std::to_string(o.port));
  const fs::path page = find_viewer(o.viewer_dir);

  const auto t0 = std::chrono::steady_clock::now();
  const io::Scenario sc = io::load_scenario_file((dir / io::run_folder::kScenarioYaml).string());
  view::FramesParams fp;
  fp.max_robot_frames = o.max_robot_frames;
  const view::RunFrames frames = view::read_trajectory(io::find_trajectory(dir), fp);  // .bin or .csv
  const std::string summary = io::read_summary_json(dir / io::run_folder::kSummaryJson);  // "" when absent
  std::string scene = view::scene_json(sc, frames, summary);
  const double load_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  view::HttpServerConfig cfg;
  cfg.host = "127.0.0.1";
  cfg.port = static_cast<std::uint16_t>(o.port);
  view::HttpServer server(cfg);
  server.mount("/", page);
  server.mount("/run/", dir);
  server.add_resource("/api/scene.json", "application/json", std::move(scene));
  server.add_resource("/api/frames.bin", "application/octet-stream", view::frames_binary(frames));

  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;  // no SA_RESTART: poll() returns EINTR at once
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);

  const std::string url = "http://127.0.0.1:" + std::to_string(server.port()) + "/";
  std::printf("perimeter view: %s (%zu robots, %zu of %zu logged steps, loaded in %.2f s)\n", o.run_dir.c_str(),
              frames.robots, frames.times.size(), frames.logged_frames, load_s);
  std::printf("serving %s  (Ctrl-C to stop)\n", url.c_str());
  std::fflush(stdout);
  if (!o.no_open) open_browser(url);
  server.serve(g_stop);
  std::printf("perimeter view: stopped\n");
  return 0;
}

void add_view(CLI::App& app, Action& action) {
  auto o = std::make_shared<ViewOptions>();
  CLI::App* cmd = app.add_subcommand("view", "Serve a 3D replay of a run folder in the browser (127.0.0.1 only)");
  cmd->add_option("run_dir", o->run_dir, "Run folder written by `perimeter run`")->required();
  cmd->add_option("--port,-p", o->port, "TCP port on 127.0.0.1 (0: any free port)")->capture_default_str();
  cmd->add_flag("--no-open", o->no_open, "Do not start a browser (one starts only when a display is set)");
  cmd->add_option("--viewer-dir", o->viewer_dir, "Folder of the built page (default: found beside the executable)");
  cmd->add_option("--max-robot-frames", o->max_robot_frames,
                  "Keep at most this many robot-steps in memory (frames are decimated evenly)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->footer(
      "\nThe page shows Gamma and the surfaces alpha1 = 0, alpha2 = 0, the robots (body radius, translucent r~),\n"
      "trails, state colours, sensing links, and charts of W, min distance and sum of speeds.");
  cmd->callback([o, &action] { action = [o] { return view_run(*o); }; });
}

}  // namespace

PERIMETER_COMMAND("view", add_view);

}  // namespace perimeter::cli
