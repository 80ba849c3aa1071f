// SPDX-License-Identifier: MIT
#include "perimeter/core/thread_pool.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <functional>
#include <thread>
#include <vector>

namespace perimeter {
namespace {

// sum of x, per chunk on the pool, then the chunks' sums in chunk order.
double chunk_ordered_sum(ThreadPool& pool, const std::vector<double>& x, std::size_t chunk) {
  std::vector<double> part(ThreadPool::chunk_count(x.size(), chunk), 0.0);
  pool.parallel_for(x.size(), chunk, [&](std::size_t c, std::size_t b, std::size_t e) {
    double s = 0;
    for (std::size_t i = b; i < e; ++i) s += x[i];
    part[c] = s;
  });
  double total = 0;
  for (const double p : part) total += p;
  return total;
}

// Every index is visited exactly once, chunk boundaries are fixed.
TEST(ThreadPool, VisitsEveryIndexOnce) {
  for (const unsigned threads : {1u, 2u, 4u}) {
    ThreadPool pool(threads);
    for (const std::size_t n : {1u, 7u, 1000u, 100003u}) {
      std::vector<int> hits(n, 0);
      pool.parallel_for(n, 64, [&](std::size_t c, std::size_t b, std::size_t e) {
        EXPECT_EQ(b, c * 64);
        EXPECT_EQ(e, std::min<std::size_t>(n, b + 64));
        for (std::size_t i = b; i < e; ++i) ++hits[i];
      });
      for (std::size_t i = 0; i < n; ++i) ASSERT_EQ(hits[i], 1) << i;
    }
  }
}

// Loops back to back (workers still spinning), after pauses longer than the
// spin (workers blocked), and with chunks that finish long after the
// caller's: every loop runs every chunk once and returns only when all are
// done, whichever path woke the threads.
TEST(ThreadPool, BackToBackAndAfterSleepsRunEveryChunkOnce) {
  for (const unsigned threads : {2u, 3u}) {
    ThreadPool pool(threads);
    std::vector<std::atomic<int>> hits(40);
    for (int round = 0; round < 300; ++round) {
      for (auto& h : hits) h.store(0);
      pool.parallel_for(hits.size() * 8, 8, [&](std::size_t c, std::size_t, std::size_t) {
        if (round % 50 == 7 && c == 3) std::this_thread::sleep_for(std::chrono::milliseconds(2));
        hits[c].fetch_add(1);
      });
      for (std::size_t c = 0; c < hits.size(); ++c) ASSERT_EQ(hits[c].load(), 1) << "round " << round << " chunk " << c;
      if (round % 60 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(3));  // workers block
    }
  }
}

// A per-chunk reduction combined in chunk order gives the same bits on any
// number of threads (a floating sum whose value depends on the order).
TEST(ThreadPool, ChunkOrderedReductionIsThreadCountIndependent) {
  const std::size_t n = 200000, chunk = 4096;
  std::vector<double> x(n);
  for (std::size_t i = 0; i < n; ++i) x[i] = std::sin(static_cast<double>(i)) * std::pow(10.0, static_cast<double>(i % 17) - 8);
  std::vector<double> sums;
  for (const unsigned threads : {1u, 2u, 3u, 8u}) {
    ThreadPool pool(threads);
    for (int rep = 0; rep < 5; ++rep) sums.push_back(chunk_ordered_sum(pool, x, chunk));
  }
  for (const double s : sums) EXPECT_EQ(s, sums[0]);
}

// A forked job runs on another thread beside the caller's loops: a loop
// started while the job waits (here: for that very loop to end) runs every
// chunk on the other threads, and join() returns once the job is done.
TEST(ThreadPool, ForkedJobRunsBesideLoopsThatDoNotNeedIt) {
  for (const unsigned threads : {1u, 2u, 3u, 4u}) {
    ThreadPool pool(threads);
    for (int round = 0; round < 200; ++round) {
      std::atomic<bool> loop_done{false}, job_done{false};
      std::thread::id job_thread;
      const std::function<void()> job = [&] {
        job_thread = std::this_thread::get_id();
        if (threads > 1) {
          const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
          while (!loop_done.load() && std::chrono::steady_clock::now() < until) std::this_thread::yield();
        }
        job_done.store(true);
      };
      pool.fork(job);
      if (threads == 1) {
        EXPECT_TRUE(job_done.load());  // no worker: run at once, on the caller
      }
      std::vector<int> hits(1000, 0);
      pool.parallel_for(hits.size(), 16, [&](std::size_t, std::size_t b, std::size_t e) {
        for (std::size_t i = b; i < e; ++i) ++hits[i];
      });
      loop_done.store(true);
      pool.join();
      ASSERT_TRUE(job_done.load()) << threads << " threads, round " << round;
      EXPECT_TRUE(threads == 1 ? job_thread == std::this_thread::get_id() : job_thread != std::this_thread::get_id());
      for (std::size_t i = 0; i < hits.size(); ++i) ASSERT_EQ(hits[i], 1) << i;
      if (round % 50 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));  // workers block
    }
  }
}

// Once the forked job is done, the next loop takes its worker back: in a
// pool of two, chunk 0 (the caller's) waits for chunk 1 to start, which only
// the worker can do while the caller is in chunk 0.
TEST(ThreadPool, LoopAfterTheForkedJobEndsUsesEveryThread) {
  ThreadPool pool(2);
  for (int round = 0; round < 50; ++round) {
    const std::function<void()> job = [] {};
    pool.fork(job);
    while (pool.forked_running()) std::this_thread::yield();
    std::atomic<bool> second_started{false};
    bool met = false;
    pool.parallel_for(2, 1, [&](std::size_t c, std::size_t, std::size_t) {
      if (c == 1) {
        second_started.store(true);
        return;
      }
      const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(5);
      while (!second_started.load() && std::chrono::steady_clock::now() < until) std::this_thread::yield();
      met = second_started.load();
    });
    ASSERT_TRUE(met) << "round " << round;
  }
}

// Forks, loops and joins in any order give each loop's chunk-ordered sum the
// same bits as a pool that never forked, and every job runs exactly once.
TEST(ThreadPool, ForksInterleavedWithLoopsKeepTheBitsAndRunEachJobOnce) {
  const std::size_t n = 50000, chunk = 512;
  std::vector<double> x(n);
  for (std::size_t i = 0; i < n; ++i) x[i] = std::cos(static_cast<double>(i)) * std::pow(10.0, static_cast<double>(i % 13) - 6);
  auto loop_sum = [&](ThreadPool& pool) { return chunk_ordered_sum(pool, x, chunk); };
  ThreadPool plain(1);
  const double expected = loop_sum(plain);
  for (const unsigned threads : {2u, 3u}) {
    ThreadPool pool(threads);
    std::atomic<int> runs{0};
    const std::function<void()> job = [&] {
      volatile double s = 0;
      for (int i = 0; i < 2000; ++i) s = s + std::sqrt(static_cast<double>(i));
      runs.fetch_add(1);
    };
    int forks = 0;
    for (int round = 0; round < 300; ++round) {
      if (round % 3 != 2) {
        pool.fork(job);  // a fork while one runs joins it first
        ++forks;
      }
      ASSERT_EQ(loop_sum(pool), expected) << threads << " threads, round " << round;
      if (round % 5 == 0) pool.join();
      EXPECT_FALSE(pool.forked_running() && round % 5 == 0);
    }
    pool.join();
    EXPECT_EQ(runs.load(), forks);
  }
}

}  // namespace
}  // namespace perimeter
