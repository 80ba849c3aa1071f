// SPDX-License-Identifier: MIT
// How much a run folder will hold, before the run writes it (issue 18: a
// 10^4-robot scenario wrote 2.1 GB of CSV by default without a word).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "perimeter/io/trajectory_bin.hpp"

namespace perimeter::io {

/// Expected bytes of a `perimeter run` folder's per-step files.
struct OutputEstimate {
  std::uint64_t logged_steps = 0;  ///< states logged: 0, K, 2K, ... and the last
  double trajectory = 0.0;         ///< trajectory.csv / .bin [bytes] (0 for none)
  double modulation_state = 0.0;   ///< modulation_state.csv [bytes]
  double vehicle_state = 0.0;      ///< vehicle_state.csv [bytes] (quadrotor runs)
  double metrics = 0.0;            ///< metrics.csv [bytes]
  double total() const noexcept { return trajectory + modulation_state + vehicle_state + metrics; }
};

/// The estimate for `robots` robots over `steps` control steps logged every
/// `log_every` (>= 1). Binary trajectories are exact (16 + 88 n bytes a
/// frame, trajectory_bin.hpp); CSV rows are counted at 200 bytes (the
/// default run's measure: 192 bytes a row of 13 shortest-form numbers),
/// modulation_state rows at 16 bytes, metrics rows at 80 bytes, and with
/// `vehicle_state` (a quadrotor run) vehicle_state.csv rows at 380 bytes (20
/// shortest-form numbers; fig8_quadrotor.yaml's rows average 330-360).
OutputEstimate estimate_run_output(std::size_t robots, std::uint64_t steps, std::size_t log_every,
                                   TrajectoryFormat format, bool vehicle_state = false) noexcept;

/// "2.1 GB", "42 MB", "900 kB" (decimal units, two significant digits at most).
std::string human_bytes(double bytes);

/// Parses a size limit: a number with an optional K, M, G or T suffix
/// (decimal: 1G = 10^9 bytes; a B after it allowed: "500MB"), or "none"
/// (no limit, returned as +inf). Throws perimeter::InputError naming
/// `option` for anything else (negative, NaN, an unknown suffix).
double parse_byte_size(const std::string& text, const std::string& option);

/// How the options that change a run's output size are spelled where the
/// limit is applied: the CLI's flags (the defaults) or perimeter.run's
/// keyword arguments.
struct OutputOptionSpelling {
  std::string binary = "--trajectory binary";
  std::string log_every = "--log-every ";  ///< followed by K
  std::string none = "--trajectory none";
  std::string limit = "--max-output";
  std::string no_limit = "none";
};

/// Refuses, before anything is written, a run folder expected to be larger
/// than `limit` bytes: throws perimeter::InputError "WHO: SOURCE would write
/// about X (N logged steps x M robots), more than LIMIT LIMIT_TEXT; choose
/// <what fits: the binary trajectory, the smallest stride of 1, 2, 5 x 10^j
/// times the current one, no trajectory>, or raise LIMIT (NO_LIMIT: no
/// limit)". Returns the estimate otherwise.
OutputEstimate check_output_limit(const std::string& who, const std::string& source, std::size_t robots,
                                  std::uint64_t steps, std::size_t log_every, TrajectoryFormat format, double limit,
                                  const std::string& limit_text, const OutputOptionSpelling& spelling = {},
                                  bool vehicle_state = false);

}  // namespace perimeter::io
