// SPDX-License-Identifier: MIT
#include "perimeter/sim/record_queue.hpp"

#include "perimeter/core/spin.hpp"

#include <algorithm>
#include <chrono>

namespace perimeter::sim {
namespace {

// How long the job polls for a next record before it returns its worker to
// the pool (the engine's loops take it back).
constexpr auto kPoll = std::chrono::microseconds(200);

}  // namespace

RecordQueue::RecordQueue(metrics::SurveillanceAccumulator& acc, ThreadPool& pool, std::size_t robots)
    : acc_(acc), pool_(pool), job_([this] { consume(); }) {
  const std::size_t slots = std::clamp<std::size_t>((std::size_t{1} << 20) / std::max<std::size_t>(1, robots), 1, 8);
  slots_.resize(slots);
  for (Slot& s : slots_) s.positions.resize(robots);
}

RecordQueue::~RecordQueue() { pool_.join(); }

void RecordQueue::consume() noexcept {
  for (;;) {
    const std::uint64_t d = done_.load(std::memory_order_relaxed);
    if (!spin_until([&] { return d != pushed_.load(std::memory_order_acquire); }, kPoll)) return;
    Slot& s = slots_[d % slots_.size()];
    acc_.record(s.t, s.positions, s.converged, nullptr);
    s.step = acc_.step();
    done_.store(d + 1, std::memory_order_release);
  }
}

// A record pushed just as the job gave up waiting would stay queued: the
// job is (re)started whenever records wait and it is not running.
void RecordQueue::ensure_running() {
  if (pool_.forked_running()) return;
  pool_.join();
  if (done() < pushed()) pool_.fork(job_);
}

void RecordQueue::wait_done(std::uint64_t n) {
  for (unsigned k = 0; done() < n; ++k) {
    if ((k & 63u) == 0) ensure_running();
    cpu_relax();
  }
}

std::vector<Vec3>& RecordQueue::next_slot() {
  const std::uint64_t p = pushed();
  if (p >= slots_.size()) wait_done(p - slots_.size() + 1);  // the slot's last record is done
  return slots_[p % slots_.size()].positions;
}

std::uint64_t RecordQueue::push(double t, bool converged) {
  const std::uint64_t p = pushed();
  Slot& s = slots_[p % slots_.size()];
  s.t = t;
  s.converged = converged;
  pushed_.store(p + 1, std::memory_order_release);
  ensure_running();
  return p;
}

}  // namespace perimeter::sim
