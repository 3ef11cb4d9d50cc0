#include "tangible/haptics/servo_loop.h"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <time.h>

#include <algorithm>
#include <cmath>

namespace tangible {
namespace {

ForceParams params_for_world(ForceParams p, const DeviceMapping& mapping) {
  p.mm_per_world_unit = mapping.mm_per_world_unit;
  return p;
}

ForceParams params_for_model(ForceParams p, const DeviceMapping& mapping) {
  p = params_for_world(p, mapping);
  p.ramp_ms = 0.0f;  // the loop's safety stage ramps every contact start (one ramp, not two)
  return p;
}

std::array<float, 3> arr(const Vec3f& v) { return {v.x(), v.y(), v.z()}; }

timespec to_timespec(std::int64_t ns) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(ns / 1'000'000'000);
  ts.tv_nsec = static_cast<long>(ns % 1'000'000'000);
  return ts;
}

}  // namespace

// Absolute-deadline sleep (clock_nanosleep TIMER_ABSTIME), then a short spin on the clock
// to absorb the wake-up latency of the scheduler.
void sleep_until_deadline(std::int64_t deadline_ns, std::int64_t spin_ns) noexcept {
  const std::int64_t sleep_to = deadline_ns - spin_ns;
  if (monotonic_ns() < sleep_to) {
    const timespec ts = to_timespec(sleep_to);
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) != 0) {
    }  // EINTR: sleep again to the same absolute time
  }
  while (monotonic_ns() < deadline_ns) {}
}

namespace {
template <typename T>
std::uint64_t touch(std::span<const T> s) noexcept {
  const auto* bytes = reinterpret_cast<const volatile unsigned char*>(s.data());
  std::uint64_t sum = 0;
  for (std::size_t i = 0; i < s.size_bytes(); i += 4096) sum += bytes[i];
  return sum;
}
}  // namespace

std::uint64_t prefault(const HapticModel& model) noexcept {
  std::uint64_t sum = 0;
  for_each_model_array(model, [&](const char*, auto s) { sum += touch(s); });
  return sum;
}

void use_least_timer_slack() noexcept {
#if defined(__linux__)
  prctl(PR_SET_TIMERSLACK, 1UL, 0UL, 0UL, 0UL);
#endif
}

std::int64_t monotonic_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

ServoWorld::ServoWorld(std::shared_ptr<const HapticModel> model_in, const DeviceMapping& mapping_in,
                       const ForceParams& params)
    : model(std::move(model_in)),
      mapping(mapping_in),
      force_params(params_for_world(params, mapping_in)),
      detector(model->mesh, model->grid, params.collision()),
      force_model(model->mesh, params_for_model(params, mapping_in)) {
  [[maybe_unused]] volatile std::uint64_t sink = prefault(*model);
}

ServoLoop::ServoLoop(Device& device, const ServoConfig& config) : device_(device), config_(config) {}

ServoLoop::~ServoLoop() {
  stop();
  delete pending_.exchange(nullptr);
  delete retired_.exchange(nullptr);
  delete current_;
}

std::uint64_t ServoLoop::publish(std::unique_ptr<ServoWorld> world) {
  collect_retired();
  const std::uint64_t generation = ++next_generation_;
  world->generation = generation;
  // Whoever exchanges a pointer out owns it: the loop (taking it) or we (it was never taken).
  delete pending_.exchange(world.release(), std::memory_order_acq_rel);
  return generation;
}

