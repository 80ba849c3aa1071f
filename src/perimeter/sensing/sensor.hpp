// SPDX-License-Identifier: MIT
// The sensing layer between the world and each controller (DESIGN.md: "The
// controller's inputs are the robot's own state and the list of neighbours
// it detects (within its own R_i)"; docs/sensing.md). Every simulator (the
// kinematic SwarmEngine and its test oracle ReferenceSwarm, the QuadrotorSwarm on its
// motion-capture estimates) hands its robots' neighbours through a Sensor.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <utility>
#include <vector>

#include "perimeter/config/sensing_config.hpp"
#include "perimeter/core/types.hpp"
#include "perimeter/sensing/model.hpp"

namespace perimeter::sensing {

/// What robot i holds of robot j: j's index and the position reported.
struct Detection {
  std::uint32_t index = 0;
  Vec3 position{0, 0, 0};
};

/// The layer for a team of n robots stepped at control period dt. A default
/// configuration (SensingConfig::is_default()) gives an inactive Sensor: the
/// simulator then hands the exact current positions as it always did (its
/// fast path, the same bytes). An active one, at each control step k:
///  1. record(): the positions the robots are seen at (true positions; a
///     quadrotor's motion-capture estimates), kept for `delay`;
///  2. refresh when k = 0 or floor(k dt rate) advances at k (every step
///     without a rate); in between, every robot holds its last detections;
///  3. at a refresh, detect(i): among the simulator's candidates j (a
///     superset of those within R_i, in increasing index order), those with
///     |q_i - q_j| <= R_i on the CURRENT positions (the sensor's range, Def.
///     1) are measured by the model from j's position d = delay_steps()
///     steps earlier (step max(0, k - d): before that, j's first recorded
///     position). The controller then applies Def. 1 once more to the
///     reported positions (a noisy or delayed report beyond R_i is ignored).
/// detect() for distinct robots may run concurrently; record() may not.
class Sensor {
 public:
  Sensor() = default;
  /// Throws perimeter::InputError for an invalid configuration.
  Sensor(const config::SensingConfig& config, double control_dt, std::size_t robots);

  bool active() const noexcept { return model_ != nullptr; }
  std::int64_t delay_steps() const noexcept { return delay_; }
  /// The current control step (the number of record() calls minus one).
  std::int64_t step() const noexcept { return step_; }
  /// Whether this step refreshes the detections.
  bool refreshing() const noexcept { return refresh_; }
  /// Whether step k refreshes (rule 2 above).
  bool refreshes_at(std::int64_t k) const noexcept;

  /// Starts the next control step: position_of(j) for j < n.
  template <class PositionOf>
  void record(PositionOf&& position_of) {
    ++step_;
    const std::size_t frames = static_cast<std::size_t>(delay_) + 1;
    Vec3* frame = history_.data() + static_cast<std::size_t>(step_) % frames * n_;
    for (std::size_t j = 0; j < n_; ++j) frame[j] = position_of(j);
    refresh_ = refreshes_at(step_);
  }

  /// j's position as of step max(0, k - delay_steps()).
  const Vec3& delayed_position(std::uint32_t j) const noexcept {
    const std::int64_t s = step_ > delay_ ? step_ - delay_ : 0;
    return history_[static_cast<std::size_t>(s) % (static_cast<std::size_t>(delay_) + 1) * n_ + j];
  }

  /// Robot i (at q_i, range R_i) rebuilds its detections when this step
  /// refreshes: candidate(k) for k < count gives (j, q_j now).
  template <class Candidate>
  void detect(std::uint32_t i, const Vec3& q_i, double R_i, std::size_t count, Candidate&& candidate) {
    if (!refresh_) return;
    std::vector<Detection>& held = held_[i];
    held.clear();
    for (std::size_t k = 0; k < count; ++k) {
      const auto [j, q_j] = candidate(k);
      if (!((q_i - q_j).norm() <= R_i)) continue;  // Def. 1 on the current positions: the range
      Detection d{static_cast<std::uint32_t>(j), Vec3::Zero()};
      if (model_->measure(Query{step_, i, d.index, delayed_position(d.index)}, d.position)) held.push_back(d);
    }
  }

  /// Robot i's detections at this step (refreshed or held).
  std::span<const Detection> detections(std::uint32_t i) const noexcept { return held_[i]; }

 private:
  std::shared_ptr<const Model> model_;  // immutable, shared by copies
  std::size_t n_ = 0;
  double dt_ = 0.0;
  std::optional<double> rate_;
  std::int64_t delay_ = 0;
  std::int64_t step_ = -1;
  bool refresh_ = true;
  std::vector<Vec3> history_;  // delay_ + 1 frames of n_ positions, a ring indexed by step
  std::vector<std::vector<Detection>> held_;
};

}  // namespace perimeter::sensing
