// SPDX-License-Identifier: MIT
#pragma once

#include <array>
#include <span>

#include "perimeter/config/run_config.hpp"
#include "perimeter/control/controller.hpp"
#include "perimeter/core/types.hpp"

namespace perimeter::sim {

/// One robot of a team (plain data, config/run_config.hpp).
using config::RobotSpec;

/// A quadrotor's state beyond its position and velocity at one control step
/// (sim::QuadrotorSwarm; the run folder's vehicle_state.csv,
/// docs/run_folder.md). Taken after the step's commands were computed, before
/// the vehicles fly the next control period.
struct VehicleSample {
  /// Attitude R (body to world, FLU, docs/conventions.md) as a unit
  /// quaternion x, y, z, w with w >= 0 (RotorPy's and ROS's order).
  std::array<double, 4> quaternion{0, 0, 0, 1};
  Vec3 omega{0, 0, 0};  ///< body angular velocity Omega [rad/s]
  double thrust = 0.0;  ///< collective thrust f = f1 + f2 + f3 + f4 along b3 [N] (the rotors' actual thrusts)
  std::array<double, 4> rotor_thrusts{0, 0, 0, 0};  ///< actual thrust of rotors 1..4 [N]
  Vec3 v_cmd{0, 0, 0};          ///< the velocity command computed at this step (flown until the next) [m/s]
  double velocity_error = 0.0;  ///< |v_cmd - qdot| with the true velocity now [m/s]
  double position_error = 0.0;  ///< |q_d - q|: the on-board desired position (eq. (9)'s e_q, true q) [m]
  double tilt_deg = 0.0;        ///< angle between b3 and e3 [deg]
};

/// What an observer sees of a team at one control step, whatever the model:
/// index i refers to the same robot in every span (robots[i].id names it).
struct SwarmView {
  std::span<const RobotSpec> robots;
  std::span<const Vec3> positions;   ///< true q_i [m]
  std::span<const Vec3> velocities;  ///< true qdot_i [m/s] (kinematic: the command v_i)
  std::span<const control::ControlOutput> outputs;  ///< the commands of this step
  /// Quadrotors only (empty for kinematic robots): index i as above.
  std::span<const VehicleSample> vehicles = {};
};

}  // namespace perimeter::sim
