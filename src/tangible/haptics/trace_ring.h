// A preallocated single-producer single-consumer ring: the servo thread pushes one sample per
// tick without waiting, another thread drains it; a push into a full ring is counted as lost.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <span>
#include <type_traits>

namespace tangible {

// Lamport's bounded queue with cached indices (as in Rigtorp's SPSCQueue and folly's
// ProducerConsumerQueue): the producer writes the slot then publishes `head_` with release;
// the consumer acquires `head_`, reads, then publishes `tail_`. Capacity is rounded up to a
// power of two; all memory is allocated in the constructor.
template <typename T>
class SpscRing {
  static_assert(std::is_trivially_copyable_v<T>, "the ring carries plain samples");

 public:
  explicit SpscRing(std::size_t capacity) {
    std::size_t c = 2;
    while (c < capacity) c <<= 1;
    capacity_ = c;
    mask_ = c - 1;
    slots_ = std::make_unique<T[]>(c);
  }
  SpscRing(const SpscRing&) = delete;
  SpscRing& operator=(const SpscRing&) = delete;

  // Producer only. false (and the sample counted as lost) when the ring is full.
  bool push(const T& sample) noexcept {
    const std::uint64_t head = head_.load(std::memory_order_relaxed);
    if (head - tail_cache_ >= capacity_) {
      tail_cache_ = tail_.load(std::memory_order_acquire);
      if (head - tail_cache_ >= capacity_) {
        lost_.fetch_add(1, std::memory_order_relaxed);
        return false;
      }
    }
    slots_[head & mask_] = sample;
    head_.store(head + 1, std::memory_order_release);
    return true;
  }

  // Consumer only: copies up to out.size() samples, oldest first; returns how many.
  std::size_t pop(std::span<T> out) noexcept {
    const std::uint64_t tail = tail_.load(std::memory_order_relaxed);
    if (head_cache_ == tail) head_cache_ = head_.load(std::memory_order_acquire);
    std::size_t n = static_cast<std::size_t>(head_cache_ - tail);
    if (n > out.size()) n = out.size();
    for (std::size_t i = 0; i < n; ++i) out[i] = slots_[(tail + i) & mask_];
    tail_.store(tail + n, std::memory_order_release);
    return n;
  }

  std::size_t capacity() const noexcept { return capacity_; }
  std::uint64_t lost() const noexcept { return lost_.load(std::memory_order_relaxed); }
  std::uint64_t pushed() const noexcept { return head_.load(std::memory_order_acquire); }
  // Approximate from another thread; exact when both sides are idle.
  std::size_t size() const noexcept {
    return static_cast<std::size_t>(head_.load(std::memory_order_acquire) - tail_.load(std::memory_order_acquire));
  }

 private:
  std::size_t capacity_ = 0;
  std::size_t mask_ = 0;
  std::unique_ptr<T[]> slots_;
  alignas(64) std::atomic<std::uint64_t> head_{0};  // written by the producer
  std::uint64_t tail_cache_ = 0;                    // producer's view of tail_
  std::atomic<std::uint64_t> lost_{0};
  alignas(64) std::atomic<std::uint64_t> tail_{0};  // written by the consumer
  std::uint64_t head_cache_ = 0;                    // consumer's view of head_
};

}  // namespace tangible