bool ServoLoop::wait_acknowledged(std::uint64_t generation, std::chrono::milliseconds timeout) {
  const auto until = std::chrono::steady_clock::now() + timeout;
  while (acknowledged_generation() < generation) {
    if (std::chrono::steady_clock::now() > until) return false;
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  collect_retired();
  return true;
}

void ServoLoop::collect_retired() { delete retired_.exchange(nullptr, std::memory_order_acq_rel); }

void ServoLoop::prepare(const DeviceLimits& limits) {
  limits_ = limits;
  period_ns_ = static_cast<std::int64_t>(std::llround(1e9 / std::max(1.0, config_.rate_hz)));
  period_ms_ = static_cast<float>(static_cast<double>(period_ns_) * 1e-6);
  if (config_.trace && !trace_) trace_ = std::make_unique<SpscRing<TraceSample>>(config_.trace_capacity);
  timing_ = TickTiming{};
  tick_index_ = 0;
  ticks_since_start_ = 0;
  ticks_in_contact_ = 0;
  was_contact_ = false;
  had_position_ = false;
  had_two_positions_ = false;
  warm_gate_.reset();
  state_.publish(ServoSnapshot{});
  prepared_ = true;
}

Status ServoLoop::start() {
  if (running()) return {};
  if (!device_.is_open()) {  // else the caller opened it to read its limits first
    Status opened = device_.open();
    if (!opened) return opened;
  }
  device_open_ = true;
  prepare(device_.limits());
  memory_locked_ = config_.lock_memory && mlockall(MCL_CURRENT) == 0;  // silently without, as reported
  device_clock_.store(config_.follow_device_clock && device_.has_own_clock());
  device_clock_timeouts_.store(0);
  stop_requested_.store(false);
  running_.store(true, std::memory_order_release);
  thread_ = std::thread([this] { run(); });
  return {};
}

void ServoLoop::stop() {
  stop_requested_.store(true, std::memory_order_release);  // the thread's last write is zero force
  if (thread_.joinable()) thread_.join();
  running_.store(false, std::memory_order_release);
  if (device_open_) {
    device_.write(DeviceCommand{});  // zero again from here: the thread is gone
    device_.close();
    device_open_ = false;
  }
  if (memory_locked_ && !running()) munlockall();  // memory_locked_ stays set for scheduling()
  collect_retired();
}

void ServoLoop::adopt_pending() noexcept {
  if (retired_.load(std::memory_order_acquire) != nullptr) return;  // the owner has not freed the last one
  ServoWorld* next = pending_.exchange(nullptr, std::memory_order_acq_rel);
  if (next == nullptr) return;
  if (current_ != nullptr) retired_.store(current_, std::memory_order_release);
  current_ = next;
  const float k = current_->force_params.stiffness_N_per_mm;
  stiffness_scale_ = k > limits_.max_stiffness_N_per_mm && k > 0 ? limits_.max_stiffness_N_per_mm / k : 1.0f;
  contact_ramp_ms_ = std::max(config_.contact_ramp_ms, current_->force_params.ramp_ms);
  was_contact_ = false;
  had_position_ = false;  // the new world's detector starts where the device is
  had_two_positions_ = false;
  warm_gate_.reset();  // its detector costs what it costs
  acknowledged_.store(current_->generation, std::memory_order_release);
}

Vec3f ServoLoop::make_safe(Vec3f f, bool contact) noexcept {
  if (!f.allFinite()) {
    invalid_forces_.fetch_add(1, std::memory_order_relaxed);
    f.setZero();
  }
  f *= stiffness_scale_;
  if (contact && !was_contact_) ticks_in_contact_ = 0;
  was_contact_ = contact;
  if (contact) {
    ++ticks_in_contact_;
    if (contact_ramp_ms_ > 0)
      f *= std::min(1.0f, static_cast<float>(ticks_in_contact_) * period_ms_ / contact_ramp_ms_);
  }
  if (config_.start_ramp_ms > 0)
    f *= std::min(1.0f, static_cast<float>(ticks_since_start_) * period_ms_ / config_.start_ramp_ms);
  const float n = f.norm();
  if (n > limits_.max_force_N) {
    clamped_forces_.fetch_add(1, std::memory_order_relaxed);
    f *= limits_.max_force_N / n;
  }
  if (!f.allFinite() || stop_requested_.load(std::memory_order_relaxed)) f.setZero();
  return f;
}

void ServoLoop::tick(const DeviceState& in, DeviceCommand& out) noexcept {
  adopt_pending();
  const std::uint64_t tick = tick_index_++;
  ++ticks_since_start_;
  const std::int64_t t_ns = tick_time_ns_ >= 0 ? tick_time_ns_ : static_cast<std::int64_t>(tick) * period_ns_;

  ServoSnapshot snap;
  snap.tick = tick;
  snap.time_ns = t_ns;
  snap.device_mm = arr(in.position_mm);
  snap.buttons = in.buttons;
  snap.device_fresh = in.fresh;
  TraceSample sample;
  TraceRow& row = sample.row;
  row.tick = tick;
  row.t_ms = static_cast<double>(t_ns) * 1e-6;

  Vec3f force_device = Vec3f::Zero();
  const bool usable = in.valid && in.position_mm.allFinite();
  if (current_ != nullptr && usable) {
    ServoWorld& w = *current_;
    const Vec3f hip = w.mapping.world_from_device(in.position_mm);
    if (!had_position_) w.detector.reset(hip);  // no walk from a position that was never real
    had_two_positions_ = had_position_;
    had_position_ = true;
    hip_before_ = w.detector.last_hip();  // detect() below makes `hip` the last one
    const std::int64_t q0 = monotonic_ns();
    const ContactReport report = w.detector.detect(hip);
    const std::int64_t q1 = monotonic_ns();
    const ForceSample fs = w.force_model.compute(report, period_ms_ * 1e-3f);
    force_device = make_safe(w.mapping.device_force_from_world(fs.force_N), report.contact);
    const Vec3f force_world = w.mapping.world_force_from_device(force_device);

    snap.generation = w.generation;
    snap.hip = arr(hip);
    snap.proxy = arr(fs.proxy);
    snap.force_world_N = arr(force_world);
    snap.force_device_N = arr(force_device);
    snap.contact = report.contact;
    snap.primitive_kind = report.primitive.kind;
    snap.primitive_id = report.primitive.id;

    sample.generation = w.generation;
    row.hip = snap.hip;
    row.proxy = arr(report.proxy);
    row.force = snap.force_world_N;
    row.contact = report.contact;
    row.primitive_kind = report.primitive.kind;
    row.primitive_id = report.primitive.id;
    row.iterations = report.iterations;
    row.query_ns = static_cast<std::uint64_t>(std::max<std::int64_t>(0, q1 - q0));
    if (report.contact) contact_ticks_.fetch_add(1, std::memory_order_relaxed);
  } else {
    if (in.valid && !in.position_mm.allFinite()) invalid_positions_.fetch_add(1, std::memory_order_relaxed);
    was_contact_ = false;
    had_position_ = false;
    had_two_positions_ = false;
  }
  out.force_N = force_device;
  state_.publish(snap);
  if (trace_) trace_->push(sample);
  ticks_.store(tick_index_, std::memory_order_release);
}

void ServoLoop::warm_detector(std::int64_t deadline_ns) noexcept {
  if (!config_.warm_detector || current_ == nullptr || !had_two_positions_) return;
  const std::int64_t t0 = monotonic_ns();
  if (!warm_gate_.fits(deadline_ns - t0)) {  // the tick is due, or a warm-up would likely overrun
    ++timing_.warm_skips;
    return;
  }
  const Vec3f last = current_->detector.last_hip();
  current_->detector.warm(last + (last - hip_before_));
  const std::int64_t t1 = monotonic_ns();
  warm_gate_.ran(t1 - t0, deadline_ns - t0);
  timing_.warm_ns.record(static_cast<std::uint64_t>(t1 - t0));
  if (t1 > deadline_ns) ++timing_.warm_overruns;
}

// Until the device's next reading, at most device_clock_timeout_periods after the last tick.
// Where the reading is not there by spin_ns before it is due, the warm-up runs then. A device
// that has failed or closed answers at once: the rest of the timeout is slept, not spun.
void ServoLoop::wait_for_device(std::int64_t deadline_ns) noexcept {
  const std::int64_t give_up =
      deadline_ns + static_cast<std::int64_t>(std::max(1, config_.device_clock_timeout_periods) - 1) * period_ns_;
  const std::int64_t warm_at = deadline_ns - config_.spin_ns;
  std::int64_t now = monotonic_ns();
  if (config_.warm_detector && now < warm_at) {
    if (device_.wait_for_reading(warm_at - now)) return;
    warm_detector(deadline_ns);
    now = monotonic_ns();
  }
  if (device_.wait_for_reading(std::max<std::int64_t>(0, give_up - now))) return;
  device_clock_timeouts_.fetch_add(1, std::memory_order_relaxed);
  sleep_until_deadline(give_up, 0);
}

void ServoLoop::run() noexcept {
  // SCHED_FIFO when the process may use it; otherwise stay as we are, and say so.
  if (config_.realtime) {
    sched_param param{};
    param.sched_priority =
        std::clamp(config_.realtime_priority, sched_get_priority_min(SCHED_FIFO), sched_get_priority_max(SCHED_FIFO));
    if (pthread_setschedparam(pthread_self(), SCHED_FIFO, &param) == 0) {
      sched_realtime_.store(true);
      sched_priority_.store(param.sched_priority);
    }
  }
#if defined(__linux__)
  if (config_.cpu >= 0 && config_.cpu < CPU_SETSIZE) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(config_.cpu, &set);
    sched_pinned_.store(pthread_setaffinity_np(pthread_self(), sizeof set, &set) == 0);
  }
#endif
  use_least_timer_slack();
  sched_started_.store(true);

  const bool device_clock = device_clock_.load();
  const std::int64_t start = monotonic_ns();
  std::int64_t deadline = start;
  first_tick_ns_ = start;
  DeviceState in;
  DeviceCommand out;
  const auto window_ticks = static_cast<std::uint64_t>(std::max(1.0, config_.rate_hz));
  std::int64_t window_start = start;
  window_cost_.clear();
  while (!stop_requested_.load(std::memory_order_acquire)) {
    if (device_clock) {
      wait_for_device(deadline);
    } else {
      sleep_until_deadline(deadline - config_.spin_ns, 0);
      warm_detector(deadline);
      sleep_until_deadline(deadline, config_.spin_ns);  // the rest of the spin
    }
    const std::int64_t wake = monotonic_ns();
    tick_time_ns_ = wake - start;
    device_.read(in);
    tick(in, out);
    device_.write(out);
    const std::int64_t end = monotonic_ns();
    last_tick_ns_ = wake;
    timing_.record(static_cast<std::uint64_t>(end - wake),
                   static_cast<std::uint64_t>(std::max<std::int64_t>(0, wake - deadline)));
    window_cost_.record(static_cast<std::uint64_t>(end - wake));
    if (window_cost_.count() == window_ticks) {  // once a second: a fixed-size scan, no allocation
      LiveTiming live;
      live.ticks = tick_index_;
      live.rate_hz =
          1e9 * static_cast<double>(window_ticks) / static_cast<double>(std::max<std::int64_t>(1, wake - window_start));
      live.cost_p99_ns = window_cost_.quantile(0.99);
      live.cost_max_ns = window_cost_.max();
      live.late_100us = timing_.late_100us;
      live.late_1ms = timing_.late_1ms;
      live_.publish(live);
      window_cost_.clear();
      window_start = wake;
    }
    if (device_clock) {  // the device's next reading is due a period after this one
      const std::int64_t unserved = (wake - deadline) / period_ns_;  // whole device periods without a tick
      if (unserved > 0) timing_.skipped_deadlines += static_cast<std::uint64_t>(unserved);
      deadline = wake + period_ns_;
    } else {
      deadline += period_ns_;
      if (end > deadline + period_ns_) {  // a whole period behind: give those deadlines up
        const std::int64_t behind = (end - deadline) / period_ns_;
        timing_.skipped_deadlines += static_cast<std::uint64_t>(behind);
        deadline += behind * period_ns_;
      }
    }
  }
  device_.write(DeviceCommand{});  // zero force before anything else on stop
  tick_time_ns_ = -1;
}

double ServoLoop::measured_rate_hz() const noexcept {
  const std::uint64_t n = timing_.cost_ns.count();
  if (n < 2 || last_tick_ns_ <= first_tick_ns_) return 0.0;
  return static_cast<double>(n - 1) / (static_cast<double>(last_tick_ns_ - first_tick_ns_) * 1e-9);
}

SchedulingReport ServoLoop::scheduling() const noexcept {
  return {sched_started_.load(), sched_realtime_.load(), sched_pinned_.load(), memory_locked_, sched_priority_.load()};
}

ClockReport ServoLoop::clock() const noexcept {
  return {device_clock_.load(), device_clock_timeouts_.load(std::memory_order_relaxed)};
}

SafetyStats ServoLoop::safety() const noexcept {
  return {invalid_forces_.load(), clamped_forces_.load(), invalid_positions_.load()};
}

}  // namespace tangible
