// SPDX-License-Identifier: MIT
#pragma once

#include <bit>
#include <cmath>
#include <cstdint>
#include <span>
#include <string_view>

#include "perimeter/core/types.hpp"
#include "perimeter/curve/curve.hpp"

namespace perimeter::control {

/// How the command is limited to v_max (Sec. 5.2; READING-NOTES.md,
/// docs/saturation.md).
enum class Saturation : std::uint8_t {
  clip,       ///< v = u * min(1, v_max / |u|)  (default)
  normalize,  ///< v = v_max u / |u|, the paper's formula, with u = 0 kept at 0
  scaled,     ///< v = v_max u / max(|u|, |u_free|): normalize for a free robot, slowed by the modulation
};

/// "clip", "normalize" or "scaled" (the scenario's `control.saturation`).
inline const char* to_string(Saturation s) noexcept {
  switch (s) {
    case Saturation::normalize: return "normalize";
    case Saturation::scaled: return "scaled";
    case Saturation::clip:
    default: return "clip";
  }
}

/// The mode named `name`, or false when there is none.
inline bool parse_saturation(const std::string_view name, Saturation& out) noexcept {
  for (const Saturation s : {Saturation::clip, Saturation::normalize, Saturation::scaled}) {
    if (name == to_string(s)) {
      out = s;
      return true;
    }
  }
  return false;
}

/// Parameters shared by the whole team.
struct TeamParams {
  double augmented_radius = 0.6;  ///< r~ [m], one value for the team (Def. 2)
  double epsilon = 0.1;           ///< eps [m], margin of Defs 3-4 (> 0)
  double v_max = 0.2;             ///< [m/s] velocity limit (Sec. 5.2)
  Saturation saturation = Saturation::clip;
  /// [m] Def. 6's tie band for Xi_rho (an addition beyond the paper,
  /// docs/priority.md): when |Lambda_ij - Lambda_ji| <= priority_tolerance
  /// (|t(q_i)| + |t(q_j)|) / 2 (the two robots' offset along the
  /// circulation differs by at most about this length), the robot with the
  /// lower id has priority. 0 (default): only exact ties are decided by id,
  /// and every other decision is the paper's.
  double priority_tolerance = 0.0;

  /// Throws perimeter::InputError naming the field when a value is not
  /// finite or not positive (priority_tolerance: not finite or negative).
  void validate() const;
};

/// One robot's own parameters (heterogeneous teams: per robot).
struct RobotParams {
  double radius = 0.3;          ///< r_i [m] body radius
  double sensing_radius = 1.4;  ///< R_i [m] detection radius (Def. 1)
};

/// A robot's id: it breaks Def. 6's exact ties (the lower id has priority).
using RobotId = int;

/// What robot i derives about a neighbour j from q_j and the curve (which
/// every robot knows): alpha1(q_j), alpha2(q_j) and t(q_j); and j's id
/// (what a robot detects of a neighbour: where it is and who it is).
struct NeighbourSample {
  Vec3 position{0, 0, 0};
  double alpha1 = 0.0;
  double alpha2 = 0.0;
  Vec3 tangent{0, 0, 0};
  RobotId id = 0;
};

/// Def. 6 with a total order (docs/priority.md): does j have priority over
/// i (j in Xi^i, i yields to j)? `own` and `other` are i's and j's values of
/// the compared quantity, larger meaning "i yields" (|alpha1|, |alpha2|, or
/// Lambda_ji against Lambda_ij), `band` >= 0 the tie band. Outside the band
/// the paper's strict comparison decides; inside it (an exact tie when
/// band = 0) the lower id has priority. For every pair with distinct ids
/// exactly one of yields(a, b, band, i, j) and yields(b, a, band, j, i) is
/// true, because a - b = -(b - a) exactly in IEEE arithmetic.
inline bool yields(double own, double other, double band, RobotId self_id, RobotId other_id) noexcept {
  const double gap = own - other;
  return gap > band || (!(gap < -band) && other_id < self_id);
}

/// Per-neighbour detail of one control step, for debugging and plots.
struct NeighbourReport {
  bool detected = false;         ///< j in Theta_i (Def. 1)
  bool priority_phi = false;     ///< j in Xi_phi^i: i yields to j (Def. 6)
  bool priority_lambda = false;  ///< j in Xi_lambda^i
  bool priority_rho = false;     ///< j in Xi_rho^i
  double distance = 0.0;         ///< Delta_ij [m]
  double delta = 0.0;            ///< collision distance delta_ij (Def. 3)
  double delta_star = 1.0;       ///< emergency stop delta*_ij (Def. 4)
};

/// The robot's mode, for display: emergency stop dominates yielding.
enum class ModulationState : std::uint8_t {
  free,       ///< phi = lambda = rho = 1
  yielding,   ///< some xi < 1: a neighbour with priority is near
  emergency,  ///< theta < 1: a neighbour is inside 2 r~ + eps (Def. 4)
};

/// Result of one control step for one robot.
struct ControlOutput {
  Vec3 u{0, 0, 0};  ///< eq. (4) before the velocity limit [m/s]
  Vec3 v{0, 0, 0};  ///< limited command sent to the robot [m/s]
  double phi = 1.0;     ///< eq. (5): xi_phi * theta
  double lambda = 1.0;  ///< eq. (5): xi_lambda * theta
  double rho = 1.0;     ///< eq. (5): xi_rho
  double xi_phi = 1.0;
  double xi_lambda = 1.0;
  double xi_rho = 1.0;
  double theta = 1.0;   ///< product of |delta*_ij| over Theta_i
  /// kappa_i > 0, the factor on the robot's command (even spacing,
  /// control/spacing.hpp, beyond the paper): v = sat(kappa u) (clip) or
  /// kappa sat(u) (scaled); 1 without spacing (the paper's command).
  double speed_factor = 1.0;
  double speed = 0.0;   ///< |v| [m/s], exact (limited_speed): the team's sum of speeds (Fig. 8c)
  double alpha1 = 0.0;  ///< alpha1(q_i)
  double alpha2 = 0.0;  ///< alpha2(q_i)
  int detected = 0;     ///< |Theta_i|
  ModulationState state = ModulationState::free;

