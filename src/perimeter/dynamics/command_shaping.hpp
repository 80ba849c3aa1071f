// SPDX-License-Identifier: MIT
#pragma once

#include "perimeter/core/types.hpp"
#include "perimeter/dynamics/se3_controller.hpp"

namespace perimeter::dynamics {

/// What eq. (8) remembers between two 50 Hz updates.
struct CommandShapingState {
  Vec3 q_prev{0, 0, 0};  ///< previous desired position q_{t-1} [m]
  Vec3 u_prev{0, 0, 0};  ///< previous velocity command u_{t-1} [m/s]
};

/// Start from position q0 [m] at rest (u_{t-1} = 0): the first update then
/// asks for the acceleration u_t / dt, as eq. (8) does.
inline CommandShapingState make_command_shaping_state(const Vec3& q0) noexcept {
  return CommandShapingState{q0, Vec3::Zero()};
}

/// eq. (8): turns the kinematic velocity command u_t [m/s] of Sec. 3 into the
/// desired flat outputs of the on-board controller and advances `state`:
///   q_d = q_{t-1} + u_t dt,  qdot_d = u_t,  qddot_d = (u_t - u_{t-1}) / dt,
///   psi_d = 0 (Omega_d = 0).
/// q_{t-1} is the previous *desired* position (the integrated command), not
/// a measurement. Precondition: dt > 0 finite (CommandShaper checks it).
DesiredState shape_command(CommandShapingState& state, const Vec3& u_t, double dt) noexcept;

struct CommandShapingParams {
  double dt = 0.02;  ///< command period [s]; Sec. 5.2 computes commands at 50 Hz

  /// Throws perimeter::InputError unless dt is finite and > 0.
  void validate() const;
};

/// eq. (8) with a validated, fixed period and its own state.
class CommandShaper {
 public:
  /// Throws perimeter::InputError for invalid params.
  CommandShaper(const CommandShapingParams& params, const Vec3& q0);

  /// One 50 Hz update (see shape_command()).
  DesiredState update(const Vec3& u_t) noexcept { return shape_command(state_, u_t, params_.dt); }

  void reset(const Vec3& q0) noexcept { state_ = make_command_shaping_state(q0); }
  const CommandShapingState& state() const noexcept { return state_; }
  const CommandShapingParams& params() const noexcept { return params_; }

 private:
  CommandShapingParams params_;
  CommandShapingState state_;
};

}  // namespace perimeter::dynamics
