// SPDX-License-Identifier: MIT
// A sensing model: what robot i reports of a robot j that is within its
// range R_i at a refresh (docs/sensing.md). The layer around it (sensor.hpp)
// owns range, delay, rate and holding; a model decides only whether the
// detection survives and where it puts j.
#pragma once

#include <cstdint>
#include <memory>

#include "perimeter/config/sensing_config.hpp"
#include "perimeter/core/random.hpp"
#include "perimeter/core/types.hpp"

namespace perimeter::sensing {

/// One detection to be measured: at control step `step`, robot `observer`
/// (the simulator's robot index i) detects robot `target` (index j), whose
/// true position as of t - delay is `position`.
struct Query {
  std::int64_t step = 0;
  std::uint32_t observer = 0;
  std::uint32_t target = 0;
  Vec3 position{0, 0, 0};
};

/// A measurement model. measure() must be a pure function of the query and
/// the model's configuration: random draws come from detection_stream(),
/// never from a stream shared across detections, so that results do not
/// depend on the thread count, the chunking or the order of the calls.
class Model {
 public:
  virtual ~Model() = default;
  /// True and `reported` set: the detection reaches the controller;
  /// false: it is lost at this refresh.
  virtual bool measure(const Query& query, Vec3& reported) const noexcept = 0;
};

/// The random numbers of one detection: a stream derived (core/random.hpp,
/// counter-based) from (seed, step, i, j) alone.
inline random::Stream detection_stream(std::uint64_t seed, std::int64_t step, std::uint32_t i,
                                       std::uint32_t j) noexcept {
  constexpr std::uint64_t kSalt = 0x73656E73696E6721ull;  // "sensing!": apart from the pipeline's streams
  const std::uint64_t key =
      random::splitmix64(random::splitmix64(random::splitmix64(static_cast<std::uint64_t>(step)) ^ i) ^ j);
  return random::Stream::derive(seed ^ kSalt, key);
}

}  // namespace perimeter::sensing
