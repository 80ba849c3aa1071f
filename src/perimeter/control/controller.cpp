// SPDX-License-Identifier: MIT
#include "perimeter/control/controller.hpp"

#include <cmath>

#include "perimeter/core/require.hpp"

namespace perimeter::control {

namespace {

void require_positive(double value, const char* field) {
  require(std::isfinite(value) && value > 0.0, field, ": expected a finite number > 0, got ", value);
}

}  // namespace

void TeamParams::validate() const {
  require_positive(augmented_radius, "team.augmented_radius");
  require_positive(epsilon, "team.epsilon");
  require_positive(v_max, "control.v_max");
  require(std::isfinite(priority_tolerance) && priority_tolerance >= 0.0,
          "team.priority_tolerance: expected a finite number >= 0 [m], got ", priority_tolerance);
}

// ControlOutput::finite, project_f, vector_field and limit_velocity are inline
// in controller.hpp (eq. (4), Sec. 5.2).

Controller::Controller(curve::Curve curve, const TeamParams& team)
    : curve_(std::move(curve)), team_(team) {
  team_.validate();
  const double d0 = 2.0 * team_.augmented_radius;
  const double d1 = d0 + team_.epsilon;
  d0_sq_ = d0 * d0;
  d1_sq_ = d1 * d1;
}

NeighbourSample Controller::sample(const Vec3& q, RobotId id) const noexcept {
  const curve::CurveSample s = curve_.evaluate(q);
  return NeighbourSample{q, s.alpha1, s.alpha2, s.tangent, id};
}

void Controller::compute(const Vec3& q, RobotId id, const RobotParams& self,
                         std::span<const Vec3> neighbours, std::span<const RobotId> neighbour_ids,
                         ControlOutput& out, std::span<NeighbourReport> reports,
                         double speed_factor) const noexcept {
  const curve::CurveSample own = curve_.evaluate(q);
  compute_with(
      q, own, id, self, neighbours.size(), [&](std::size_t k) -> const Vec3& { return neighbours[k]; },
      [&](std::size_t k) { return sample(neighbours[k], neighbour_ids[k]); }, out, reports, speed_factor);
}

void Controller::compute(const Vec3& q, const curve::CurveSample& own, RobotId id, const RobotParams& self,
                         std::span<const NeighbourSample> neighbours, ControlOutput& out,
                         std::span<NeighbourReport> reports, double speed_factor) const noexcept {
  compute_with(
      q, own, id, self, neighbours.size(),
      [&](std::size_t k) -> const Vec3& { return neighbours[k].position; },
      [&](std::size_t k) -> const NeighbourSample& { return neighbours[k]; }, out, reports, speed_factor);
}

}  // namespace perimeter::control
