// SPDX-License-Identifier: MIT
#include "perimeter/io/output_estimate.hpp"

#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>

#include "perimeter/core/error.hpp"

namespace perimeter::io {

OutputEstimate estimate_run_output(std::size_t robots, std::uint64_t steps, std::size_t log_every,
                                   TrajectoryFormat format, bool vehicle_state) noexcept {
  OutputEstimate e;
  const std::uint64_t k = log_every == 0 ? 1 : log_every;
  e.logged_steps = steps / k + 1 + (steps % k != 0 ? 1 : 0);  // 0, K, 2K, ... and the last step
  const double frames = static_cast<double>(e.logged_steps), n = static_cast<double>(robots);
  switch (format) {
    case TrajectoryFormat::csv: e.trajectory = frames * n * 200.0; break;
    case TrajectoryFormat::binary:
      e.trajectory = static_cast<double>(trajectory_header_size(robots)) +
                     frames * static_cast<double>(trajectory_frame_size(robots));
      break;
    case TrajectoryFormat::none: break;
  }
  if (format != TrajectoryFormat::none) e.modulation_state = frames * n * 16.0;
  if (format != TrajectoryFormat::none && vehicle_state) e.vehicle_state = frames * n * 380.0;
  e.metrics = frames * 80.0;
  return e;
}

std::string human_bytes(double bytes) {
  static const char* units[] = {"B", "kB", "MB", "GB", "TB", "PB"};
  int u = 0;
  while (bytes >= 1000.0 && u < 5) {
    bytes /= 1000.0;
    ++u;
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, bytes < 10.0 && u > 0 ? "%.1f %s" : "%.0f %s", bytes, units[u]);
  return buf;
}

double parse_byte_size(const std::string& text, const std::string& option) {
  if (text == "none") return std::numeric_limits<double>::infinity();
  const auto bad = [&] {
    throw InputError(option + " '" + text +
                     "': expected a size in bytes with an optional K, M, G or T suffix (decimal: 1G = 10^9 bytes), "
                     "or none");
  };
  double v = 0.0;
  const char* end = text.data() + text.size();
  const auto r = std::from_chars(text.data(), end, v);
  if (text.empty() || r.ec != std::errc() || !std::isfinite(v) || v < 0.0) bad();
  std::string suffix(r.ptr, end);
  if (!suffix.empty() && (suffix.back() == 'B' || suffix.back() == 'b')) suffix.pop_back();
  double scale = 1.0;
  if (suffix.size() > 1) bad();
  if (suffix.size() == 1) {
    switch (std::toupper(static_cast<unsigned char>(suffix[0]))) {
      case 'K': scale = 1e3; break;
      case 'M': scale = 1e6; break;
      case 'G': scale = 1e9; break;
      case 'T': scale = 1e12; break;
      default: bad();
    }
  }
  return v * scale;
}

OutputEstimate check_output_limit(const std::string& who, const std::string& source, std::size_t robots,
                                  std::uint64_t steps, std::size_t log_every, TrajectoryFormat format, double limit,
                                  const std::string& limit_text, const OutputOptionSpelling& spelling,
                                  bool vehicle_state) {
  const bool vs = vehicle_state;  // a quadrotor run's vehicle_state.csv counts too
  const OutputEstimate e = estimate_run_output(robots, steps, log_every, format, vs);
  if (e.total() <= limit) return e;
  std::string options;
  if (format == TrajectoryFormat::csv) {
    const double bin = estimate_run_output(robots, steps, log_every, TrajectoryFormat::binary, vs).total();
    if (bin <= limit) options += spelling.binary + " (about " + human_bytes(bin) + "), ";
  }
  bool found = false;
  for (std::uint64_t decade = 1; !found && decade <= steps; decade *= 10) {
    for (const std::uint64_t m : {1u, 2u, 5u}) {
      const std::uint64_t k = m * decade * log_every;
      if (k <= log_every || k > steps) continue;
      const double t = estimate_run_output(robots, steps, k, format, vs).total();
      if (t <= limit) {
        options += spelling.log_every + std::to_string(k) + " (about " + human_bytes(t) + "), ";
        found = true;
        break;
      }
    }
  }
  options += spelling.none + " (about " +
             human_bytes(estimate_run_output(robots, steps, log_every, TrajectoryFormat::none).total()) + ")";
  throw InputError(who + ": " + source + " would write about " + human_bytes(e.total()) + " (" +
                   std::to_string(e.logged_steps) + " logged steps x " + std::to_string(robots) + " robots), more than " +
                   spelling.limit + " " + limit_text + "; choose " + options + ", or raise " + spelling.limit + " (" +
                   spelling.no_limit + ": no limit)");
}

}  // namespace perimeter::io
