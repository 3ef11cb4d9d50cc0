// Latest-value handoff from one writer thread (the servo loop) to any number of readers (the
// graphics thread): a seqlock over a small trivially copyable value; neither side ever waits.
#pragma once

#include <atomic>
#include <cstdint>
#include <cstring>
#include <type_traits>

namespace tangible {

// Seqlock (Lameter 2005; memory orders after Boehm, "Can seqlocks get along with programming
// language memory models?", 2012, without standalone fences, which TSan does not model). The
// payload is stored as atomic 64-bit words (release stores, acquire loads: plain moves on
// x86), so a reader racing the writer copies a possibly mixed value, detects it by the
// sequence number and retries: it never returns a torn value, and there is no data race in
// the C++ memory model (TSan-clean). A reader that sees any word of a new value also sees the
// odd sequence number stored before it. publish() is wait-free; try_read() fails only while a
// write is in flight. Single writer; readers may be many.
template <typename T>
class StateChannel {
  static_assert(std::is_trivially_copyable_v<T>, "StateChannel carries plain values");
  static constexpr std::size_t kWords = (sizeof(T) + sizeof(std::uint64_t) - 1) / sizeof(std::uint64_t);

 public:
  StateChannel() {
    for (auto& w : words_) w.store(0, std::memory_order_relaxed);
  }
  explicit StateChannel(const T& initial) : StateChannel() { publish(initial); }

  // Writer thread only. noexcept, no allocation, no lock.
  void publish(const T& value) noexcept {
    std::uint64_t buffer[kWords] = {};
    std::memcpy(buffer, &value, sizeof(T));
    const std::uint64_t s = seq_.load(std::memory_order_relaxed);
    seq_.store(s + 1, std::memory_order_relaxed);  // odd: write in progress
    for (std::size_t i = 0; i < kWords; ++i) words_[i].store(buffer[i], std::memory_order_release);
    seq_.store(s + 2, std::memory_order_release);
  }

  // One attempt: true and `out` set when no write overlapped the copy.
  bool try_read(T& out) const noexcept {
    const std::uint64_t s0 = seq_.load(std::memory_order_acquire);
    if ((s0 & 1u) != 0) return false;
    std::uint64_t buffer[kWords];
    for (std::size_t i = 0; i < kWords; ++i) buffer[i] = words_[i].load(std::memory_order_acquire);
    if (seq_.load(std::memory_order_relaxed) != s0) return false;  // ordered after the acquires
    std::memcpy(&out, buffer, sizeof(T));
    return true;
  }

  // Retries until a consistent copy (a write takes well under a microsecond).
  T read() const noexcept {
    T out;
    while (!try_read(out)) {}
    return out;
  }

  // Number of values published so far.
  std::uint64_t version() const noexcept { return seq_.load(std::memory_order_acquire) / 2; }

 private:
  alignas(64) std::atomic<std::uint64_t> seq_{0};
  std::atomic<std::uint64_t> words_[kWords];
};

}  // namespace tangible
