// SPDX-License-Identifier: MIT
#include "perimeter/control/controller.hpp"

#include <cmath>
#include <sstream>

#include "perimeter/core/error.hpp"

namespace perimeter::control {

namespace {

void require_positive(double value, const char* field) {
  if (!std::isfinite(value) || !(value > 0.0)) {
    std::ostringstream os;
    os.precision(17);
    os << field << ": expected a finite number > 0, got " << value;
    throw InputError(os.str());
  }
}

}  // namespace

void TeamParams::validate() const {
  require_positive(augmented_radius, "team.augmented_radius");
  require_positive(epsilon, "team.epsilon");
  require_positive(v_max, "control.v_max");
}

bool ControlOutput::finite() const noexcept {
  return u.allFinite() && v.allFinite() && std::isfinite(phi) && std::isfinite(lambda) &&
         std::isfinite(rho) && std::isfinite(alpha1) && std::isfinite(alpha2);
}

// f_{alpha_k}(b), eq. (4): the orthogonal projection of b onto the null space
// of g^T when g and b compete (g.b < 0).
Vec3 project_f(const Vec3& g, const Vec3& b) noexcept {
  const double gb = g.dot(b);
  if (gb >= 0.0) return b;
  const double gg = g.dot(g);
  if (!(gg > 0.0)) return b;  // unreachable for finite g (g.b < 0 needs g != 0)
  return b - (gb / gg) * g;
}

// eq. (4)
Vec3 vector_field(const curve::CurveSample& s, double phi, double lambda, double rho) noexcept {
  const Vec3 grad_a1_sq = (2.0 * s.alpha1) * s.grad_alpha1;  // grad(alpha1^2)
  const Vec3 grad_a2_sq = (2.0 * s.alpha2) * s.grad_alpha2;  // grad(alpha2^2)
  return -phi * project_f(grad_a2_sq, grad_a1_sq) - lambda * project_f(grad_a1_sq, grad_a2_sq) +
         rho * s.tangent;
}

// Sec. 5.2 and READING-NOTES.md.
Vec3 limit_velocity(const Vec3& u, double v_max, Saturation mode) noexcept {
  const double n = u.norm();
  switch (mode) {
    case Saturation::normalize:
      return n > 0.0 ? Vec3(u * (v_max / n)) : Vec3(0.0, 0.0, 0.0);
    case Saturation::clip:
    default:
      return n > v_max ? Vec3(u * (v_max / n)) : u;
  }
}

Controller::Controller(curve::Curve curve, const TeamParams& team)
    : curve_(std::move(curve)), team_(team) {
  team_.validate();
  const double d0 = 2.0 * team_.augmented_radius;
  const double d1 = d0 + team_.epsilon;
  d0_sq_ = d0 * d0;
  d1_sq_ = d1 * d1;
}

NeighbourSample Controller::sample(const Vec3& q) const noexcept {
  const curve::CurveSample s = curve_.evaluate(q);
  return NeighbourSample{q, s.alpha1, s.alpha2, s.tangent};
}

void Controller::compute(const Vec3& q, const RobotParams& self,
                         std::span<const Vec3> neighbours, ControlOutput& out,
                         std::span<NeighbourReport> reports) const noexcept {
  const curve::CurveSample own = curve_.evaluate(q);
  compute_with(
      q, own, self, neighbours.size(), [&](std::size_t k) -> const Vec3& { return neighbours[k]; },
      [&](std::size_t k) { return sample(neighbours[k]); }, out, reports);
}

void Controller::compute(const Vec3& q, const curve::CurveSample& own, const RobotParams& self,
                         std::span<const NeighbourSample> neighbours, ControlOutput& out,
                         std::span<NeighbourReport> reports) const noexcept {
  compute_with(
      q, own, self, neighbours.size(),
      [&](std::size_t k) -> const Vec3& { return neighbours[k].position; },
      [&](std::size_t k) -> const NeighbourSample& { return neighbours[k]; }, out, reports);
}

}  // namespace perimeter::control
