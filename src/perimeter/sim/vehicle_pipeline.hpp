// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
#include <vector>

#include "perimeter/config/run_config.hpp"
#include "perimeter/core/random.hpp"
#include "perimeter/core/types.hpp"
#include "perimeter/dynamics/command_shaping.hpp"
#include "perimeter/dynamics/quadrotor.hpp"
#include "perimeter/dynamics/se3_controller.hpp"
#include "perimeter/sim/body_model.hpp"

namespace perimeter::sim {

/// The pipeline's rates, noise and link, and the airframe (plain data,
/// config/run_config.hpp).
using config::PipelineConfig;
using config::VehicleConfig;

/// The team-wide part of the Sec. 5.2 vehicle pipeline: the validated rates,
/// noise and link, the airframe, the on-board SE(3) controller of eq. (9)
/// and the schedule (which physics ticks sample the motion capture, which
/// send on the radio). Every vehicle of a team flies one VehiclePipeline;
/// each Vehicle holds its own state. Used by sim::QuadrotorSwarm (the whole
/// pipeline) and by the fleet runtime's world (runtime/world.cpp: every
/// stage but the radio, whose place there is taken by the DDS command link).
/// Here in sim/ rather than dynamics/: it is configured by config::
/// PipelineConfig / VehicleConfig (config/ sits above dynamics/), and it is
/// a simulated sensor and link around the vehicle, not vehicle physics.
class VehiclePipeline {
 public:
  /// Throws perimeter::InputError for invalid pipeline parameters
  /// (PipelineConfig::validate, naming the field).
  VehiclePipeline(const VehicleConfig& vehicle, const PipelineConfig& pipeline);

  const VehicleConfig& vehicle() const noexcept { return vehicle_; }
  const PipelineConfig& config() const noexcept { return pipeline_; }
  const dynamics::Se3Controller& se3() const noexcept { return se3_; }

  /// Tick k samples the motion capture when floor(k M / P) advances (P the
  /// physics rate, M the mocap rate), and at k = 0.
  bool mocap_samples_at(std::int64_t k) const noexcept {
    const std::int64_t P = pipeline_.physics_rate, M = pipeline_.mocap_rate;
    return k == 0 || (k * M) / P != ((k - 1) * M) / P;
  }
  /// Tick k sends on the radio every physics_rate / radio_rate ticks.
  bool radio_sends_at(std::int64_t k) const noexcept {
    return k % (pipeline_.physics_rate / pipeline_.radio_rate) == 0;
  }
  /// The time of physics tick k [s]: k / physics_rate, formed as k * physics_dt().
  double tick_time(std::int64_t k) const noexcept { return static_cast<double>(k) * pipeline_.physics_dt(); }

  std::int64_t mocap_delay_ticks() const noexcept { return mocap_delay_ticks_; }
  std::int64_t radio_delay_ticks() const noexcept { return radio_delay_ticks_; }
  /// Messages in flight at once: those sent within the latency, plus the one due now.
  std::size_t mocap_capacity() const noexcept { return cap_mocap_; }
  std::size_t radio_capacity() const noexcept { return cap_radio_; }

