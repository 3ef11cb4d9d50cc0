// The 1 kHz haptic servo loop (paper Sec. 2.1, 3.1): read the device, map it to the world,
// detect, compute the force, map it back, write the device, publish the state, trace the tick.
#pragma once

#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <thread>

#include "tangible/collision/contact_detector.h"
#include "tangible/core/expected.h"
#include "tangible/devices/device.h"
#include "tangible/haptics/device_mapping.h"
#include "tangible/haptics/force_model.h"
#include "tangible/haptics/state_channel.h"
#include "tangible/haptics/tick_timing.h"
#include "tangible/haptics/trace_ring.h"
#include "tangible/io/csv.h"
#include "tangible/prep/haptic_model.h"

namespace tangible {

// What the loop touches, built whole on a normal thread and handed over through an atomic
// pointer (ServoLoop::publish). The model, mapping and parameters never change; the detector
// and force model are the loop's per-world working state, constructed here so that adopting
// a world allocates nothing, and touched only by the servo thread once it has taken it.
struct ServoWorld {
  // `model` is shared with whoever else reads it (the viewer); it must not change. Every page
  // of its arrays is touched here (a cache is memory-mapped: the servo thread must not take
  // the page faults).
  ServoWorld(std::shared_ptr<const HapticModel> model, const DeviceMapping& mapping, const ForceParams& params);

  std::shared_ptr<const HapticModel> model;
  DeviceMapping mapping;
  // As given, except: mm_per_world_unit is the mapping's (so stiffness applies in device mm),
  // and the contact ramp is done by the loop's safety stage (ramp_ms here is the one asked for).
  ForceParams force_params;
  ContactDetector detector;  // the response params.response names
  ForceModel force_model;
  std::uint64_t generation = 0;  // set by publish()
};

// The latest state for the graphics thread (StateChannel). World positions in world units;
// forces in N. Plain data, so the seqlock can copy it.
struct ServoSnapshot {
  std::uint64_t tick = 0;
  std::uint64_t generation = 0;  // of the world this tick used (0: none yet)
  std::int64_t time_ns = 0;      // since the loop started
  std::array<float, 3> device_mm{};
  std::array<float, 3> hip{};
  std::array<float, 3> proxy{};
  std::array<float, 3> force_world_N{};
  std::array<float, 3> force_device_N{};
  std::uint32_t buttons = 0;
  std::uint32_t primitive_id = kInvalidId;
  PrimitiveKind primitive_kind = PrimitiveKind::kNone;
  bool contact = false;
  bool device_fresh = false;
};

// One tick for the trace writer (TRACE.csv row plus the world generation).
struct TraceSample {
  TraceRow row;
  std::uint64_t generation = 0;
};

struct ServoConfig {
  double rate_hz = 1000.0;  // on a device with its own clock: the rate that clock is expected to keep
  bool realtime = true;     // ask for SCHED_FIFO; falls back silently (see scheduling())
  int realtime_priority = 80;
  int cpu = -1;                    // pin the servo thread to this CPU; -1: no pinning
  std::int64_t spin_ns = 100'000;  // sleep until this long before a deadline, then spin
  // At the start of that spin, a detector tick at the HIP extrapolated from the last two,
  // result thrown away (HybridDetector::warm): the lines the real tick reads are then in the
  // caches when the device's position comes, not cold loads after a millisecond of the
  // renderer's memory traffic. It is skipped when the sleep ended past the deadline or closer
  // to it than recent warm-ups took (WarmGate, TickTiming::warm_skips); its cost is the spin's
  // (TickTiming::warm_ns), and one that runs past the deadline delays that tick
  // (TickTiming::warm_overruns).
  bool warm_detector = true;
  float start_ramp_ms = 250.0f;           // force rises linearly over this time after start()
  float contact_ramp_ms = 5.0f;           // at least this ramp when a contact begins
  std::size_t trace_capacity = 1u << 16;  // samples (65 s at 1 kHz)
  bool trace = true;                      // push a TraceSample every tick
  bool lock_memory = false;               // mlockall(MCL_CURRENT) at start(): no page is evicted meanwhile
  // One clock: on a device with its own (Device::has_own_clock: OpenHaptics' scheduler) each
  // tick waits for the device's next reading instead of sleeping to the loop's deadline, and
  // ticks anyway after device_clock_timeout_periods periods without one, so that a stalled
  // device still gets ticks (its stale-force fade runs; stop() stays prompt). The warm-up runs
  // in that wait, from spin_ns before the reading is due, when the reading has not come first.
  // false: the loop's own clock for every device.
  bool follow_device_clock = true;
  int device_clock_timeout_periods = 3;
};

// How the servo thread got scheduled.
struct SchedulingReport {
  bool started = false;
  bool realtime = false;       // SCHED_FIFO granted
  bool pinned = false;         // affinity set to ServoConfig::cpu
  bool memory_locked = false;  // mlockall succeeded at the last start()
  int priority = 0;
};

// The loop's timing over its last full second, for a live display (published once a second
// by the servo thread; readers take it through a seqlock).
struct LiveTiming {
  std::uint64_t ticks = 0;        // ticks so far
  double rate_hz = 0;             // over the last window
  std::uint64_t cost_p99_ns = 0;  // tick cost over the last window
  std::uint64_t cost_max_ns = 0;
  std::uint64_t late_100us = 0;  // since start
  std::uint64_t late_1ms = 0;
};

// Which clock the servo thread ticks on, and how often the device's clock failed it (readable
// from any thread while the loop runs).
struct ClockReport {
  bool device_clock = false;   // ticks follow the device's readings (ServoConfig::follow_device_clock)
  std::uint64_t timeouts = 0;  // device clock: ticks that ran because no reading came in time
};

// Counters of the safety stage (servo thread writes, any thread reads).
struct SafetyStats {
  std::uint64_t invalid_forces = 0;  // NaN or Inf replaced by zero
  std::uint64_t clamped_forces = 0;  // cut to the device's max_force_N
  std::uint64_t invalid_positions = 0;
};

// Threads: the owner (one control thread) calls publish/start/stop; the servo thread runs
// tick(); readers poll state(); one consumer drains trace(). Life cycle: publish a world,
// start() (opens the device unless it is open already, prepare(), launches the thread), ...,
// stop() (zero force first, then join, then close the device). Tests may instead call
// prepare() and tick() directly.
// Timing (TickTiming): on the loop's own clock a tick's deadline is the fixed 1 / rate_hz grid
// from the start, and "late" is how long after its deadline the tick woke. On a device clock
// the deadline is one period after the previous tick woke, when the device's next reading is
// due: "late" is then how much longer than one period the gap between two ticks was (the
// device's own jitter plus the servo thread's wake-up), a timeout tick is late by
// device_clock_timeout_periods - 1 periods, and skipped_deadlines counts the whole periods in
// such gaps (device periods no tick served).
// Safety, applied to every device after the force is mapped back: NaN/Inf => zero; the
// world's stiffness scaled down to the device's max_stiffness; a linear ramp over
// start_ramp_ms after start and over max(contact_ramp_ms, force_params.ramp_ms) when a contact
// begins; |force| clamped to max_force_N; zero on stop.
class ServoLoop {
 public:
  ServoLoop(Device& device, const ServoConfig& config = {});
  ~ServoLoop();  // stop()
  ServoLoop(const ServoLoop&) = delete;
  ServoLoop& operator=(const ServoLoop&) = delete;

