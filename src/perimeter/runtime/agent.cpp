// SPDX-License-Identifier: MIT
#include "perimeter/runtime/agent.hpp"

#include <algorithm>
#include <csignal>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>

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
  if (sc.spacing.enabled) {
    // Even spacing (docs/spacing.md): the same resolved law and the same
    // arc length as `perimeter run` (io::body_setup).
    if (!sc.spacing_arc) throw InputError("spacing: no arc length of Gamma for the phase in " + sc.source);
    Spacing sp{sc.spacing.resolve(sc.team.v_max), *sc.spacing_arc, {}, {}, 1.0, {}};
    sp.track.target = sp.params.nominal_speed;  // sim::SpacingRing's initial target
    for (int rid : ids_) sp.heard.push_back({rid, 0.0, -std::numeric_limits<double>::infinity()});
    spacing_.emplace(std::move(sp));
  }
  if (sc.flight.enabled) {
    config::FlightConfig f = sc.flight;
    if (timeouts.own_pose_given) f.failsafe.pose_timeout = timeouts.own_pose;
    if (timeouts.neighbour_given) f.failsafe.neighbour_timeout = timeouts.neighbour;
    timeouts_.own_pose = f.failsafe.pose_timeout;
    std::size_t index = 0;
    for (std::size_t i = 0; i < sc.robots.size(); ++i) {
      if (sc.robots[i].id == id) index = i;
      order_.push_back(sc.robots[i].id);
    }
    ops_.emplace(f, sc.robots, index);
    clock_.emplace(f.failsafe.future_stamp, f.failsafe.stale_stamp);
    in_pos_.resize(order_.size());
    in_age_.resize(order_.size());
  }
}

bool AgentCore::on_pose(int robot, double stamp, const Vec3& q, double wall) {
  bool listed = false;
  for (int r : ids_) listed = listed || r == robot;
  if (!listed) {
    ++counters_.rejected_unknown;
    return false;
  }
  if (!q.allFinite() || !std::isfinite(stamp)) {
    ++counters_.rejected_nan;
    return false;
  }
  auto it = known_.find(robot);
  // The same sample again (the world republishes the t = 0 poses while it
  // waits): fresh news that it is still there, not a new stamp to learn.
  const bool repeat = it != known_.end() && stamp == it->second.stamp;
  if (clock_ && !repeat) {
    switch (clock_->observe(stamp, wall * speed_)) {
      case SourceClock::Verdict::future: ++counters_.rejected_future; return false;
      case SourceClock::Verdict::stale: ++counters_.rejected_stale; return false;
      default: break;
    }
  }
  if (it != known_.end() && stamp < it->second.stamp) return true;  // out of order: keep the newest
  known_[robot] = {stamp, q, wall};
  if (!first_wall_) first_wall_ = wall;
  if (robot == id_) {
    own_wall_ = wall;
    own_new_ = true;
  }
  return true;
}

void AgentCore::on_heartbeat(double wall) { heartbeat_wall_ = wall; }

bool AgentCore::on_phase(const PhaseMsg& m) {
  if (!spacing_ || m.id == id_) return false;
  const double L = spacing_->arc.length();
  if (!std::isfinite(m.stamp) || !std::isfinite(m.s) || !(m.s >= 0.0 && m.s < L) ||
      !(std::abs(m.length - L) <= 1e-9 * L)) {
    return false;
  }
  for (control::PhaseMessage& h : spacing_->heard) {
    if (h.id != m.id) continue;
    if (m.stamp >= h.stamp) h = control::PhaseMessage{m.id, m.s, m.stamp};
    return true;
  }
  return false;  // not a robot of the scenario
}

std::optional<AgentCore::SpacingView> AgentCore::spacing_view() const {
  if (!spacing_) return std::nullopt;
  const control::SpacingTrack& tr = spacing_->track;
  return SpacingView{tr.s, tr.target, tr.comp, spacing_->kappa, spacing_->ring};
}

