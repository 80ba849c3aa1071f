// SPDX-License-Identifier: MIT
#include "perimeter/io/trajectory_bin.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <random>

#include <unistd.h>

#include "perimeter/core/error.hpp"

namespace perimeter::io {
namespace {

namespace fs = std::filesystem;

fs::path temp_file(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("perimeter_trajectory_bin_test_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d / name;
}

std::string error_of(const fs::path& p) {
  try {
    TrajectoryBinReader r(p);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

std::vector<unsigned char> bytes_of(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void write_bytes(const fs::path& p, const std::vector<unsigned char>& b) {
  std::ofstream out(p, std::ios::binary);
  out.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

// Three robots (ids 7, -2, 40), four frames of seeded random doubles
// including -0.0, the smallest subnormal and the largest double.
struct Fixture {
  std::vector<int> ids{7, -2, 40};
  std::vector<std::vector<double>> frames;
  std::vector<double> times{0.0, 0.5, 1.0, 1.25};
  std::vector<std::uint64_t> steps{0, 25, 50, 62};
  Fixture() {
    std::mt19937_64 rng(42);
    std::uniform_real_distribution<double> u(-1e3, 1e3);
    for (std::size_t f = 0; f < times.size(); ++f) {
      std::vector<double> v(ids.size() * kTrajectoryFields);
      for (double& x : v) x = u(rng);
      frames.push_back(v);
    }
    frames[1][0] = -0.0;
    frames[1][1] = std::numeric_limits<double>::denorm_min();
    frames[2][5] = std::numeric_limits<double>::max();
    frames[3][32] = -std::numeric_limits<double>::min();
  }
  void write(const fs::path& p) const {
    TrajectoryBinWriter w(p, ids);
    for (std::size_t f = 0; f < frames.size(); ++f) w.write_frame(times[f], steps[f], frames[f]);
    w.close();
  }
};

bool same_bits(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }

TEST(TrajectoryBin, RoundTripIsBitExactInOrderAndOnDemand) {
  // Given a file of 4 frames of 3 robots
  const Fixture fx;
  const fs::path p = temp_file("round_trip.bin");
  fx.write(p);
  // Then its size is the header (224 + 4*3 = 236 -> 240) plus 4 frames of 16 + 88*3 = 280
  EXPECT_EQ(trajectory_header_size(3), 240u);
  EXPECT_EQ(trajectory_frame_size(3), 280u);
  EXPECT_EQ(fs::file_size(p), 240u + 4u * 280u);

  // When read in order, every value has the same bits (-0.0 keeps its sign)
  TrajectoryBinReader r(p);
  EXPECT_EQ(r.robots(), 3u);
  EXPECT_EQ(r.frames(), 4u);
  EXPECT_EQ(r.ids(), fx.ids);
  TrajectoryFrame f;
  std::size_t k = 0;
  while (r.next(f)) {
    ASSERT_LT(k, 4u);
    EXPECT_TRUE(same_bits(f.t, fx.times[k]));
    EXPECT_EQ(f.step, fx.steps[k]);
    ASSERT_EQ(f.values.size(), 33u);
    for (std::size_t j = 0; j < 33; ++j) EXPECT_TRUE(same_bits(f.values[j], fx.frames[k][j])) << k << " " << j;
    ++k;
  }
  EXPECT_EQ(k, 4u);
  EXPECT_TRUE(std::signbit(fx.frames[1][0]));

  // And on demand, in any order (frame 2 then 0 then next() = 1)
  r.read_frame(2, f);
  EXPECT_TRUE(same_bits(f.row(1)[0], fx.frames[2][11]));
  EXPECT_EQ(f.step, 50u);
  r.read_frame(0, f);
  EXPECT_EQ(f.values, fx.frames[0]);
  ASSERT_TRUE(r.next(f));
  EXPECT_TRUE(same_bits(f.values[0], -0.0));
  double t = 0;
  std::uint64_t step = 0;
  r.read_time(3, t, step);
  EXPECT_EQ(t, 1.25);
  EXPECT_EQ(step, 62u);
  EXPECT_THROW(r.read_frame(4, f), InputError);
}

TEST(TrajectoryBin, HeaderBytesAreTheDocumentedLayout) {
  const Fixture fx;
  const fs::path p = temp_file("layout.bin");
  fx.write(p);
  const auto b = bytes_of(p);
  ASSERT_GE(b.size(), 240u);
  EXPECT_EQ(std::memcmp(b.data(), "PERIMTRJ", 8), 0);
  auto u32 = [&](std::size_t o) { return b[o] | b[o + 1] << 8 | b[o + 2] << 16 | static_cast<std::uint32_t>(b[o + 3]) << 24; };
  auto u64 = [&](std::size_t o) { return u32(o) | static_cast<std::uint64_t>(u32(o + 4)) << 32; };
  EXPECT_EQ(u32(8), 1u);     // version
  EXPECT_EQ(u32(12), 240u);  // header size
  EXPECT_EQ(u64(16), 3u);    // robots
  EXPECT_EQ(u64(24), 4u);    // frames
  EXPECT_EQ(u64(32), 280u);  // frame size
  EXPECT_EQ(u32(40), 11u);
  EXPECT_EQ(u32(44), 16u);
  EXPECT_STREQ(reinterpret_cast<const char*>(b.data() + 48 + 6 * 16), "alpha1");
  EXPECT_EQ(static_cast<std::int32_t>(u32(224 + 4)), -2);  // second id
  EXPECT_EQ(u32(236), 0u);                                 // padding
  // frame 1 at 240 + 280: t = 0.5 (0x3FE0000000000000), step 25, then -0.0 (sign bit only)
  EXPECT_EQ(u64(520), 0x3FE0000000000000u);
  EXPECT_EQ(u64(528), 25u);
  EXPECT_EQ(u64(536), 0x8000000000000000u);
}

TEST(TrajectoryBin, ZeroFramesIsAValidEmptyTrajectory) {
  const fs::path p = temp_file("empty.bin");
  {
    const std::vector<int> ids{1, 2};
    TrajectoryBinWriter w(p, ids);
    w.close();
  }
  TrajectoryBinReader r(p);
  EXPECT_EQ(r.frames(), 0u);
  EXPECT_EQ(r.ids(), (std::vector<int>{1, 2}));
  TrajectoryFrame f;
  EXPECT_FALSE(r.next(f));
}

TEST(TrajectoryBin, TruncatedUnfinishedAndForeignFilesAreInputErrors) {
  const Fixture fx;
  const fs::path p = temp_file("good.bin");
  fx.write(p);
  const auto good = bytes_of(p);

  // Truncated by one byte: the size no longer matches H + F frame_size
  auto b = good;
  b.pop_back();
  const fs::path t = temp_file("truncated.bin");
  write_bytes(t, b);
  std::string e = error_of(t);
  EXPECT_NE(e.find(t.string()), std::string::npos) << e;
  EXPECT_NE(e.find("expected 240 + 4 frames x 280 bytes"), std::string::npos) << e;

  // A frame more than the count says is also wrong
  b = good;
  b.insert(b.end(), 280, 0);
  write_bytes(t, b);
  EXPECT_NE(error_of(t).find("truncated or damaged"), std::string::npos);

  // Unfinished: the writer was destroyed without close()
  const fs::path u = temp_file("unfinished.bin");
  {
    TrajectoryBinWriter w(u, fx.ids);
    w.write_frame(0.0, 0, fx.frames[0]);
  }
  EXPECT_NE(error_of(u).find("unfinished file"), std::string::npos) << error_of(u);

  // Wrong magic (a CSV renamed), wrong version, wrong field name, short header
  const fs::path m = temp_file("magic.bin");
  write_bytes(m, std::vector<unsigned char>{'t', ',', 'i', 'd', ',', 'x', '\n'});
  e = error_of(m);
  EXPECT_NE(e.find(m.string() + ": not a trajectory.bin file (expected the magic bytes PERIMTRJ"), std::string::npos) << e;
  b = good;
  b[8] = 2;
  write_bytes(m, b);
  EXPECT_NE(error_of(m).find("format version 2, expected 1"), std::string::npos) << error_of(m);
  b = good;
  b[48] = 'q';
  write_bytes(m, b);
  EXPECT_NE(error_of(m).find("field 0 is 'q', expected the fields x,y,z,vx"), std::string::npos) << error_of(m);
  b.assign(good.begin(), good.begin() + 20);
  write_bytes(m, b);
  EXPECT_NE(error_of(m).find("truncated header"), std::string::npos) << error_of(m);
  b = good;
  b[16] = 4;  // robots 4: header and frame sizes no longer agree
  write_bytes(m, b);
  EXPECT_NE(error_of(m).find("for 4 robots"), std::string::npos) << error_of(m);
  EXPECT_NE(error_of(temp_file("missing.bin")).find("cannot open"), std::string::npos);

  // A NaN in a frame (never written by a run, which stops on NaN) is damage
  b = good;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::memcpy(b.data() + 240 + 280 + 16 + 8 * 3, &nan, 8);
  write_bytes(m, b);
  TrajectoryBinReader r(m);
  TrajectoryFrame f;
  EXPECT_TRUE(r.next(f));
  try {
    r.next(f);
    ADD_FAILURE() << "NaN read without an error";
  } catch (const InputError& ex) {
    EXPECT_NE(std::string(ex.what()).find("frame 1: a value is not finite"), std::string::npos) << ex.what();
  }
}

TEST(TrajectoryBin, FrameOfTheWrongSizeIsRefused) {
  const std::vector<int> ids{1, 2};
  TrajectoryBinWriter w(temp_file("wrong_size.bin"), ids);
  const std::vector<double> v(21, 0.0);
  EXPECT_THROW(w.write_frame(0.0, 0, v), InputError);
}

TEST(TrajectoryBin, FormatNamesAndFolderLookup) {
  EXPECT_EQ(parse_trajectory_format("binary", "--trajectory"), TrajectoryFormat::binary);
  EXPECT_EQ(parse_trajectory_format("none", "--trajectory"), TrajectoryFormat::none);
  EXPECT_EQ(std::string(trajectory_file_name(TrajectoryFormat::csv)), "trajectory.csv");
  try {
    parse_trajectory_format("bin", "--trajectory");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "--trajectory: expected csv, binary or none, got 'bin'");
  }
  const fs::path d = temp_file("run_dir");
  fs::create_directories(d);
  EXPECT_THROW(find_trajectory(d), InputError);
  std::ofstream(d / "trajectory.csv") << "t\n";
  EXPECT_EQ(find_trajectory(d), d / "trajectory.csv");
  std::ofstream(d / "trajectory.bin") << "x";
  EXPECT_EQ(find_trajectory(d), d / "trajectory.bin");
}

}  // namespace
}  // namespace perimeter::io
