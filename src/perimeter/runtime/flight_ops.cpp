// SPDX-License-Identifier: MIT
#include "perimeter/runtime/flight_ops.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace perimeter::runtime {

namespace {
constexpr double kHoldGain = 1.0;  // [1/s] hold a point: v = k (target - q), capped
constexpr double kTouchdown = 0.01;  // [m] above the ground: landed
std::string fmt(const char* f, double a) {
  char b[160];
  std::snprintf(b, sizeof b, f, a);
  return b;
}
}  // namespace

const char* to_string(FlightState s) noexcept {
  switch (s) {
    case FlightState::idle: return "idle";
    case FlightState::takeoff: return "takeoff";
    case FlightState::hover: return "hover";
    case FlightState::goto_start: return "goto_start";
    case FlightState::at_start: return "at_start";
    case FlightState::perimeter: return "perimeter";
    case FlightState::hold: return "hold";
    case FlightState::landing: return "landing";
    case FlightState::failsafe_hover: return "failsafe_hover";
    case FlightState::emergency_stop: return "emergency_stop";
  }
  return "?";
}

const char* to_string(OperatorCommand c) noexcept {
  switch (c) {
    case OperatorCommand::heartbeat: return "heartbeat";
    case OperatorCommand::takeoff: return "takeoff";
    case OperatorCommand::start: return "start";
    case OperatorCommand::hold: return "hold";
    case OperatorCommand::resume: return "resume";
    case OperatorCommand::land: return "land";
    case OperatorCommand::stop: return "stop";
    case OperatorCommand::reset: return "reset";
  }
  return "?";
}

bool parse_operator_command(const std::string& name, OperatorCommand& out) noexcept {
  for (int k = 0; k <= 7; ++k) {
    const auto c = static_cast<OperatorCommand>(k);
    if (name == to_string(c)) {
      out = c;
      return true;
    }
  }
  return false;
}

FlightOps::FlightOps(const config::FlightConfig& config, std::vector<config::RobotSpec> robots, std::size_t index)
    : cfg_(config), robots_(std::move(robots)), self_(index) {}

void FlightOps::go(FlightState to, double now, std::string reason) {
  history_.push_back({now, state_, to, reason});
  if (history_.size() > 256) history_.erase(history_.begin());
  state_ = to;
  reason_ = std::move(reason);
  since_ = now;
  ++transitions_;
}

Vec3 FlightOps::hold_at(const std::optional<Vec3>& q, const Vec3& target, double speed) const noexcept {
  if (!q) return Vec3::Zero();
  Vec3 v = kHoldGain * (target - *q);
  const double n = v.norm();
  if (n > speed) v *= speed / n;
  return v;
}

std::string FlightOps::link_problem(const FlightInput& in) const {
  const config::FailsafeConfig& f = cfg_.failsafe;
  if (!(in.own_age <= f.pose_timeout)) return fmt("no own pose for %.3g s", f.pose_timeout);
  for (std::size_t j = 0; j < in.robots.size(); ++j) {
    if (j == self_) continue;
    if (!in.robots[j] || !(in.robot_age[j] <= f.neighbour_timeout)) {
      return "no pose of robot " + std::to_string(robots_[j].id) + fmt(" for %.3g s", f.neighbour_timeout);
    }
  }
  if (f.operator_timeout > 0 && !(in.heartbeat_age <= f.operator_timeout)) {
    return fmt("no operator heartbeat for %.3g s", f.operator_timeout);
  }
  return "";
}

bool FlightOps::station_ok(const FlightInput& in, std::size_t j, bool at_start) const noexcept {
  if (!in.robots[j] || !(in.robot_age[j] <= cfg_.failsafe.neighbour_timeout)) return false;
  const Vec3& q = *in.robots[j];
  if (at_start) return (q - robots_[j].position).norm() <= 2 * cfg_.arrive_tolerance;
  const Vec3 h = cfg_.hover_point(robots_, j);
  return std::hypot(q.x() - h.x(), q.y() - h.y()) <= robots_[j].params.radius &&
         std::abs(q.z() - h.z()) <= 2 * cfg_.arrive_tolerance;
}

