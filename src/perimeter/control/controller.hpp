// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
#include <span>

#include "perimeter/core/types.hpp"
#include "perimeter/curve/curve.hpp"

namespace perimeter::control {

/// How the command is limited to v_max (Sec. 5.2; READING-NOTES.md).
enum class Saturation : std::uint8_t {
  clip,       ///< v = u * min(1, v_max / |u|)  (default)
  normalize,  ///< v = v_max u / |u|, the paper's formula, with u = 0 kept at 0
};

/// Parameters shared by the whole team.
struct TeamParams {
  double augmented_radius = 0.6;  ///< r~ [m], one value for the team (Def. 2)
  double epsilon = 0.1;           ///< eps [m], margin of Defs 3-4 (> 0)
  double v_max = 0.2;             ///< [m/s] velocity limit (Sec. 5.2)
  Saturation saturation = Saturation::clip;

  /// Throws perimeter::InputError naming the field when a value is not
  /// finite or not positive.
  void validate() const;
};

/// One robot's own parameters (heterogeneous teams: per robot).
struct RobotParams {
  double radius = 0.3;          ///< r_i [m] body radius
  double sensing_radius = 1.4;  ///< R_i [m] detection radius (Def. 1)
};

/// What robot i derives about a neighbour j from q_j and the curve (which
/// every robot knows): alpha1(q_j), alpha2(q_j) and t(q_j).
struct NeighbourSample {
  Vec3 position{0, 0, 0};
  double alpha1 = 0.0;
  double alpha2 = 0.0;
  Vec3 tangent{0, 0, 0};
};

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
  double alpha1 = 0.0;  ///< alpha1(q_i)
  double alpha2 = 0.0;  ///< alpha2(q_i)
  int detected = 0;     ///< |Theta_i|
  ModulationState state = ModulationState::free;

  bool finite() const noexcept;
};

/// f_{alpha_k}(b) of eq. (4): b when g.b >= 0, else b with its component
/// along g removed. g = grad(alpha_k^2); g = 0 gives b (no division).
Vec3 project_f(const Vec3& g, const Vec3& b) noexcept;

/// eq. (4): u = -phi f_{a2}(grad a1^2) - lambda f_{a1}(grad a2^2) + rho t.
Vec3 vector_field(const curve::CurveSample& s, double phi, double lambda, double rho) noexcept;

/// The velocity limit (Sec. 5.2).
Vec3 limit_velocity(const Vec3& u, double v_max, Saturation mode) noexcept;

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
  /// `reports`, when not empty, must have neighbours.size() entries.
  void compute(const Vec3& q, const RobotParams& self, std::span<const Vec3> neighbours,
               ControlOutput& out, std::span<NeighbourReport> reports = {}) const noexcept;

  /// From precomputed curve samples (a simulator evaluates the curve once
  /// per robot per step and shares it with the neighbours). Same result,
  /// bit for bit, as the overload above.
  void compute(const Vec3& q, const curve::CurveSample& own, const RobotParams& self,
               std::span<const NeighbourSample> neighbours, ControlOutput& out,
               std::span<NeighbourReport> reports = {}) const noexcept;

  NeighbourSample sample(const Vec3& q) const noexcept;

  const curve::Curve& curve() const noexcept { return curve_; }
  const TeamParams& team() const noexcept { return team_; }

 private:
  template <class PositionAt, class SampleAt>
  void compute_impl(const Vec3& q, const curve::CurveSample& own, const RobotParams& self,
                    std::size_t count, PositionAt&& position_at, SampleAt&& sample_at,
                    ControlOutput& out, std::span<NeighbourReport> reports) const noexcept;

  curve::Curve curve_;
  TeamParams team_;
  double d0_sq_;  ///< (2 r~)^2
  double d1_sq_;  ///< (2 r~ + eps)^2
};

}  // namespace perimeter::control
