// SPDX-License-Identifier: MIT
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace perimeter {

/// A fixed set of worker threads running data-parallel loops.
///
/// parallel_for() splits [0, n) into chunks of a FIXED size (not a size
/// derived from the thread count), so a caller that reduces per chunk and
/// then combines the chunk results in chunk order gets the same bits on any
/// number of threads. Each thread first runs its own contiguous block of
/// chunks (thread t of T: chunks [t C / T, (t + 1) C / T)), the same block
/// in every loop of the same size, so the data a thread wrote in one loop is
/// still in its cache for the next; a thread done with its block takes
/// unclaimed chunks from the others' (load balance). Each chunk is run by
/// exactly one thread. The calling thread works too. Idle workers spin for
/// a short while (kSpin) before they block, so back-to-back loops start
/// without a wake-up latency; the caller spins likewise for the last chunk.
///
/// fork() hands one job to the last worker and returns: the caller goes on
/// beside it (sim::run records the surveillance figures of one state while
/// the engine computes the next). Until the job is done, parallel_for runs
/// on the other threads (the caller alone in a pool of two): the chunks are
/// the same, so are the bits. A loop started after the job finished takes
/// the worker back.
class ThreadPool {
 public:
  /// threads = 0: one per hardware thread. threads = 1: no worker threads,
  /// everything runs on the caller.
  explicit ThreadPool(unsigned threads = 0);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  unsigned size() const noexcept { return static_cast<unsigned>(workers_.size()) + 1; }

  using ChunkFn = std::function<void(std::size_t chunk, std::size_t begin, std::size_t end)>;

  /// Runs fn(c, c * chunk, min(n, (c + 1) * chunk)) for every chunk c of
  /// [0, n) and returns when all are done. fn must not throw.
  void parallel_for(std::size_t n, std::size_t chunk, const ChunkFn& fn);

  static std::size_t chunk_count(std::size_t n, std::size_t chunk) noexcept {
    return chunk == 0 ? 0 : (n + chunk - 1) / chunk;
  }

  /// Starts job() on the last worker and returns at once; with no worker
  /// (size() == 1), runs it on the caller before returning. `job` must stay
  /// alive until join() and must not throw; it must not call this pool. A
  /// second fork() first joins the first. Only the caller of parallel_for
  /// may fork and join.
  void fork(const std::function<void()>& job);
  /// Waits until the forked job (if any) is done. The pool's destructor
  /// joins too.
  void join();
  /// True while a forked job runs (false once it is done, even before join).
  bool forked_running() const noexcept {
    return forked_ && !fork_done_.load(std::memory_order_acquire);
  }

 private:
  void worker_loop(unsigned self);
  void run_chunks(unsigned self);

  /// One thread's block of the current loop: [next, end), claimed chunk by
  /// chunk (by its owner first, then by any thread done with its own).
  struct alignas(64) Block {
    std::atomic<std::size_t> next{0};
    std::size_t end = 0;
  };

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable start_cv_;
  std::condition_variable done_cv_;
  // Written under mutex_; atomic so that a spinning thread can poll them
  // without it (a loop that follows another within microseconds must not
  // wait for a futex wake-up: at N = 10^3 a whole step is ~40 us).
  // generation_ advances by 2 per loop; its low bit says the last worker is
  // not in that loop (it runs a forked job).
  std::atomic<std::size_t> generation_{0};
  std::atomic<std::size_t> busy_{0};
  std::atomic<bool> stop_{false};
  // The current loop.
  const ChunkFn* fn_ = nullptr;
  std::size_t n_ = 0;
  std::size_t chunk_ = 1;
  std::vector<Block> blocks_;  // one per thread; index 0 is the caller
  // The forked job: published by fork_gen_ (under mutex_), done when
  // fork_done_; forked_ is the caller's own record that one was started.
  const std::function<void()>* fork_job_ = nullptr;
  std::atomic<std::size_t> fork_gen_{0};
  std::atomic<bool> fork_done_{true};
  bool forked_ = false;
};

}  // namespace perimeter