bool FlightOps::command(OperatorCommand c, double now, const FlightInput& in) {
  const bool up = airborne(state_);
  switch (c) {
    case OperatorCommand::heartbeat: return true;
    case OperatorCommand::stop:
      if (state_ == FlightState::emergency_stop) return true;
      latched_ = true;
      if (!up) {
        reason_ = "emergency stop (on the ground: latched until reset)";
        return true;
      }
      target_ = in.own ? *in.own : Vec3::Zero();
      have_target_ = in.own.has_value();
      go(FlightState::emergency_stop, now, "emergency stop by the operator: command 0, landing in " +
                                               fmt("%.3g s", cfg_.failsafe.stop_hover_time));
      return true;
    case OperatorCommand::reset:
      if (up) {
        reason_ = "reset refused: in the air (" + std::string(to_string(state_)) + ")";
        return false;
      }
      latched_ = false;
      reason_ = "emergency stop cleared: ready for takeoff";
      return true;
    case OperatorCommand::takeoff:
      if (up) return true;
      if (latched_) {
        reason_ = "takeoff refused: emergency stop latched (send reset)";
        return false;
      }
      if (const std::string why = link_problem(in); !why.empty() || !in.own) {
        reason_ = "takeoff refused: " + (why.empty() ? std::string("no own pose") : why);
        return false;
      }
      target_ = Vec3(in.own->x(), in.own->y(), cfg_.ground + cfg_.takeoff_height);
      have_target_ = true;
      start_pending_ = false;
      go(FlightState::takeoff, now, "takeoff by the operator to z = " + fmt("%.3g m", target_.z()));
      return true;
    case OperatorCommand::start:
      if (state_ == FlightState::takeoff) {
        start_pending_ = true;
        return true;
      }
      if (state_ == FlightState::hover || (state_ == FlightState::hold && resume_to_ != FlightState::perimeter)) {
        in_transit_ = false;
        seen_at_start_.assign(robots_.size(), false);
        target_ = in.own ? *in.own : target_;
        go(FlightState::goto_start, now, "start by the operator: to the start, one at a time");
        return true;
      }
      if (state_ == FlightState::goto_start || state_ == FlightState::at_start || state_ == FlightState::perimeter) return true;
      reason_ = std::string("start refused in ") + to_string(state_);
      return false;
    case OperatorCommand::hold:
      if (state_ == FlightState::goto_start || state_ == FlightState::at_start || state_ == FlightState::perimeter ||
          state_ == FlightState::hover || state_ == FlightState::takeoff) {
        resume_to_ = state_ == FlightState::takeoff ? FlightState::hover : state_;
        target_ = in.own ? *in.own : target_;
        go(FlightState::hold, now, "hold by the operator");
        return true;
      }
      return state_ == FlightState::hold;
    case OperatorCommand::resume:
      if (state_ != FlightState::hold) return false;
      if (resume_to_ == FlightState::hover) target_ = in.own ? *in.own : target_;
      go(resume_to_, now, std::string("resume by the operator: back to ") + to_string(resume_to_));
      return true;
    case OperatorCommand::land:
      if (!up || state_ == FlightState::landing) return true;
      blind_ = !in.own || !(in.own_age <= cfg_.failsafe.pose_timeout);
      target_ = in.own ? Vec3(in.own->x(), in.own->y(), cfg_.ground) : Vec3::Zero();
      if (blind_ && in.own) land_until_ = now + (in.own->z() - cfg_.ground) / cfg_.land_speed + 0.5;
      go(FlightState::landing, now, "land by the operator");
      return true;
  }
  return false;
}

