// SPDX-License-Identifier: MIT
#pragma once

#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "perimeter/config/run_config.hpp"
#include "perimeter/control/controller.hpp"
#include "perimeter/core/thread_pool.hpp"
#include "perimeter/core/types.hpp"
#include "perimeter/metrics/team_metrics.hpp"
#include "perimeter/sim/swarm_view.hpp"

namespace perimeter::sim {

/// Per-vehicle tracking figures of a run, sampled at every physics step.
struct VehicleTracking {
  int id = 0;
  double max_velocity_error = 0.0;  ///< max |v_cmd - qdot| [m/s], v_cmd the latest command
  double rms_velocity_error = 0.0;  ///< RMS of the same [m/s]
  double max_tilt_deg = 0.0;        ///< max angle between b3 and e3 [deg]
  /// Time [s] during which the exact inverse unmix(f, M) of eq. (9)'s
  /// wrench left [0, f_max] for some rotor, so that the allocation had to
  /// give up thrust (moment priority) or clamp.
  double saturation_time = 0.0;
};

/// What the run loop reads of robot i after compute_commands(): its id,
/// true position and curve values (to name it when W or V_i overflows).
struct RobotValues {
  int id = 0;
  Vec3 position{0, 0, 0};
  double alpha1 = 0.0;
  double alpha2 = 0.0;
};

/// A team of bodies the one run loop (sim::run, simulation.hpp) steps: the
/// kinematic model of eq. (1) (SwarmEngine; ReferenceSwarm, its test
/// oracle) or the Sec. 5.2 vehicle pipeline (QuadrotorSwarm). A step has two
/// phases: compute_commands() (every command from one frozen snapshot, the
/// team's metrics at this state), then advance() (the bodies move for one
/// control period). Indices are the team's original order.
class BodyModel {
 public:
  virtual ~BodyModel() = default;

  virtual std::size_t size() const noexcept = 0;
  virtual const control::Controller& controller() const noexcept = 0;

  /// Throws perimeter::InputError when `config` cannot drive this model
  /// (the quadrotor pipeline: dt is not its control period).
  virtual void check_config(const config::SimulationConfig& config) const;

  /// Phase 1 at time t: the team's metrics (eq. (6)'s W, distances, speeds)
  /// and the pairs (i < j) whose bodies touch, appended to `touching`.
  virtual metrics::StepMetrics compute_commands(double t, std::vector<metrics::RobotPair>& touching) = 0;
  /// First robot whose command or state was not finite at the last compute_commands().
  virtual std::optional<std::size_t> first_non_finite() const noexcept = 0;
  /// The InputError message for robot i found not finite at time t.
  virtual std::string not_finite_message(std::size_t i, double t) const = 0;
  virtual RobotValues values(std::size_t i) const noexcept = 0;
  /// Every robot's state and commands of the last compute_commands() (the
  /// spans stay valid until the next call on this object).
  virtual SwarmView view() = 0;
  /// Phase 2: one control period of dt [s].
  virtual void advance(double dt) = 0;

  /// Per-vehicle tracking figures for summary.json (models with no vehicle: none).
  virtual std::vector<VehicleTracking> tracking() const;

  /// Every robot's position, out[i] = values(i).position (out.size() == size()).
  virtual void positions(std::span<Vec3> out) const noexcept {
    for (std::size_t i = 0; i < out.size(); ++i) out[i] = values(i).position;
  }
  /// The model's worker threads, for the run loop's per-robot figures
  /// (surveillance projections); null: none.
  virtual ThreadPool* pool() noexcept { return nullptr; }
};

/// The kinematic models' message: the curve or the command is not finite at
/// robot `id`, position q, time t.
std::string curve_not_finite_message(int id, const Vec3& q, double t);

}  // namespace perimeter::sim
