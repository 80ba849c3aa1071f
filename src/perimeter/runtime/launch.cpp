// SPDX-License-Identifier: MIT
#include "perimeter/runtime/launch.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>

#include "perimeter/core/format.hpp"
#include "perimeter/core/error.hpp"
#include "perimeter/runtime/agent.hpp"
#include "perimeter/runtime/transport.hpp"

namespace perimeter::runtime {

AgentEvent parse_agent_event(const std::string& text, AgentEvent::Kind kind, const std::string& flag) {
  const auto at = text.find('@');
  AgentEvent e;
  e.kind = kind;
  auto fail = [&] { throw InputError(flag + " '" + text + "': expected ID@T (robot id, world time in s)"); };
  if (at == std::string::npos) fail();
  const char* b = text.data();
  auto r1 = std::from_chars(b, b + at, e.id);
  auto r2 = std::from_chars(b + at + 1, b + text.size(), e.t);
  if (r1.ec != std::errc() || r1.ptr != b + at || r2.ec != std::errc() || r2.ptr != b + text.size() ||
      !std::isfinite(e.t) || e.t < 0) {
    fail();
  }
  return e;
}

OperatorEvent parse_operator_event(const std::string& text, const std::string& flag) {
  const auto at = text.rfind('@');
  auto fail = [&](const std::string& why) {
    throw InputError(flag + " '" + text + "': " + why +
                     " (expected CMD@T or CMD:ID@T, CMD one of takeoff start hold resume land stop reset, T world time in s)");
  };
  if (at == std::string::npos) fail("no '@'");
  std::string head = text.substr(0, at);
  OperatorEvent e;
  const auto colon = head.find(':');
  if (colon != std::string::npos) {
    const std::string id = head.substr(colon + 1);
    auto r = std::from_chars(id.data(), id.data() + id.size(), e.target);
    if (r.ec != std::errc() || r.ptr != id.data() + id.size() || e.target < 0) fail("bad robot id '" + id + "'");
    head = head.substr(0, colon);
  }
  OperatorCommand c;
  if (!parse_operator_command(head, c) || c == OperatorCommand::heartbeat) fail("unknown command '" + head + "'");
  e.command = static_cast<std::uint8_t>(c);
  const char* b = text.data() + at + 1;
  auto r = std::from_chars(b, text.data() + text.size(), e.t);
  if (r.ec != std::errc() || r.ptr != text.data() + text.size() || !std::isfinite(e.t) || e.t < 0) fail("bad time");
  return e;
}

namespace {

pid_t spawn(const std::string& exe, const std::vector<std::string>& args, const std::filesystem::path& log) {
  std::vector<char*> argv;
  argv.push_back(const_cast<char*>(exe.c_str()));
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    // The child dies with the launcher, whatever kills the launcher.
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (getppid() != parent) _exit(1);
    if (!log.empty()) {
      const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
      if (fd >= 0) {
        dup2(fd, STDOUT_FILENO);
        dup2(fd, STDERR_FILENO);
        close(fd);
      }
    }
    execv(exe.c_str(), argv.data());
    _exit(127);
  }
  return pid;
}

}  // namespace

