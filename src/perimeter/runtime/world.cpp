// SPDX-License-Identifier: MIT
#include "perimeter/runtime/world.hpp"
#include "perimeter/io/json_text.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>

#include "perimeter/core/error.hpp"
#include "perimeter/dynamics/quadrotor.hpp"
#include "perimeter/io/run_folder.hpp"
#include "perimeter/metrics/team_metrics.hpp"
#include "perimeter/runtime/agent.hpp"
#include "perimeter/runtime/transport.hpp"
#include "perimeter/runtime/world_bodies.hpp"
#include "perimeter/sim/simulation.hpp"
#include "perimeter/sim/vehicle_pipeline.hpp"

namespace perimeter::runtime {

namespace {

/// The run folder of a world run (io/run_folder.hpp, the format of
/// `perimeter run`): trajectory.csv, modulation_state.csv, metrics.csv,
/// events.csv, scenario.yaml, summary.json. phi, lambda, rho and the
/// modulation state are what each agent's last status reported (the
/// controller's own decision, not re-derived here).
io::RunFolderWriter::Options world_folder_options(bool quadrotor) {
  io::RunFolderWriter::Options o;
  o.trajectory = io::TrajectoryFormat::csv;
  o.modulation_state = true;
  o.vehicle_state = quadrotor;  // vehicle_state.csv, as `perimeter run`'s quadrotors
  o.events = true;
  return o;
}

/// The ModulationState a status message reports, or nullopt for a value no
/// controller sends (bad input on the wire: the world keeps the previous one).
std::optional<control::ModulationState> reported_state(std::uint8_t v) noexcept {
  switch (v) {
    case static_cast<std::uint8_t>(control::ModulationState::free): return control::ModulationState::free;
    case static_cast<std::uint8_t>(control::ModulationState::yielding): return control::ModulationState::yielding;
    case static_cast<std::uint8_t>(control::ModulationState::emergency): return control::ModulationState::emergency;
    default: return std::nullopt;
  }
}

/// Quadrotor bodies for the world: the Sec. 5.2 vehicle pipeline of
/// sim::QuadrotorSwarm (sim/vehicle_pipeline.hpp, one sim::Vehicle per
/// robot: motion capture with its latency, finite-difference velocity
/// low-passed, eq. (8) on each new cmd_vel with the acceleration cap, eq. (9)
/// SE(3) on board on (estimated position and velocity, true attitude and
/// rates), dynamics::step() at pipeline.physics_rate), every stage but the
/// radio: the world's command link is DDS (the agents' cmd_vel through the
/// world's fault lines), so a shaped command is on board at once
/// (sim::Vehicle::deliver). The ground controller is the agents.
class QuadrotorBodies {
 public:
  explicit QuadrotorBodies(const io::Scenario& sc) : pipe_(sc.vehicle, sc.pipeline) {
    vehicles_.reserve(sc.robots.size());
    for (std::size_t i = 0; i < sc.robots.size(); ++i) vehicles_.emplace_back(pipe_, sc.robots[i].position, i);
    v_cmd_.assign(sc.robots.size(), Vec3::Zero());
  }
  std::int64_t physics_rate() const noexcept { return pipe_.config().physics_rate; }

