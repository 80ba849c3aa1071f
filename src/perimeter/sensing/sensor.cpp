// SPDX-License-Identifier: MIT
#include "perimeter/sensing/sensor.hpp"

#include <cmath>

#include "perimeter/sensing/registry.hpp"

namespace perimeter::sensing {

Sensor::Sensor(const config::SensingConfig& config, double control_dt, std::size_t robots) {
  config.validate(control_dt);
  if (config.is_default()) return;  // exact detection: inactive
  model_ = make_model(config);
  n_ = robots;
  dt_ = control_dt;
  rate_ = config.rate;
  delay_ = config.delay_steps(control_dt);
  history_.assign((static_cast<std::size_t>(delay_) + 1) * n_, Vec3::Zero());
  held_.resize(n_);
}

bool Sensor::refreshes_at(std::int64_t k) const noexcept {
  if (!rate_ || k <= 0) return true;
  // Refresh k when floor(k dt rate) advances; 1e-9 absorbs the rounding of
  // k dt rate at whole numbers (25 Hz at dt = 0.02 s: every second step).
  const double per_step = dt_ * *rate_;
  const double now = std::floor(static_cast<double>(k) * per_step + 1e-9);
  const double before = std::floor(static_cast<double>(k - 1) * per_step + 1e-9);
  return now != before;
}

}  // namespace perimeter::sensing
