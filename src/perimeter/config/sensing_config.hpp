// SPDX-License-Identifier: MIT
// The scenario's `sensing:` section as plain data: what robot i detects of
// robot j (range R_i always; optional noise, dropout, delay and detection
// rate). No simulator is included here (the sensing layer is
// src/perimeter/sensing/, docs/sensing.md).
#pragma once

#include <cstdint>
#include <optional>
#include <string>

namespace perimeter::config {

/// The sensing layer's parameters. All defaults: exact detection, the
/// paper's assumption (every neighbour within R_i, its exact current
/// position, at every control step), and the simulators then take their
/// exact path (the same bytes as before the layer existed).
struct SensingConfig {
  std::string model = "gaussian";  ///< the measurement model (sensing/registry.cpp)
  double noise = 0.0;    ///< std dev of each coordinate of a reported position [m], >= 0
  double dropout = 0.0;  ///< probability that one detection is lost, [0, 1]
  /// [s], >= 0: a detection reports j's position as of t - delay, rounded
  /// to the nearest whole control step (delay_steps()).
  double delay = 0.0;
  /// [Hz], > 0: a robot refreshes its detections at this rate and holds the
  /// last ones in between; empty: at every control step.
  std::optional<double> rate;
  std::uint64_t seed = 1;  ///< the noise and dropout draws (default: simulation.seed)

  /// True when every field but the seed has its default: exact detection.
  bool is_default() const noexcept {
    return model == "gaussian" && noise == 0.0 && dropout == 0.0 && delay == 0.0 && !rate;
  }

  /// delay / control_dt rounded to the nearest integer (halves away from 0).
  std::int64_t delay_steps(double control_dt) const noexcept;

  /// Throws perimeter::InputError naming the field (`sensing.<name>`) and
  /// the expected range (the model's name is checked against the registry
  /// by whoever knows it: sensing::make_model, the scenario reader): noise not finite or < 0, dropout outside [0, 1],
  /// delay not finite, < 0 or more than kMaxDelaySteps control periods,
  /// rate not finite or not in (0, 1e6].
  void validate(double control_dt) const;

  static constexpr std::int64_t kMaxDelaySteps = 10000;
};

}  // namespace perimeter::config
