// SPDX-License-Identifier: MIT
#pragma once

#include <span>

#include "perimeter/control/controller.hpp"
#include "perimeter/core/types.hpp"

namespace perimeter::sim {

/// One robot of a team: a typed id, where it starts, its own parameters.
struct RobotSpec {
  int id = 0;
  Vec3 position{0, 0, 0};  ///< q_i(0) [m]
  control::RobotParams params;
};

/// What an observer sees of a team at one control step, whatever the model:
/// index i refers to the same robot in every span (robots[i].id names it).
struct SwarmView {
  std::span<const RobotSpec> robots;
  std::span<const Vec3> positions;   ///< true q_i [m]
  std::span<const Vec3> velocities;  ///< true qdot_i [m/s] (kinematic: the command v_i)
  std::span<const control::ControlOutput> outputs;  ///< the commands of this step
};

}  // namespace perimeter::sim
