// SPDX-License-Identifier: MIT
#include "perimeter/sim/body_registry.hpp"

#include "perimeter/sim/quadrotor_swarm.hpp"
#include "perimeter/sim/swarm_engine.hpp"

namespace perimeter::sim {

std::unique_ptr<BodyModel> make_body_model(control::Controller controller, const BodySetup& setup) {
  switch (setup.model) {
    case config::Model::quadrotor: {  // Sec. 5.2 pipeline
      QuadrotorSwarmOptions o;
      o.threads = setup.threads;
      auto q = std::make_unique<QuadrotorSwarm>(std::move(controller), setup.robots, setup.vehicle, setup.pipeline, o);
      q->set_sensing(setup.sensing);
      return q;
    }
    case config::Model::kinematic:  // eq. (1), on the large-team engine
      break;
  }
  EngineOptions o;
  o.threads = setup.threads;
  auto e = std::make_unique<SwarmEngine>(std::move(controller), setup.robots, o);
  e->set_sensing(setup.sensing, setup.dt);
  return e;
}

}  // namespace perimeter::sim