  /// eq. (8) on robot i's new command u [m/s] (period dt), |qddot_d| capped; on board at once.
  void command(std::size_t i, const Vec3& u, double dt) noexcept {
    vehicles_[i].shape(pipe_, u, dt);  // eq. (8)
    vehicles_[i].deliver();
    v_cmd_[i] = u;
  }
  /// The latest delivered motion-capture sample of robot i (what the world publishes).
  const Vec3& measured(std::size_t i) const noexcept { return vehicles_[i].estimated_position(); }
  /// Physics tick k: every vehicle senses (a sample when the tick samples,
  /// sim::VehiclePipeline::mocap_samples_at) and flies one tick (eq. (9),
  /// allocation, one rigid-body step).
  void tick(std::int64_t k) noexcept {
    const bool sample = pipe_.mocap_samples_at(k);
    const double t = pipe_.tick_time(k);
    for (std::size_t i = 0; i < vehicles_.size(); ++i) {
      vehicles_[i].sense(pipe_, k, sample, t);
      vehicles_[i].actuate(pipe_, v_cmd_[i]);
    }
  }
  const dynamics::QuadrotorState& state(std::size_t i) const noexcept { return vehicles_[i].state(); }
  /// Vehicle i as vehicle_state.csv records it (its last command in force).
  sim::VehicleSample sample(std::size_t i) const noexcept { return vehicles_[i].sample(v_cmd_[i]); }
  /// Max angle between b3 and e3 over every vehicle so far [deg].
  double max_tilt_deg() const noexcept {
    double m = 0.0;
    for (const auto& v : vehicles_) m = std::max(m, v.max_tilt_deg());
    return m;
  }
  /// First vehicle whose state is not finite.
  std::optional<std::size_t> diverged() const noexcept {
    for (std::size_t i = 0; i < vehicles_.size(); ++i) {
      if (!vehicles_[i].finite()) return i;
    }
    return std::nullopt;
  }

 private:
  sim::VehiclePipeline pipe_;
  std::vector<sim::Vehicle> vehicles_;
  std::vector<Vec3> v_cmd_;  // the command in force (tracking figures)
};

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const auto k = static_cast<std::size_t>(std::ceil(p * static_cast<double>(v.size()))) ;
  return v[std::min(v.size() - 1, k == 0 ? 0 : k - 1)];
}

}  // namespace

WorldConfig::Blackout parse_blackout(const std::string& text, const std::string& flag) {
  WorldConfig::Blackout b;
  char tail = 0;
  if (std::sscanf(text.c_str(), "%d@%lf:%lf%c", &b.id, &b.t0, &b.t1, &tail) != 3 || !std::isfinite(b.t0) ||
      !std::isfinite(b.t1) || b.t0 < 0 || b.t1 <= b.t0) {
    throw InputError(flag + " '" + text + "': expected ID@T0:T1 (robot id, world times in s, T0 < T1)");
  }
  return b;
}

WorldConfig::Gust parse_gust(const std::string& text, const std::string& flag) {
  WorldConfig::Gust g;
  char tail = 0;
  if (std::sscanf(text.c_str(), "%d@%lf:%lf:%lf%c", &g.id, &g.t0, &g.t1, &g.speed, &tail) != 4 || !std::isfinite(g.t0) ||
      !std::isfinite(g.t1) || !std::isfinite(g.speed) || g.t0 < 0 || g.t1 <= g.t0 || g.speed <= 0 || g.speed > 10) {
    throw InputError(flag + " '" + text + "': expected ID@T0:T1:SPEED (robot id, world times in s, T0 < T1, 0 < SPEED <= 10 m/s)");
  }
  return g;
}

WorldConfig::BadPose parse_bad_pose(const std::string& text, const std::string& flag) {
  WorldConfig::BadPose b;
  const auto colon = text.find(':');
  char tail = 0;
  if (colon != std::string::npos) b.kind = text.substr(0, colon);
  const bool kind_ok = b.kind == "nan" || b.kind == "future" || b.kind == "stale" || b.kind == "unknown" || b.kind == "malformed";
  if (!kind_ok || std::sscanf(text.c_str() + colon + 1, "%d@%lf:%lf%c", &b.id, &b.t0, &b.t1, &tail) != 3 ||
      !std::isfinite(b.t0) || !std::isfinite(b.t1) || b.t0 < 0 || b.t1 <= b.t0) {
    throw InputError(flag + " '" + text + "': expected KIND:ID@T0:T1 (KIND nan, future, stale, unknown or malformed; world times in s, T0 < T1)");
  }
  return b;
}

namespace {
bool link_profile_has_modes(Profile p) { return p == Profile::crazyswarm2 || p == Profile::px4; }
}  // namespace