  bool finite() const noexcept {
    return u.allFinite() && v.allFinite() && std::isfinite(speed) && std::isfinite(phi) && std::isfinite(lambda) &&
           std::isfinite(rho) && std::isfinite(alpha1) && std::isfinite(alpha2);
  }
};

/// c ? a : b on the bits, without a branch (both values are already
/// computed; a mispredicted branch costs more than the select).
inline double select(bool c, double a, double b) noexcept {
  const std::uint64_t m = std::uint64_t{0} - static_cast<std::uint64_t>(c);
  return std::bit_cast<double>((std::bit_cast<std::uint64_t>(a) & m) | (std::bit_cast<std::uint64_t>(b) & ~m));
}

/// f_{alpha_k}(b) of eq. (4): b when g.b >= 0, else b with its component
/// along g removed. g = grad(alpha_k^2); g = 0 gives b (no division).
/// Inline (defined here) so that the engine's inner loop inlines it.
inline Vec3 project_f(const Vec3& g, const Vec3& b) noexcept {
  const double gb = g.dot(b);
  if (gb >= 0.0) return b;
  const double gg = g.dot(g);
  if (!(gg > 0.0)) return b;  // unreachable for finite g (g.b < 0 needs g != 0)
  return b - (gb / gg) * g;
}

/// eq. (4): u = -phi f_{a2}(grad a1^2) - lambda f_{a1}(grad a2^2) + rho t.
inline Vec3 vector_field(const curve::CurveSample& s, double phi, double lambda, double rho) noexcept {
  const Vec3 grad_a1_sq = (2.0 * s.alpha1) * s.grad_alpha1;  // grad(alpha1^2)
  const Vec3 grad_a2_sq = (2.0 * s.alpha2) * s.grad_alpha2;  // grad(alpha2^2)
  return -phi * project_f(grad_a2_sq, grad_a1_sq) - lambda * project_f(grad_a1_sq, grad_a2_sq) +
         rho * s.tangent;  // eq. (4)
}

/// The velocity limit (Sec. 5.2 and READING-NOTES.md), given n = |u| and,
/// for `scaled`, n_free = |u_free|, the norm of eq. (4) with phi = lambda =
/// rho = 1 (the robot's command if it detected no neighbour).
/// scaled (docs/saturation.md, beyond the paper): v = v_max u / max(n, n_free),
/// so a free robot moves exactly as under `normalize` (u = u_free) and a
/// modulated one keeps the slowdown of eq. (5) that `normalize` undoes; |v| <= v_max.
inline Vec3 limit_velocity(const Vec3& u, double n, double n_free, double v_max, Saturation mode) noexcept {
  switch (mode) {
    case Saturation::normalize:
      return n > 0.0 ? Vec3(u * (v_max / n)) : Vec3(0.0, 0.0, 0.0);
    case Saturation::scaled: {
      const double m = n > n_free ? n : n_free;
      return m > 0.0 ? Vec3(u * (v_max / m)) : Vec3(0.0, 0.0, 0.0);
    }
    case Saturation::clip:
    default:
      return n > v_max ? Vec3(u * (v_max / n)) : u;
  }
}

/// The velocity limit (Sec. 5.2) for clip and normalize (scaled needs u_free:
/// the overload above).
inline Vec3 limit_velocity(const Vec3& u, double v_max, Saturation mode) noexcept {
  const double n = u.norm();
  return limit_velocity(u, n, n, v_max, mode);
}

/// |v| of the limited command, exactly (no rounding of |u (v_max / n)|):
/// min(n, v_max) for clip, v_max (0 for u = 0) for normalize,
/// v_max n / max(n, n_free) for scaled; n = |u|.
inline double limited_speed(double n, double n_free, double v_max, Saturation mode) noexcept {
  switch (mode) {
    case Saturation::normalize:
      return n > 0.0 ? v_max : 0.0;
    case Saturation::scaled: {
      const double m = n > n_free ? n : n_free;
      return m > 0.0 ? (n == m ? v_max : n * (v_max / m)) : 0.0;
    }
    case Saturation::clip:
    default:
      return n > v_max ? v_max : n;
  }
}

/// The decentralized controller of Sec. 3: robot i's command from its own
/// position and parameters and the positions of the neighbours it detects.
///
/// Neighbours farther than R_i are ignored (Def. 1), so the caller may pass
/// any superset of Theta_i. The order of the neighbours changes only the
/// rounding of the products in eq. (5); pass them in a fixed order (e.g.
/// by id) for bit-reproducible results.
///
/// compute() is const noexcept, allocation-free and thread-safe. Non-finite
/// curve values propagate to the output (ControlOutput::finite()); the
/// caller reports them.
class Controller {
 public:
  /// Throws perimeter::InputError for invalid team parameters.
  Controller(curve::Curve curve, const TeamParams& team);

