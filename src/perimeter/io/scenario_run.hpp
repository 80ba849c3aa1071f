// SPDX-License-Identifier: MIT
#pragma once
// A scenario's run, as `perimeter run` makes it: the body model its
// `simulation.model` registers (sim::make_body_model: SwarmEngine for
// kinematic, QuadrotorSwarm for the Sec. 5.2 pipeline) with the scenario's
// team, vehicle, pipeline and sensing, through the one run loop sim::run.
// The CLI's `run` and Python's perimeter.run both call run_scenario(), so
// they are the same run, bit for bit.

#include <cstddef>
#include <vector>

#include "perimeter/io/scenario.hpp"
#include "perimeter/metrics/run_metrics.hpp"
#include "perimeter/sim/body_model.hpp"
#include "perimeter/sim/body_registry.hpp"
#include "perimeter/sim/simulation.hpp"

namespace perimeter::io {

/// What sim::make_body_model needs for `scenario` (threads: 0 = all cores;
/// the results are the same bits on any count).
sim::BodySetup body_setup(const Scenario& scenario, unsigned threads = 0);

/// What a run gives besides what its observer saw.
struct ScenarioRun {
  metrics::RunSummary summary;
  double wall_seconds = 0.0;  ///< from building the bodies to the end of the run loop
  std::vector<sim::VehicleTracking> tracking;  ///< quadrotor runs: per vehicle (summary.json's "vehicles")
};

/// Builds the scenario's body model and runs it for scenario.simulation
/// (sim::run(bodies, scenario.simulation, observer, view_every), with the
/// surveillance accumulator of scenario.surveillance: sim::make_surveillance). Throws
/// perimeter::InputError as sim::run and sim::make_body_model do (invalid
/// vehicle or pipeline, a value that becomes non-finite: robot, position, time).
ScenarioRun run_scenario(const Scenario& scenario, sim::StepObserver* observer, std::size_t view_every,
                         unsigned threads = 0);

}  // namespace perimeter::io
