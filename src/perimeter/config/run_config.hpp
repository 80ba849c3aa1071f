// SPDX-License-Identifier: MIT
// What a run is made of, as plain data: the robots, the run's length, the
// vehicle and the Sec. 5.2 pipeline. No simulator is included here: the
// scenario reader, the on-board agent and every simulator share these
// types (issue 15: "the scenario as plain data").
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

#include "perimeter/control/controller.hpp"
#include "perimeter/core/types.hpp"
#include "perimeter/dynamics/quadrotor.hpp"
#include "perimeter/dynamics/se3_controller.hpp"

namespace perimeter::config {

/// One robot of a team: a typed id, where it starts, its own parameters.
struct RobotSpec {
  int id = 0;
  Vec3 position{0, 0, 0};  ///< q_i(0) [m]
  control::RobotParams params;
};

/// What a run is (the scenario's `simulation:` section).
struct SimulationConfig {
  double dt = 0.02;                     ///< control period [s] (50 Hz)
  double duration = 60.0;               ///< [s]
  double convergence_tolerance = 1e-4;  ///< V_i threshold for `converged`

  /// Number of steps: duration / dt, rounded up (a duration that is a
  /// multiple of dt up to rounding gives exactly that multiple).
  std::size_t steps() const noexcept;
};

/// Rates, noise and link of the Sec. 5.2 pipeline. Every rate is an integer
/// number of hertz so that the schedule is exact integer arithmetic on the
/// physics tick k (t = k / physics_rate).
struct PipelineConfig {
  std::int64_t physics_rate = 1000;  ///< rigid body + on-board SE(3), eq. (9) [Hz]
  std::int64_t mocap_rate = 150;     ///< motion capture [Hz]; need not divide physics_rate
  double mocap_noise = 1e-3;         ///< std dev of each position coordinate [m]
  double mocap_latency = 0.0;        ///< [s], a multiple of 1/physics_rate
  std::int64_t control_rate = 50;    ///< decentralized controller + eq. (8) [Hz]; divides physics_rate
  std::int64_t radio_rate = 50;      ///< command link [Hz]; divides physics_rate
  double radio_latency = 0.0;        ///< [s], a multiple of 1/physics_rate
  double radio_loss = 0.0;           ///< probability that one radio message is lost, [0, 1)
  std::uint64_t seed = 1;            ///< mocap noise and radio loss, one stream per robot
  /// Cap on |qddot_d| of eq. (8) [m/s^2]; empty: none (eq. (8) as printed).
  /// eq. (8) turns a command change du into qddot_d = du / dt: at 50 Hz a
  /// step of v_max = 0.2 m/s asks for 10 m/s^2 > g, which downwards points
  /// F = m (g e3 + qddot_d) below the horizon (eq. (9) then flips the
  /// vehicle), and sideways asks for a 45 degree tilt whose moment exceeds
  /// what the rotors can give around hover, so that moment-priority
  /// allocation raises the collective thrust and the vehicle climbs.
  /// Measured on fig8_quadrotor.yaml (hummingbird, 1 mm noise): with no cap
  /// vehicles flip; 1 m/s^2 (tilt from feed-forward <= 5.8 degrees) flies
  /// with max tilt about 13-15 degrees over seeds 1-3.
  std::optional<double> acceleration_limit = 1.0;
  /// Time constant [s] of a first-order low-pass on the finite-difference
  /// velocity, v <- v + (1 - exp(-h / tau)) (fd - v) for samples h apart;
  /// empty: the raw difference. Raw differences of 1 mm noise at 150 Hz
  /// have about 0.2 m/s of noise per axis (sqrt(2) 1e-3 * 150): k_v turns
  /// that into force noise of 15 % of the weight, which with eq. (9)'s
  /// attitude gains saturates the rotors and flips vehicles
  /// (fig8_quadrotor.yaml with `velocity_filter: none`). 0.02 s keeps the
  /// estimate's lag below half a control period.
  std::optional<double> velocity_filter = 0.02;

  /// Throws perimeter::InputError naming the field (`pipeline.<name>`) when
  /// a rate is not positive, control_rate or radio_rate does not divide
  /// physics_rate, mocap_rate exceeds physics_rate, a latency is negative,
  /// not finite or not a multiple of the physics period, mocap_noise is
  /// negative or not finite, radio_loss is outside [0, 1), or
  /// acceleration_limit is not finite and > 0.
  void validate() const;

  double physics_dt() const noexcept { return 1.0 / static_cast<double>(physics_rate); }
  double control_dt() const noexcept { return 1.0 / static_cast<double>(control_rate); }
  /// Physics ticks per control period.
  std::int64_t ticks_per_control() const noexcept { return physics_rate / control_rate; }
};

/// The airframe, its on-board controller gains and the wrench allocation.
struct VehicleConfig {
  std::string preset = "hummingbird";  ///< hummingbird or crazyflie: where the defaults come from
  dynamics::QuadrotorParams params = dynamics::QuadrotorParams::hummingbird();
  dynamics::Se3ControllerParams gains = dynamics::Se3ControllerParams::hummingbird();
  dynamics::Allocation allocation = dynamics::Allocation::moment_priority;
};

}  // namespace perimeter::config