FlightState FlightOps::update(const FlightInput& in) {
  const double now = in.now;
  const config::FailsafeConfig& f = cfg_.failsafe;
  auto begin_landing = [&](std::string why) {
    blind_ = !in.own || !(in.own_age <= f.pose_timeout);
    target_ = in.own ? Vec3(in.own->x(), in.own->y(), cfg_.ground) : Vec3::Zero();
    land_until_ = now + (in.own ? std::max(0.0, in.own->z() - cfg_.ground) : cfg_.takeoff_height + 1.0) / cfg_.land_speed + 0.5;
    go(FlightState::landing, now, std::move(why));
  };
  switch (state_) {
    case FlightState::idle: break;
    case FlightState::landing:
      if (!blind_ && !(in.own_age <= f.pose_timeout)) {
        blind_ = true;  // descend open loop for the rest of the height
        reason_ = "landing without own pose (open loop, " + fmt("%.3g m/s)", cfg_.land_speed);
      }
      // Touchdown: within 1 cm of the ground (the descent never slows below 2 cm/s).
      if (blind_ ? now >= land_until_ : (in.own && in.own->z() - cfg_.ground <= kTouchdown)) {
        go(FlightState::idle, now, blind_ ? "landed (open loop: no own pose)" : "landed");
      }
      break;
    case FlightState::emergency_stop:
      if (now - since_ >= f.stop_hover_time) begin_landing("emergency stop: landing");
      break;
    case FlightState::failsafe_hover: {
      const std::string why = link_problem(in);
      if (!geofenced_ && why.empty()) {
        if (resume_to_ == FlightState::hover || resume_to_ == FlightState::hold) target_ = in.own ? *in.own : target_;
        go(resume_to_, now, std::string("links back: back to ") + to_string(resume_to_));
      } else if (now - since_ >= f.hover_time) {
        begin_landing((geofenced_ ? std::string("geofence") : why) + fmt(": hovered %.3g s, landing", f.hover_time));
      }
      break;
    }
    default: {
      // Airborne and flying: the link failsafes first.
      if (const std::string why = link_problem(in); !why.empty()) {
        resume_to_ = state_ == FlightState::takeoff ? FlightState::hover : state_;
        geofenced_ = false;
        target_ = in.own ? *in.own : target_;
        go(FlightState::failsafe_hover, now, why + fmt(": hover, landing in %.3g s", f.hover_time));
        break;
      }
      if (!in.own) break;
      const Vec3 q = *in.own;
      if (state_ == FlightState::takeoff && (q - target_).norm() <= cfg_.arrive_tolerance) {
        go(FlightState::hover, now, fmt("takeoff done at z = %.3g m", q.z()));
        if (start_pending_) {
          start_pending_ = false;
          in_transit_ = false;
          seen_at_start_.assign(robots_.size(), false);
          go(FlightState::goto_start, now, "start (given during takeoff): to the start, one at a time");
        }
      } else if (state_ == FlightState::goto_start &&
                 (q - robots_[self_].position).norm() <= cfg_.arrive_tolerance) {
        target_ = robots_[self_].position;
        go(FlightState::at_start, now, "at the start: waiting for every robot at its own");
      }
      if (state_ == FlightState::goto_start || state_ == FlightState::at_start) {
        // Latched: a robot seen at its start holds there until the handover
        // (the last to arrive may see the others already gone).
        seen_at_start_.resize(robots_.size(), false);
        for (std::size_t j = 0; j < robots_.size(); ++j) {
          if (j != self_ && !seen_at_start_[j] && station_ok(in, j, true)) seen_at_start_[j] = true;
        }
      }
      if (state_ == FlightState::at_start) {
        bool all = true;
        for (std::size_t j = 0; j < robots_.size() && all; ++j) all = j == self_ || seen_at_start_[j];
        if (all) go(FlightState::perimeter, now, "every robot at its start: the paper's controller");
      }
      break;
    }
  }
  return state_;
}