double AgentCore::spacing_step(double t, const Vec3& q, Step& step) {
  if (!spacing_) return 1.0;
  Spacing& sp = *spacing_;
  // What sim::SpacingRing::update does for each robot: the own phase, the
  // ring over the messages heard (stale ones dropped after ring_timeout, each
  // advanced by v_c times its age), c_i and sigma_i.
  const control::OwnPhase phase = control::measure_phase(sp.arc, sp.track, q, t);
  sp.ring = control::select_ring(id_, phase.s, sp.arc.length(), t, sp.params.ring_timeout, sp.params.nominal_speed,
                                 sp.heard);
  control::advance_track(sp.track, phase, sp.ring, t, sp.params);
  const double speed = sp.track.speed();
  // kappa_i (control::speed_factor, docs/spacing.md) on eq. (4)'s command.
  sp.kappa = control::speed_factor(speed, controller_.curve().evaluate(q).tangent.norm(), controller_.team());
  // 3. the broadcast of {id, s_i, t}.
  step.publish_phase = true;
  step.phase = PhaseMsg{id_, t, sp.track.s, sp.arc.length()};
  return sp.kappa;
}

std::optional<Vec3> AgentCore::own_position() const {
  const auto it = known_.find(id_);
  if (it == known_.end()) return std::nullopt;
  return it->second.q;
}

void AgentCore::on_operator(const OperatorMsg& m, double wall, double receipt_system) {
  if (!ops_ || (m.target != -1 && m.target != id_)) return;
  ++counters_.operator_commands;
  const auto c = static_cast<OperatorCommand>(m.command);
  if (m.command > static_cast<std::uint8_t>(OperatorCommand::reset)) return;
  if (c == OperatorCommand::heartbeat) {
    on_heartbeat(wall);
    return;
  }
  const FlightState before = ops_->state();
  ops_->command(c, wall * speed_, flight_input(wall));
  if (ops_->state() != before || c == OperatorCommand::stop) {
    pending_issue_lag_ = receipt_system - m.stamp;
    pending_wall_ = wall;
  }
}

FlightInput AgentCore::flight_input(double wall) {
  FlightInput in;
  in.now = wall * speed_;
  const auto own = known_.find(id_);
  if (own != known_.end()) {
    in.own = own->second.q;
    in.own_age = (wall - own->second.wall) * speed_;
  }
  for (std::size_t j = 0; j < order_.size(); ++j) {
    const auto it = known_.find(order_[j]);
    if (it == known_.end()) {
      in_pos_[j].reset();
      in_age_[j] = std::numeric_limits<double>::infinity();
    } else {
      in_pos_[j] = it->second.q;
      // By stamps against the own pose (one source clock), plus the own pose's age.
      in_age_[j] = own == known_.end() ? (wall - it->second.wall) * speed_
                                       : std::max(0.0, own->second.stamp - it->second.stamp) + in.own_age;
    }
  }
  in.robots = in_pos_;
  in.robot_age = in_age_;
  if (heartbeat_wall_) in.heartbeat_age = (wall - *heartbeat_wall_) * speed_;
  return in;
}

void AgentCore::report_control(const control::ControlOutput& out) noexcept {
  last_status_.phi = out.phi;  // eq. (5)
  last_status_.lambda = out.lambda;
  last_status_.rho = out.rho;
  last_status_.alpha1 = out.alpha1;
  last_status_.alpha2 = out.alpha2;
  last_status_.detected = out.detected;
  last_status_.modulation_state = static_cast<std::uint8_t>(out.state);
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
  // up to this one. Steps count from the first control stamp, whatever the
  // source clock's origin (world time from 0, system time, an offset): k =
  // round((t - t0) / dt). A jump of more than kMaxCatchUp steps (a source
  // clock that stepped) re-anchors t0 instead of recording every step between.
  constexpr std::int64_t kMaxCatchUp = 100000;
  if (!sensing_t0_) sensing_t0_ = t;
  auto k = static_cast<std::int64_t>(std::llround((t - *sensing_t0_) / dt_));
  if (k - sensor_.step() > kMaxCatchUp) {
    sensing_t0_ = t - static_cast<double>(sensor_.step() + 1) * dt_;
    k = sensor_.step() + 1;
  }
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
  if (ops_) return step_flight(wall);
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
      const double kappa = spacing_step(t, own->second.q, s);  // 1 without spacing
      controller_.compute(own->second.q, id_, self_, neighbours_, neighbour_ids_, out, {}, kappa);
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
      report_control(out);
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
  fill_status(s, mode, message, stale);
  s.status.own_pose_fresh = mode != AgentMode::hover && own != known_.end();
  return s;
}

