// The seqlock state channel and the SPSC trace ring between two real threads (run under TSan).
#include <atomic>
#include <chrono>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "tangible/haptics/state_channel.h"
#include "tangible/haptics/trace_ring.h"

namespace tangible {
namespace {

// Every field derives from one counter, so a torn copy shows as fields that disagree.
struct Stamp {
  std::uint64_t a = 0;
  float b[13] = {};
  std::uint32_t c = 0;
  std::uint64_t d = 0;
};
Stamp make_stamp(std::uint64_t i) {
  Stamp s;
  s.a = i;
  for (int k = 0; k < 13; ++k) s.b[k] = static_cast<float>(i % 100000) + static_cast<float>(k);
  s.c = static_cast<std::uint32_t>(i * 2654435761u);
  s.d = ~i;
  return s;
}
bool consistent(const Stamp& s) {
  if (s.d != ~s.a || s.c != static_cast<std::uint32_t>(s.a * 2654435761u)) return false;
  for (int k = 0; k < 13; ++k)
    if (s.b[k] != static_cast<float>(s.a % 100000) + static_cast<float>(k)) return false;
  return true;
}

void spin_for(std::chrono::nanoseconds d) {
  const auto until = std::chrono::steady_clock::now() + d;
  while (std::chrono::steady_clock::now() < until) {}
}

TEST(StateChannel, ReadsWhatWasPublished) {
  StateChannel<Stamp> channel;
  EXPECT_EQ(channel.version(), 0u);
  channel.publish(make_stamp(41));
  channel.publish(make_stamp(42));
  const Stamp s = channel.read();
  EXPECT_EQ(s.a, 42u);
  EXPECT_TRUE(consistent(s));
  EXPECT_EQ(channel.version(), 2u);
}

// Many fast publishes against a reader copying as fast as it can.
TEST(StateChannel, ReaderNeverSeesATornValue) {
  StateChannel<Stamp> channel(make_stamp(0));
  std::atomic<bool> stop{false};
  std::thread writer([&] {
    for (std::uint64_t i = 1; !stop.load(std::memory_order_relaxed); ++i) channel.publish(make_stamp(i));
  });
  std::uint64_t reads = 0, torn = 0, last = 0, backwards = 0;
  // 0.3 s of reads, longer (up to 5 s) until there are 1,001: under TSan on a loaded machine
  // a read can take 300 us; a reader the writer starves still ends the loop, at 5 s.
  const auto start = std::chrono::steady_clock::now();
  const auto enough = start + std::chrono::milliseconds(300), at_most = start + std::chrono::seconds(5);
  for (auto now = start; now < enough || (reads <= 1000 && now < at_most); now = std::chrono::steady_clock::now()) {
    const Stamp s = channel.read();
    ++reads;
    if (!consistent(s)) ++torn;
    if (s.a < last) ++backwards;
    last = s.a;
  }
  stop = true;
  writer.join();
  EXPECT_GT(reads, 1000u) << "the reader was starved";
  EXPECT_EQ(torn, 0u);
  EXPECT_EQ(backwards, 0u);  // one writer: values only move forward
}

// A slow reader (spins between reads) and a writer that pauses at random: neither waits for
// the other, and the values seen still only go forward and are whole.
TEST(StateChannel, SlowReaderAndSlowWriterStress) {
  StateChannel<Stamp> channel(make_stamp(0));
  std::atomic<bool> stop{false};
  std::atomic<std::uint64_t> published{0};
  std::thread writer([&] {
    std::uint64_t i = 1;
    while (!stop.load(std::memory_order_relaxed)) {
      channel.publish(make_stamp(i));
      published.store(i++, std::memory_order_relaxed);
      if (i % 7 == 0) spin_for(std::chrono::microseconds(50));
    }
  });
  std::uint64_t torn = 0, reads = 0, failed_tries = 0, last = 0;
  const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(300);
  while (std::chrono::steady_clock::now() < until) {
    Stamp s;
    if (!channel.try_read(s)) {
      ++failed_tries;
      continue;
    }
    ++reads;
    if (!consistent(s) || s.a < last) ++torn;
    last = s.a;
    spin_for(std::chrono::microseconds(reads % 3 == 0 ? 200 : 5));
  }
  stop = true;
  writer.join();
  EXPECT_GT(reads, 100u);
  EXPECT_EQ(torn, 0u);
  EXPECT_GT(published.load(), reads);  // the writer was never held back by the slow reader
}

TEST(SpscRing, KeepsOrderAndCountsLostWhenFull) {
  SpscRing<std::uint64_t> ring(5);
  EXPECT_EQ(ring.capacity(), 8u);
  for (std::uint64_t i = 0; i < 11; ++i) ring.push(i);
  EXPECT_EQ(ring.lost(), 3u);
  std::vector<std::uint64_t> out(20);
  ASSERT_EQ(ring.pop(std::span<std::uint64_t>(out)), 8u);
  for (std::uint64_t i = 0; i < 8; ++i) EXPECT_EQ(out[i], i);
  EXPECT_TRUE(ring.push(99));
  ASSERT_EQ(ring.pop(std::span<std::uint64_t>(out)), 1u);
  EXPECT_EQ(out[0], 99u);
}

// A producer at full speed against a consumer that drains slowly: every sample is either
// received, in order and intact, or counted as lost: received + lost == pushed attempts.
TEST(SpscRing, SlowConsumerLosesOnlyWhatIsCounted) {
  struct Sample {
    std::uint64_t index;
    std::uint64_t check;
  };
  SpscRing<Sample> ring(256);
  constexpr std::uint64_t kAttempts = 200000;
  std::atomic<bool> done{false};
  std::thread producer([&] {
    for (std::uint64_t i = 0; i < kAttempts; ++i) {
      ring.push({i, i * 31 + 7});
      if (i % 1000 == 0) std::this_thread::yield();
    }
    done = true;
  });
  std::uint64_t received = 0, bad = 0, last = 0;
  bool first = true;
  std::vector<Sample> buffer(64);
  while (true) {
    const bool finished = done.load();
    const std::size_t n = ring.pop(std::span<Sample>(buffer));
    for (std::size_t i = 0; i < n; ++i) {
      if (buffer[i].check != buffer[i].index * 31 + 7 || (!first && buffer[i].index <= last)) ++bad;
      last = buffer[i].index;
      first = false;
    }
    received += n;
    if (finished && n == 0) break;
    spin_for(std::chrono::microseconds(20));
  }
  producer.join();
  EXPECT_EQ(bad, 0u);
  EXPECT_GT(ring.lost(), 0u);  // the consumer was slow enough to lose some
  EXPECT_EQ(received + ring.lost(), kAttempts);
}

}  // namespace
}  // namespace tangible
