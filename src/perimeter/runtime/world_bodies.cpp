// SPDX-License-Identifier: MIT
#include "perimeter/runtime/world_bodies.hpp"

#include <cmath>

namespace perimeter::runtime {

WorldBodies::WorldBodies(const io::Scenario& sc, std::size_t ticks_per_step, const std::vector<Vec3>& q,
                         const std::vector<Vec3>& vel, std::set<metrics::RobotPair>& touched, Hooks hooks)
    : sc_(sc),
      controller_(sc.curve, sc.team),
      m_(ticks_per_step),
      q_(q),
      vel_(vel),
      touched_(touched),
      hooks_(std::move(hooks)),
      outputs_(q.size()) {}

metrics::StepMetrics WorldBodies::compute_commands(double t, std::vector<metrics::RobotPair>& touching) {
  hooks_.wait(k_ * m_);
  metrics::TeamAccumulator team;
  for (std::size_t i = 0; i < q_.size(); ++i) {
    control::ControlOutput o = hooks_.reported(i);  // the agent's decision, not re-derived here
    const curve::CurveSample cs = sc_.curve.evaluate(q_[i]);
    o.alpha1 = cs.alpha1;
    o.alpha2 = cs.alpha2;
    o.v = vel_[i];
    o.speed = vel_[i].norm();
    outputs_[i] = o;
    team.add_robot(metrics::lyapunov_V(cs.alpha1, cs.alpha2), o.speed);  // eq. (6)
  }
  // Every pair (a fleet is small: the agents' own range test is theirs).
  metrics::add_all_pairs(team, q_, [&](std::size_t i) { return sc_.robots[i].params.radius; });
  touching.insert(touching.end(), touched_.begin(), touched_.end());
  touched_.clear();
  return team.step(t);
}

std::optional<std::size_t> WorldBodies::first_non_finite() const noexcept {
  for (std::size_t i = 0; i < q_.size(); ++i) {
    if (!q_[i].allFinite() || !vel_[i].allFinite() || !std::isfinite(outputs_[i].alpha1) ||
        !std::isfinite(outputs_[i].alpha2)) {
      return i;
    }
  }
  return std::nullopt;
}

std::string WorldBodies::not_finite_message(std::size_t i, double t) const {
  return sim::curve_not_finite_message(sc_.robots[i].id, q_[i], t);
}

sim::RobotValues WorldBodies::values(std::size_t i) const noexcept {
  return {sc_.robots[i].id, q_[i], outputs_[i].alpha1, outputs_[i].alpha2};
}

sim::SwarmView WorldBodies::view() { return {sc_.robots, q_, vel_, outputs_}; }

void WorldBodies::advance(double) {
  const std::size_t j0 = k_ * m_;
  hooks_.fly(j0);
  for (std::size_t r = 1; r < m_; ++r) {
    hooks_.wait(j0 + r);
    hooks_.fly(j0 + r);
  }
  ++k_;
}

}  // namespace perimeter::runtime