Vec3 FlightOps::command_velocity(const FlightInput& in) {
  const double v_hold = cfg_.goto_speed;
  switch (state_) {
    case FlightState::idle: return Vec3::Zero();
    case FlightState::takeoff: {
      if (!in.own) return Vec3::Zero();
      Vec3 v = hold_at(in.own, target_, cfg_.takeoff_speed);
      const double dz = target_.z() - in.own->z();
      // Full climb speed until 0.2 s from the top, then the gain 5/s.
      v.z() = std::abs(dz) > cfg_.takeoff_speed * 0.2 ? std::copysign(cfg_.takeoff_speed, dz) : dz / 0.2;
      return v;
    }
    case FlightState::hover:
    case FlightState::at_start:
    case FlightState::emergency_stop: return Vec3::Zero();  // at once, exactly
    case FlightState::hold:
    case FlightState::failsafe_hover:
      if (!have_target_ && in.own) {
        target_ = *in.own;
        have_target_ = true;
      }
      return hold_at(in.own, target_, v_hold);
    case FlightState::goto_start: {
      // One at a time: earlier robots at their starts, later ones over their
      // pads; once its transit began, the robot goes on (the others wait for it).
      for (std::size_t j = 0; j < robots_.size() && !in_transit_; ++j) {
        if (j != self_ && !station_ok(in, j, j < self_)) {
          const std::string r = "waiting for robot " + std::to_string(robots_[j].id) +
                                (j < self_ ? " to reach its start" : " to hover over its pad");
          if (reason_ != r) reason_ = r;
          return hold_at(in.own, target_, v_hold);
        }
      }
      if (!in_transit_) reason_ = "flying to its start";
      in_transit_ = true;
      const Vec3 v = hold_at(in.own, robots_[self_].position, 1e300);
      const double n = v.norm();
      // Full goto_speed until the gain brings it down near the start.
      return n > cfg_.goto_speed ? Vec3(v * (cfg_.goto_speed / n)) : v;
    }
    case FlightState::landing: {
      if (blind_ || !in.own) return Vec3(0, 0, -cfg_.land_speed);
      Vec3 v = hold_at(in.own, Vec3(target_.x(), target_.y(), in.own->z()), cfg_.land_speed);
      const double dz = in.own->z() - cfg_.ground;
      v.z() = -std::min(cfg_.land_speed, std::max(dz, 0.0) / 0.2 + 0.02);
      // A robot below in its column: wait (bodies do not pass through each other).
      for (std::size_t j = 0; j < robots_.size(); ++j) {
        if (j == self_ || !in.robots[j]) continue;
        const Vec3& p = *in.robots[j];
        const double gap = robots_[self_].params.radius + robots_[j].params.radius + cfg_.clearance;
        if (p.z() < in.own->z() && std::hypot(p.x() - in.own->x(), p.y() - in.own->y()) < gap &&
            in.own->z() - p.z() < gap + cfg_.land_speed) {
          v.z() = 0.0;
          reason_ = "landing paused: robot " + std::to_string(robots_[j].id) + " below";
        }
      }
      return v;
    }
    case FlightState::perimeter: return Vec3::Zero();  // the caller's controller flies it
  }
  return Vec3::Zero();
}

Vec3 FlightOps::vet(const std::optional<Vec3>& q, const Vec3& v, double now) {
  if (!cfg_.geofence || !q || state_ == FlightState::idle || state_ == FlightState::landing) return v;
  if (state_ == FlightState::failsafe_hover && geofenced_) return v;  // already holding for the fence
  const bool floor = state_ != FlightState::takeoff;
  const Vec3 ahead = *q + cfg_.geofence->lookahead * v;
  if (cfg_.geofence->allows(ahead, floor)) return v;
  char buf[200];
  std::snprintf(buf, sizeof buf, "geofence: at (%.2f, %.2f, %.2f) m, heading out in %.2g s (%s): hold, landing in %.3g s",
                q->x(), q->y(), q->z(), cfg_.geofence->lookahead, cfg_.geofence->violated_face(ahead, floor).c_str(),
                cfg_.failsafe.hover_time);
  geofenced_ = true;
  target_ = *q;
  have_target_ = true;
  go(FlightState::failsafe_hover, now, buf);
  return Vec3::Zero();
}

SourceClock::Verdict SourceClock::observe(double stamp, double local) {
  const double d = stamp - local;
  Verdict v = Verdict::learning;
  if (ready_) {
    if (d - offset_ > future_) v = Verdict::future;
    else if (offset_ - d > stale_) v = Verdict::stale;
    else v = Verdict::ok;
    run_ = v == Verdict::ok ? 0 : run_ + 1;
    if (run_ >= kStepAfter) {  // the source's clock stepped: learn it again
      window_.clear();
      next_ = 0;
      ready_ = false;
      run_ = 0;
      ++resyncs_;
    }
    if (v != Verdict::ok) return v;  // a refused stamp does not move the estimate
  }
  if (window_.size() < kWindow) {
    window_.push_back(d);
  } else {
    window_[next_] = d;
    next_ = (next_ + 1) % kWindow;
  }
  std::vector<double> w = window_;
  std::nth_element(w.begin(), w.begin() + static_cast<std::ptrdiff_t>(w.size() / 2), w.end());
  offset_ = w[w.size() / 2];
  if (!ready_ && window_.size() >= 8) ready_ = true;
  return v == Verdict::learning ? Verdict::ok : v;
}

}  // namespace perimeter::runtime
