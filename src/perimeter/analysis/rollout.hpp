// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "perimeter/core/types.hpp"
#include "perimeter/io/scenario.hpp"
#include "perimeter/sim/simulation.hpp"

namespace perimeter::analysis {

/// What one simulated run of the real dynamics (sim::SwarmEngine through
/// sim::run: the scenario's saturation, v_max and dt) amounts to,
/// with the closest approach named: the pair's ids, their positions, the
/// time and the distance.
struct RolloutOutcome {
  std::size_t robots = 0;
  bool collided = false;    ///< some pair came within r_i + r_j
  bool converged = false;   ///< every V_i <= tolerance at the end
  bool deadlock = false;    ///< sum of speeds ~0 over the last 10% with some V_i > tolerance
  bool error = false;       ///< the run stopped: a curve value or command became non-finite
  std::string error_message;
  double min_distance = std::numeric_limits<double>::infinity();  ///< [m]
  double time = 0.0;        ///< [s] of the closest approach (of the first touch when collided)
  double limit = 0.0;       ///< r_i + r_j of that pair [m]
  int id_a = -1, id_b = -1; ///< the pair at the closest approach (-1: not identified, large team)
  Vec3 pa{0, 0, 0}, pb{0, 0, 0};  ///< their positions then
  double final_W = 0.0;
  double final_max_V = 0.0;
  double duration = 0.0;
  std::size_t steps = 0;
};

/// Runs `robots` (ids and starts) on the scenario's curve and team for
/// cfg.duration with cfg.dt. Never throws for a non-finite value (reported
/// in `error`).
RolloutOutcome rollout(const io::Scenario& sc, const std::vector<sim::RobotSpec>& robots,
                       const sim::SimulationConfig& cfg);

/// The scenario's starts moved by a seeded displacement of at most
/// `amplitude` [m] each (uniform in a ball) and the ids permuted; every
/// pair still farther apart than `min_separation`. Empty when no such
/// copy was found in a few tries (the amplitude is halved each time).
std::vector<sim::RobotSpec> perturbed_team(const std::vector<sim::RobotSpec>& robots, double amplitude,
                                           double min_separation, std::uint64_t seed);

}  // namespace perimeter::analysis
