// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "perimeter/control/controller.hpp"
#include "perimeter/core/types.hpp"
#include "perimeter/metrics/run_metrics.hpp"
#include "perimeter/sim/body_model.hpp"
#include "perimeter/sensing/sensor.hpp"
#include "perimeter/sim/swarm_view.hpp"

namespace perimeter::sim {

/// THE TEST ORACLE of the kinematic model, deliberately simple: O(N^2) per
/// step, one thread, no spatial structure, for tests only (production runs
/// use SwarmEngine, which the tests hold to these commands bit for bit).
///
/// N kinematic robots, eq. (1) q_dot_i = u_i, under the decentralized
/// controller, stepped with the command held over each control period
/// (zero-order hold): q_{k+1} = q_k + dt v_k. A step has two phases
/// (compute_commands, then advance): every command is computed from the
/// same frozen snapshot, then every robot moves. Robot i is handed every
/// robot j != i within its R_i (Def. 1), in increasing index order (the
/// order of eq. (5)'s products), found by looking at every pair.
class ReferenceSwarm final : public BodyModel {
 public:
  /// Robots are kept in the given order (index = position in `robots`).
  ReferenceSwarm(control::Controller controller, std::vector<RobotSpec> robots);

  /// Phase 1: every robot's command from the current snapshot. Returns the
  /// team's metrics at this state (W and the sum of speeds summed in index
  /// order) and appends to `touching` the pairs whose bodies touch
  /// (Delta_ij <= r_i + r_j), i < j, in (i, j) order.
  metrics::StepMetrics compute_commands(double t, std::vector<metrics::RobotPair>& touching) override;

  /// Phase 2: q <- q + dt v, with v from the last compute_commands().
  void advance(double dt) noexcept override;

  /// The sensing layer (sensing/sensor.hpp) for control period dt; a
  /// default config keeps exact detection. Throws perimeter::InputError for
  /// an invalid config.
  void set_sensing(const config::SensingConfig& config, double dt) { sensor_ = sensing::Sensor(config, dt, size()); }

  std::size_t size() const noexcept override { return robots_.size(); }
  /// The robots as given (start positions).
  std::span<const RobotSpec> robots() const noexcept { return robots_; }
  std::span<const Vec3> positions() const noexcept { return positions_; }
  std::span<const control::ControlOutput> outputs() const noexcept { return outputs_; }
  const control::Controller& controller() const noexcept override { return controller_; }
  /// Velocities q_dot = v of the last compute_commands() (eq. (1)).
  std::span<const Vec3> velocities() const noexcept { return velocities_; }
  SwarmView view() noexcept override { return SwarmView{robots_, positions_, velocities_, outputs_}; }

  /// First robot whose curve values or command are not finite after the last
  /// compute_commands() (a curve undefined there, e.g. log of a negative).
  std::optional<std::size_t> first_non_finite() const noexcept override;
  std::string not_finite_message(std::size_t i, double t) const override {
    return curve_not_finite_message(robots_[i].id, positions_[i], t);
  }
  RobotValues values(std::size_t i) const noexcept override {
    return RobotValues{robots_[i].id, positions_[i], outputs_[i].alpha1, outputs_[i].alpha2};
  }

 private:
  control::Controller controller_;
  std::vector<RobotSpec> robots_;
  std::vector<Vec3> positions_;
  std::vector<curve::CurveSample> samples_;
  std::vector<control::NeighbourSample> shared_;  // what neighbours read of robot j
  std::vector<control::ControlOutput> outputs_;
  std::vector<Vec3> velocities_;
  double pair_reach_;  // pairs at most this far apart feed the metrics (as SwarmEngine's lists)
  std::vector<control::NeighbourSample> neighbours_;
  sensing::Sensor sensor_;  // inactive by default: exact detection
};

}  // namespace perimeter::sim
