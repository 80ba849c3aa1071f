// SPDX-License-Identifier: MIT
#include "perimeter/sim/body_registry.hpp"

#include "perimeter/core/require.hpp"
#include "perimeter/sim/quadrotor_swarm.hpp"
#include "perimeter/sim/swarm_engine.hpp"

namespace perimeter::sim {

namespace {

std::vector<int> team_ids(const std::vector<RobotSpec>& robots) {
  std::vector<int> ids;
  ids.reserve(robots.size());
  for (const RobotSpec& r : robots) ids.push_back(r.id);
  return ids;
}

SpacingRing make_ring(const BodySetup& setup) {
  if (!setup.spacing) return {};
  require(setup.spacing_arc.has_value(), "spacing: no arc length of Gamma given for the phase");
  return SpacingRing(*setup.spacing, *setup.spacing_arc, team_ids(setup.robots));
}

}  // namespace

std::unique_ptr<BodyModel> make_body_model(control::Controller controller, const BodySetup& setup) {
  switch (setup.model) {
    case config::Model::quadrotor: {  // Sec. 5.2 pipeline
      QuadrotorSwarmOptions o;
      o.threads = setup.threads;
      auto q = std::make_unique<QuadrotorSwarm>(std::move(controller), setup.robots, setup.vehicle, setup.pipeline, o);
      q->set_sensing(setup.sensing);
      q->set_spacing(make_ring(setup));
      q->set_failures(FailureSchedule(team_ids(setup.robots), setup.failures));
      return q;
    }
    case config::Model::kinematic:  // eq. (1), on the large-team engine
      break;
  }
  EngineOptions o;
  o.threads = setup.threads;
  auto e = std::make_unique<SwarmEngine>(std::move(controller), setup.robots, o);
  e->set_sensing(setup.sensing, setup.dt);
  e->set_spacing(make_ring(setup));
  e->set_failures(FailureSchedule(team_ids(setup.robots), setup.failures));
  return e;
}

}  // namespace perimeter::sim
