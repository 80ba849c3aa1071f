// SPDX-License-Identifier: MIT
#include "perimeter/sim/spacing_ring.hpp"

#include <algorithm>

#include "perimeter/core/require.hpp"

namespace perimeter::sim {

FailureSchedule::FailureSchedule(std::span<const int> ids, std::span<const config::RobotFailure> failures) {
  if (failures.empty()) return;
  at_.assign(ids.size(), std::numeric_limits<double>::infinity());
  mode_.assign(ids.size(), config::FailureMode::stop);
  state_.assign(ids.size(), 0);
  for (const config::RobotFailure& f : failures) {
    const auto it = std::find(ids.begin(), ids.end(), f.id);
    require(it != ids.end(), "failures: no robot of the team has id ", f.id);
    const auto i = static_cast<std::size_t>(it - ids.begin());
    at_[i] = f.at;
    mode_[i] = f.mode;
  }
}

bool FailureSchedule::update(double t) noexcept {
  bool changed = false;
  for (std::size_t i = 0; i < at_.size(); ++i) {
    if (state_[i] == 0 && t >= at_[i]) {
      state_[i] = mode_[i] == config::FailureMode::leave ? 2 : 1;
      any_gone_ = any_gone_ || state_[i] == 2;
      changed = true;
    }
  }
  return changed;
}

SpacingRing::SpacingRing(const control::SpacingParams& params, curve::ArcLength arc, std::vector<int> ids)
    : params_(params), arc_(std::move(arc)), ids_(std::move(ids)) {
  const std::size_t n = ids_.size();
  s_.assign(n, 0.0);
  speed_.assign(n, params_.nominal_speed);
  ring_.assign(n, control::RingNeighbours{});
  heard_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    heard_[i] = control::PhaseMessage{ids_[i], 0.0, -std::numeric_limits<double>::infinity()};
  }
}

}  // namespace perimeter::sim
