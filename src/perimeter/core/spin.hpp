// SPDX-License-Identifier: MIT
#pragma once
// Short busy waits between threads (ThreadPool, sim::RecordQueue): a loop
// that follows another within microseconds must not pay a futex wake-up.

#include <chrono>
#include <thread>

namespace perimeter {

/// One pause of a busy wait (x86 PAUSE; elsewhere a yield).
inline void cpu_relax() noexcept {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#else
  std::this_thread::yield();
#endif
}

/// Polls done() for up to `timeout` (the clock read every 64 polls); true
/// when it became true.
template <class Done>
bool spin_until(Done&& done, std::chrono::microseconds timeout) noexcept {
  const auto until = std::chrono::steady_clock::now() + timeout;
  for (unsigned k = 1;; ++k) {
    if (done()) return true;
    cpu_relax();
    if ((k & 63u) == 0 && std::chrono::steady_clock::now() >= until) return done();
  }
}

}  // namespace perimeter
