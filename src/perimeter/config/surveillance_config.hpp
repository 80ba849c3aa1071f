// SPDX-License-Identifier: MIT
// The scenario's optional `surveillance:` section as plain data: how the
// idle (revisit) times of the perimeter are measured (metrics/surveillance.hpp,
// docs/run_folder.md "Surveillance"). Every field has a default; a default
// section is not written into a run folder's scenario.yaml.
#pragma once

#include <cstddef>
#include <optional>

namespace perimeter::config {

struct SurveillanceConfig {
  /// B: Gamma cut into this many bins of equal arc length, in [1, 10^7].
  std::size_t bins = kDefaultBins;
  /// d_w [m], > 0: a robot at most this far from Gamma is on watch; empty:
  /// the team's augmented radius r~ (Def. 2).
  std::optional<double> watch_distance;
  /// [s], >= 0: idle times counted from this time; empty: from convergence
  /// (summary.json's converged_time).
  std::optional<double> from;

  static constexpr std::size_t kDefaultBins = 200;
  static constexpr std::size_t kMaxBins = 10'000'000;

  bool is_default() const noexcept { return bins == kDefaultBins && !watch_distance && !from; }

  /// The watch distance used: watch_distance, or r~.
  double watch_distance_or(double augmented_radius) const noexcept {
    return watch_distance ? *watch_distance : augmented_radius;
  }

  /// Throws perimeter::InputError naming the field (`surveillance.<name>`)
  /// and the expected range: bins outside [1, 10^7], watch_distance not
  /// finite or <= 0, from not finite or < 0.
  void validate() const;
};

}  // namespace perimeter::config
