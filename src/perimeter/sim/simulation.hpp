// SPDX-License-Identifier: MIT
#pragma once

#include <cstddef>

#include "perimeter/config/run_config.hpp"
#include "perimeter/metrics/run_metrics.hpp"
#include "perimeter/sim/kinematic_swarm.hpp"
#include "perimeter/sim/quadrotor_swarm.hpp"
#include "perimeter/sim/swarm_engine.hpp"

namespace perimeter::sim {

/// What a run is (the scenario's `simulation:` section; config/run_config.hpp).
using config::SimulationConfig;

/// Receives every state of a run: k = 0 .. steps, with t = k dt, after the
/// commands of that state are computed.
class StepObserver {
 public:
  virtual ~StepObserver() = default;
  virtual void on_state(std::size_t k, double t, const SwarmView& view, const metrics::StepMetrics& m) = 0;
};

/// Runs the swarm for config.steps() steps. Throws perimeter::InputError
/// when a command or curve value becomes non-finite (naming the robot, its
/// position and the time), so that no NaN reaches any output.
metrics::RunSummary run_kinematic(KinematicSwarm& swarm, const SimulationConfig& config,
                                  StepObserver* observer = nullptr);

/// The kinematic run on the large-team engine: the same commands and
/// trajectory as run_kinematic() (bit for bit), at a cost linear in N on
/// several threads. The observer's view is filled only at steps 0,
/// view_every, 2 view_every, ... and the last (elsewhere its spans are
/// empty), so a run that logs rarely keeps its memory per robot small;
/// view_every = 0: never (an observer that writes no trajectory). The
/// view's outputs carry v, alpha1, alpha2, phi, lambda, rho and the state
/// (not u).
metrics::RunSummary run_engine(SwarmEngine& engine, const SimulationConfig& config,
                               StepObserver* observer = nullptr, std::size_t view_every = 1);

/// The same run loop for quadrotors: the observer and the metrics see every
/// control step (t = k dt, dt = 1 / pipeline.control_rate), between which
/// the swarm flies ticks_per_control() physics ticks. Throws
/// perimeter::InputError when config.dt is not the control period, or a
/// command or vehicle state becomes non-finite (naming the robot and time).
metrics::RunSummary run_quadrotor(QuadrotorSwarm& swarm, const SimulationConfig& config,
                                  StepObserver* observer = nullptr);

}  // namespace perimeter::sim
