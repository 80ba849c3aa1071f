// SPDX-License-Identifier: MIT
#include "perimeter/sim/kinematic_swarm.hpp"

#include <algorithm>
#include <cmath>

#include "perimeter/core/error.hpp"
#include "perimeter/metrics/team_metrics.hpp"

namespace perimeter::sim {

KinematicSwarm::KinematicSwarm(control::Controller controller, std::vector<RobotSpec> robots)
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
  // Large enough for every sensing range and for every body contact, so
  // that both detection and collision counting see every relevant pair.
  cell_size_ = std::max({max_R, 2.0 * max_r, 1e-6});
}

metrics::StepMetrics KinematicSwarm::compute_commands(double t,
                                                      std::vector<metrics::RobotPair>& touching) {
  const std::size_t n = robots_.size();
  metrics::TeamAccumulator m;
  // The curve is evaluated once per robot per step and shared with the
  // neighbours (what robot i derives from q_j alone, READING-NOTES.md).
  for (std::size_t i = 0; i < n; ++i) {
    samples_[i] = controller_.curve().evaluate(positions_[i]);
    shared_[i] = control::NeighbourSample{positions_[i], samples_[i].alpha1, samples_[i].alpha2,
                                          samples_[i].tangent, robots_[i].id};
  }
  grid_.build(positions_, cell_size_);

  for (std::size_t i = 0; i < n; ++i) {
    candidates_.clear();
    grid_.candidates(i, candidates_);
    neighbours_.clear();
    const double R = robots_[i].params.sensing_radius;
    for (const std::uint32_t j : candidates_) {
      const double dist = (positions_[i] - positions_[j]).norm();
      // Pairs within one cell side are all found, so the smallest distance is
      // exact whenever it is at most the cell side; beyond, the all-pairs
      // fallback below decides (pairs in neighbouring cells but farther than
      // a side would otherwise give a minimum over an arbitrary subset).
      if (j > i && dist <= cell_size_) {
        m.add_pair(static_cast<std::uint32_t>(i), j, dist, robots_[i].params.radius, robots_[j].params.radius,
                   touching);
      }
      if (dist <= R) neighbours_.push_back(shared_[j]);  // sensing: Def. 1
    }
    control::ControlOutput& out = outputs_[i];
    controller_.compute(positions_[i], samples_[i], robots_[i].id, robots_[i].params, neighbours_, out);
    m.add_robot(metrics::lyapunov_V(out.alpha1, out.alpha2), out.speed);  // eq. (6); |v_i|
    velocities_[i] = out.v;  // eq. (1)
  }
  metrics::add_all_pairs_if_none(m, positions_, [&](std::size_t i) { return robots_[i].params.radius; });
  return m.step(t);
}

void KinematicSwarm::advance(double dt) noexcept {
  for (std::size_t i = 0; i < positions_.size(); ++i) {
    positions_[i] += dt * outputs_[i].v;  // eq. (1), zero-order hold
  }
}

std::optional<std::size_t> KinematicSwarm::first_non_finite() const noexcept {
  for (std::size_t i = 0; i < outputs_.size(); ++i) {
    if (!outputs_[i].finite() || !positions_[i].allFinite()) return i;
  }
  return std::nullopt;
}

std::size_t KinematicSwarm::memory_bytes() const noexcept {
  return robots_.capacity() * sizeof(RobotSpec) + positions_.capacity() * sizeof(Vec3) +
         samples_.capacity() * sizeof(curve::CurveSample) +
         shared_.capacity() * sizeof(control::NeighbourSample) +
         outputs_.capacity() * sizeof(control::ControlOutput) + velocities_.capacity() * sizeof(Vec3) +
         grid_.memory_bytes() +
         candidates_.capacity() * sizeof(std::uint32_t) +
         neighbours_.capacity() * sizeof(control::NeighbourSample);
}

}  // namespace perimeter::sim
