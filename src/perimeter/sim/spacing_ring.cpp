// SPDX-License-Identifier: MIT
#include "perimeter/sim/spacing_ring.hpp"

#include <algorithm>

#include "perimeter/core/require.hpp"

namespace perimeter::sim {

FailureSchedule::FailureSchedule(std::span<const int> ids, std::span<const config::RobotFailure> failures) {
  if (failures.empty()) return;
  at_.assign(ids.size(), std::numeric_limits<double>::infinity());
  mode_.assign(ids.size(), config::FailureMode::stop);
  state_.assign(ids.size(), 0);
  for (const config::RobotFailure& f : failures) {
    const auto it = std::find(ids.begin(), ids.end(), f.id);
    require(it != ids.end(), "failures: no robot of the team has id ", f.id);
    const auto i = static_cast<std::size_t>(it - ids.begin());
    at_[i] = f.at;
    mode_[i] = f.mode;
  }
}

bool FailureSchedule::update(double t) noexcept {
  bool changed = false;
  for (std::size_t i = 0; i < at_.size(); ++i) {
    if (state_[i] == 0 && t >= at_[i]) {
      state_[i] = mode_[i] == config::FailureMode::leave ? 2 : 1;
      any_gone_ = any_gone_ || state_[i] == 2;
      changed = true;
    }
  }
  return changed;
}

SpacingRing::SpacingRing(const control::SpacingParams& params, curve::ArcLength arc, std::vector<int> ids)
    : params_(params), arc_(std::move(arc)), ids_(std::move(ids)) {
  const std::size_t n = ids_.size();
  control::SpacingTrack track;
  track.target = params_.nominal_speed;  // speed() before the first step: v_c
  tracks_.assign(n, track);
  ring_.assign(n, control::RingNeighbours{});
  heard_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    heard_[i] = control::PhaseMessage{ids_[i], 0.0, -std::numeric_limits<double>::infinity()};
  }
}

void RingIndex::build(std::span<const control::PhaseMessage> messages, double now, double timeout, double speed,
                      double L) {
  L_ = L;
  sorted_.clear();
  fresh_.assign(messages.size(), 0);
  for (std::size_t k = 0; k < messages.size(); ++k) {
    const control::PhaseMessage& m = messages[k];
    if (!(now - m.stamp <= timeout)) continue;  // select_ring's freshness test
    fresh_[k] = 1;
    sorted_.push_back(Entry{control::expected_phase(m, now, speed, L), m.id, static_cast<std::ptrdiff_t>(k)});
  }
  // (phase, id): a strict total order when ids are unique, so one order.
  std::sort(sorted_.begin(), sorted_.end(),
            [](const Entry& a, const Entry& b) { return a.e < b.e || (a.e == b.e && a.id < b.id); });
}

control::RingNeighbours RingIndex::select(control::RobotId id, double s, std::ptrdiff_t own) const noexcept {
  control::RingNeighbours r;
  const std::size_t n = sorted_.size();
  // p: the first entry after (s, id) in the cyclic order's linear cut
  // (select_ring's "before(s, id, e, m.id)").
  const auto it = std::upper_bound(sorted_.begin(), sorted_.end(), std::pair<double, control::RobotId>(s, id),
                                   [](const std::pair<double, control::RobotId>& v, const Entry& x) {
                                     return v.first < x.e || (v.first == x.e && v.second < x.id);
                                   });
  const auto p = static_cast<std::size_t>(it - sorted_.begin());
  // At most one entry is robot id's own (ids are unique): each search below
  // skips it.
  auto first_other = [&](std::size_t from, std::size_t to) -> std::ptrdiff_t {  // in [from, to)
    for (std::size_t k = from; k < to; ++k) {
      if (sorted_[k].id != id) return static_cast<std::ptrdiff_t>(k);
    }
    return -1;
  };
  auto last_other = [&](std::size_t from, std::size_t to) -> std::ptrdiff_t {  // in [from, to)
    for (std::size_t k = to; k > from; --k) {
      if (sorted_[k - 1].id != id) return static_cast<std::ptrdiff_t>(k - 1);
    }
    return -1;
  };
  std::ptrdiff_t succ = first_other(p, n);
  if (succ < 0) succ = first_other(0, p);  // the smallest wraps round
  std::ptrdiff_t pred = last_other(0, p);
  if (pred < 0) pred = last_other(p, n);  // the largest wraps round
  const bool own_fresh = own >= 0 && static_cast<std::size_t>(own) < fresh_.size() && fresh_[static_cast<std::size_t>(own)] != 0;
  r.fresh = static_cast<int>(n) - (own_fresh ? 1 : 0);
  if (r.fresh == 0) return r;
  const Entry& a = sorted_[static_cast<std::size_t>(succ)];
  const Entry& b = sorted_[static_cast<std::size_t>(pred)];
  r.successor = a.index;
  r.predecessor = b.index;
  r.gap_ahead = control::cyclic_ahead(s, a.e, L_);
  r.gap_behind = r.fresh == 1 ? L_ - r.gap_ahead : control::cyclic_ahead(b.e, s, L_);
  return r;
}

}  // namespace perimeter::sim
