// SPDX-License-Identifier: MIT
#include "perimeter/io/scenario_run.hpp"

#include <chrono>
#include <optional>
#include <memory>

namespace perimeter::io {

sim::BodySetup body_setup(const Scenario& sc, unsigned threads) {
  sim::BodySetup setup;  // the registered body model of sc.model (sim/body_registry.hpp)
  setup.model = sc.model;
  setup.robots = sc.robots;
  setup.vehicle = sc.vehicle;
  setup.pipeline = sc.pipeline;
  setup.threads = threads;
  setup.sensing = sc.sensing;  // the sensing layer (default: exact detection)
  setup.dt = sc.simulation.dt;
  if (sc.spacing.enabled) {  // even spacing (docs/spacing.md)
    setup.spacing = sc.spacing.resolve(sc.team.v_max);
    setup.spacing_arc = sc.spacing_arc;
  }
  setup.failures = sc.failures;  // `failures:` (default: none)
  return setup;
}

ScenarioRun run_scenario(const Scenario& sc, sim::StepObserver* observer, std::size_t view_every, unsigned threads) {
  ScenarioRun r;
  const auto t0 = std::chrono::steady_clock::now();
  const std::unique_ptr<sim::BodyModel> bodies =
      sim::make_body_model(control::Controller(sc.curve, sc.team), body_setup(sc, threads));
  // Idle times along Gamma (metrics/surveillance.hpp; none when Gamma has no closed loop about the origin)
  std::optional<metrics::SurveillanceAccumulator> watch =
      sim::make_surveillance(bodies->controller(), sc.robots.size(), sc.surveillance);
  r.summary = sim::run(*bodies, sc.simulation, observer, view_every, watch ? &*watch : nullptr);
  r.tracking = bodies->tracking();
  r.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace perimeter::io
