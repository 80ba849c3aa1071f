// SPDX-License-Identifier: MIT
#include "perimeter/config/spacing_config.hpp"

#include <cmath>

#include "perimeter/core/require.hpp"

namespace perimeter::config {

control::SpacingParams SpacingConfig::resolve(double v_max) const noexcept {
  control::SpacingParams p;
  p.nominal_speed = nominal_speed ? *nominal_speed : 0.75 * v_max;
  p.gain = gain;
  p.min_speed = min_speed ? *min_speed : 0.5 * p.nominal_speed;
  p.max_speed = max_speed ? *max_speed : v_max;
  p.ring_timeout = ring_timeout;
  p.compensation = compensation;
  return p;
}

void SpacingConfig::validate(const control::TeamParams& team, double dt) const {
  const double v_max = team.v_max;
  const control::SpacingParams p = resolve(v_max);
  const auto finite = [](const char* field, double v) {
    require(std::isfinite(v), "spacing.", field, ": expected a finite number, got ", v);
  };
  finite("nominal_speed", p.nominal_speed);
  finite("min_speed", p.min_speed);
  finite("max_speed", p.max_speed);
  finite("gain", p.gain);
  finite("ring_timeout", p.ring_timeout);
  finite("compensation", p.compensation);
  require(p.max_speed > 0.0 && p.max_speed <= v_max, "spacing.max_speed: expected a speed > 0 and <= control.v_max = ",
          v_max, " m/s, got ", p.max_speed);
  require(p.nominal_speed > 0.0 && p.nominal_speed <= p.max_speed,
          "spacing.nominal_speed: expected a speed > 0 and <= max_speed = ", p.max_speed, " m/s, got ", p.nominal_speed);
  require(p.min_speed > 0.0 && p.min_speed <= p.nominal_speed,
          "spacing.min_speed: expected a speed > 0 (circulation must not stop, Lemma 1) and <= nominal_speed = ",
          p.nominal_speed, " m/s, got ", p.min_speed);
  require(p.gain > 0.0 && p.gain * dt < 1.0, "spacing.gain: expected a gain > 0 [1/s] with gain * simulation.dt < 1 ",
          "(the discrete-time law's stability; dt = ", dt, " s), got ", p.gain);
  require(p.compensation >= 0.0 && p.compensation * dt < 1.0,
          "spacing.compensation: expected a rate >= 0 [1/s] (0: off) with compensation * simulation.dt < 1 (dt = ", dt,
          " s), got ", p.compensation);
  require(p.ring_timeout > dt, "spacing.ring_timeout: expected more than one control period (", dt,
          " s: the phases heard are one period old) [s], got ", p.ring_timeout);
  if (box) box->validate();
  require(!enabled || team.saturation != control::Saturation::normalize,
          "spacing.enabled: control.saturation normalize keeps |v| = v_max, so no circulation speed can be set; "
          "use clip or scaled");
}

}  // namespace perimeter::config
