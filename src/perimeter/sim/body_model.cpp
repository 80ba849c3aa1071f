// SPDX-License-Identifier: MIT
#include "perimeter/sim/body_model.hpp"

#include "perimeter/core/require.hpp"

namespace perimeter::sim {

void BodyModel::check_config(const config::SimulationConfig&) const {}

std::vector<VehicleTracking> BodyModel::tracking() const { return {}; }

std::string curve_not_finite_message(int id, const Vec3& q, double t) {
  return message("curve: not finite at robot ", id, " (position ", q.x(), ", ", q.y(), ", ", q.z(), ") at t = ", t,
                 " s: alpha1, phi or their gradients are undefined there (e.g. log or sqrt of a negative number, or an "
                 "overflow)");
}

}  // namespace perimeter::sim
