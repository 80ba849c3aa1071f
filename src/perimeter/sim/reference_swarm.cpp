// SPDX-License-Identifier: MIT
#include "perimeter/sim/reference_swarm.hpp"

#include <algorithm>
#include <cmath>

#include "perimeter/metrics/team_metrics.hpp"

namespace perimeter::sim {

ReferenceSwarm::ReferenceSwarm(control::Controller controller, std::vector<RobotSpec> robots)
    : controller_(std::move(controller)), robots_(std::move(robots)) {
  const std::size_t n = robots_.size();
  positions_.resize(n);
  samples_.resize(n);
  shared_.resize(n);
  outputs_.resize(n);
  velocities_.assign(n, Vec3::Zero());
  double max_r = 0.0, max_R = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    positions_[i] = robots_[i].position;
    max_r = std::max(max_r, robots_[i].params.radius);
    max_R = std::max(max_R, robots_[i].params.sensing_radius);
  }
  // Every sensing range and every body contact is within reach, so the
  // smallest distance is exact whenever it is at most the reach; beyond,
  // the all-pairs fallback decides (as SwarmEngine, whose lists reach
  // farther still).
  pair_reach_ = std::max({max_R, 2.0 * max_r, 1e-6});
}

metrics::StepMetrics ReferenceSwarm::compute_commands(double t, std::vector<metrics::RobotPair>& touching) {
  const std::size_t n = robots_.size();
  metrics::TeamAccumulator m;
  // The curve is evaluated once per robot per step and shared with the
  // neighbours (what robot i derives from q_j alone, READING-NOTES.md).
  for (std::size_t i = 0; i < n; ++i) {
    samples_[i] = controller_.curve().evaluate(positions_[i]);
    shared_[i] = control::NeighbourSample{positions_[i], samples_[i].alpha1, samples_[i].alpha2,
                                          samples_[i].tangent, robots_[i].id};
  }
  if (sensor_.active()) sensor_.record([&](std::size_t j) -> const Vec3& { return positions_[j]; });
  for (std::size_t i = 0; i < n; ++i) {
    neighbours_.clear();
    const double R = robots_[i].params.sensing_radius;
    for (std::size_t j = 0; j < n; ++j) {  // every pair: O(N^2)
      if (j == i) continue;
      const double dist = (positions_[i] - positions_[j]).norm();
      if (j > i && dist <= pair_reach_) {
        m.add_pair(static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j), dist, robots_[i].params.radius,
                   robots_[j].params.radius, touching);
      }
      if (dist <= R && !sensor_.active()) neighbours_.push_back(shared_[j]);  // exact sensing: Def. 1
    }
    if (sensor_.active()) {  // the sensing layer: range on the true positions, then its model
      sensor_.detect(static_cast<std::uint32_t>(i), positions_[i], R, n - 1, [&](std::size_t k) {
        const auto j = static_cast<std::uint32_t>(k < i ? k : k + 1);  // every other robot, in index order
        return std::pair<std::uint32_t, const Vec3&>(j, positions_[j]);
      });
      for (const sensing::Detection& d : sensor_.detections(static_cast<std::uint32_t>(i))) {
        neighbours_.push_back(controller_.sample(d.position, robots_[d.index].id));
      }
    }
    control::ControlOutput& out = outputs_[i];
    controller_.compute(positions_[i], samples_[i], robots_[i].id, robots_[i].params, neighbours_, out);
    m.add_robot(metrics::lyapunov_V(out.alpha1, out.alpha2), out.speed);  // eq. (6); |v_i|
    velocities_[i] = out.v;  // eq. (1)
  }
  metrics::add_all_pairs_if_none(m, positions_, [&](std::size_t i) { return robots_[i].params.radius; });
  return m.step(t);
}

void ReferenceSwarm::advance(double dt) noexcept {
  for (std::size_t i = 0; i < positions_.size(); ++i) {
    positions_[i] += dt * outputs_[i].v;  // eq. (1), zero-order hold
  }
}

std::optional<std::size_t> ReferenceSwarm::first_non_finite() const noexcept {
  for (std::size_t i = 0; i < outputs_.size(); ++i) {
    if (!outputs_[i].finite() || !positions_[i].allFinite()) return i;
  }
  return std::nullopt;
}

}  // namespace perimeter::sim
