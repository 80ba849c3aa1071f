// SPDX-License-Identifier: MIT
#include "perimeter/dynamics/command_shaping.hpp"

#include <cmath>

#include "perimeter/core/require.hpp"

namespace perimeter::dynamics {

DesiredState shape_command(CommandShapingState& state, const Vec3& u_t, double dt) noexcept {
  DesiredState d;
  d.q_d = state.q_prev + u_t * dt;        // eq. (8)
  d.qdot_d = u_t;                         // eq. (8)
  d.qddot_d = (u_t - state.u_prev) / dt;  // eq. (8)
  d.psi_d = 0.0;
  d.Omega_d = Vec3::Zero();
  state.q_prev = d.q_d;
  state.u_prev = u_t;
  return d;
}

void CommandShapingParams::validate() const {
  require(std::isfinite(dt) && dt > 0.0, "CommandShapingParams.dt must be finite and > 0 (got ", dt, ")");
}

CommandShaper::CommandShaper(const CommandShapingParams& params, const Vec3& q0)
    : params_(params), state_(make_command_shaping_state(q0)) {
  params_.validate();
}

}  // namespace perimeter::dynamics
