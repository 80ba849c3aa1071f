// SPDX-License-Identifier: MIT
#pragma once
// Surveillance records beside the engine (sim::run): the run loop copies
// the positions of a state into a slot and goes on with the next states,
// while a job forked on the engine's pool (ThreadPool::fork) records the
// slots into the accumulator, in order. With several slots the job never
// waits for one hand-over: the loop and the records each run at their own
// pace (at N = 10^3 both take about one step's time), and the run waits
// only when every slot is still to be recorded. The accumulator sees the
// same records in the same order as in line, so every figure has the same
// bits.

#include <atomic>
#include <cstdint>
#include <functional>
#include <vector>

#include "perimeter/core/thread_pool.hpp"
#include "perimeter/core/types.hpp"
#include "perimeter/metrics/surveillance.hpp"

namespace perimeter::sim {

class RecordQueue {
 public:
  /// Records into `acc` on `pool`'s last worker (pool.size() >= 2), robots
  /// positions each. Slots: up to 8, about 2^20 positions in all (one for
  /// 10^6 robots).
  RecordQueue(metrics::SurveillanceAccumulator& acc, ThreadPool& pool, std::size_t robots);
  ~RecordQueue();  // joins the job
  RecordQueue(const RecordQueue&) = delete;
  RecordQueue& operator=(const RecordQueue&) = delete;

  /// The slot of the next record to fill (after waiting until it is free):
  /// copy the state's positions into it, then push().
  std::vector<Vec3>& next_slot();
  /// Queues the filled slot as record number pushed() (time t, converged),
  /// starting the job if it is not running. Returns that number.
  std::uint64_t push(double t, bool converged);

  std::uint64_t pushed() const noexcept { return pushed_.load(std::memory_order_relaxed); }
  /// Records done, in order: records 0 .. done() - 1.
  std::uint64_t done() const noexcept { return done_.load(std::memory_order_acquire); }
  /// Waits until records 0 .. n - 1 are done.
  void wait_done(std::uint64_t n);
  /// acc.step() right after record `seq` (done): valid until record
  /// seq + slots() is pushed.
  const metrics::SurveillanceStep& step_after(std::uint64_t seq) const noexcept {
    return slots_[seq % slots_.size()].step;
  }
  std::size_t slots() const noexcept { return slots_.size(); }

 private:
  struct Slot {
    std::vector<Vec3> positions;
    double t = 0.0;
    bool converged = false;
    metrics::SurveillanceStep step;
  };
  void consume() noexcept;  // the forked job
  void ensure_running();

  metrics::SurveillanceAccumulator& acc_;
  ThreadPool& pool_;
  std::vector<Slot> slots_;
  std::atomic<std::uint64_t> pushed_{0};  // written by the run loop only
  std::atomic<std::uint64_t> done_{0};    // written by the job only
  const std::function<void()> job_;
};

}  // namespace perimeter::sim
