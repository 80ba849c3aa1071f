// SPDX-License-Identifier: MIT
// The simulated side of even spacing (docs/spacing.md): each robot's phase
// from its own position, the broadcast of every robot's {id, s, stamp}
// (heard by every robot one control period later), each robot's ring and
// its circulation speed (control/spacing.hpp); and robots that fail
// mid-run (`failures:`).
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <vector>

#include "perimeter/config/spacing_config.hpp"
#include "perimeter/control/spacing.hpp"
#include "perimeter/curve/arc_length.hpp"

namespace perimeter::sim {

/// Which robots have failed, and how (config::RobotFailure), by the team's
/// index. Inactive (no failures): every query is false.
class FailureSchedule {
 public:
  FailureSchedule() = default;
  /// `ids[i]` is robot i's id; every failure's id must be one of them
  /// (perimeter::InputError otherwise).
  FailureSchedule(std::span<const int> ids, std::span<const config::RobotFailure> failures);

  bool active() const noexcept { return !at_.empty(); }
  /// Updates the state for the control step at time t; true when some
  /// robot failed at this step (a simulator then refreshes what depends on
  /// who is there, e.g. neighbour lists).
  bool update(double t) noexcept;
  /// Robot i no longer follows its controller (stopped or left).
  bool failed(std::size_t i) const noexcept { return !state_.empty() && state_[i] != 0; }
  /// Robot i has left the team: neither sensed nor counted.
  bool gone(std::size_t i) const noexcept { return !state_.empty() && state_[i] == 2; }
  /// Some robot has left (a simulator's slower path filters neighbours then).
  bool any_gone() const noexcept { return any_gone_; }

 private:
  std::vector<double> at_;                 // by index; +inf: never
  std::vector<config::FailureMode> mode_;  // by index
  std::vector<std::uint8_t> state_;        // 0 flying, 1 stopped, 2 gone
  bool any_gone_ = false;
};

/// Every robot's phase, the simulated communication and the spacing law.
/// At the control step at time t (update()):
///  1. robot i measures its phase s_i = the arc length of the closest point
///     of Gamma's loop to its own position (at the first step over the whole
///     loop, then project_near within control::kPhaseWindow of its last phase: continuous
///     along its path, allocation-free, O(kPhaseWindow / h));
///  2. it hears the messages broadcast at the previous step (one control
///     period old; at the first step none), drops those older than
///     ring_timeout, advances each by nominal_speed times its age
///     (control::expected_phase), picks its ring neighbours by arc-length order
///     (control::select_ring) and sets its speed (control::spacing_speed);
///  3. every robot that still broadcasts publishes {id, s_i, t}.
/// Each robot uses only its own position and the messages; the ring and the
/// speeds are the same bits for any thread count (serial, index order).
/// Cost per step: N projections plus N select_ring scans of N messages.
/// Every robot's ring at once (control::select_ring for each of n robots
/// is O(n^2) for a team that hears everyone): the fresh messages' expected
/// phases are the same for every receiver (they depend on the message, the
/// time and the team's nominal speed only), so they are sorted once by
/// (phase, id), and each robot's successor and predecessor are found by a
/// binary search. select() returns what control::select_ring returns for
/// the same arguments, bit for bit (the same expected_phase and
/// cyclic_ahead arithmetic; the same tie order), in O(log n).
class RingIndex {
 public:
  /// Sorts the fresh messages (now - stamp <= timeout) at now.
  void build(std::span<const control::PhaseMessage> messages, double now, double timeout, double speed, double L);
  /// Robot `id`'s ring at phase s. `own`: the index of its own message among
  /// the messages built from (-1: none); ids must be unique, as in a team.
  control::RingNeighbours select(control::RobotId id, double s, std::ptrdiff_t own) const noexcept;

 private:
  struct Entry {
    double e;                 // expected phase
    control::RobotId id;
    std::ptrdiff_t index;     // into the messages
  };
  std::vector<Entry> sorted_;
  std::vector<std::uint8_t> fresh_;  // by message index
  double L_ = 0.0;
};

class SpacingRing {
 public:
  SpacingRing() = default;  ///< inactive: speed() is never asked
  SpacingRing(const control::SpacingParams& params, curve::ArcLength arc, std::vector<int> ids);

  bool active() const noexcept { return arc_.has_value(); }
  const control::SpacingParams& params() const noexcept { return params_; }
  const curve::ArcLength& arc() const noexcept { return *arc_; }

  /// One control step at time t; position_at(i) is robot i's own position
  /// (its estimate, for a vehicle), broadcasting(i) whether it still sends.
  template <class PositionAt, class Broadcasting>
  void update(double t, PositionAt&& position_at, Broadcasting&& broadcasting) {
    const std::size_t n = ids_.size();
    // The ring is taken from the last step's messages (heard_): one pass a
    // robot, its phase, ring, c_i and sigma_i (control::measure_phase,
    // advance_track: what an agent does for itself).
    index_.build(heard_, t, params_.ring_timeout, params_.nominal_speed, arc_->length());
    for (std::size_t i = 0; i < n; ++i) {
      const control::OwnPhase phase = control::measure_phase(*arc_, tracks_[i], position_at(i), t);
      ring_[i] = index_.select(ids_[i], phase.s, static_cast<std::ptrdiff_t>(i));  // = control::select_ring(..., heard_)
      control::advance_track(tracks_[i], phase, ring_[i], t, params_);
    }
    for (std::size_t i = 0; i < n; ++i) {
      if (broadcasting(i)) heard_[i] = control::PhaseMessage{ids_[i], tracks_[i].s, t};
    }
  }

  double phase(std::size_t i) const noexcept { return tracks_[i].s; }             ///< s_i [m]
  double speed(std::size_t i) const noexcept { return tracks_[i].speed(); }       ///< c_i sigma_i [m/s], commanded
  double target(std::size_t i) const noexcept { return tracks_[i].target; }       ///< sigma_i [m/s], the law's
  double compensation(std::size_t i) const noexcept { return tracks_[i].comp; }   ///< c_i >= 1
  const control::RingNeighbours& ring(std::size_t i) const noexcept { return ring_[i]; }
  /// The messages as heard now (index = sender's index; a robot never heard
  /// from has stamp -infinity, never fresh).
  std::span<const control::PhaseMessage> messages() const noexcept { return heard_; }

 private:
  control::SpacingParams params_;
  std::optional<curve::ArcLength> arc_;
  std::vector<int> ids_;
  std::vector<control::SpacingTrack> tracks_;
  std::vector<control::RingNeighbours> ring_;
  std::vector<control::PhaseMessage> heard_;
  RingIndex index_;
};

}  // namespace perimeter::sim
