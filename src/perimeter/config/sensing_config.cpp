// SPDX-License-Identifier: MIT
#include "perimeter/config/sensing_config.hpp"

#include <cmath>
#include <sstream>

#include "perimeter/core/error.hpp"

namespace perimeter::config {

namespace {

[[noreturn]] void fail(const std::string& field, const std::string& what) {
  throw InputError("sensing." + field + ": " + what);
}

std::string num(double v) {
  std::ostringstream os;
  os.precision(12);
  os << v;
  return os.str();
}

}  // namespace

std::int64_t SensingConfig::delay_steps(double control_dt) const noexcept {
  return static_cast<std::int64_t>(std::llround(delay / control_dt));
}

void SensingConfig::validate(double control_dt) const {
  if (!(std::isfinite(noise) && noise >= 0.0)) fail("noise", "expected a finite std dev >= 0 [m], got " + num(noise));
  if (!(dropout >= 0.0 && dropout <= 1.0)) fail("dropout", "expected a probability from 0 to 1, got " + num(dropout));
  if (!(std::isfinite(delay) && delay >= 0.0)) fail("delay", "expected a finite delay >= 0 [s], got " + num(delay));
  if (!(delay / control_dt <= static_cast<double>(kMaxDelaySteps))) {
    fail("delay", "expected at most " + std::to_string(kMaxDelaySteps) + " control periods (" +
                      num(static_cast<double>(kMaxDelaySteps) * control_dt) + " s), got " + num(delay) + " s");
  }
  if (rate && !(std::isfinite(*rate) && *rate > 0.0 && *rate <= 1e6)) {
    fail("rate", "expected a rate > 0 and at most 1e6 [Hz], got " + num(*rate));
  }
}

}  // namespace perimeter::config
