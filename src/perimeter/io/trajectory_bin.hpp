// SPDX-License-Identifier: MIT
#pragma once
// trajectory.bin's codec, part of the run-folder module (run_folder.hpp):
// the content of trajectory.csv (t, id, x, y, z, vx, vy, vz, alpha1, alpha2,
// phi, lambda, rho) as raw little-endian float64, bit-exact, for large runs
// (39% of the CSV's size, and written without formatting numbers). The
// layout is in run_folder_schema.hpp (docs/run_folder.md has the table).
//
// A whole file has size H + F frame_size exactly; the reader checks it, so a
// truncated or unfinished file is an error, never a short trajectory. In
// numpy: np.memmap(path, dtype=[("t","<f8"),("step","<u8"),("data","<f8",(N,11))],
// mode="r", offset=H, shape=(F,)).

#include <array>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "perimeter/io/run_folder_schema.hpp"

namespace perimeter::io {

/// The trajectory file of a run folder (`perimeter run --trajectory`).
enum class TrajectoryFormat { csv, binary, none };

/// "csv" | "binary" | "none"; anything else: perimeter::InputError naming
/// `where` and the accepted values.
TrajectoryFormat parse_trajectory_format(const std::string& s, const std::string& where);

/// The file name a format writes: trajectory.csv, trajectory.bin, or "" (none).
const char* trajectory_file_name(TrajectoryFormat f) noexcept;

/// DIR/trajectory.bin or DIR/trajectory.csv, whichever exists (the binary
/// one when both do: it is written only on request). Throws
/// perimeter::InputError when there is neither (e.g. a run with
/// `--trajectory none`), naming the folder.
std::filesystem::path find_trajectory(const std::filesystem::path& run_dir);

/// Field layout of version 1 (run_folder_schema.hpp).
using run_folder::kTrajectoryFieldNames;
using run_folder::kTrajectoryFieldNameSize;
using run_folder::kTrajectoryFields;
using run_folder::kTrajectoryMagic;
using run_folder::kTrajectoryUnfinished;
using run_folder::kTrajectoryVersion;

/// Bytes of the header of a file of n robots (a multiple of 8).
std::size_t trajectory_header_size(std::size_t robots) noexcept;
/// Bytes of one frame of n robots: 16 + 88 n.
std::size_t trajectory_frame_size(std::size_t robots) noexcept;

/// Writes trajectory.bin frame by frame. The header is written at once with
/// frames = 2^64-1; close() writes the real count. A writer destroyed
/// without close() leaves a file the reader rejects.
class TrajectoryBinWriter {
 public:
  /// Throws perimeter::InputError when `path` cannot be written.
  TrajectoryBinWriter(std::filesystem::path path, std::span<const int> ids);
  ~TrajectoryBinWriter();
  TrajectoryBinWriter(const TrajectoryBinWriter&) = delete;
  TrajectoryBinWriter& operator=(const TrajectoryBinWriter&) = delete;

  std::size_t robots() const noexcept { return robots_; }
  std::size_t frames() const noexcept { return frames_; }

  /// One frame: values holds robots() x 11 doubles, row-major in the order
  /// of the ids. Throws perimeter::InputError on a size mismatch.
  void write_frame(double t, std::uint64_t step, std::span<const double> values);

  /// Writes the frame count and closes the file. Throws
  /// perimeter::InputError when writing failed (disk full).
  void close();

 private:
  std::filesystem::path path_;
  std::FILE* f_ = nullptr;
  std::size_t robots_ = 0;
  std::uint64_t frames_ = 0;
  bool failed_ = false;
  std::vector<unsigned char> buf_;
};

/// One frame read back.
struct TrajectoryFrame {
  double t = 0.0;          ///< [s]
  std::uint64_t step = 0;  ///< simulation step index
  std::vector<double> values;  ///< robots x 11, row-major (x y z vx vy vz alpha1 alpha2 phi lambda rho)
  std::span<const double> row(std::size_t i) const noexcept {
    return {values.data() + i * kTrajectoryFields, kTrajectoryFields};
  }
};

/// Reads trajectory.bin: the header and ids at construction (every check of
/// the file's shape happens there), then frame k on demand or frames in
/// order. Errors (perimeter::InputError, naming the file and what was
/// expected): cannot open, wrong magic, unknown version, field names other
/// than version 1's, a size other than H + F frame_size (truncated or
/// unfinished), a non-finite value in a frame read.
class TrajectoryBinReader {
 public:
  explicit TrajectoryBinReader(std::filesystem::path path);
  ~TrajectoryBinReader();
  TrajectoryBinReader(const TrajectoryBinReader&) = delete;
  TrajectoryBinReader& operator=(const TrajectoryBinReader&) = delete;

  std::size_t robots() const noexcept { return ids_.size(); }
  std::size_t frames() const noexcept { return frames_; }
  const std::vector<int>& ids() const noexcept { return ids_; }
  const std::filesystem::path& path() const noexcept { return path_; }

  /// Frame k < frames() (any order).
  void read_frame(std::size_t k, TrajectoryFrame& out);
  /// t and step of frame k only (cheap: 16 bytes).
  void read_time(std::size_t k, double& t, std::uint64_t& step);
  /// The next frame in order (frame 0 first; after read_frame(k), k + 1);
  /// false at the end.
  bool next(TrajectoryFrame& out);

 private:
  void seek(std::size_t k, std::size_t within);
  std::filesystem::path path_;
  std::FILE* f_ = nullptr;
  std::size_t header_size_ = 0;
  std::size_t frame_size_ = 0;
  std::size_t frames_ = 0;
  std::size_t next_ = 0;  // frame next() reads
  std::size_t at_ = 0;    // frame the file position is at the start of (or -1: unknown)
  std::vector<int> ids_;
  std::vector<unsigned char> buf_;
};

}  // namespace perimeter::io