  /// From positions only: evaluates the curve at q_i and at each neighbour.
  /// `id` is robot i's id, `neighbour_ids[k]` the id of neighbours[k]
  /// (the same size; ids distinct: they break Def. 6's ties).
  /// `reports`, when not empty, must have neighbours.size() entries.
  /// `speed_factor` is kappa_i > 0 (even spacing, control/spacing.hpp):
  /// u stays eq. (4) with eq. (5)'s modulation; the command is
  /// v = sat(kappa u) for clip and kappa sat(u) for scaled (normalize ignores
  /// it). 1 (default) is the paper's command, bit for bit.
  void compute(const Vec3& q, RobotId id, const RobotParams& self, std::span<const Vec3> neighbours,
               std::span<const RobotId> neighbour_ids, ControlOutput& out,
               std::span<NeighbourReport> reports = {}, double speed_factor = 1.0) const noexcept;

  /// From precomputed curve samples (a simulator evaluates the curve once
  /// per robot per step and shares it with the neighbours). Same result,
  /// bit for bit, as the overload above.
  void compute(const Vec3& q, const curve::CurveSample& own, RobotId id, const RobotParams& self,
               std::span<const NeighbourSample> neighbours, ControlOutput& out,
               std::span<NeighbourReport> reports = {}, double speed_factor = 1.0) const noexcept;

  /// What a robot derives about a neighbour with id `id` at q.
  NeighbourSample sample(const Vec3& q, RobotId id) const noexcept;

  /// The core of both overloads, for callers with their own neighbour
  /// storage: position_at(k) gives q_j (k < count) and sample_at(k) what i
  /// derives about j, its id included (called only for detected neighbours: Def. 1's test
  /// stays a branch, since evaluating a neighbour that is not detected costs
  /// more than a mispredicted branch, measured in a dense cloud).
  template <class PositionAt, class SampleAt>
  void compute_with(const Vec3& q, const curve::CurveSample& own, RobotId id, const RobotParams& self,
                    std::size_t count, PositionAt&& position_at, SampleAt&& sample_at,
                    ControlOutput& out, std::span<NeighbourReport> reports = {},
                    double speed_factor = 1.0) const noexcept;

  const curve::Curve& curve() const noexcept { return curve_; }
  const TeamParams& team() const noexcept { return team_; }

