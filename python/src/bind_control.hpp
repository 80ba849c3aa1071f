// SPDX-License-Identifier: MIT
// Controller helpers shared by bind_control.cpp and bind_sim.cpp.
#pragma once

#include <optional>
#include <vector>

#include "common.hpp"
#include "perimeter/control/controller.hpp"

namespace perimeter::python {

/// A ControlOutput with its per-neighbour reports (Python's ControlOutput).
struct ControlStep {
  control::ControlOutput out;
  std::vector<control::NeighbourReport> reports;
};

/// None -> defaults, one RobotParams -> copies, a list -> checked to have n entries.
std::vector<control::RobotParams> robot_params_list(const py::object& params, std::size_t n);

/// Every robot's command as `perimeter control` computes it: robot i is handed
/// every other robot in index order. Raises InputError naming ids[i] when
/// the curve is not finite at robot i. Returns a dict of arrays.
py::dict team_commands(const control::Controller& controller, const Points& positions,
                       const std::vector<control::RobotParams>& params, const std::vector<int>& ids);

}  // namespace perimeter::python