int run_launch(const io::Scenario& sc, const LaunchConfig& cfg, const std::string& exe,
               const std::atomic<bool>& stop) {
  // Fail closed before any process starts: every identity's files verified.
  std::optional<SecurityFiles> sec;
  if (!cfg.security.empty()) {
    for (const auto& r : sc.robots) verify_security(cfg.security, robot_identity(r.id));
    sec = verify_security(cfg.security, kWorldIdentity);
  }
  const std::filesystem::path logs = cfg.out / "logs";
  std::error_code ec;
  std::filesystem::create_directories(logs, ec);
  if (ec) throw InputError(cfg.out.string() + ": cannot create the output folder (" + ec.message() + ")");
  for (const auto& e : cfg.events) {
    bool found = false;
    for (const auto& r : sc.robots) found = found || r.id == e.id;
    if (!found) throw InputError("--kill/--restart: robot " + std::to_string(e.id) + " is not in the scenario");
  }
  const std::string speed = format::general(cfg.speed, 17);
  auto common = [&](std::vector<std::string>& a) {
    a.insert(a.end(), {"--scenario", cfg.scenario_path, "--domain", std::to_string(cfg.domain), "--speed", speed});
    if (cfg.loopback) a.push_back("--loopback");
    if (sec) a.insert(a.end(), {"--security", cfg.security.string()});
  };
  std::map<int, pid_t> agents;
  auto start_agent = [&](int id) {
    std::vector<std::string> a{"agent", "--id", std::to_string(id)};
    common(a);
    a.insert(a.end(), cfg.agent_args.begin(), cfg.agent_args.end());
    agents[id] = spawn(exe, a, logs / ("agent_" + std::to_string(id) + ".log"));
  };
  for (const auto& r : sc.robots) start_agent(r.id);
  std::vector<std::string> wa{"world", "--out", cfg.out.string()};
  common(wa);
  wa.insert(wa.end(), cfg.world_args.begin(), cfg.world_args.end());
  const pid_t world = spawn(exe, wa, cfg.quiet ? logs / "world.log" : std::filesystem::path());
  if (!cfg.quiet) {
    std::fprintf(stderr, "launch: world pid %d, %zu agents (logs in %s/)\n", world, agents.size(), logs.c_str());
  }

  // The launcher watches one robot's pose to know the world time.
  // Only with scheduled kills/restarts: a participant that follows the
  // world time on one pose topic (none otherwise: one participant fewer).
  std::optional<Transport> net;
  const bool operate = !cfg.operator_events.empty() || cfg.heartbeat_until >= 0;
  for (const auto& e : cfg.operator_events) {
    bool found = e.target == -1;
    for (const auto& r : sc.robots) found = found || r.id == e.target;
    if (!found) throw InputError("--op: robot " + std::to_string(e.target) + " is not in the scenario");
  }
  if (cfg.system_clock && (!cfg.events.empty() || !cfg.operator_events.empty())) {
    throw InputError("--kill/--restart/--op follow the world time on the pose stamps: they need --clock world");
  }
  if (!cfg.events.empty() || operate) {
    net.emplace(cfg.domain, cfg.loopback ? loopback_config() : std::string(), sec ? &*sec : nullptr);
    if (cfg.follow_status) {
      net->add_status_reader(sc.robots.front().id);
    } else {
      net->add_pose_reader(sc.robots.front().id);
    }
    if (operate) net->add_operator_writer();
  }
  std::vector<bool> op_done(cfg.operator_events.size(), false);
  std::uint32_t op_seq = 0;
  double last_heartbeat = -1e300;
  std::vector<PoseMsg> poses;
  std::vector<StatusMsg> statuses;
  double world_t = 0.0;
  std::vector<bool> done(cfg.events.size(), false);
  int world_status = -1;
  while (world_status < 0) {
    int st = 0;
    pid_t p;
    while ((p = waitpid(-1, &st, WNOHANG)) > 0) {
      if (p == world) {
        world_status = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
        if (WIFSIGNALED(st)) std::fprintf(stderr, "launch: the world (pid %d) died of signal %d\n", p, WTERMSIG(st));
        continue;
      }
      for (auto& [id, pid] : agents) {
        if (pid == p) {
          if (WIFSIGNALED(st) && WTERMSIG(st) != SIGKILL) {
            std::fprintf(stderr, "launch: agent %d (pid %d) died of signal %d\n", id, p, WTERMSIG(st));
          } else if (!cfg.quiet) {
            std::fprintf(stderr, "launch: agent %d (pid %d) exited\n", id, p);
          }
          pid = -1;
        }
      }
    }
    if (world_status >= 0 || stop.load()) break;
    poses.clear();
    if (net) {
      net->wait(0.01);
      net->take(poses);
      statuses.clear();
      net->take(statuses);
      for (const auto& status : statuses) {
        if (status.own_pose_fresh || status.stamp > 0) world_t = std::max(world_t, status.stamp - cfg.stamp_offset);
      }
    } else {
      usleep(10000);
    }
    for (const auto& ps : poses) world_t = std::max(world_t, ps.stamp - cfg.stamp_offset);
    if (net && operate) {
      const double w = wall_seconds();
      if (world_t <= cfg.heartbeat_until && w - last_heartbeat >= 0.1) {
        net->publish(OperatorMsg{-1, 0, ++op_seq, system_seconds(), "launch"}, true);
        last_heartbeat = w;
      }
      for (std::size_t k = 0; k < cfg.operator_events.size(); ++k) {
        const OperatorEvent& e = cfg.operator_events[k];
        if (op_done[k] || world_t < e.t) continue;
        op_done[k] = true;
        net->publish(OperatorMsg{e.target, e.command, ++op_seq, system_seconds(), "launch"}, false);
        if (!cfg.quiet) {
          std::fprintf(stderr, "launch: t = %.2f s: operator %s to %s\n", world_t,
                       to_string(static_cast<OperatorCommand>(e.command)),
                       e.target < 0 ? "every robot" : ("robot " + std::to_string(e.target)).c_str());
        }
      }
    }
    for (std::size_t k = 0; k < cfg.events.size(); ++k) {
      const AgentEvent& e = cfg.events[k];
      if (done[k] || world_t < e.t) continue;
      done[k] = true;
      if (e.kind == AgentEvent::Kind::kill) {
        if (agents[e.id] > 0) {
          kill(agents[e.id], SIGKILL);
          if (!cfg.quiet) std::fprintf(stderr, "launch: t = %.2f s: killed agent %d (SIGKILL)\n", world_t, e.id);
        }
      } else if (agents[e.id] <= 0 || kill(agents[e.id], 0) != 0 || waitpid(agents[e.id], nullptr, WNOHANG) > 0) {
        start_agent(e.id);
        if (!cfg.quiet) std::fprintf(stderr, "launch: t = %.2f s: restarted agent %d\n", world_t, e.id);
      }
    }
  }

  // Stop everything: SIGTERM, wait, SIGKILL after the timeout; reap all.
  std::vector<pid_t> alive;
  for (const auto& [id, pid] : agents) {
    if (pid > 0) alive.push_back(pid);
  }
  if (world_status < 0) alive.push_back(world);
  for (pid_t p : alive) kill(p, SIGTERM);
  const double deadline = wall_seconds() + cfg.stop_timeout;
  while (!alive.empty()) {
    for (auto it = alive.begin(); it != alive.end();) {
      int st = 0;
      if (waitpid(*it, &st, WNOHANG) == *it) {
        if (*it == world) world_status = 130;
        it = alive.erase(it);
      } else {
        ++it;
      }
    }
    if (alive.empty()) break;
    if (wall_seconds() > deadline) {
      for (pid_t p : alive) kill(p, SIGKILL);
      for (pid_t p : alive) waitpid(p, nullptr, 0);
      if (!cfg.quiet) std::fprintf(stderr, "launch: %zu process(es) killed after %g s\n", alive.size(), cfg.stop_timeout);
      break;
    }
    usleep(10000);
  }
  if (!cfg.quiet) std::fprintf(stderr, "launch: all processes stopped\n");
  return world_status;
}

}  // namespace perimeter::runtime