 private:
  curve::Curve curve_;
  TeamParams team_;
  double d0_sq_;  ///< (2 r~)^2
  double d1_sq_;  ///< (2 r~ + eps)^2
};

// ---- implementation of the template ----

// position_at(k) gives q_j; sample_at(k) the curve values at q_j, asked only
// for detected neighbours (evaluating the curve is the expensive part).
template <class PositionAt, class SampleAt>
inline void Controller::compute_with(const Vec3& q, const curve::CurveSample& own, RobotId id,
                              const RobotParams& self, std::size_t count,
                              PositionAt&& position_at, SampleAt&& sample_at, ControlOutput& out,
                              std::span<NeighbourReport> reports, double speed_factor) const noexcept {
  const double d0 = 2.0 * team_.augmented_radius;  // 2 r~
  const double d1 = d0 + team_.epsilon;            // 2 r~ + eps
  const double R = self.sensing_radius;
  const double delta_den = R * R - d1_sq_;         // Def. 3 denominator
  const double star_den = d1_sq_ - d0_sq_;         // Def. 4 denominator (> 0: eps > 0)
  const double abs_a1 = std::abs(own.alpha1);
  const double abs_a2 = std::abs(own.alpha2);
  const double tol = team_.priority_tolerance;  // Def. 6's tie band (0: exact ties only)
  const double own_t = tol > 0.0 ? own.tangent.norm() : 0.0;

  double xi_phi = 1.0, xi_lambda = 1.0, xi_rho = 1.0, theta = 1.0;
  int detected = 0;
  for (std::size_t k = 0; k < count; ++k) {
    const Vec3 diff = q - position_at(k);  // q_i - q_j
    const double dist = diff.norm();       // Delta_ij
    const bool in = dist <= R;             // Def. 1: j in Theta_i
    NeighbourReport rep;
    rep.distance = dist;
    if (in) {
      rep.detected = true;
      ++detected;
      const auto& nb = sample_at(k);  // binds a temporary too (lifetime extended)
      const double dist_sq = dist * dist;
      // The cases below are selected without branches (select() picks one of
      // two values computed anyway): in a crowd they are data-dependent coin
      // flips. Def. 3. With R_i <= 2 r~ + eps the set {d1 <= Delta <= R_i}
      // holds at most Delta = R_i = d1, where the numerator is 0: delta = 0.
      rep.delta = select(dist >= d1 && delta_den > 0.0, (dist_sq - d1_sq_) / delta_den, 0.0);
      // Def. 4: 1 beyond d1, 0 inside d0, the ramp between.
      rep.delta_star = select(dist > d1, 1.0, select(dist >= d0, (dist_sq - d0_sq_) / star_den, 0.0));
      // Def. 6 (READING-NOTES.md): j in Xi^i means j has priority over i.
      // A total order (docs/priority.md, beyond the paper): on a tie the
      // lower id has priority, so of any pair exactly one robot yields.
      rep.priority_phi = yields(abs_a1, std::abs(nb.alpha1), 0.0, id, nb.id);
      rep.priority_lambda = yields(abs_a2, std::abs(nb.alpha2), 0.0, id, nb.id);
      const double lambda_ij = diff.dot(own.tangent);    // Def. 5: Lambda_ij
      const double lambda_ji = (-diff).dot(nb.tangent);  // Lambda_ji
      // j ahead (Lambda_ij < Lambda_ji): j has priority. The band scales
      // with |t| so that it is a length along the circulation; |t_i| + |t_j|
      // is the same sum (same bits) for both robots of the pair.
      const double band = tol > 0.0 ? tol * (0.5 * (own_t + nb.tangent.norm())) : 0.0;
      rep.priority_rho = yields(lambda_ji, lambda_ij, band, id, nb.id);
      // eq. (5)'s products over Theta_i; a factor 1 (no priority) leaves a
      // product's bits as they are.
      const double abs_delta = std::abs(rep.delta);
      xi_phi *= select(rep.priority_phi, abs_delta, 1.0);
      xi_lambda *= select(rep.priority_lambda, abs_delta, 1.0);
      xi_rho *= select(rep.priority_rho, abs_delta, 1.0);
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
  out.speed_factor = speed_factor;
  out.u = vector_field(own, out.phi, out.lambda, out.rho);  // eq. (4)
  const double u_norm = out.u.norm();
  // scaled: |u_free|, eq. (4) with no modulation (only that mode needs it).
  const double free_norm =
      team_.saturation == Saturation::scaled ? vector_field(own, 1.0, 1.0, 1.0).norm() : u_norm;
  if (speed_factor == 1.0) {  // the paper's command
    out.v = limit_velocity(out.u, u_norm, free_norm, team_.v_max, team_.saturation);  // Sec. 5.2
    out.speed = limited_speed(u_norm, free_norm, team_.v_max, team_.saturation);
  } else if (team_.saturation == Saturation::scaled) {  // spacing: kappa sat(u), |v| <= kappa v_max
    out.v = speed_factor * limit_velocity(out.u, u_norm, free_norm, team_.v_max, team_.saturation);
    out.speed = speed_factor * limited_speed(u_norm, free_norm, team_.v_max, team_.saturation);
  } else {  // spacing: sat(kappa u), the direction of u kept (docs/spacing.md)
    const double n = speed_factor * u_norm;
    out.v = limit_velocity(Vec3(speed_factor * out.u), n, n, team_.v_max, team_.saturation);  // Sec. 5.2
    out.speed = limited_speed(n, n, team_.v_max, team_.saturation);
  }
  if (theta < 1.0) {
    out.state = ModulationState::emergency;
  } else if (xi_phi < 1.0 || xi_lambda < 1.0 || xi_rho < 1.0) {
    out.state = ModulationState::yielding;
  } else {
    out.state = ModulationState::free;
  }
}

}  // namespace perimeter::control