 private:
  VehicleConfig vehicle_;
  PipelineConfig pipeline_;
  dynamics::Se3Controller se3_;
  std::int64_t mocap_delay_ticks_ = 0;
  std::int64_t radio_delay_ticks_ = 0;
  std::size_t cap_mocap_ = 1, cap_radio_ = 1;
};

/// One vehicle of the Sec. 5.2 pipeline, its stages called by its owner
/// at every physics tick k (each depends on this vehicle alone, so a team's
/// vehicles may run on any threads):
///  1. sense(): motion capture: when the tick samples, true position +
///     N(0, mocap_noise^2) per axis (the vehicle's own portable stream),
///     delivered mocap_latency later; on delivery the estimate becomes the
///     sample and the velocity estimate the finite difference of the last
///     two samples over their timestamps (never the true velocity),
///     low-passed by velocity_filter;
///  2. shape(): eq. (8) on a new velocity command v, |qddot_d| capped at
///     acceleration_limit: the desired state, ground side;
///  3. radio(): at radio ticks the latest desired state is sent, lost with
///     probability radio_loss, delivered radio_latency later; the vehicle
///     keeps its last delivered desired state (deliver(): a link that is
///     not this radio model hands it over at once);
///  4. actuate(): on board, eq. (9) SE(3) on (estimated position and
///     velocity, true R and Omega: a perfect IMU), the allocation, one
///     dynamics::step() of 1 / physics_rate; the tracking figures.
/// A vehicle starts hovering at q0 with the rotors at hover thrust, its
/// desired state holding q0; before the first sample arrives its estimate
/// is q0 (where it was placed).
class Vehicle {
 public:
  /// Vehicle `index` of the team: its mocap noise is stream 2 index and its
  /// radio losses stream 2 index + 1 of Stream::derive(pipeline seed, .).
  Vehicle(const VehiclePipeline& pipe, const Vec3& q0, std::uint64_t index);

  void sense(const VehiclePipeline& pipe, std::int64_t k, bool sample_now, double t) noexcept;
  void shape(const VehiclePipeline& pipe, const Vec3& v, double dt) noexcept;
  void radio(const VehiclePipeline& pipe, std::int64_t k, bool send) noexcept;
  void deliver() noexcept { onboard_ = desired_; }
  /// `v_cmd`: the command in force, for the tracking figures.
  void actuate(const VehiclePipeline& pipe, const Vec3& v_cmd) noexcept;

  const dynamics::QuadrotorState& state() const noexcept { return state_; }
  const Vec3& estimated_position() const noexcept { return est_position_; }
  const Vec3& estimated_velocity() const noexcept { return est_velocity_; }
  const dynamics::DesiredState& desired() const noexcept { return desired_; }
  const dynamics::DesiredState& onboard() const noexcept { return onboard_; }
  /// The rigid-body state is finite (position, velocity, R, Omega).
  bool finite() const noexcept;

  /// The tracking figures over `ticks` actuated ticks (the robot's id given).
  VehicleTracking tracking(const VehiclePipeline& pipe, int id, std::int64_t ticks) const;
  /// max angle between b3 and e3 so far [deg].
  double max_tilt_deg() const noexcept;
  /// The vehicle now as vehicle_state.csv records it (attitude with w >= 0,
  /// body rates, thrusts, tracking errors), `v_cmd` the command in force:
  /// `perimeter run`'s quadrotors and the fleet runtime's world alike.
  VehicleSample sample(const Vec3& v_cmd) const noexcept;

 private:
  struct MocapSample {
    std::int64_t due = 0;    // tick at which it is delivered
    double t = 0.0;          // sample time [s]
    Vec3 position{0, 0, 0};  // measured position [m]
  };
  struct RadioMessage {
    std::int64_t due = 0;
    dynamics::DesiredState desired;
  };

  dynamics::QuadrotorState state_;
  Vec3 est_position_{0, 0, 0};
  Vec3 est_velocity_{0, 0, 0};
  double last_sample_t_ = 0.0;
  bool has_sample_ = false;
  random::Stream mocap_rng_;
  random::Stream radio_rng_;
  // Fixed-capacity FIFOs (the pipeline's mocap_capacity(), radio_capacity()).
  std::vector<MocapSample> mocap_queue_;
  std::size_t mocap_head_ = 0, mocap_count_ = 0;
  std::vector<RadioMessage> radio_queue_;
  std::size_t radio_head_ = 0, radio_count_ = 0;
  dynamics::CommandShapingState shaping_;
  dynamics::DesiredState desired_;  // latest shaped, ground side
  dynamics::DesiredState onboard_;  // latest delivered, vehicle side
  // Tracking accumulators.
  double max_err_ = 0.0, sum_err_sq_ = 0.0, min_cos_tilt_ = 1.0;
  std::int64_t sat_ticks_ = 0;
};

}  // namespace perimeter::sim
