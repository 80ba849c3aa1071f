// SPDX-License-Identifier: MIT
#pragma once

#include <memory>
#include <optional>
#include <vector>

#include "perimeter/config/model.hpp"
#include "perimeter/config/run_config.hpp"
#include "perimeter/config/sensing_config.hpp"
#include "perimeter/config/spacing_config.hpp"
#include "perimeter/curve/arc_length.hpp"
#include "perimeter/control/controller.hpp"
#include "perimeter/sim/body_model.hpp"

namespace perimeter::sim {

/// Everything a body model may need to be built (a model reads what it uses).
struct BodySetup {
  config::Model model = config::Model::kinematic;
  std::vector<RobotSpec> robots;
  config::VehicleConfig vehicle;    ///< quadrotor: the airframe
  config::PipelineConfig pipeline;  ///< quadrotor: rates, noise, link
  /// Worker threads (0: one per hardware thread; the results are the same
  /// bits on any count).
  unsigned threads = 0;
  /// The sensing layer (docs/sensing.md; default: exact detection), for
  /// every model (the quadrotor: on top of its motion-capture estimates).
  config::SensingConfig sensing;
  /// The control period [s] the run will use (simulation.dt): the kinematic
  /// model counts the sensing delay and rate in it (the quadrotor uses
  /// 1 / pipeline.control_rate, which the run loop checks is the same).
  double dt = 0.02;
  /// Even spacing (docs/spacing.md): the law's parameters and the arc
  /// length that is the phase (both, or neither: the paper's field).
  std::optional<control::SpacingParams> spacing;
  std::optional<curve::ArcLength> spacing_arc;
  /// Robots that fail mid-run (`failures:`; ids of `robots`).
  std::vector<config::RobotFailure> failures;
};

/// The registration of the body models: `simulation.model` -> the
/// production simulator (kinematic: SwarmEngine, eq. (1); quadrotor:
/// QuadrotorSwarm, Sec. 5.2), with the spacing ring and the failures of
/// `setup` when given. Throws perimeter::InputError for invalid pipeline or
/// vehicle parameters, a spacing without its loop, or a failure of an
/// unknown id.
std::unique_ptr<BodyModel> make_body_model(control::Controller controller, const BodySetup& setup);

}  // namespace perimeter::sim
