// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "perimeter/config/run_config.hpp"
#include "perimeter/control/controller.hpp"
#include "perimeter/core/thread_pool.hpp"
#include "perimeter/core/types.hpp"
#include "perimeter/metrics/run_metrics.hpp"
#include "perimeter/sim/body_model.hpp"
#include "perimeter/sensing/sensor.hpp"
#include "perimeter/core/spatial_hash.hpp"
#include "perimeter/sim/spacing_ring.hpp"
#include "perimeter/sim/swarm_view.hpp"
#include "perimeter/sim/vehicle_pipeline.hpp"

namespace perimeter::sim {

/// How QuadrotorSwarm spreads its work over threads. Every vehicle's 1 kHz
/// loop (mocap, radio, eq. (9), step()) and every robot's 50 Hz command
/// depend only on that vehicle's state and on the frozen snapshot of the
/// estimates, and the team's sums are taken serially in robot order, so the
/// results are the same bits for any thread count and any chunk size.
struct QuadrotorSwarmOptions {
  unsigned threads = 0;     ///< 0: one per hardware thread; 1: everything on the caller
  std::size_t chunk = 128;  ///< vehicles per work item; teams of at most one chunk run on the caller
};

/// N quadrotors flying the Sec. 5.2 pipeline (one sim::Vehicle each, on one
/// sim::VehiclePipeline: vehicle_pipeline.hpp) at every physics tick k:
///  1. motion capture (mocap_rate; tick k samples when floor(k M / P)
///     advances, P = physics rate, M = mocap rate): true position +
///     N(0, mocap_noise^2) per axis, delivered mocap_latency later; on
///     delivery the estimate becomes the sample and the velocity estimate
///     the finite difference of the last two samples over their timestamps
///     (never the true velocity), low-passed by velocity_filter;
///  2. at control ticks: every robot's command from one frozen snapshot of
///     the estimates (its own estimate and the estimates of the robots
///     within its R_i, found with a NeighbourGrid, in increasing index
///     order), the same control::Controller as the kinematic model, then
///     eq. (8) shaping of the limited command v into q_d, qdot_d, qddot_d,
///     with |qddot_d| capped at acceleration_limit;
///  3. at radio ticks: the latest desired state of each robot is sent,
///     lost with probability radio_loss, delivered radio_latency later; a
///     vehicle keeps its last delivered desired state;
///  4. on board: eq. (9) SE(3) controller on (estimated position and
///     velocity, true R and Omega: the IMU is taken as perfect), moment-
///     priority allocation, one dynamics::step() of 1/physics_rate.
/// Every vehicle starts hovering at its RobotSpec position with the rotors
/// at hover thrust. Deterministic: same inputs give the same bits, on any
/// number of threads (QuadrotorSwarmOptions).
class QuadrotorSwarm final : public BodyModel {
 public:
  /// Throws perimeter::InputError for invalid pipeline or vehicle params.
  QuadrotorSwarm(control::Controller controller, std::vector<RobotSpec> robots, const VehicleConfig& vehicle,
                 const PipelineConfig& pipeline);
  /// The same with explicit threading (the default constructor uses
  /// QuadrotorSwarmOptions{}: all cores for teams larger than one chunk).
  QuadrotorSwarm(control::Controller controller, std::vector<RobotSpec> robots, const VehicleConfig& vehicle,
                 const PipelineConfig& pipeline, const QuadrotorSwarmOptions& options);
  ~QuadrotorSwarm();
  QuadrotorSwarm(QuadrotorSwarm&&) noexcept;
  QuadrotorSwarm& operator=(QuadrotorSwarm&&) noexcept;

  /// At a control tick: sensing, every robot's command, eq. (8), radio.
  /// Returns the team's metrics at the TRUE state (W from true positions,
  /// distances, sum of true speeds) and appends the touching pairs.
  metrics::StepMetrics compute_commands(double t, std::vector<metrics::RobotPair>& touching) override;

  /// The sensing layer (sensing/sensor.hpp) on top of the motion-capture
  /// estimates, at the control period 1 / pipeline.control_rate; a default
  /// config keeps today's detection (every estimate within R_i). Throws
  /// perimeter::InputError for an invalid config.
  void set_sensing(const config::SensingConfig& config) {
    sensor_ = sensing::Sensor(config, pipeline().control_dt(), size());
  }