void AgentCore::fill_status(Step& s, AgentMode mode, const std::string& message, int stale) {
  const auto own = known_.find(id_);
  s.status_changed = s.status_changed || mode != mode_ || message != message_;
  mode_ = mode;
  message_ = message;
  StatusMsg& st = s.status;
  st = last_status_;
  st.id = id_;
  st.stamp = own == known_.end() ? 0.0 : own->second.stamp;
  st.mode = mode;
  st.own_pose_fresh = own != known_.end();
  st.stale_neighbours = stale;
  st.commands = commands_;
  st.message = message;
  st.rejected_nan = counters_.rejected_nan;
  st.rejected_unknown = counters_.rejected_unknown;
  st.rejected_future = counters_.rejected_future;
  st.rejected_stale = counters_.rejected_stale;
  st.operator_commands = counters_.operator_commands;
  st.reaction = reaction_;
  if (clock_) st.clock_offset = clock_->offset();
  if (ops_) {
    st.flight_state = static_cast<std::uint8_t>(ops_->state());
    st.flight_reason = ops_->reason();
    st.transitions = ops_->transitions();
  }
}

AgentCore::Step AgentCore::step_flight(double wall) {
  Step s;
  const FlightState before = ops_->state();
  const std::string reason_before = ops_->reason();
  FlightInput in = flight_input(wall);
  ops_->update(in);
  const auto own = known_.find(id_);
  const bool fresh = own != known_.end() && in.own_age <= timeouts_.own_pose;
  int stale = 0;
  for (std::size_t j = 0; j < order_.size(); ++j) stale += order_[j] != id_ && !(in_age_[j] <= timeouts_.neighbour);
  const bool control_instant = fresh && own_new_ && own->second.stamp >= next_control_ - kStampTolerance;
  // A stop, hold or failsafe acts at once, not at the next control instant.
  const FlightState st = ops_->state();
  const bool urgent = st != published_state_ && (st == FlightState::emergency_stop || st == FlightState::hold ||
                                                  st == FlightState::failsafe_hover);
  const bool blind = !fresh && (wall - last_publish_wall_) * speed_ >= dt_;
  const double t = own == known_.end() ? 0.0 : own->second.stamp;
  if (control_instant || urgent || blind) {
    Vec3 v = Vec3::Zero();
    if (ops_->wants_controller() && fresh) {
      gather_neighbours(t);  // exact, or the scenario's sensing: section
      control::ControlOutput out;
      const double kappa = spacing_step(t, own->second.q, s);  // 1 without spacing
      controller_.compute(own->second.q, id_, self_, neighbours_, neighbour_ids_, out, {}, kappa);
      if (out.finite()) {
        v = out.v;
        report_control(out);
      }
    } else {
      v = ops_->command_velocity(in);
    }
    v = ops_->vet(in.own, v, in.now);
    if (!v.allFinite()) v = Vec3::Zero();
    s.publish = true;
    s.cmd = {id_, t, v};
    if (control_instant) next_control_ = (std::floor(t / dt_ + kStampTolerance) + 1.0) * dt_;
  } else if ((wall - last_publish_wall_) * speed_ >= 2 * dt_ && commands_ > 0) {
    s.publish = true;  // keep-alive (the world waiting at t = 0)
    s.cmd = last_cmd_;
  } else if (commands_ == 0 && own != known_.end() && (wall - last_publish_wall_) * speed_ >= dt_) {
    s.publish = true;  // idle before the first control instant: 0, so the world starts
    s.cmd = {id_, t, Vec3::Zero()};
  }
  own_new_ = false;
  if (s.publish) {
    ++commands_;
    last_publish_wall_ = wall;
    last_cmd_ = s.cmd;
    published_state_ = ops_->state();
    if (pending_issue_lag_) {
      reaction_ = *pending_issue_lag_ + (wall - pending_wall_);
      pending_issue_lag_.reset();
    }
  }
  const AgentMode mode = own == known_.end() ? AgentMode::waiting
                         : (ops_->state() == FlightState::failsafe_hover || ops_->state() == FlightState::emergency_stop)
                             ? AgentMode::hover
                             : AgentMode::running;
  s.status_changed = ops_->state() != before || ops_->reason() != reason_before;
  std::string message = std::string(to_string(ops_->state())) + ": " + ops_->reason();
  fill_status(s, mode, message, stale);
  s.status.own_pose_fresh = fresh;
  return s;
}

