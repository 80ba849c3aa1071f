// SPDX-License-Identifier: MIT
// The scenario's `spacing:` section (even spacing along Gamma, an addition
// beyond the paper: docs/spacing.md) and `failures:` (robots stopped
// mid-run), as plain data. No simulator is included here.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "perimeter/control/controller.hpp"
#include "perimeter/control/spacing.hpp"
#include "perimeter/curve/curve_sampling.hpp"

namespace perimeter::config {

/// `spacing:`. All defaults (enabled false, nothing else given): the
/// paper's controller, and nothing is written to a run folder's
/// scenario.yaml (run folders keep their bytes).
struct SpacingConfig {
  bool enabled = false;
  std::optional<double> nominal_speed;  ///< v_c [m/s]; default 0.75 v_max
  double gain = 0.5;                    ///< k [1/s] (control::spacing_speed)
  std::optional<double> min_speed;      ///< [m/s]; default v_c / 2
  std::optional<double> max_speed;      ///< [m/s]; default v_max
  double ring_timeout = 1.0;            ///< [s] a ring neighbour silent this long is dropped
  double compensation = 0.2;            ///< k_c [1/s] >= 0 (control::compensation_step); 0: off
  /// Where Gamma is traced for the arc length (the longest closed loop);
  /// empty: growing squares about the origin (as team.generate on_curve).
  std::optional<curve::SamplingBox> box;

  bool is_default() const noexcept {
    return !enabled && !nominal_speed && gain == 0.5 && !min_speed && !max_speed && ring_timeout == 1.0 && compensation == 0.2 &&
           !box;
  }

  /// The law's parameters with the defaults resolved against v_max.
  control::SpacingParams resolve(double v_max) const noexcept;

  /// Throws perimeter::InputError naming the field (`spacing.<name>`) and
  /// what was expected: every number finite; 0 < min_speed <= nominal_speed
  /// <= max_speed <= v_max; gain > 0 with gain dt < 1 (the discrete-time
  /// law's stability, docs/spacing.md); ring_timeout > dt (messages are one
  /// control period old); enabled with saturation normalize (which keeps
  /// |v| = v_max, so no speed can be set).
  void validate(const control::TeamParams& team, double dt) const;
};

/// What a failed robot does from its failure time on.
enum class FailureMode {
  stop,   ///< holds its position (a kinematic robot: v = 0; a quadrotor hovers), still sensed, silent
  leave,  ///< leaves the team (lands): no longer sensed, silent, in no team figure
};

/// "stop" or "leave".
inline const char* to_string(FailureMode m) noexcept { return m == FailureMode::leave ? "leave" : "stop"; }

/// One entry of `failures:`: robot `id` fails at the first control step with t >= at.
struct RobotFailure {
  int id = 0;
  double at = 0.0;  ///< [s] >= 0
  FailureMode mode = FailureMode::stop;
};

}  // namespace perimeter::config
