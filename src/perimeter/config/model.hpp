// SPDX-License-Identifier: MIT
#pragma once

#include <string_view>

namespace perimeter::config {

/// The body model a scenario flies (`simulation.model`).
enum class Model {
  kinematic,  ///< eq. (1): q_dot_i = u_i
  quadrotor,  ///< the Sec. 5.2 vehicle pipeline (rigid body, SE(3) control, motion capture)
};

/// "kinematic" or "quadrotor": the scenario's spelling.
constexpr std::string_view to_string(Model m) noexcept {
  return m == Model::quadrotor ? "quadrotor" : "kinematic";
}

/// The model named `name`; false (and `out` unchanged) for any other text.
constexpr bool parse_model(std::string_view name, Model& out) noexcept {
  if (name == "kinematic") {
    out = Model::kinematic;
    return true;
  }
  if (name == "quadrotor") {
    out = Model::quadrotor;
    return true;
  }
  return false;
}

}  // namespace perimeter::config