int run_agent(const io::Scenario& sc, const AgentConfig& cfg, const std::atomic<bool>& stop) {
  AgentCore core(sc, cfg.id, cfg.timeouts, cfg.speed);
  Transport net(cfg.domain, cfg.dds_config, cfg.security ? &*cfg.security : nullptr);
  // The profile (runtime/profiles.hpp) replaces the pose readers and the
  // command writer; status and operator topics are perimeter's in all.
  std::unique_ptr<AgentLink> link;
  if (cfg.profile.profile == Profile::perimeter) {
    for (const auto& r : sc.robots) net.add_pose_reader(r.id);
    net.add_cmd_writer(cfg.id);
  } else {
    if (!core.flight_ops() && cfg.profile.profile != Profile::mocap) {
      throw InputError(std::string("--profile ") + to_string(cfg.profile.profile) + ": the scenario " + sc.source +
                       " has no flight: section (the vehicles' arming, takeoff and landing need flight operations)");
    }
    link = make_agent_link(cfg.profile, net, sc, cfg.id, cfg.speed);
  }
  net.add_status_writer(cfg.id);
  if (core.flight_ops()) net.add_operator_reader();
  // Even spacing: the own phase out, the others' in (docs/runtime.md);
  // nothing of it without a spacing: section (the default's wire unchanged).
  std::vector<PhaseMsg> phases;
  std::uint64_t phases_refused = 0;
  if (core.spacing()) {
    net.add_phase_writer(cfg.id);
    for (const auto& r : sc.robots) {
      if (r.id != cfg.id) net.add_phase_reader(r.id);
    }
  }
  std::vector<OperatorMsg> ops;
  std::uint64_t heartbeats = 0, heartbeats_seen = 0;
  FaultLine<PoseMsg> line(cfg.faults.pose, cfg.faults.seed * 1000003ULL + static_cast<std::uint64_t>(cfg.id));
  FaultLine<PhaseMsg> phase_line(cfg.faults.phase, cfg.faults.seed * 1000033ULL + static_cast<std::uint64_t>(cfg.id));
  std::vector<PoseMsg> poses;
  const double t0 = wall_seconds();
  // World time as this agent sees it, for the fault line: wall x speed.
  auto world_now = [&] { return (wall_seconds() - t0) * cfg.speed; };
  double last_status_wall = -1e300;
  std::uint32_t reported_malformed = 0;
  std::string reported_vehicle_state;
  std::fprintf(stderr, "agent %d: domain %d, %zu robots, control period %g s\n", cfg.id, cfg.domain,
               sc.robots.size(), sc.simulation.dt);
  while (!stop.load()) {
    net.wait(0.002);
    poses.clear();
    if (link) {
      link->take(poses);
    } else {
      net.take(poses);
    }
    const double now = world_now();
    for (const auto& p : poses) line.push(p, now);
    PoseMsg p;
    const double wall = wall_seconds();
    while (line.pop(now, p)) core.on_pose(p.id, p.stamp, p.position, wall);
    if (core.spacing()) {
      phases.clear();
      net.take(phases);
      for (const auto& ph : phases) phase_line.push(ph, now);  // --fault phase:... (none: passed through)
      PhaseMsg ph;
      while (phase_line.pop(now, ph)) phases_refused += !core.on_phase(ph);
    }
    if (core.flight_ops()) {
      ops.clear();
      net.take(ops, heartbeats);
      if (heartbeats != heartbeats_seen) {
        heartbeats_seen = heartbeats;
        core.on_heartbeat(wall);
      }
      for (const auto& m : ops) {
        core.on_operator(m, wall, system_seconds());
        std::fprintf(stderr, "agent %d: operator %s (target %d, from %s)\n", cfg.id,
                     to_string(static_cast<OperatorCommand>(m.command)), m.target, m.source.c_str());
      }
    }
    AgentCore::Step s = core.step(wall);
    if (link) {
      const FlightState fs = core.ops() ? core.ops()->state() : FlightState::perimeter;
      if (s.publish) link->command(s.cmd, fs);
      link->tick(fs, core.own_position(), wall);
      // What the profile refused before the gate, in the status message.
      const LinkCounters& lc = link->counters();
      if (lc.malformed > 0) s.status.message += " [" + std::string(to_string(cfg.profile.profile)) + ": " +
                                                std::to_string(lc.malformed) + " malformed samples refused]";
      if (lc.malformed != reported_malformed && reported_malformed == 0) s.status_changed = true;  // logged once
      reported_malformed = lc.malformed;
      // The vehicle's own report (px4: VehicleStatus and refused commands): in
      // the status message, and logged when it changes.
      if (!lc.vehicle_state.empty()) {
        s.status.message += " [" + std::string(to_string(cfg.profile.profile)) + ": " + lc.vehicle_state + "]";
      }
      if (lc.vehicle_state != reported_vehicle_state) {
        s.status_changed = true;
        reported_vehicle_state = lc.vehicle_state;
      }
    } else if (s.publish) {
      net.publish(s.cmd);
    }
    if (s.publish_phase) net.publish(s.phase);
    // Status: with every command (the world records its modulation), on every
    // change, else at ~5 Hz wall.
    if (s.status_changed || s.publish || wall - last_status_wall > 0.2) {
      net.publish(s.status);
      last_status_wall = wall;
    }
    if (s.status_changed) {
      std::fprintf(stderr, "agent %d: %s%s%s\n", cfg.id, to_string(s.status.mode), s.status.message.empty() ? "" : ": ",
                   s.status.message.c_str());
      if (s.status.reaction >= 0 && core.flight_ops()) {
        std::fprintf(stderr, "agent %d: reaction to the last operator command %.3f ms (wall)\n", cfg.id, 1e3 * s.status.reaction);
      }
    }
  }
  StatusMsg bye;
  bye.id = cfg.id;
  bye.mode = AgentMode::stopping;
  bye.commands = core.commands();
  bye.message = "stopped by signal";
  net.publish(bye);
  std::fprintf(stderr, "agent %d: stopped (%u commands)\n", cfg.id, core.commands());
  if (const auto sv = core.spacing_view()) {
    std::fprintf(stderr, "agent %d: spacing: phase %.4f m, sigma %.4f m/s, c %.4f, kappa %.4f, ring of %d, %llu phase messages refused",
                 cfg.id, sv->s, sv->target, sv->comp, sv->kappa, sv->ring.fresh,
                 static_cast<unsigned long long>(phases_refused));
    if (cfg.faults.phase.active()) {
      std::fprintf(stderr, ", %llu dropped by --fault phase", static_cast<unsigned long long>(phase_line.dropped()));
    }
    std::fprintf(stderr, "\n");
  }
  {
    // The gate's counters (and the profile's) at exit, for logs and tests.
    const StatusMsg last = core.step(wall_seconds()).status;
    std::fprintf(stderr, "agent %d: refused samples: nan %u unknown %u future %u stale %u malformed %u (profile %s)\n",
                 cfg.id, last.rejected_nan, last.rejected_unknown, last.rejected_future, last.rejected_stale,
                 link ? link->counters().malformed : 0U, to_string(cfg.profile.profile));
    if (link) {
      const LinkCounters& lc = link->counters();
      std::fprintf(stderr, "agent %d: profile %s: %u samples, %u setpoints, %u vehicle commands sent", cfg.id,
                   to_string(cfg.profile.profile), lc.samples, lc.setpoints, lc.vehicle_commands);
      if (cfg.profile.profile == Profile::px4) {
        std::fprintf(stderr, " (%u acknowledged, %u refused, %u sent again)", lc.acks_accepted, lc.acks_refused, lc.retries);
      } else if (cfg.profile.profile == Profile::crazyswarm2) {
        std::fprintf(stderr, " (%u answered, %u unanswered after 1 s)", lc.acks_accepted, lc.unanswered);
      }
      std::fprintf(stderr, "\n");
    }
  }
  return 0;
}

}  // namespace perimeter::runtime
