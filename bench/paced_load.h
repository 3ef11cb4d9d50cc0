// What the paced benchmarks share: a thread that keeps the caches cold, as the renderer does
// in the real program, the 1 kHz deadlines, and the percentile of a sorted sample.
#pragma once

#include <time.h>

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <thread>
#include <vector>

namespace tangible::bench {

// Streams through a buffer much larger than the caches while a paced run goes on, so the data
// a 1 kHz tick reads is cold between ticks.
class MemoryStreamer {
 public:
  explicit MemoryStreamer(bool on) {
    if (!on) return;
    thread_ = std::thread([this] {
      std::vector<std::uint64_t> buffer(64u << 20);  // 512 MB
      std::uint64_t sum = 0;
      while (!stop_.load(std::memory_order_relaxed))
        for (std::size_t i = 0; i < buffer.size() && !stop_.load(std::memory_order_relaxed); i += 8) {
          sum += buffer[i];
          buffer[i] = sum;
        }
      sink_.store(sum);
    });
  }
  ~MemoryStreamer() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }
  MemoryStreamer(const MemoryStreamer&) = delete;
  MemoryStreamer& operator=(const MemoryStreamer&) = delete;

 private:
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> sink_{0};
  std::thread thread_;
};

// A 1 kHz clock of absolute deadlines (CLOCK_MONOTONIC): wait_next() sleeps to the next one.
class MillisecondTicks {
 public:
  MillisecondTicks() { clock_gettime(CLOCK_MONOTONIC, &deadline_); }
  void wait_next() {
    deadline_.tv_nsec += 1000000;
    if (deadline_.tv_nsec >= 1000000000) {
      deadline_.tv_nsec -= 1000000000;
      ++deadline_.tv_sec;
    }
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &deadline_, nullptr);
  }

 private:
  timespec deadline_{};
};

// The q-quantile of an ascending sample (0 when empty).
inline double percentile(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) return 0;
  const std::size_t i = std::min(sorted.size() - 1, static_cast<std::size_t>(q * double(sorted.size())));
  return sorted[i];
}

}  // namespace tangible::bench
