// What the paced benchmarks share: a thread that keeps the caches cold, as the renderer does
// in the real program, the 1 kHz deadlines, and the percentile of a sorted sample.
#pragma once

#include <time.h>

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <thread>
#include <vector>

#include "tangible/haptics/servo_loop.h"
#include "tangible/haptics/tick_timing.h"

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
// The calling thread's timer slack is set to 1 ns, as the servo thread's is: the kernel's
// default of 50 us would make a sleep end that late past its deadline on purpose.
class MillisecondTicks {
 public:
  MillisecondTicks() {
    use_least_timer_slack();
    clock_gettime(CLOCK_MONOTONIC, &deadline_);
  }
  void wait_next() {
    advance();
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &deadline_, nullptr);
  }
  // As the servo loop waits: sleeps to `lead_ns` before the next deadline, runs `in_spin`
  // there (the loop's warm-up), then spins on the clock to the deadline. Like the loop, it
  // skips the warm-up when the sleep ended past the deadline, or closer to it than recent
  // warm-ups took (WarmGate). Returns how long `in_spin` took in ns, or -1 when it was skipped.
  template <typename F>
  std::int64_t wait_next_spinning(std::int64_t lead_ns, F&& in_spin) {
    advance();
    const std::int64_t deadline = ns(deadline_);
    const std::int64_t wake = deadline - lead_ns;
    const timespec wake_ts{static_cast<time_t>(wake / 1000000000), static_cast<long>(wake % 1000000000)};
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &wake_ts, nullptr);
    const std::int64_t t0 = now();
    if (!gate_.fits(deadline - t0)) {  // as ServoLoop's warm_detector
      ++(t0 >= deadline ? woke_late_ : skipped_);
      while (now() < deadline) {}
      return -1;
    }
    in_spin();
    const std::int64_t t1 = now();
    gate_.ran(t1 - t0, deadline - t0);
    overran_ += t1 > deadline ? 1 : 0;
    while (now() < deadline) {}
    return t1 - t0;
  }
  // Ticks whose sleep ended past the deadline, warm-ups skipped for want of time, and warm-ups
  // that ran past the deadline (that tick started late by the overrun).
  std::uint64_t woke_late() const { return woke_late_; }
  std::uint64_t skipped() const { return skipped_; }
  std::uint64_t overran() const { return overran_; }

 private:
  void advance() {
    deadline_.tv_nsec += 1000000;
    if (deadline_.tv_nsec >= 1000000000) {
      deadline_.tv_nsec -= 1000000000;
      ++deadline_.tv_sec;
    }
  }
  static std::int64_t ns(const timespec& ts) { return std::int64_t(ts.tv_sec) * 1000000000 + ts.tv_nsec; }
  static std::int64_t now() {
    timespec ts{};
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ns(ts);
  }
  timespec deadline_{};
  std::uint64_t woke_late_ = 0, skipped_ = 0, overran_ = 0;
  WarmGate gate_;
};

// The q-quantile of an ascending sample (0 when empty).
inline double percentile(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) return 0;
  const std::size_t i = std::min(sorted.size() - 1, static_cast<std::size_t>(q * double(sorted.size())));
  return sorted[i];
}

}  // namespace tangible::bench
