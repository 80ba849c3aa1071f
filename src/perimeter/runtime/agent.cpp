// SPDX-License-Identifier: MIT
#include "perimeter/runtime/agent.hpp"

#include <algorithm>
#include <csignal>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "perimeter/core/error.hpp"

namespace perimeter::runtime {

namespace {
std::atomic<bool> g_stop{false};
extern "C" void on_stop_signal(int) { g_stop.store(true); }
constexpr double kStampTolerance = 1e-6;  // [s] stamps carry nanoseconds
}  // namespace

const std::atomic<bool>& install_stop_signals() {
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  return g_stop;
}

double wall_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

AgentCore::AgentCore(const io::Scenario& sc, int id, const AgentTimeouts& timeouts, double speed)
    : controller_(sc.curve, sc.team), id_(id), dt_(sc.simulation.dt), speed_(speed), timeouts_(timeouts) {
  bool found = false;
  for (const auto& r : sc.robots) {
    ids_.push_back(r.id);
    if (r.id == id) {
      self_ = r.params;
      found = true;
    }
  }
  if (!found) throw InputError("--id: robot " + std::to_string(id) + " is not in scenario " + sc.source);
  if (!(speed > 0) || !std::isfinite(speed)) throw InputError("--speed: expected a positive number");
  neighbours_.reserve(ids_.size());
  neighbour_ids_.reserve(ids_.size());
  for (std::size_t i = 0; i < ids_.size(); ++i) {
    if (ids_[i] == id) own_index_ = static_cast<std::uint32_t>(i);
  }
  if (!sc.sensing.is_default()) {
    sensor_ = sensing::Sensor(sc.sensing, dt_, ids_.size());
    seen_.assign(ids_.size(), Vec3::Zero());
    known_since_.assign(ids_.size(), -1);
  }
  last_cmd_.id = id;
}

void AgentCore::on_pose(int robot, double stamp, const Vec3& q, double wall) {
  auto it = known_.find(robot);
  if (it != known_.end() && stamp < it->second.stamp) return;  // out of order: keep the newest
  bool listed = false;
  for (int r : ids_) listed = listed || r == robot;
  if (!listed) return;
  known_[robot] = {stamp, q};
  if (!first_wall_) first_wall_ = wall;
  if (robot == id_) {
    own_wall_ = wall;
    own_new_ = true;
  }
}

void AgentCore::gather_neighbours(double t) {
  neighbours_.clear();
  neighbour_ids_.clear();
  if (!sensor_.active()) {
    // Exact sensing: every other robot at its last known position (Def. 1:
    // the controller keeps those within R_K), in id order.
    for (const auto& [rid, k] : known_) {
      if (rid != id_) {
        neighbours_.push_back(k.q);
        neighbour_ids_.push_back(rid);
      }
    }
    return;
  }
  // The sensing layer (sensing/sensor.hpp), one record() per control step
  // up to this one.
  const auto k = static_cast<std::int64_t>(std::llround(t / dt_));
  for (std::size_t i = 0; i < ids_.size(); ++i) {
    const auto it = known_.find(ids_[i]);
    if (it == known_.end()) continue;
    seen_[i] = it->second.q;
    if (known_since_[i] < 0) known_since_[i] = std::max<std::int64_t>(0, sensor_.step() + 1);
  }
  while (sensor_.step() < k) sensor_.record([&](std::size_t j) -> const Vec3& { return seen_[j]; });
  // Candidates: robots known now and already at the delayed step (before it
  // the Sensor would report a position never received), in index order.
  std::vector<std::uint32_t>& cand = candidates_;
  cand.clear();
  for (std::size_t j = 0; j < ids_.size(); ++j) {
    if (j != own_index_ && known_since_[j] >= 0 && known_since_[j] <= std::max<std::int64_t>(0, k - sensor_.delay_steps())) {
      cand.push_back(static_cast<std::uint32_t>(j));
    }
  }
  sensor_.detect(own_index_, seen_[own_index_], self_.sensing_radius, cand.size(),
                 [&](std::size_t c) { return std::pair<std::size_t, Vec3>(cand[c], seen_[cand[c]]); });
  for (const sensing::Detection& d : sensor_.detections(own_index_)) {
    neighbours_.push_back(d.position);
    neighbour_ids_.push_back(ids_[d.index]);
  }
}

AgentCore::Step AgentCore::step(double wall) {
  Step s;
  AgentMode mode = AgentMode::waiting;
  std::string message;
  const auto own = known_.find(id_);
  const bool all_heard = known_.size() == ids_.size();
  const bool grace_over = first_wall_ && wall - *first_wall_ >= timeouts_.startup;
  int stale = 0;
  control::ControlOutput out;

  if (own == known_.end()) {
    message = "waiting for its own pose";
  } else if ((wall - *own_wall_) * speed_ > timeouts_.own_pose) {
    // Own-pose watchdog: the robot does not know where it is: command 0.
    mode = AgentMode::hover;
    char buf[96];
    std::snprintf(buf, sizeof buf, "hover: no own pose within %g s: command 0", timeouts_.own_pose);
    message = buf;
    if ((wall - last_publish_wall_) * speed_ >= dt_) {
      s.publish = true;
      s.cmd = {id_, own->second.stamp, Vec3::Zero()};
    }
  } else if (!all_heard && !grace_over) {
    message = "waiting to hear every robot";
  } else {
    mode = AgentMode::running;
    const double t = own->second.stamp;
    for (const auto& [rid, k] : known_) {
      if (rid != id_ && t - k.stamp > timeouts_.neighbour) ++stale;
    }
    if (own_new_ && t >= next_control_ - kStampTolerance) {
      gather_neighbours(t);
      controller_.compute(own->second.q, id_, self_, neighbours_, neighbour_ids_, out);
      if (!out.finite()) {
        mode = AgentMode::hover;
        message = "hover: non-finite command (curve undefined here?)";
        s.cmd = {id_, t, Vec3::Zero()};
      } else {
        s.cmd = {id_, t, out.v};
        message = stale ? std::to_string(stale) + " neighbour(s) silent, kept at their last position" : "";
      }
      running_message_ = message;
      s.publish = true;
      next_control_ = (std::floor(t / dt_ + kStampTolerance) + 1.0) * dt_;
      last_status_.phi = out.phi;
      last_status_.lambda = out.lambda;
      last_status_.rho = out.rho;
      last_status_.alpha1 = out.alpha1;
      last_status_.alpha2 = out.alpha2;
      last_status_.detected = out.detected;
      last_status_.modulation_state = static_cast<std::uint8_t>(out.state);
    } else if ((wall - last_publish_wall_) * speed_ >= 2 * dt_ && commands_ > 0) {
      // Keep-alive: resend the last command while no new pose arrives
      // (the world waiting at t = 0, a command lost before discovery).
      s.publish = true;
      s.cmd = last_cmd_;
      message = running_message_;
    } else {
      message = running_message_;
    }
    own_new_ = false;
  }
  if (s.publish) {
    ++commands_;
    last_publish_wall_ = wall;
    last_cmd_ = s.cmd;
  }
  s.status_changed = mode != mode_ || message != message_;
  mode_ = mode;
  message_ = message;
  StatusMsg& st = s.status;
  st = last_status_;
  st.id = id_;
  st.stamp = own == known_.end() ? 0.0 : own->second.stamp;
  st.mode = mode;
  st.own_pose_fresh = mode != AgentMode::hover && own != known_.end();
  st.stale_neighbours = stale;
  st.commands = commands_;
  st.message = message;
  return s;
}

int run_agent(const io::Scenario& sc, const AgentConfig& cfg, const std::atomic<bool>& stop) {
  AgentCore core(sc, cfg.id, cfg.timeouts, cfg.speed);
  Transport net(cfg.domain, cfg.dds_config, cfg.security ? &*cfg.security : nullptr);
  for (const auto& r : sc.robots) net.add_pose_reader(r.id);
  net.add_cmd_writer(cfg.id);
  net.add_status_writer(cfg.id);
  FaultLine<PoseMsg> line(cfg.faults.pose, cfg.faults.seed * 1000003ULL + static_cast<std::uint64_t>(cfg.id));
  std::vector<PoseMsg> poses;
  const double t0 = wall_seconds();
  // World time as this agent sees it, for the fault line: wall x speed.
  auto world_now = [&] { return (wall_seconds() - t0) * cfg.speed; };
  double last_status_wall = -1e300;
  std::fprintf(stderr, "agent %d: domain %d, %zu robots, control period %g s\n", cfg.id, cfg.domain,
               sc.robots.size(), sc.simulation.dt);
  while (!stop.load()) {
    net.wait(0.002);
    poses.clear();
    net.take(poses);
    const double now = world_now();
    for (const auto& p : poses) line.push(p, now);
    PoseMsg p;
    const double wall = wall_seconds();
    while (line.pop(now, p)) core.on_pose(p.id, p.stamp, p.position, wall);
    const AgentCore::Step s = core.step(wall);
    if (s.publish) net.publish(s.cmd);
    // Status: with every command (the world records its modulation), on every
    // change, else at ~5 Hz wall.
    if (s.status_changed || s.publish || wall - last_status_wall > 0.2) {
      net.publish(s.status);
      last_status_wall = wall;
    }
    if (s.status_changed) {
      std::fprintf(stderr, "agent %d: %s%s%s\n", cfg.id, to_string(s.status.mode), s.status.message.empty() ? "" : ": ",
                   s.status.message.c_str());
    }
  }
  StatusMsg bye;
  bye.id = cfg.id;
  bye.mode = AgentMode::stopping;
  bye.commands = core.commands();
  bye.message = "stopped by signal";
  net.publish(bye);
  std::fprintf(stderr, "agent %d: stopped (%u commands)\n", cfg.id, core.commands());
  return 0;
}

}  // namespace perimeter::runtime
