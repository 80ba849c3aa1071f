// SPDX-License-Identifier: MIT
#pragma once
// `perimeter plot`'s work, shared with `perimeter run --plot`.

#include <cstddef>
#include <string>
#include <vector>

namespace perimeter::cli {

struct PlotRequest {
  std::string run_dir;
  /// Further runs: their metrics overlaid on the first's in compare_W,
  /// compare_min_distance and compare_sum_speed (out_dir required).
  std::vector<std::string> more_runs;
  /// Where the figures go (default: run_dir).
  std::string out_dir;
  std::vector<std::string> formats{"png"};  ///< png, svg, pdf
  bool log_w = false;                       ///< W(t) on a log axis
  std::size_t max_frames = 1500;
  bool quiet = false;
};

/// Draws the figures of a run folder; throws perimeter::InputError (exit 2)
/// for a bad folder. Returns 0, or 1 when the plotting script failed (its
/// error is on stderr).
int plot_run(const PlotRequest& request);

}  // namespace perimeter::cli