  /// Even spacing (docs/spacing.md) on the estimates: each robot's phase
  /// from its own estimated position, kappa_i from the ring's speed.
  void set_spacing(SpacingRing ring) { ring_ = std::move(ring); }
  /// Robots that fail mid-run (`failures:`): from its failure step a
  /// robot's command is 0 (eq. (8) then holds q_d: it hovers); `leave`: it
  /// is also no longer sensed nor counted in the team's figures.
  void set_failures(FailureSchedule failures) { failures_ = std::move(failures); }
  const SpacingRing& spacing() const noexcept { return ring_; }

  /// Flies one control period: ticks_per_control() physics ticks. Returns
  /// false (and stops) if a vehicle state became non-finite.
  bool advance() noexcept;
  /// The run loop's phase 2: advance() (dt is the control period,
  /// check_config()); a non-finite state is reported at the next step.
  void advance(double dt) override;
  /// config.dt must be the control period 1 / pipeline.control_rate.
  void check_config(const config::SimulationConfig& config) const override;

  std::size_t size() const noexcept override { return robots_.size(); }
  std::span<const RobotSpec> robots() const noexcept { return robots_; }
  std::span<const Vec3> positions() const noexcept { return positions_; }
  std::span<const Vec3> velocities() const noexcept { return velocities_; }
  std::span<const Vec3> estimated_positions() const noexcept { return est_position_; }
  std::span<const Vec3> estimated_velocities() const noexcept { return est_velocity_; }
  std::span<const control::ControlOutput> outputs() const noexcept { return outputs_; }
  /// Every vehicle (its rigid-body state, estimates, desired states).
  std::span<const Vehicle> vehicles() const noexcept { return vehicles_; }
  /// With every vehicle's attitude, thrusts, command and tracking error (VehicleSample).
  SwarmView view() noexcept override;
  /// Vehicle i's VehicleSample now.
  VehicleSample sample(std::size_t i) const noexcept;
  const control::Controller& controller() const noexcept override { return controller_; }
  const PipelineConfig& pipeline() const noexcept { return pipe_.config(); }
  /// Physics ticks flown so far.
  std::int64_t tick() const noexcept { return tick_; }
  /// Threads that fly the vehicles (1 when the team fits in one chunk).
  unsigned threads() const noexcept { return pool_ ? pool_->size() : 1u; }

  /// First robot whose command or vehicle state is not finite.
  std::optional<std::size_t> first_non_finite() const noexcept override;
  std::string not_finite_message(std::size_t i, double t) const override;
  /// The true position; alpha1, alpha2 at the estimate (the command's).
  RobotValues values(std::size_t i) const noexcept override {
    return RobotValues{robots_[i].id, positions_[i], outputs_[i].alpha1, outputs_[i].alpha2};
  }

  /// Tracking figures so far, one per robot, in robot order.
  std::vector<VehicleTracking> tracking() const override;

 private:
  struct Scratch {  // per chunk, for the 50 Hz commands
    std::vector<std::uint32_t> candidates;
    std::vector<control::NeighbourSample> neighbours;
  };

  void command_one(std::size_t i, Scratch& scratch) noexcept;
  /// fn(chunk, begin, end) over the vehicles, on the pool when there is one.
  void for_chunks(const ThreadPool::ChunkFn& fn);
  void update_true_state() noexcept;

  control::Controller controller_;
  QuadrotorSwarmOptions options_;
  std::unique_ptr<ThreadPool> pool_;  // null: everything on the caller
  std::vector<Scratch> scratch_;      // one per chunk
  std::vector<RobotSpec> robots_;
  VehiclePipeline pipe_;
  std::int64_t tick_ = 0;

  std::vector<Vehicle> vehicles_;
  std::vector<Vec3> positions_;   // true (copies of the vehicles' states, for the view)
  std::vector<Vec3> velocities_;  // true
  std::vector<Vec3> est_position_;  // the vehicles' estimates, for sensing
  std::vector<Vec3> est_velocity_;
  std::vector<control::ControlOutput> outputs_;
  std::vector<VehicleSample> vehicle_samples_;  // view()'s, filled when asked

  // Sensing scratch.
  std::vector<curve::CurveSample> samples_;
  std::vector<control::NeighbourSample> shared_;
  spatial::NeighbourGrid grid_;        // on the estimates (sensing)
  spatial::NeighbourGrid truth_grid_;  // on the true positions (metrics)
  double cell_size_ = 1.0;
  std::vector<std::uint32_t> candidates_;  // metrics (serial)
  sensing::Sensor sensor_;                 // inactive by default: every estimate within R_i
  SpacingRing ring_;                       // inactive by default: the paper's field
  FailureSchedule failures_;               // inactive by default: no failure

  std::int64_t tracked_ticks_ = 0;
};

}  // namespace perimeter::sim
