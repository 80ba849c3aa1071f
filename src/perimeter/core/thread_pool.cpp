// SPDX-License-Identifier: MIT
#include "perimeter/core/thread_pool.hpp"

#include "perimeter/core/spin.hpp"

#include <algorithm>
#include <chrono>

namespace perimeter {

ThreadPool::ThreadPool(unsigned threads) {
  if (threads == 0) threads = std::max(1u, std::thread::hardware_concurrency());
  blocks_ = std::vector<Block>(threads);
  for (unsigned k = 1; k < threads; ++k) workers_.emplace_back([this, k] { worker_loop(k); });
}

ThreadPool::~ThreadPool() {
  join();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_.store(true, std::memory_order_release);
  }
  start_cv_.notify_all();
  for (auto& w : workers_) w.join();
}

void ThreadPool::run_chunks(unsigned self) {
  const std::size_t threads = blocks_.size();
  for (std::size_t k = 0; k < threads; ++k) {  // own block first, then the others'
    Block& b = blocks_[(self + k) % threads];
    for (;;) {
      const std::size_t c = b.next.fetch_add(1, std::memory_order_relaxed);
      if (c >= b.end) break;
      const std::size_t begin = c * chunk_;
      (*fn_)(c, begin, std::min(n_, begin + chunk_));
    }
  }
}

namespace {

// How long a thread polls before it blocks on a condition variable.
constexpr auto kSpin = std::chrono::microseconds(100);

// Polls done() for up to kSpin; true when it became true.
template <class Done>
bool spin_until(Done&& done) noexcept {
  return perimeter::spin_until(done, kSpin);
}

}  // namespace

void ThreadPool::worker_loop(unsigned self) {
  const bool forks = self + 1 == blocks_.size();  // the last worker runs the forked jobs
  std::size_t seen = 0, fork_seen = 0;
  for (;;) {
    const auto started = [&] {
      return stop_.load(std::memory_order_acquire) || generation_.load(std::memory_order_acquire) != seen ||
             (forks && fork_gen_.load(std::memory_order_acquire) != fork_seen);
    };
    if (!spin_until(started)) {
      std::unique_lock<std::mutex> lock(mutex_);
      start_cv_.wait(lock, started);
    }
    if (stop_.load(std::memory_order_acquire)) return;
    if (forks && fork_gen_.load(std::memory_order_acquire) != fork_seen) {
      fork_seen = fork_gen_.load(std::memory_order_acquire);
      (*fork_job_)();
      fork_done_.store(true, std::memory_order_release);
      std::lock_guard<std::mutex> lock(mutex_);  // the caller may be blocked in join()
      done_cv_.notify_all();
      continue;
    }
    const std::size_t g = generation_.load(std::memory_order_acquire);
    if (g == seen) continue;
    seen = g;
    if (forks && (g & 1u)) continue;  // a loop run without this worker (it was forked)
    run_chunks(self);
    if (busy_.fetch_sub(1, std::memory_order_acq_rel) == 1) {
      // The caller may be blocked (it spun out): wake it under the lock, so
      // that the wake-up cannot fall between its check and its wait.
      std::lock_guard<std::mutex> lock(mutex_);
      done_cv_.notify_one();
    }
  }
}

void ThreadPool::fork(const std::function<void()>& job) {
  join();
  if (workers_.empty()) {
    job();
    return;
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    fork_job_ = &job;
    fork_done_.store(false, std::memory_order_relaxed);
    forked_ = true;
    fork_gen_.fetch_add(1, std::memory_order_acq_rel);
  }
  start_cv_.notify_all();
}

void ThreadPool::join() {
  if (!forked_) return;
  const auto done = [&] { return fork_done_.load(std::memory_order_acquire); };
  if (!spin_until(done)) {
    std::unique_lock<std::mutex> lock(mutex_);
    done_cv_.wait(lock, done);
  }
  forked_ = false;
  fork_job_ = nullptr;
}

void ThreadPool::parallel_for(std::size_t n, std::size_t chunk, const ChunkFn& fn) {
  if (n == 0) return;
  chunk = std::max<std::size_t>(1, chunk);
  if (forked_ && fork_done_.load(std::memory_order_acquire)) join();  // the worker is free again
  const std::size_t workers = workers_.size() - (forked_ ? 1 : 0);  // those in this loop
  if (workers == 0 || n <= chunk) {
    for (std::size_t c = 0, b = 0; b < n; ++c, b += chunk) fn(c, b, std::min(n, b + chunk));
    return;
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    fn_ = &fn;
    n_ = n;
    chunk_ = chunk;
    const std::size_t chunks = chunk_count(n, chunk), threads = workers + 1;
    for (std::size_t t = 0; t < blocks_.size(); ++t) {  // the forked worker's block (the last) stays empty
      blocks_[t].next.store(t < threads ? t * chunks / threads : chunks, std::memory_order_relaxed);
      blocks_[t].end = t < threads ? (t + 1) * chunks / threads : chunks;
    }
    busy_.store(workers, std::memory_order_relaxed);
    // Publishes the loop to spinning workers; the low bit: without the last.
    const std::size_t g = generation_.load(std::memory_order_relaxed);
    generation_.store((g | 1u) + 1u + (forked_ ? 1u : 0u), std::memory_order_release);
  }
  start_cv_.notify_all();
  run_chunks(0);
  const auto done = [&] { return busy_.load(std::memory_order_acquire) == 0; };
  if (!spin_until(done)) {
    std::unique_lock<std::mutex> lock(mutex_);
    done_cv_.wait(lock, done);
  }
  fn_ = nullptr;
}

}  // namespace perimeter
