// SPDX-License-Identifier: MIT
#include "perimeter/core/thread_pool.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <thread>
#include <vector>

namespace perimeter {
namespace {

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
    std::vector<double> part(ThreadPool::chunk_count(n, chunk), 0.0);
    for (int rep = 0; rep < 5; ++rep) {
      pool.parallel_for(n, chunk, [&](std::size_t c, std::size_t b, std::size_t e) {
        double s = 0;
        for (std::size_t i = b; i < e; ++i) s += x[i];
        part[c] = s;
      });
      double total = 0;
      for (const double p : part) total += p;
      sums.push_back(total);
    }
  }
  for (const double s : sums) EXPECT_EQ(s, sums[0]);
}

}  // namespace
}  // namespace perimeter
