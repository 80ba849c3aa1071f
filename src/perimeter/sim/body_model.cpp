// SPDX-License-Identifier: MIT
#include "perimeter/core/format.hpp"
#include "perimeter/sim/body_model.hpp"


namespace perimeter::sim {

void BodyModel::check_config(const config::SimulationConfig&) const {}

std::vector<VehicleTracking> BodyModel::tracking() const { return {}; }

std::string curve_not_finite_message(int id, const Vec3& q, double t) {
  const auto g = [](double v) { return format::general(v, 17); };  // core/format.hpp, as %.17g
  return "curve: not finite at robot " + std::to_string(id) + " (position " + g(q.x()) + ", " + g(q.y()) + ", " +
         g(q.z()) + ") at t = " + g(t) +
         " s: alpha1, phi or their gradients are undefined there (e.g. log or sqrt of a negative number, or an overflow)";
}

}  // namespace perimeter::sim
