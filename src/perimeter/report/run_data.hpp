// SPDX-License-Identifier: MIT
#pragma once
// Reading a run folder back (DESIGN.md "Run folder"): metrics.csv whole,
// the trajectory (trajectory.csv, or trajectory.bin: io/trajectory_bin.hpp;
// io::find_trajectory() picks the folder's) one logged frame at a time (a
// 10^4-robot run's trajectory does not fit comfortably in memory, and plots
// and exports decimate it). CSV columns are found by header name, so that
// files with added columns read.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "perimeter/core/types.hpp"

namespace perimeter::report {

/// metrics.csv: one row per logged step.
struct MetricsTable {
  std::vector<double> t;                           ///< [s]
  std::vector<double> W;                           ///< eq. (6)
  std::vector<std::optional<double>> min_distance;   ///< [m]; empty field: not set
  std::vector<std::optional<double>> min_clearance;  ///< [m]
  std::vector<double> sum_speed;                   ///< [m/s]
  std::size_t size() const noexcept { return t.size(); }
};

/// Reads DIR/metrics.csv. Throws perimeter::InputError naming the file and
/// line of a malformed row.
MetricsTable read_metrics_csv(const std::filesystem::path& path);

/// One row of trajectory.csv.
struct TrajectoryRow {
  int id = 0;
  Vec3 q{0, 0, 0};  ///< position [m]
  Vec3 v{0, 0, 0};  ///< velocity [m/s]
  double alpha1 = 0.0;
  double alpha2 = 0.0;
  double phi = 1.0;
  double lambda = 1.0;
  double rho = 1.0;
};

/// Called once per logged time with every robot's row at that time, in file
/// order; return false to stop reading.
using FrameCallback = std::function<bool(double t, std::span<const TrajectoryRow> rows)>;

/// Streams DIR/trajectory.csv (rows of one frame share t and are
/// consecutive, as RunWriter writes them) or, for a path ending in .bin,
/// DIR/trajectory.bin frame by frame. Returns the number of frames read.
/// Throws perimeter::InputError for a malformed file.
std::size_t for_each_frame(const std::filesystem::path& path, const FrameCallback& callback);

/// The frames kept by for_each_kept_frame() and the extent of every row read.
struct KeptFrames {
  std::size_t frames = 0;  ///< frames in the file
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity());   ///< smallest x, y, z of any row
  Vec3 hi = Vec3::Constant(-std::numeric_limits<double>::infinity());  ///< largest
};

/// Streams the trajectory (as for_each_frame) and hands `on_kept` frames 0, stride,
/// 2 stride, ... and always the last one (figures and exports of long runs
/// keep their end). stride >= 1.
KeptFrames for_each_kept_frame(const std::filesystem::path& path, std::size_t stride,
                               const std::function<void(double t, std::span<const TrajectoryRow> rows)>& on_kept);

/// Splits one CSV line into fields (no quoting: run folders have none).
void split_csv(const std::string& line, std::vector<std::string_view>& fields);

/// Parses a number written by RunWriter; empty gives std::nullopt. Throws
/// perimeter::InputError naming `where` when it is not a number.
std::optional<double> parse_field(std::string_view s, const std::string& where);

}  // namespace perimeter::report
