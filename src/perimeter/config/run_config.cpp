// SPDX-License-Identifier: MIT
#include "perimeter/config/run_config.hpp"

#include <cmath>
#include <sstream>
#include <string>
#include <utility>

#include "perimeter/core/format.hpp"
#include "perimeter/core/error.hpp"

namespace perimeter::config {

namespace {

[[noreturn]] void fail(const std::string& field, const std::string& what) {
  throw InputError("pipeline." + field + ": " + what);
}

std::string num(double v) { return format::general(v, 12); }  // core/format.hpp

}  // namespace

std::size_t SimulationConfig::steps() const noexcept {
  const double ratio = duration / dt;
  return static_cast<std::size_t>(std::ceil(ratio - 1e-9 * ratio));
}

void PipelineConfig::validate() const {
  const std::pair<const char*, std::int64_t> rates[] = {{"physics_rate", physics_rate},
                                                        {"mocap_rate", mocap_rate},
                                                        {"control_rate", control_rate},
                                                        {"radio_rate", radio_rate}};
  for (const auto& [name, r] : rates) {
    if (r <= 0) fail(name, "expected a rate > 0 [Hz], got " + std::to_string(r));
  }
  if (physics_rate > 1'000'000) fail("physics_rate", "expected at most 1000000 Hz, got " + std::to_string(physics_rate));
  for (const auto& [name, r] : {rates[2], rates[3]}) {
    if (physics_rate % r != 0) {
      fail(name, "expected an integer divisor of pipeline.physics_rate = " + std::to_string(physics_rate) +
                     " Hz, got " + std::to_string(r) + " Hz");
    }
  }
  if (mocap_rate > physics_rate) {
    fail("mocap_rate", "expected at most pipeline.physics_rate = " + std::to_string(physics_rate) + " Hz, got " +
                           std::to_string(mocap_rate) + " Hz");
  }
  if (!std::isfinite(mocap_noise) || mocap_noise < 0.0) fail("mocap_noise", "expected a number >= 0 [m], got " + num(mocap_noise));
  for (const auto& [name, lat] : {std::pair<const char*, double>{"mocap_latency", mocap_latency},
                                  std::pair<const char*, double>{"radio_latency", radio_latency}}) {
    if (!std::isfinite(lat) || lat < 0.0 || lat > 10.0) fail(name, "expected a number from 0 to 10 [s], got " + num(lat));
    const double ticks = lat * static_cast<double>(physics_rate);
    if (std::abs(ticks - std::round(ticks)) > 1e-6) {
      fail(name, "expected a multiple of the physics period 1 / physics_rate = " + num(physics_dt()) + " s, got " +
                     num(lat) + " s");
    }
  }
  if (!std::isfinite(radio_loss) || radio_loss < 0.0 || radio_loss >= 1.0) {
    fail("radio_loss", "expected a probability in [0, 1), got " + num(radio_loss));
  }
  if (acceleration_limit && !(std::isfinite(*acceleration_limit) && *acceleration_limit > 0.0)) {
    fail("acceleration_limit", "expected a number > 0 [m/s^2], got " + num(*acceleration_limit));
  }
  if (velocity_filter && !(std::isfinite(*velocity_filter) && *velocity_filter > 0.0)) {
    fail("velocity_filter", "expected a time constant > 0 [s], got " + num(*velocity_filter));
  }
}

}  // namespace perimeter::config