  // Hands a new world to the loop; returns its generation (1, 2, ...). The loop takes it at
  // its next tick, unless the world it let go of last time has not been freed yet (see
  // collect_retired): then one tick later. A world published but never taken is freed here.
  std::uint64_t publish(std::unique_ptr<ServoWorld> world);
  // The generation the servo thread is using (0: none).
  std::uint64_t acknowledged_generation() const noexcept { return acknowledged_.load(std::memory_order_acquire); }
  // Waits (polling, on the calling thread) until `generation` is acknowledged; frees the old world.
  bool wait_acknowledged(std::uint64_t generation, std::chrono::milliseconds timeout);
  // Frees the world the loop has let go of, if any. Control thread; publish() calls it too.
  void collect_retired();

  // Sizes everything the tick touches for a device with these limits (normal thread).
  void prepare(const DeviceLimits& limits);
  // Opens the device (unless Device::is_open), prepares, launches the servo thread.
  Status start();
  // Zero force first, then join, then close the device. Idempotent.
  void stop();
  bool running() const noexcept { return running_.load(std::memory_order_acquire); }

  // One tick (the servo thread's body; tests call it directly). noexcept, no allocation, no
  // lock, no I/O.
  void tick(const DeviceState& in, DeviceCommand& out) noexcept;

