// Timing of the servo loop: histograms of each tick's cost and of how late it started after
// its deadline, and counts of ticks more than 100 us and 1 ms late. Fixed size, no allocation.
#pragma once

#include <array>
#include <bit>
#include <cstdint>

namespace tangible {

// Log-linear histogram of nanosecond values (the HdrHistogram layout, 32 sub-buckets per
// power of two): a value is reported as the upper bound of its bucket, within 3.2% above the
// true value; values below 64 ns are exact. The maximum is kept exactly. Single writer;
// read it after the writer has stopped (or from the writer).
class LatencyHistogram {
 public:
  static constexpr int kSubBits = 5;
  static constexpr std::uint64_t kSub = 1u << kSubBits;
  static constexpr std::size_t kBuckets = (64 - kSubBits) * kSub + kSub;

  void record(std::uint64_t ns) noexcept {
    ++counts_[index(ns)];
    ++count_;
    if (ns > max_) max_ = ns;
    sum_ += ns;
  }

  std::uint64_t count() const noexcept { return count_; }
  std::uint64_t max() const noexcept { return max_; }
  double mean() const noexcept { return count_ == 0 ? 0.0 : static_cast<double>(sum_) / static_cast<double>(count_); }

  // The smallest bucket bound with at least q of the values at or below it (0 <= q <= 1);
  // never above max().
  std::uint64_t quantile(double q) const noexcept {
    if (count_ == 0) return 0;
    const double wanted = q * static_cast<double>(count_);
    std::uint64_t seen = 0;
    for (std::size_t i = 0; i < kBuckets; ++i) {
      seen += counts_[i];
      if (seen > 0 && static_cast<double>(seen) >= wanted) {
        const std::uint64_t bound = upper_bound(i);
        return bound < max_ ? bound : max_;
      }
    }
    return max_;
  }

  void clear() noexcept { *this = LatencyHistogram{}; }

  static std::size_t index(std::uint64_t ns) noexcept {
    if (ns < 2 * kSub) return static_cast<std::size_t>(ns);
    const int top = 63 - std::countl_zero(ns);  // >= kSubBits + 1
    const int shift = top - kSubBits;
    const std::uint64_t sub = (ns >> shift) & (kSub - 1);
    return static_cast<std::size_t>((static_cast<std::uint64_t>(shift) + 1) * kSub + sub);
  }
  // The largest value that falls in bucket i.
  static std::uint64_t upper_bound(std::size_t i) noexcept {
    if (i < 2 * kSub) return i;
    const std::uint64_t shift = i / kSub - 1;
    const std::uint64_t sub = i % kSub;
    return ((kSub + sub + 1) << shift) - 1;
  }

 private:
  std::array<std::uint64_t, kBuckets> counts_{};
  std::uint64_t count_ = 0;
  std::uint64_t max_ = 0;
  std::uint64_t sum_ = 0;
};

// p50, p99, p99.9 and the maximum, in ns.
struct LatencySummary {
  std::uint64_t p50 = 0, p99 = 0, p999 = 0, max = 0;
  double mean = 0;
};
inline LatencySummary summarize(const LatencyHistogram& h) {
  return {h.quantile(0.5), h.quantile(0.99), h.quantile(0.999), h.max(), h.mean()};
}

// Whether a warm-up fits in the time left before a deadline (ServoConfig::warm_detector): its
// cost is guessed from the recent ones, a maximum that decays by an eighth a tick, so one long
// warm-up holds the next few back. One that still ran past its deadline (it delayed the very
// tick it was for) holds the next ones back for 1, 2, 4, ... up to 64 ticks, doubling while the
// warm-ups that run keep overrunning: a warm-up on a fast slide over a fine mesh is long, and a
// run of them that each just miss would otherwise overrun every few ticks
// (docs/experiments/2026-12-warm-up-in-the-spin.md).
class WarmGate {
 public:
  static constexpr std::uint32_t kMaxHold = 64;

  // `time_left_ns` <= 0: the tick is due.
  bool fits(std::int64_t time_left_ns) noexcept {
    if (hold_ > 0) {
      --hold_;
      decay();
      return false;
    }
    const bool ok = time_left_ns > 0 && time_left_ns >= expected_ns_;
    if (!ok) decay();
    return ok;
  }
  // A warm-up took `took_ns` where `time_left_ns` was left before its deadline.
  void ran(std::int64_t took_ns, std::int64_t time_left_ns) noexcept {
    decay();
    if (took_ns > expected_ns_) expected_ns_ = took_ns;
    if (took_ns > time_left_ns) {
      backoff_ = backoff_ == 0 ? 1 : (2 * backoff_ < kMaxHold ? 2 * backoff_ : kMaxHold);
      hold_ = backoff_;
    } else {
      backoff_ = 0;
    }
  }
  void reset() noexcept { *this = WarmGate{}; }

 private:
  void decay() noexcept { expected_ns_ -= expected_ns_ / 8; }
  std::int64_t expected_ns_ = 0;
  std::uint32_t hold_ = 0, backoff_ = 0;
};

// Per-tick timing of the loop, recorded by the servo thread.
struct TickTiming {
  static constexpr std::uint64_t kLate100us = 100'000;
  static constexpr std::uint64_t kLate1ms = 1'000'000;

  LatencyHistogram cost_ns;             // from wake-up to the device write returning
  LatencyHistogram lateness_ns;         // wake-up minus deadline (0 when early)
  LatencyHistogram warm_ns;             // the detector's warm-up in the spin before the deadline, when it ran
  std::uint64_t late_100us = 0;         // ticks that started more than 100 us after their deadline
  std::uint64_t late_1ms = 0;           // ... more than 1 ms
  std::uint64_t skipped_deadlines = 0;  // deadlines given up after an overrun of a whole period
  std::uint64_t warm_skips = 0;         // warm-ups skipped: the tick was due, or WarmGate said it would not fit
  std::uint64_t warm_overruns = 0;      // warm-ups that ended past their deadline

  void record(std::uint64_t cost, std::uint64_t lateness) noexcept {
    cost_ns.record(cost);
    lateness_ns.record(lateness);
    if (lateness > kLate100us) ++late_100us;
    if (lateness > kLate1ms) ++late_1ms;
  }
};

}  // namespace tangible
