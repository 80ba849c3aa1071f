// SPDX-License-Identifier: MIT
// The rules on a scenario's parameters that the paper's guarantees rest on,
// in one place (issue 15: "validation in one place"): the reader
// (scenario_validate.cpp) turns them into errors and warnings, `perimeter
// check` (analysis/check.cpp) into its "parameters" findings, so the two can
// never draw the line in different places.
#pragma once

#include <cstddef>
#include <vector>

#include "perimeter/io/scenario.hpp"

namespace perimeter::io::rules {

/// Def. 2: r~ = r_i + tau_i with tau_i > max_j r_j, i.e. r~ > r_i + max_j r_j.
struct Def2 {
  enum class Verdict {
    holds,     ///< r~ > r_i + max_j r_j for every robot
    boundary,  ///< r~ = r_i + max_j r_j for some robot (the paper's own Sec. 5.3 team)
    violated,  ///< r~ < r_i + max_j r_j for `robot` (beyond a relative 1e-12: decimal text)
  };
  Verdict verdict = Verdict::holds;
  double need = 0.0;      ///< max_i (r_i + max_j r_j)
  std::size_t robot = 0;  ///< the first robot that violates it (verdict violated)
  double robot_need = 0.0;
};
Def2 def2(const Scenario& sc);

/// Sec. 3: the modulation is continuous only when R_i > 2 r~ + eps. The
/// indices of the robots with R_i <= 2 r~ + eps, in the team's order.
std::vector<std::size_t> low_sensing(const Scenario& sc);

/// Def. 4's emergency band [2 r~, 2 r~ + eps] against one control step.
enum class Step {
  safe,            ///< 2 v_max dt < eps: no pair crosses the band in one step
  pair_can_cross,  ///< v_max dt < eps <= 2 v_max dt: two robots closing head-on can
  robot_can_cross, ///< v_max dt >= eps: one robot can
};
Step step(const Scenario& sc);

}  // namespace perimeter::io::rules
