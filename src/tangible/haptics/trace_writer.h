// Drains the servo loop's trace ring in its own thread: streams TRACE.csv (through
// write_file_atomic: a temporary file renamed at the end) and judges each tick for pop-throughs.
#pragma once

#include <atomic>
#include <cstdint>
#include <string>
#include <thread>

#include "tangible/collision/pop_through_oracle.h"
#include "tangible/core/expected.h"
#include "tangible/core/file_io.h"
#include "tangible/haptics/servo_loop.h"
#include "tangible/haptics/tick_timing.h"
#include "tangible/haptics/trace_ring.h"

namespace tangible {

struct TraceWriterOptions {
  std::string path;                          // empty: judge and count only, write nothing
  const PopThroughOracle* oracle = nullptr;  // null: no pop-through judging
  int poll_ms = 5;                           // sleep between drains when the ring is empty
};

struct TraceSummary {
  std::uint64_t samples = 0;
  std::uint64_t contact_ticks = 0;
  std::uint64_t pop_throughs = 0;            // ticks the oracle judged (issue 3, sec. 5)
  std::uint64_t judged_ticks = 0;            // ticks with a previous tick of the same world to judge against
  std::uint64_t first_pop_through_tick = 0;  // valid when pop_throughs > 0
  std::uint64_t gaps = 0;                    // places where tick numbers jump (lost samples)
  LatencyHistogram query_ns;                 // the collision query's cost per tick (trace rows)
};

// Thread: start() launches the drain thread; finish() (owner thread) waits until the ring is
// empty after the producer has stopped, closes the file and returns the write's status. The
// pop-through oracle is not real-time, which is why it runs here and not on the servo thread.
class TraceWriter {
 public:
  TraceWriter(SpscRing<TraceSample>& ring, TraceWriterOptions options);
  ~TraceWriter();  // finish()
  TraceWriter(const TraceWriter&) = delete;
  TraceWriter& operator=(const TraceWriter&) = delete;

  void start();
  // Call after the producer stopped pushing. Idempotent; returns the first error.
  Status finish();
  // After finish().
  const TraceSummary& summary() const { return summary_; }

 private:
  void run();
  Status drain_into(std::string* text, FileWriter* out);
  void judge(const TraceSample& s);

  SpscRing<TraceSample>& ring_;
  TraceWriterOptions options_;
  TraceSummary summary_;
  Status status_;
  bool have_previous_ = false;
  TraceSample previous_;
  std::thread thread_;
  std::atomic<bool> finish_requested_{false};
  bool finished_ = false;
};

}  // namespace tangible
