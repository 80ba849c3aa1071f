// SPDX-License-Identifier: MIT
#pragma once
// What the browser viewer loads about a run folder: the trajectory as
// compact frames (decimated in time to a budget) and a scene description
// (robots, team, Gamma and the two surfaces, summary) as JSON.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "perimeter/io/scenario.hpp"

namespace perimeter::view {

struct FramesParams {
  /// At most this many (robot, frame) pairs are kept: a run of N robots
  /// keeps min(F, max(2, max_robot_frames / N)) of its F logged frames,
  /// evenly spaced, first and last included.
  std::size_t max_robot_frames = 2'000'000;
};

/// Modulation value coded in a byte: 0 iff v <= 0, 255 iff v >= 1, else
/// 1 + floor(253 v) in [1, 254]: exactly 0 and exactly 1 survive, which the
/// viewer's state colours need.
std::uint8_t quantize_modulation(double v) noexcept;

/// The trajectory of a run folder, frame by frame.
struct RunFrames {
  std::size_t robots = 0;          ///< N: rows per logged step
  std::size_t logged_frames = 0;   ///< F: logged steps in the trajectory file
  std::vector<std::size_t> source;  ///< kept frame k is the file's frame source[k]
  std::vector<double> times;        ///< t of each kept frame [s]
  std::vector<int> ids;             ///< robot ids in file order (the same in every frame)
  std::vector<float> positions;     ///< [frame][robot][x y z] [m]
  std::vector<std::uint8_t> modulation;  ///< [frame][robot][phi lambda rho], quantize_modulation()
};

/// Reads trajectory.csv or, for a path ending in .bin, trajectory.bin
/// through the run folder's reader (io/run_folder.hpp: io::for_each_frame,
/// only the kept frames decoded). Throws perimeter::InputError naming the
/// file and line (or frame) of a bad row.
RunFrames read_trajectory(const std::filesystem::path& path, const FramesParams& params = {});

/// positions (float32) followed by modulation (uint8), little-endian: the
/// body of /api/frames.bin.
std::string frames_binary(const RunFrames& frames);

/// The scene as JSON: name, team (augmented_radius, epsilon, v_max), robots
/// (id, radius, sensing_radius in frame order), frames (count, robots,
/// logged, times), curve (Gamma loops, the alpha1 = 0 cylinder's xy loops
/// and z range, the alpha2 = 0 height grid), bounds and summary (the parsed
/// summary.json text, or null when empty). Throws perimeter::InputError when
/// a trajectory id is not a robot of the scenario.
std::string scene_json(const io::Scenario& scenario, const RunFrames& frames, const std::string& summary_text);

}  // namespace perimeter::view
