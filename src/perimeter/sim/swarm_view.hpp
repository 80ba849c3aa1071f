// SPDX-License-Identifier: MIT
#pragma once

#include <span>

#include "perimeter/config/run_config.hpp"
#include "perimeter/control/controller.hpp"
#include "perimeter/core/types.hpp"

namespace perimeter::sim {

/// One robot of a team (plain data, config/run_config.hpp).
using config::RobotSpec;

/// What an observer sees of a team at one control step, whatever the model:
/// index i refers to the same robot in every span (robots[i].id names it).
struct SwarmView {
  std::span<const RobotSpec> robots;
  std::span<const Vec3> positions;   ///< true q_i [m]
  std::span<const Vec3> velocities;  ///< true qdot_i [m/s] (kinematic: the command v_i)
  std::span<const control::ControlOutput> outputs;  ///< the commands of this step
};

}  // namespace perimeter::sim