int run_world(const io::Scenario& sc, const WorldConfig& cfg, const std::atomic<bool>& stop) {
  const bool quad = sc.model == config::Model::quadrotor;
  if (!(cfg.speed > 0) || !std::isfinite(cfg.speed)) throw InputError("--speed: expected a positive number");
  if (cfg.pose_rate < 0 || !std::isfinite(cfg.pose_rate)) throw InputError("--pose-rate: expected a positive number [Hz]");
  const double pose_rate =
      cfg.pose_rate > 0 ? cfg.pose_rate : quad ? static_cast<double>(sc.pipeline.mocap_rate) : 150.0;
  const std::size_t n = sc.robots.size();
  const double dt = sc.simulation.dt;
  const std::size_t m = std::max<std::size_t>(1, static_cast<std::size_t>(std::lround(dt * pose_rate)));
  const double h = dt / static_cast<double>(m);  // motion-capture period [s]

  std::optional<io::RunFolderWriter> rec;
  if (!cfg.out.empty()) rec.emplace(cfg.out, world_folder_options(quad));
  std::vector<int> rec_ids;      // a recorded frame's ids and fields (run_folder::kTrajectoryFieldNames)
  std::vector<double> rec_fields;
  std::vector<double> veh_fields;  // vehicle_state.csv rows of a recorded frame (quadrotor bodies)
  for (const auto& r : sc.robots) rec_ids.push_back(r.id);

  const Profile profile = cfg.profile.profile;
  // Quadrotor bodies: the default profile, or mocap (the pipeline's motion
  // capture as the lab's PoseArray); the crazyswarm2 and px4 stand-ins take
  // off from the floor, which the rigid body does not model.
  if (quad && profile != Profile::perimeter && profile != Profile::mocap) {
    throw InputError(std::string("--profile ") + to_string(profile) +
                     ": the stand-in vehicles are kinematic bodies (simulation.model: kinematic), not " + sc.source +
                     "'s quadrotors (quadrotor bodies: --profile perimeter or mocap)");
  }
  if (profile != Profile::perimeter && profile != Profile::mocap && !sc.flight.enabled) {
    throw InputError(std::string("--profile ") + to_string(profile) + ": the scenario " + sc.source +
                     " has no flight: section (the stand-in vehicles stand on the floor until they take off)");
  }
  if (cfg.watchdog_land && (quad || link_profile_has_modes(profile))) {
    throw InputError("--on-watchdog land: only for kinematic bodies with --profile perimeter or mocap (a quadrotor holds q_d; "
                     "stand-in vehicles have their own failsafes)");
  }
  Transport net(cfg.domain, cfg.dds_config, cfg.security ? &*cfg.security : nullptr);
  std::map<int, std::size_t> index;
  for (std::size_t i = 0; i < n; ++i) {
    index[sc.robots[i].id] = i;
    if (profile == Profile::perimeter) {
      net.add_pose_writer(sc.robots[i].id);
      net.add_cmd_reader(sc.robots[i].id);
    }
    net.add_status_reader(sc.robots[i].id);
  }
  // The stand-in for the profile's vehicles and bridges (runtime/profiles.hpp);
  // crazyswarm2 and px4 vehicles have their own modes and watchdogs.
  std::unique_ptr<WorldLink> link;
  if (profile != Profile::perimeter) link = make_world_link(cfg.profile, net, sc);
  const bool vehicle_modes = profile == Profile::crazyswarm2 || profile == Profile::px4;
  for (const auto& b : cfg.bad_poses) {
    if (!index.count(b.id)) throw InputError("--bad-pose: robot " + std::to_string(b.id) + " is not in the scenario");
    const bool possible = b.kind != "unknown" || profile == Profile::mocap || profile == Profile::crazyswarm2;
    if (profile == Profile::perimeter || !possible) {
      throw InputError("--bad-pose " + b.kind + ": not possible with --profile " + to_string(profile) +
                       (profile == Profile::perimeter ? " (use tests/runtime/dds_inject)" : " (per-vehicle topics only: no unknown names)"));
    }
  }
  for (const auto& g : cfg.gusts) {
    if (!index.count(g.id)) throw InputError("--gust: robot " + std::to_string(g.id) + " is not in the scenario");
  }
  std::vector<bool> calm(cfg.gusts.size(), false);
  std::vector<Vec3> q(n), v(n, Vec3::Zero());  // true positions; commands in force
  std::vector<Vec3> vel(n, Vec3::Zero());        // true velocities (kinematic: = v)
  for (std::size_t i = 0; i < n; ++i) q[i] = sc.robots[i].position;
  // Flight operations (docs/flying.md): kinematic bodies stand on their
  // pads on the floor until they take off, and never go below it.
  const bool on_floor = sc.flight.enabled && !quad;
  if (on_floor) {
    for (std::size_t i = 0; i < n; ++i) q[i] = sc.flight.pad(sc.robots, i);
  }
  std::optional<QuadrotorBodies> quads;
  if (quad) quads.emplace(sc);
  if (!(std::isfinite(cfg.stamp_offset) && std::isfinite(cfg.stamp_jitter) && cfg.stamp_jitter >= 0 &&
        cfg.stamp_jitter < 0.5 * dt / static_cast<double>(m))) {
    throw InputError("--stamp-jitter: expected a finite jitter >= 0 and below half a pose period (" +
                     std::to_string(0.5 * dt / static_cast<double>(m)) + " s); --stamp-offset: a finite number [s]");
  }
  // Stamps: base + t (+ jitter); the base moves to the system clock when the world clock starts.
  double stamp_base = cfg.stamp_offset + (cfg.system_clock ? system_seconds() : 0.0);
  random::Stream stamp_rng(cfg.faults.seed * 7919ULL + 3);
  auto stamp_of = [&](double t) {
    return stamp_base + t + (cfg.stamp_jitter > 0 ? cfg.stamp_jitter * (2.0 * stamp_rng.uniform() - 1.0) : 0.0);
  };
  std::int64_t physics_tick = 0;  // quadrotor: physics ticks flown
  std::vector<double> cmd_stamp(n, -1.0), cmd_time(n, -1e300);
  std::vector<bool> stopped(n, false), heard(n, false);
  std::vector<StatusMsg> status(n);
  std::vector<control::ModulationState> mod_state(n, control::ModulationState::free);
  std::uint64_t bad_status = 0;  // status messages with an unknown modulation state
  std::vector<AgentMode> last_mode(n, AgentMode::waiting);
  std::vector<std::string> last_msg(n);
  for (std::size_t i = 0; i < n; ++i) status[i].id = sc.robots[i].id;

  FaultLine<CmdMsg> cmd_line(cfg.faults.cmd, cfg.faults.seed * 7919ULL + 1);
  FaultLine<StatusMsg> status_line(cfg.faults.status, cfg.faults.seed * 7919ULL + 2);
  constexpr std::size_t kRing = 8192;
  std::vector<std::pair<std::size_t, double>> pose_wall(kRing, {SIZE_MAX, 0.0});
  std::vector<double> latency;  // [s] wall, pose published -> command using it received
  std::uint64_t cmds_received = 0, watchdog_trips = 0;

  const double created_wall = wall_seconds();
  double start_wall = 0.0;
  bool started = false;
  auto world_now = [&] { return started ? (wall_seconds() - start_wall) * cfg.speed : 0.0; };
  auto event = [&](double t, int id, const char* what, const std::string& detail) {
    if (rec) rec->write_event(t, id, what, detail);
    if (!cfg.quiet) std::fprintf(stderr, "world: t = %.3f s robot %d %s %s\n", t, id, what, detail.c_str());
  };

  std::vector<CmdMsg> cmds;
  std::vector<StatusMsg> stats;
  auto pump = [&] {
    cmds.clear();
    stats.clear();
    if (link) {
      link->take(cmds, world_now(), q);
    } else {
      net.take(cmds);
    }
    net.take(stats);
    // The fault lines run on their own clock (wall x speed since the world
    // process started), which also advances while the world waits at t = 0.
    const double wall = wall_seconds();
    const double line_now = (wall - created_wall) * cfg.speed;
    const double now = world_now();
    for (const auto& c : cmds) cmd_line.push(c, line_now);
    for (const auto& s : stats) status_line.push(s, line_now);
    CmdMsg c;
    while (cmd_line.pop(line_now, c)) {
      const auto it = index.find(c.id);
      if (it == index.end() || !c.v.allFinite()) continue;
      const std::size_t i = it->second;
      if (c.stamp < cmd_stamp[i] - 1e-9) continue;  // older than what we have
      if (c.stamp > cmd_stamp[i] + 1e-9) {
        const long long jj = std::llround((c.stamp - stamp_base) / h);
        const auto j = static_cast<std::size_t>(std::max(0LL, jj));
        const auto& slot = pose_wall[j % kRing];
        if (jj >= 0 && slot.first == j) latency.push_back(wall - slot.second);
      }
      ++cmds_received;
      const bool fresh = c.stamp > cmd_stamp[i] + 1e-9 || cmd_stamp[i] < 0;
      cmd_stamp[i] = c.stamp;
      cmd_time[i] = now;
      v[i] = c.v;
      if (quads && (fresh || stopped[i])) quads->command(i, c.v, dt);  // eq. (8) on each new command
      heard[i] = true;
      if (stopped[i]) {
        stopped[i] = false;
        event(now, c.id, "commands_resumed", "");
      }
    }
    StatusMsg s;
    while (status_line.pop(line_now, s)) {
      const auto it = index.find(s.id);
      if (it == index.end()) continue;
      const std::size_t i = it->second;
      // With a stand-in the world starts when every agent is up: a
      // Crazyflie's agent sends no setpoint before its takeoff.
      if (link && !heard[i]) heard[i] = true;
      if (s.mode != last_mode[i] || s.message != last_msg[i]) {
        event(now, s.id, (std::string("agent_") + to_string(s.mode)).c_str(), s.message);
        last_mode[i] = s.mode;
        last_msg[i] = s.message;
      }
      if (const auto ms = reported_state(s.modulation_state)) {
        mod_state[i] = *ms;
      } else {
        ++bad_status;
      }
      status[i] = s;
    }
  };
  for (const auto& b : cfg.blackouts) {
    if (!index.count(b.id)) throw InputError("--blackout: robot " + std::to_string(b.id) + " is not in the scenario");
  }
  auto blacked_out = [&](int id, double t) {
    for (const auto& b : cfg.blackouts) {
      if (b.id == id && t >= b.t0 && t < b.t1) return true;
    }
    return false;
  };
  auto publish_poses = [&](std::size_t j, double t) {
    pose_wall[j % kRing] = {j, wall_seconds()};
    if (link) {
      const double stamp = stamp_of(t);
      for (std::size_t i = 0; i < n; ++i) {
        if (blacked_out(sc.robots[i].id, t)) {
          link->lost(i, stamp);
        } else {
          link->publish(i, stamp, q[i], Eigen::Quaterniond(1, 0, 0, 0));
        }
      }
      for (const auto& b : cfg.bad_poses) {
        if (started && t >= b.t0 && t < b.t1) link->publish_bad(index[b.id], stamp, q[index[b.id]], b.kind);
      }
      return;
    }
    for (std::size_t i = 0; i < n; ++i) {
      if (!blacked_out(sc.robots[i].id, t)) net.publish(PoseMsg{sc.robots[i].id, stamp_of(t), q[i]});
    }
  };

  // Start: publish the t = 0 poses until every robot has sent a command
  // (the agents' first commands are computed from exactly these poses).
  if (!cfg.quiet) {
    std::fprintf(stderr, "world: %zu robots, dt %g s, poses every %g s (%zu per control period), speed x%g, domain %d\n",
                 n, dt, h, m, cfg.speed, cfg.domain);
  }
  const double wait_start = wall_seconds();
  for (;;) {
    if (stop.load()) return 130;
    publish_poses(0, 0.0);
    const double until = wall_seconds() + 0.02;
    while (wall_seconds() < until) {
      net.wait(0.005);
      pump();
    }
    if (std::all_of(heard.begin(), heard.end(), [](bool b) { return b; })) break;
    if (wall_seconds() - wait_start > cfg.start_timeout) {
      std::fprintf(stderr, "world: warning: not every robot sent a command within %g s; starting anyway\n",
                   cfg.start_timeout);
      break;
    }
  }
  started = true;
  start_wall = wall_seconds();
  if (cfg.system_clock) stamp_base = cfg.stamp_offset + system_seconds();
  for (std::size_t i = 0; i < n; ++i) cmd_time[i] = 0.0;

  const auto radius = [&](std::size_t i) { return sc.robots[i].params.radius; };
  std::set<metrics::RobotPair> touched;  // since the last control step
  struct Interrupted {};
  WorldBodies::Hooks hooks;
  // Pose tick j: its wall-clock time (serving the network meanwhile), then
  // the world's watchdog.
  hooks.wait = [&](std::size_t j) {
    const double t = static_cast<double>(j) * h;
    const double target = start_wall + t / cfg.speed;
    for (;;) {
      pump();
      const double rest = target - wall_seconds();
      if (rest <= 0) break;
      net.wait(std::min(rest, 0.002));
      if (stop.load()) {
        std::fprintf(stderr, "world: interrupted at t = %.3f s; no run folder written\n", t);
        throw Interrupted{};
      }
    }
    // World watchdog: a robot whose commands stopped arriving is stopped
    // (stand-in vehicles with modes have their own, in the link).
    for (std::size_t i = 0; i < n && !vehicle_modes; ++i) {
      if (!stopped[i] && t - cmd_time[i] > cfg.cmd_timeout) {
        stopped[i] = true;
        if (quads) quads->command(i, Vec3::Zero(), dt);  // hold the desired position
        ++watchdog_trips;
        char buf[64];
        std::snprintf(buf, sizeof buf, "no command for %g s: stopped", cfg.cmd_timeout);
        event(t, sc.robots[i].id, "watchdog_stop", buf);
      }
      if (stopped[i]) v[i] = cfg.watchdog_land ? Vec3(0.0, 0.0, -sc.team.v_max) : Vec3::Zero();
    }
  };
  hooks.reported = [&](std::size_t i) {
    control::ControlOutput o;
    o.phi = status[i].phi;
    o.lambda = status[i].lambda;
    o.rho = status[i].rho;
    o.state = mod_state[i];
    return o;
  };
  auto check_contacts = [&] {
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t l = i + 1; l < n; ++l) {
        if (metrics::touching((q[i] - q[l]).norm(), radius(i), radius(l))) {
          touched.insert({static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(l)});
        }
      }
    }
  };
  // Pose tick j: publish and fly one pose period.
  hooks.fly = [&](std::size_t j) {
    const double t = static_cast<double>(j) * h;
    if (!quads) {
      publish_poses(j, t);
      if (link) {
        // The stand-in vehicles: what each flies given its modes and its latest setpoint.
        for (std::size_t i = 0; i < n; ++i) vel[i] = link->velocity(i, t, q[i], v[i], cmd_time[i]);
        for (const auto& [i, what] : link->events()) event(t, sc.robots[i].id, "vehicle", what);
      } else {
        vel = v;
      }
      for (std::size_t k = 0; k < cfg.gusts.size(); ++k) {
        const auto& g = cfg.gusts[k];
        const std::size_t i = index[g.id];
        const Vec3 out(q[i].x(), q[i].y(), 0.0);
        if (t < g.t0 || t >= g.t1 || calm[k] || out.norm() < 1e-9) continue;
        // The gust dies once the robot reports that it holds (or lands): it
        // tests the geofence's reaction, not how far a storm can carry a body.
        const auto fs = static_cast<FlightState>(status[i].flight_state);
        if (fs == FlightState::failsafe_hover || fs == FlightState::landing || fs == FlightState::idle) {
          calm[k] = true;
          event(t, g.id, "gust_end", std::string("robot reports ") + to_string(fs));
          continue;
        }
        vel[i] += g.speed * out.normalized();
      }
      for (std::size_t i = 0; i < n; ++i) q[i] += h * vel[i];  // eq. (1), held over h
      if (on_floor) {
        for (std::size_t i = 0; i < n; ++i) {
          // The floor stops a descending body; an idle one (motors off after
          // a touchdown within 1 cm, or an open-loop landing) rests on it.
          const bool idle = vehicle_modes ? link->motors_off(i) : status[i].flight_state == 0 && status[i].transitions > 0;
          if (q[i].z() < sc.flight.ground || (idle && q[i].z() > sc.flight.ground)) {
            if (idle && q[i].z() > sc.flight.ground + 0.05) {
              event(t, sc.robots[i].id, "motors_off_drop", std::to_string(q[i].z() - sc.flight.ground) + " m");
            }
            q[i].z() = sc.flight.ground;
            vel[i].z() = 0.0;
          }
        }
      }
      check_contacts();
      return;
    }
    // Quadrotors: publish the latest motion-capture sample (noisy, taken at
    // pipeline.mocap_rate on physics ticks) with the true attitude, then fly
    // the physics ticks up to the next pose tick (K_j = round(t_j P)),
    // checking contacts at every tick.
    pose_wall[j % kRing] = {j, wall_seconds()};
    const double link_stamp = link ? stamp_of(t) : 0.0;  // one stamp per sample of the mocap array
    for (std::size_t i = 0; i < n; ++i) {
      const Vec3 meas = quads->measured(i);
      if (blacked_out(sc.robots[i].id, t)) {
        if (link) link->lost(i, link_stamp);
        continue;
      }
      const Eigen::Quaterniond att(quads->state(i).R);
      if (link) {
        link->publish(i, link_stamp, meas, att);
      } else {
        net.publish(PoseMsg{sc.robots[i].id, stamp_of(t), meas, att.w(), att.x(), att.y(), att.z()});
      }
    }
    if (link) {
      for (const auto& b : cfg.bad_poses) {
        if (started && t >= b.t0 && t < b.t1) link->publish_bad(index[b.id], link_stamp, quads->measured(index[b.id]), b.kind);
      }
    }
    const auto next_tick = static_cast<std::int64_t>(std::llround(static_cast<double>(j + 1) * h *
                                                                  static_cast<double>(quads->physics_rate())));
    for (; physics_tick < next_tick; ++physics_tick) {
      quads->tick(physics_tick);
      for (std::size_t i = 0; i < n; ++i) q[i] = quads->state(i).position;
      check_contacts();
    }
    for (std::size_t i = 0; i < n; ++i) vel[i] = quads->state(i).velocity;
    if (const auto bad = quads->diverged()) {
      throw InputError(sc.source + ": quadrotor " + std::to_string(sc.robots[*bad].id) + " diverged at t = " +
                       std::to_string(t) + " s (check vehicle gains and pipeline rates)");
    }
  };
  // The run folder of every control step (the agents' phi, lambda, rho and
  // modulation state, as they reported them), and the progress line.
  double next_print = 0.0;
  sim::FunctionObserver recorder([&](std::size_t k, double t, const sim::SwarmView& view, const metrics::StepMetrics& sm) {
    if (rec) {
      rec_fields.clear();
      for (std::size_t i = 0; i < n; ++i) {
        const Vec3& p = view.positions[i];
        const Vec3& u = view.velocities[i];
        const control::ControlOutput& o = view.outputs[i];
        rec_fields.insert(rec_fields.end(), {p.x(), p.y(), p.z(), u.x(), u.y(), u.z(), o.alpha1, o.alpha2, o.phi, o.lambda, o.rho});
      }
      rec->write_frame(t, k, rec_ids, rec_fields, mod_state);
      if (quads) {
        veh_fields.clear();
        for (std::size_t i = 0; i < n; ++i) {
          const auto row = io::vehicle_fields(quads->sample(i));
          veh_fields.insert(veh_fields.end(), row.begin(), row.end());
        }
        rec->write_vehicle_frame(t, rec_ids, veh_fields);
      }
      rec->write_metrics(sm.t, sm);
    }
    if (!cfg.quiet && sm.t >= next_print) {
      std::fprintf(stderr, "world: t = %7.2f s  W = %-10.4g min clearance %.3f m\n", sm.t, sm.W, sm.min_clearance);
      next_print += 5.0;
    }
  });
  WorldBodies bodies(sc, m, q, vel, touched, std::move(hooks));
  // Idle times along Gamma (metrics/surveillance.hpp), exactly as for
  // `perimeter run`: the same accumulator from the same config, fed the
  // true positions at the same control steps by the same run loop.
  std::optional<metrics::SurveillanceAccumulator> watch = sim::make_surveillance(bodies.controller(), n, sc.surveillance);
  metrics::RunSummary s;
  try {
    s = sim::run(bodies, sc.simulation, &recorder, 1, watch ? &*watch : nullptr);  // the one run loop
  } catch (const Interrupted&) {
    return 130;
  }
  const double wall = wall_seconds() - start_wall;
  nlohmann::ordered_json j = nlohmann::ordered_json::parse(io::summary_json(sc, s, wall));
  nlohmann::ordered_json rt;
  rt["transport"] = "cyclonedds";
  rt["profile"] = to_string(profile);
  rt["speed"] = cfg.speed;
  rt["pose_period"] = h;
  rt["bodies"] = quad ? "quadrotor" : "kinematic";
  if (quads) {
    rt["physics_rate"] = quads->physics_rate();
    rt["max_tilt_deg"] = quads->max_tilt_deg();
  }
  rt["security"] = cfg.security.has_value();
  rt["cmd_timeout"] = cfg.cmd_timeout;
  rt["clock"] = cfg.system_clock ? "system" : "world";
  rt["stamp_offset"] = cfg.stamp_offset;
  rt["stamp_jitter"] = cfg.stamp_jitter;
  rt["commands_received"] = cmds_received;
  rt["watchdog_stops"] = watchdog_trips;
  rt["latency_samples"] = latency.size();
  rt["latency_p50_ms"] = 1e3 * percentile(latency, 0.50);
  rt["latency_p99_ms"] = 1e3 * percentile(latency, 0.99);
  rt["latency_max_ms"] = 1e3 * percentile(latency, 1.0);
  rt["cmd_dropped_injected"] = cmd_line.dropped();
  rt["status_dropped_injected"] = status_line.dropped();
  rt["status_bad_modulation_state"] = bad_status;
  j["runtime"] = rt;
  if (rec) rec->commit(io::scenario_yaml_text(sc), io::json_text(j));
  if (!cfg.quiet) {
    std::printf("world: %s: %s, final W %.4g, min clearance %.4f m, collisions %zu, watchdog stops %llu\n",
                sc.name.c_str(), s.converged ? "converged" : "not converged", s.final_W, s.min_clearance, s.collisions,
                static_cast<unsigned long long>(watchdog_trips));
    std::printf("world: pose-to-command latency p50 %.3f ms, p99 %.3f ms (%zu samples, wall clock)\n",
                1e3 * percentile(latency, 0.5), 1e3 * percentile(latency, 0.99), latency.size());
    if (!cfg.out.empty()) std::printf("wrote %s/\n", cfg.out.string().c_str());
  }
  return 0;
}

}  // namespace perimeter::runtime
