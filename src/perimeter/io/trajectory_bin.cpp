// SPDX-License-Identifier: MIT
#include "perimeter/io/trajectory_bin.hpp"

#include <bit>
#include <cmath>
#include <cstring>

#include "perimeter/core/error.hpp"

namespace perimeter::io {

namespace {

constexpr std::size_t kFixedHeader = run_folder::kTrajectoryFixedHeader;
constexpr std::size_t kNamesEnd = run_folder::kTrajectoryNamesEnd;  // 224

// Little-endian encoding whatever the host (the shifts compile to a plain
// store on little-endian machines).
void put_u64(unsigned char* p, std::uint64_t v) noexcept {
  for (int b = 0; b < 8; ++b) p[b] = static_cast<unsigned char>(v >> (8 * b));
}
void put_u32(unsigned char* p, std::uint32_t v) noexcept {
  for (int b = 0; b < 4; ++b) p[b] = static_cast<unsigned char>(v >> (8 * b));
}
std::uint64_t get_u64(const unsigned char* p) noexcept {
  std::uint64_t v = 0;
  for (int b = 0; b < 8; ++b) v |= std::uint64_t{p[b]} << (8 * b);
  return v;
}
std::uint32_t get_u32(const unsigned char* p) noexcept {
  std::uint32_t v = 0;
  for (int b = 0; b < 4; ++b) v |= std::uint32_t{p[b]} << (8 * b);
  return v;
}
void put_f64s(unsigned char* p, const double* v, std::size_t n) noexcept {
  if constexpr (std::endian::native == std::endian::little) {
    std::memcpy(p, v, n * 8);
  } else {
    for (std::size_t i = 0; i < n; ++i) put_u64(p + 8 * i, std::bit_cast<std::uint64_t>(v[i]));
  }
}
void get_f64s(const unsigned char* p, double* v, std::size_t n) noexcept {
  if constexpr (std::endian::native == std::endian::little) {
    std::memcpy(v, p, n * 8);
  } else {
    for (std::size_t i = 0; i < n; ++i) v[i] = std::bit_cast<double>(get_u64(p + 8 * i));
  }
}

std::string expected_names() {
  std::string s;
  for (const char* n : kTrajectoryFieldNames) {
    if (!s.empty()) s.push_back(',');
    s.append(n);
  }
  return s;
}

}  // namespace

TrajectoryFormat parse_trajectory_format(const std::string& s, const std::string& where) {
  if (s == "csv") return TrajectoryFormat::csv;
  if (s == "binary") return TrajectoryFormat::binary;
  if (s == "none") return TrajectoryFormat::none;
  throw InputError(where + ": expected csv, binary or none, got '" + s + "'");
}

const char* trajectory_file_name(TrajectoryFormat f) noexcept {
  switch (f) {
    case TrajectoryFormat::csv: return run_folder::kTrajectoryCsv;
    case TrajectoryFormat::binary: return run_folder::kTrajectoryBin;
    case TrajectoryFormat::none: break;
  }
  return "";
}

std::filesystem::path find_trajectory(const std::filesystem::path& run_dir) {
  std::error_code ec;
  for (const char* name : {run_folder::kTrajectoryBin, run_folder::kTrajectoryCsv}) {
    if (std::filesystem::is_regular_file(run_dir / name, ec)) return run_dir / name;
  }
  throw InputError(run_dir.string() +
                   ": no trajectory.csv nor trajectory.bin (a run with `--trajectory none`? run again with "
                   "--trajectory csv or binary)");
}

std::size_t trajectory_header_size(std::size_t robots) noexcept {
  const std::size_t raw = kNamesEnd + 4 * robots;
  return (raw + 7) / 8 * 8;
}

std::size_t trajectory_frame_size(std::size_t robots) noexcept { return 16 + 8 * kTrajectoryFields * robots; }

// ---------------------------------------------------------------- writer

TrajectoryBinWriter::TrajectoryBinWriter(std::filesystem::path path, std::span<const int> ids)
    : path_(std::move(path)), robots_(ids.size()) {
  f_ = std::fopen(path_.c_str(), "wb");
  if (!f_) throw InputError(path_.string() + ": cannot write (check the --out folder)");
  std::vector<unsigned char> h(trajectory_header_size(robots_), 0);
  std::memcpy(h.data(), kTrajectoryMagic, 8);
  put_u32(h.data() + 8, kTrajectoryVersion);
  put_u32(h.data() + 12, static_cast<std::uint32_t>(h.size()));
  put_u64(h.data() + 16, robots_);
  put_u64(h.data() + 24, kTrajectoryUnfinished);
  put_u64(h.data() + 32, trajectory_frame_size(robots_));
  put_u32(h.data() + 40, static_cast<std::uint32_t>(kTrajectoryFields));
  put_u32(h.data() + 44, static_cast<std::uint32_t>(kTrajectoryFieldNameSize));
  for (std::size_t k = 0; k < kTrajectoryFields; ++k) {
    std::memcpy(h.data() + kFixedHeader + k * kTrajectoryFieldNameSize, kTrajectoryFieldNames[k],
                std::strlen(kTrajectoryFieldNames[k]));
  }
  for (std::size_t i = 0; i < robots_; ++i) put_u32(h.data() + kNamesEnd + 4 * i, static_cast<std::uint32_t>(ids[i]));
  if (std::fwrite(h.data(), 1, h.size(), f_) != h.size()) failed_ = true;
  buf_.resize(trajectory_frame_size(robots_));
}

TrajectoryBinWriter::~TrajectoryBinWriter() {
  if (f_) std::fclose(f_);
}

void TrajectoryBinWriter::write_frame(double t, std::uint64_t step, std::span<const double> values) {
  if (values.size() != robots_ * kTrajectoryFields) {
    throw InputError(path_.string() + ": a frame of " + std::to_string(values.size()) + " values, expected " +
                     std::to_string(robots_ * kTrajectoryFields) + " (11 per robot)");
  }
  put_f64s(buf_.data(), &t, 1);
  put_u64(buf_.data() + 8, step);
  put_f64s(buf_.data() + 16, values.data(), values.size());
  if (std::fwrite(buf_.data(), 1, buf_.size(), f_) != buf_.size()) failed_ = true;
  ++frames_;
}

void TrajectoryBinWriter::close() {
  if (!f_) return;
  unsigned char n[8];
  put_u64(n, frames_);
  if (std::fflush(f_) != 0 || std::fseek(f_, 24, SEEK_SET) != 0 || std::fwrite(n, 1, 8, f_) != 8) failed_ = true;
  if (std::fclose(f_) != 0) failed_ = true;
  f_ = nullptr;
  if (failed_) throw InputError(path_.string() + ": writing failed (disk full?)");
}

// ---------------------------------------------------------------- reader

TrajectoryBinReader::TrajectoryBinReader(std::filesystem::path path) : path_(std::move(path)) {
  const std::string file = path_.string();
  f_ = std::fopen(path_.c_str(), "rb");
  if (!f_) throw InputError(file + ": cannot open (is this a run folder written by `perimeter run`?)");
  auto fail = [&](const std::string& what) {
    std::fclose(f_);
    f_ = nullptr;
    throw InputError(file + ": " + what);
  };
  unsigned char h[kNamesEnd];
  const std::size_t got = std::fread(h, 1, kFixedHeader, f_);
  if (got < 8 || std::memcmp(h, kTrajectoryMagic, 8) != 0) {
    fail("not a trajectory.bin file (expected the magic bytes PERIMTRJ at offset 0)");
  }
  if (got < kFixedHeader) fail("truncated header (" + std::to_string(got) + " bytes, expected 48 or more)");
  const std::uint32_t version = get_u32(h + 8);
  if (version != kTrajectoryVersion) {
    fail("format version " + std::to_string(version) + ", expected 1 (written by a newer perimeter?)");
  }
  const std::uint64_t header_size = get_u32(h + 12);
  const std::uint64_t robots = get_u64(h + 16);
  const std::uint64_t frames = get_u64(h + 24);
  const std::uint64_t frame_size = get_u64(h + 32);
  const std::uint32_t fields = get_u32(h + 40);
  const std::uint32_t name_size = get_u32(h + 44);
  if (fields != kTrajectoryFields || name_size != kTrajectoryFieldNameSize) {
    fail("header: " + std::to_string(fields) + " fields of " + std::to_string(name_size) +
         "-byte names, expected 11 of 16 (" + expected_names() + ")");
  }
  if (robots == 0 || robots > (std::uint64_t{1} << 31)) {
    fail("header: robot count " + std::to_string(robots) + ", expected 1 to 2^31");
  }
  if (header_size != trajectory_header_size(robots) || frame_size != trajectory_frame_size(robots)) {
    fail("header: header_size " + std::to_string(header_size) + " and frame_size " + std::to_string(frame_size) +
         ", expected " + std::to_string(trajectory_header_size(robots)) + " and " +
         std::to_string(trajectory_frame_size(robots)) + " for " + std::to_string(robots) + " robots");
  }
  if (std::fread(h + kFixedHeader, 1, kNamesEnd - kFixedHeader, f_) != kNamesEnd - kFixedHeader) {
    fail("truncated header (field names)");
  }
  for (std::size_t k = 0; k < kTrajectoryFields; ++k) {
    char name[kTrajectoryFieldNameSize + 1] = {};
    std::memcpy(name, h + kFixedHeader + k * kTrajectoryFieldNameSize, kTrajectoryFieldNameSize);
    if (std::strcmp(name, kTrajectoryFieldNames[k]) != 0) {
      fail("header: field " + std::to_string(k) + " is '" + name + "', expected the fields " + expected_names());
    }
  }
  if (frames == kTrajectoryUnfinished) {
    fail("unfinished file (the frame count was never written: the run stopped while writing it)");
  }
  std::error_code ec;
  const std::uintmax_t size = std::filesystem::file_size(path_, ec);
  if (ec) fail("cannot read its size (" + ec.message() + ")");
  // size = H + F frame_size, compared without overflow.
  const bool fits = size >= header_size && frames <= (size - header_size) / frame_size;
  if (!fits || size != header_size + frames * frame_size) {
    fail(std::to_string(size) + " bytes, expected " + std::to_string(header_size) + " + " + std::to_string(frames) +
         " frames x " + std::to_string(frame_size) + " bytes (truncated or damaged)");
  }
  header_size_ = static_cast<std::size_t>(header_size);
  frame_size_ = static_cast<std::size_t>(frame_size);
  frames_ = static_cast<std::size_t>(frames);
  std::vector<unsigned char> idb(4 * robots);
  if (std::fread(idb.data(), 1, idb.size(), f_) != idb.size()) fail("truncated header (robot ids)");
  ids_.resize(robots);
  for (std::size_t i = 0; i < robots; ++i) ids_[i] = static_cast<std::int32_t>(get_u32(idb.data() + 4 * i));
  buf_.resize(frame_size_);
  next_ = 0;
  at_ = static_cast<std::size_t>(-1);  // after the ids, maybe not at frame 0 (padding)
}

TrajectoryBinReader::~TrajectoryBinReader() {
  if (f_) std::fclose(f_);
}

void TrajectoryBinReader::seek(std::size_t k, std::size_t within) {
  const auto off = static_cast<long long>(header_size_) + static_cast<long long>(k) * static_cast<long long>(frame_size_) +
                   static_cast<long long>(within);
  if (fseeko(f_, static_cast<off_t>(off), SEEK_SET) != 0) {
    throw InputError(path_.string() + ": cannot seek to frame " + std::to_string(k));
  }
}

void TrajectoryBinReader::read_time(std::size_t k, double& t, std::uint64_t& step) {
  if (k >= frames_) {
    throw InputError(path_.string() + ": frame " + std::to_string(k) + " of " + std::to_string(frames_));
  }
  seek(k, 0);
  unsigned char b[16];
  if (std::fread(b, 1, 16, f_) != 16) throw InputError(path_.string() + ": read failed at frame " + std::to_string(k));
  at_ = static_cast<std::size_t>(-1);
  get_f64s(b, &t, 1);
  step = get_u64(b + 8);
  if (!std::isfinite(t)) throw InputError(path_.string() + ": frame " + std::to_string(k) + ": t is not finite");
}

void TrajectoryBinReader::read_frame(std::size_t k, TrajectoryFrame& out) {
  if (k >= frames_) {
    throw InputError(path_.string() + ": frame " + std::to_string(k) + " of " + std::to_string(frames_));
  }
  if (k != at_) seek(k, 0);
  at_ = static_cast<std::size_t>(-1);
  if (std::fread(buf_.data(), 1, frame_size_, f_) != frame_size_) {
    throw InputError(path_.string() + ": read failed at frame " + std::to_string(k) + " (file shrank?)");
  }
  get_f64s(buf_.data(), &out.t, 1);
  out.step = get_u64(buf_.data() + 8);
  out.values.resize(robots() * kTrajectoryFields);
  get_f64s(buf_.data() + 16, out.values.data(), out.values.size());
  at_ = next_ = k + 1;
  bool finite = std::isfinite(out.t);
  for (const double v : out.values) finite = finite && std::isfinite(v);
  if (!finite) {
    throw InputError(path_.string() + ": frame " + std::to_string(k) + ": a value is not finite (damaged file)");
  }
}

bool TrajectoryBinReader::next(TrajectoryFrame& out) {
  if (next_ >= frames_) return false;
  read_frame(next_, out);
  return true;
}

}  // namespace perimeter::io
