// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
#include <deque>
#include <string>

#include "perimeter/core/random.hpp"

namespace perimeter::runtime {

/// Faults injected on one kind of topic, in our own transport layer (these
/// machines' kernels have no netem): every received sample is dropped with
/// probability `loss`, else delivered `delay + U(0, jitter)` later. Times are
/// world time [s] (at --speed F, F times faster than the wall clock).
struct LinkFaults {
  double loss = 0.0;    ///< probability in [0, 1)
  double delay = 0.0;   ///< [s] >= 0
  double jitter = 0.0;  ///< [s] >= 0, uniform extra delay
  bool active() const noexcept { return loss > 0 || delay > 0 || jitter > 0; }
};

/// Per-topic faults of one process (pose, cmd_vel, status, phase) and the seed.
struct FaultConfig {
  LinkFaults pose;
  LinkFaults cmd;
  LinkFaults status;
  LinkFaults phase;  ///< the spacing law's phase messages, as each agent receives them
  std::uint64_t seed = 1;
};

/// Parses "pose:loss=0.1,delay=0.02,jitter=0.01" (topic pose|cmd|status|phase;
/// keys loss, delay, jitter; any subset) into `config`. Throws
/// perimeter::InputError naming the flag, the key and what was expected.
void parse_fault_spec(const std::string& spec, FaultConfig& config, const std::string& flag = "--fault");

/// The same options as command-line arguments (for a child process).
std::string fault_spec(const char* topic, const LinkFaults& f);

/// A seeded loss/delay line: push() samples as they arrive, pop() those
/// whose delivery time has come, in delivery order. Deterministic for a
/// given seed and sequence of push() calls.
template <class T>
class FaultLine {
 public:
  FaultLine(const LinkFaults& f, std::uint64_t seed) : f_(f), rng_(seed) {}

  /// Returns false when the sample is dropped.
  bool push(const T& sample, double now) {
    if (!f_.active()) {
      queue_.push_back({now, sample});
      return true;
    }
    if (f_.loss > 0 && rng_.uniform() < f_.loss) {
      ++dropped_;
      return false;
    }
    const double at = now + f_.delay + (f_.jitter > 0 ? f_.jitter * rng_.uniform() : 0.0);
    // Keep delivery order (jitter may reorder samples: a later sample may
    // overtake; insertion keeps the queue sorted by delivery time).
    auto it = queue_.end();
    while (it != queue_.begin() && std::prev(it)->at > at) --it;
    queue_.insert(it, {at, sample});
    return true;
  }

  /// The next sample due at `now`, if any.
  bool pop(double now, T& out) {
    if (queue_.empty() || queue_.front().at > now) return false;
    out = queue_.front().sample;
    queue_.pop_front();
    return true;
  }

  std::uint64_t dropped() const noexcept { return dropped_; }

 private:
  struct Item {
    double at;
    T sample;
  };
  LinkFaults f_;
  random::Stream rng_;  // portable (core/random.hpp)
  std::deque<Item> queue_;
  std::uint64_t dropped_ = 0;
};

}  // namespace perimeter::runtime