  const StateChannel<ServoSnapshot>& state() const noexcept { return state_; }
  LiveTiming live_timing() const noexcept { return live_.read(); }
  // The trace ring (null before prepare() or with config.trace false); one consumer.
  SpscRing<TraceSample>* trace() noexcept { return trace_.get(); }
  std::uint64_t lost_trace_samples() const noexcept { return trace_ ? trace_->lost() : 0; }

  std::uint64_t ticks() const noexcept { return ticks_.load(std::memory_order_acquire); }
  std::uint64_t contact_ticks() const noexcept { return contact_ticks_.load(std::memory_order_relaxed); }
  // Read after stop() (the servo thread writes it).
  const TickTiming& timing() const noexcept { return timing_; }
  // Ticks per second of the thread, from its first to its last tick (after stop()).
  double measured_rate_hz() const noexcept;
  SchedulingReport scheduling() const noexcept;
  SafetyStats safety() const noexcept;
  ClockReport clock() const noexcept;
  const ServoConfig& config() const noexcept { return config_; }
  Device& device() noexcept { return device_; }

 private:
  void run() noexcept;
  void adopt_pending() noexcept;
  void warm_detector(std::int64_t deadline_ns) noexcept;    // ServoConfig::warm_detector, in the spin
  void wait_for_device(std::int64_t deadline_ns) noexcept;  // ServoConfig::follow_device_clock
  Vec3f make_safe(Vec3f force_device, bool contact) noexcept;

  Device& device_;
  ServoConfig config_;
  DeviceLimits limits_;
  bool prepared_ = false;
  bool device_open_ = false;
  std::int64_t period_ns_ = 1'000'000;
  float period_ms_ = 1.0f;

  std::atomic<ServoWorld*> pending_{nullptr};  // published, not yet taken
  std::atomic<ServoWorld*> retired_{nullptr};  // let go of by the loop, to be freed by the owner
  std::atomic<std::uint64_t> acknowledged_{0};
  std::uint64_t next_generation_ = 0;
  ServoWorld* current_ = nullptr;  // servo thread only while running

  // Servo-thread state.
  std::uint64_t tick_index_ = 0;
  std::int64_t tick_time_ns_ = -1;  // set by run(); -1: derive from the tick index
  std::uint64_t ticks_since_start_ = 0;
  std::uint64_t ticks_in_contact_ = 0;
  bool was_contact_ = false;
  bool had_position_ = false;         // the last tick had a usable device position in this world
  bool had_two_positions_ = false;    // ... and the one before too (warm_detector extrapolates)
  Vec3f hip_before_ = Vec3f::Zero();  // world, the tick before the detector's last_hip()
  WarmGate warm_gate_;                // whether the next warm-up fits before its deadline
  float stiffness_scale_ = 1.0f;
  float contact_ramp_ms_ = 0.0f;
  TickTiming timing_;
  std::int64_t first_tick_ns_ = 0, last_tick_ns_ = 0;

  StateChannel<ServoSnapshot> state_;
  StateChannel<LiveTiming> live_;
  LatencyHistogram window_cost_;  // servo thread: this second's tick costs
  std::unique_ptr<SpscRing<TraceSample>> trace_;
  std::atomic<std::uint64_t> ticks_{0};
  std::atomic<std::uint64_t> contact_ticks_{0};
  std::atomic<std::uint64_t> invalid_forces_{0}, clamped_forces_{0}, invalid_positions_{0};

  std::thread thread_;
  std::atomic<bool> stop_requested_{false};
  std::atomic<bool> running_{false};
  std::atomic<bool> sched_started_{false}, sched_realtime_{false}, sched_pinned_{false};
  std::atomic<bool> device_clock_{false};
  std::atomic<std::uint64_t> device_clock_timeouts_{0};
  bool memory_locked_ = false;
  std::atomic<int> sched_priority_{0};
};

// Reads one byte of every page of the model's arrays (returns a checksum, so it is not elided).
std::uint64_t prefault(const HapticModel& model) noexcept;

// The kernel lets a normal thread's sleep end up to its timer slack (50 us by default) late on
// purpose (SCHED_FIFO threads have none): this sets the calling thread's to 1 ns, so that a
// sleep to spin_ns before a deadline ends there, where the warm-up and the spin need it.
void use_least_timer_slack() noexcept;

// Monotonic clock in ns (CLOCK_MONOTONIC), the loop's time base.
std::int64_t monotonic_ns() noexcept;
// The loop's wait: clock_nanosleep(TIMER_ABSTIME) to spin_ns before the deadline, then a spin.
void sleep_until_deadline(std::int64_t deadline_ns, std::int64_t spin_ns) noexcept;

}  // namespace tangible
