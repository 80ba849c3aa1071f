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

// position_at(k) gives q_j; sample_at(k) the curve values at q_j, asked only
// for detected neighbours (evaluating the curve is the expensive part).
template <class PositionAt, class SampleAt>
void Controller::compute_impl(const Vec3& q, const curve::CurveSample& own,
                              const RobotParams& self, std::size_t count,
                              PositionAt&& position_at, SampleAt&& sample_at, ControlOutput& out,
                              std::span<NeighbourReport> reports) const noexcept {
  const double d0 = 2.0 * team_.augmented_radius;  // 2 r~
  const double d1 = d0 + team_.epsilon;            // 2 r~ + eps
  const double R = self.sensing_radius;
  const double delta_den = R * R - d1_sq_;         // Def. 3 denominator
  const double star_den = d1_sq_ - d0_sq_;         // Def. 4 denominator (> 0: eps > 0)
  const double abs_a1 = std::abs(own.alpha1);
  const double abs_a2 = std::abs(own.alpha2);

  double xi_phi = 1.0, xi_lambda = 1.0, xi_rho = 1.0, theta = 1.0;
  int detected = 0;
  for (std::size_t k = 0; k < count; ++k) {
    const Vec3 diff = q - position_at(k);  // q_i - q_j
    const double dist = diff.norm();    // Delta_ij
    NeighbourReport rep;
    rep.distance = dist;
    if (dist <= R) {  // Def. 1: j in Theta_i
      rep.detected = true;
      ++detected;
      const auto& nb = sample_at(k);  // binds a temporary too (lifetime extended)
      const double dist_sq = dist * dist;
      // Def. 3. With R_i <= 2 r~ + eps the set {d1 <= Delta <= R_i} holds at
      // most Delta = R_i = d1, where the numerator is 0: delta = 0.
      rep.delta = (dist >= d1 && delta_den > 0.0) ? (dist_sq - d1_sq_) / delta_den : 0.0;
      // Def. 4
      if (dist > d1) {
        rep.delta_star = 1.0;
      } else if (dist >= d0) {
        rep.delta_star = (dist_sq - d0_sq_) / star_den;
      } else {
        rep.delta_star = 0.0;
      }
      // Def. 6 (READING-NOTES.md): j in Xi^i means j has priority over i.
      rep.priority_phi = abs_a1 > std::abs(nb.alpha1);
      rep.priority_lambda = abs_a2 > std::abs(nb.alpha2);
      const double lambda_ij = diff.dot(own.tangent);       // Def. 5: Lambda_ij
      const double lambda_ji = (-diff).dot(nb.tangent);     // Lambda_ji
      rep.priority_rho = lambda_ij < lambda_ji;
      const double abs_delta = std::abs(rep.delta);
      if (rep.priority_phi) xi_phi *= abs_delta;
      if (rep.priority_lambda) xi_lambda *= abs_delta;
      if (rep.priority_rho) xi_rho *= abs_delta;
      theta *= std::abs(rep.delta_star);
    }
    if (!reports.empty()) reports[k] = rep;
  }

  out.xi_phi = xi_phi;
  out.xi_lambda = xi_lambda;
  out.xi_rho = xi_rho;
  out.theta = theta;
  out.phi = xi_phi * theta;        // eq. (5)
  out.lambda = xi_lambda * theta;  // eq. (5)
  out.rho = xi_rho;                // eq. (5): the tangential term is never emergency-stopped
  out.alpha1 = own.alpha1;
  out.alpha2 = own.alpha2;
  out.detected = detected;
  out.u = vector_field(own, out.phi, out.lambda, out.rho);  // eq. (4)
  out.v = limit_velocity(out.u, team_.v_max, team_.saturation);
  if (theta < 1.0) {
    out.state = ModulationState::emergency;
  } else if (xi_phi < 1.0 || xi_lambda < 1.0 || xi_rho < 1.0) {
    out.state = ModulationState::yielding;
  } else {
    out.state = ModulationState::free;
  }
}

void Controller::compute(const Vec3& q, const RobotParams& self,
                         std::span<const Vec3> neighbours, ControlOutput& out,
                         std::span<NeighbourReport> reports) const noexcept {
  const curve::CurveSample own = curve_.evaluate(q);
  compute_impl(
      q, own, self, neighbours.size(), [&](std::size_t k) -> const Vec3& { return neighbours[k]; },
      [&](std::size_t k) { return sample(neighbours[k]); }, out, reports);
}

void Controller::compute(const Vec3& q, const curve::CurveSample& own, const RobotParams& self,
                         std::span<const NeighbourSample> neighbours, ControlOutput& out,
                         std::span<NeighbourReport> reports) const noexcept {
  compute_impl(
      q, own, self, neighbours.size(),
      [&](std::size_t k) -> const Vec3& { return neighbours[k].position; },
      [&](std::size_t k) -> const NeighbourSample& { return neighbours[k]; }, out, reports);
}

}  // namespace perimeter::control
