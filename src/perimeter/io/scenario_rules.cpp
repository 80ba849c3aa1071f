// SPDX-License-Identifier: MIT
#include "perimeter/io/scenario_rules.hpp"

#include <algorithm>

namespace perimeter::io::rules {

Def2 def2(const Scenario& sc) {
  double max_r = 0.0;
  for (const auto& r : sc.robots) max_r = std::max(max_r, r.params.radius);
  const double rt = sc.team.augmented_radius;
  Def2 d;
  for (std::size_t i = 0; i < sc.robots.size(); ++i) {
    const double need = sc.robots[i].params.radius + max_r;
    d.need = std::max(d.need, need);
    if (rt < need * (1.0 - 1e-12)) {
      if (d.verdict != Def2::Verdict::violated) d.robot = i, d.robot_need = need;
      d.verdict = Def2::Verdict::violated;
    } else if (rt <= need && d.verdict == Def2::Verdict::holds) {
      d.verdict = Def2::Verdict::boundary;
    }
  }
  return d;
}

std::vector<std::size_t> low_sensing(const Scenario& sc) {
  const double d1 = 2.0 * sc.team.augmented_radius + sc.team.epsilon;
  std::vector<std::size_t> low;
  for (std::size_t i = 0; i < sc.robots.size(); ++i) {
    if (!(sc.robots[i].params.sensing_radius > d1)) low.push_back(i);
  }
  return low;
}

Step step(const Scenario& sc) {
  const double s = sc.team.v_max * sc.simulation.dt;
  if (s >= sc.team.epsilon) return Step::robot_can_cross;
  if (2.0 * s >= sc.team.epsilon) return Step::pair_can_cross;
  return Step::safe;
}

}  // namespace perimeter::io::rules
