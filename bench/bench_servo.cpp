#include "bench_servo.h"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <functional>
#include <iostream>
#include <memory>
#include <random>
#include <thread>
#include <vector>

#include <fmt/format.h>

#include "bench_inputs.h"
#include "markdown_table.h"
#include "tangible/collision/pop_through_oracle.h"
#include "tangible/devices/sim_device.h"
#include "tangible/haptics/servo_loop.h"
#include "tangible/haptics/trace_writer.h"
#include "tangible/io/mesh_file.h"

namespace tangible::bench {
namespace {

// Strikes at random vertices, in device mm: from 5 mm out along the vertex normal to 1.5 mm
// in at 0.2 mm per tick, a 300 ms slide of 30 mm along the tangent plane (the hand pulls, the
// surface pushes back), then back out. About 0.5 s per strike.
Trajectory strike_script(const HapticMesh& mesh, const DeviceMapping& mapping, double seconds, std::uint64_t seed) {
  Trajectory t;
  t.frame = TrajectoryFrame::kDevice;
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<VertexId> pick(0, mesh.vertex_count() - 1);
  std::uniform_real_distribution<float> angle(0.0f, 6.2831853f);
  double ms = 0;
  const auto add = [&](double dt, const Vec3f& p) {
    ms += dt;
    t.t_ms.push_back(ms);
    t.points.push_back(p);
  };
  while (ms < seconds * 1000.0) {
    const VertexId v = pick(rng);
    const Vec3f p = mapping.device_from_world(mesh.position(v));
    const Vec3f n = mapping.device_force_from_world(mesh.vertex_normal(v)).normalized();
    if (!n.allFinite()) continue;
    Vec3f u = n.unitOrthogonal();
    const Vec3f w = n.cross(u);
    const float a = angle(rng);
    u = std::cos(a) * u + std::sin(a) * w;
    add(t.t_ms.empty() ? 0.0 : 1.0, p + 5.0f * n);
    add(6.5 / 0.2, p - 1.5f * n);
    add(300, p - 1.5f * n + 30.0f * u);
    add(50, p + 30.0f * u + 5.0f * n);
  }
  return t;
}

// Keeps a core busy streaming through memory (the renderer's stand-in: it evicts the caches).
void stream_memory(std::vector<std::uint64_t>& buffer, const std::atomic<bool>& stop,
                   std::atomic<std::uint64_t>& sink) {
  std::uint64_t sum = 0;
  while (!stop.load(std::memory_order_relaxed)) {
    for (std::size_t i = 0; i < buffer.size(); i += 8) {
      buffer[i] += sum;
      sum += buffer[i] ^ i;
    }
  }
  sink.fetch_add(sum);
}

// Keeps a core busy with arithmetic on registers only (xorshift): CPU load without the memory
// stream's traffic, so that it competes for the core and not for the caches.
void spin_arithmetic(const std::atomic<bool>& stop, std::atomic<std::uint64_t>& sink) {
  std::uint64_t x = 0x9E3779B97F4A7C15ull;
  while (!stop.load(std::memory_order_relaxed)) {
    for (int i = 0; i < 4096; ++i) {
      x ^= x << 13;
      x ^= x >> 7;
      x ^= x << 17;
    }
  }
  sink.fetch_add(x);
}

// Threads beside a block, running until stop() (or destruction).
class Background {
 public:
  Background() = default;
  ~Background() { stop(); }
  Background(const Background&) = delete;
  Background& operator=(const Background&) = delete;

  void add(std::function<void(const std::atomic<bool>&, std::atomic<std::uint64_t>&)> body) {
    threads_.emplace_back([this, body = std::move(body)] { body(stop_, sink_); });
  }
  void stop() {
    stop_ = true;
    for (auto& t : threads_) t.join();
    threads_.clear();
  }

 private:
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> sink_{0};
  std::vector<std::thread> threads_;
};

// The loop's device for all its blocks: a ServoLoop keeps one Device for its life and a
// SimDevice replays its script from the start at every open(), so each block swaps in a
// SimDevice of its own strikes while the loop is stopped. One virtual call more per read and
// write than the SimDevice alone.
class BlockDevice final : public Device {
 public:
  void set(std::unique_ptr<SimDevice> device) { device_ = std::move(device); }
  std::string name() const override { return device_->name(); }
  Status open() override { return device_->open(); }
  void close() noexcept override { device_->close(); }
  DeviceLimits limits() const override { return device_->limits(); }
  void read(DeviceState& out) noexcept override { device_->read(out); }
  void write(const DeviceCommand& command) noexcept override { device_->write(command); }
  DeviceStats stats() const noexcept override { return device_->stats(); }

 private:
  std::unique_ptr<SimDevice> device_;
};

// Adds `from`'s values to `into` at bucket resolution (LatencyHistogram keeps its counts to
// itself and has no merge): the k-th smallest of n values lies in the bucket of
// from.quantile((k - 0.5) / n), and a binary search finds where each bucket's run of k ends.
// The maximum stays exact; the mean does not (it is not reported here).
void add_histogram(LatencyHistogram& into, const LatencyHistogram& from) {
  const std::uint64_t n = from.count();
  const auto kth = [&](std::uint64_t k) {
    return from.quantile((static_cast<double>(k) - 0.5) / static_cast<double>(n));
  };
  for (std::uint64_t k = 1; k <= n;) {
    const std::uint64_t v = kth(k);
    std::uint64_t lo = k, hi = n;  // kth(lo) == v
    while (lo < hi) {
      const std::uint64_t mid = lo + (hi - lo + 1) / 2;
      if (kth(mid) == v) {
        lo = mid;
      } else {
        hi = mid - 1;
      }
    }
    for (std::uint64_t i = k; i <= lo; ++i) into.record(v);
    k = lo + 1;
  }
}

enum Arm : int { kBare = 0, kLoop = 1, kLoopRender = 2 };
constexpr std::array<const char*, 3> kArmNames = {"bare timer", "loop", "loop + render traffic"};
constexpr std::array<const char*, 3> kArmTags = {"bare", "loop", "loop-render"};
constexpr std::array<const char*, 3> kLoadNames = {"none", "CPU load", "both"};

// One arm in one load condition, summed over its blocks.
struct ArmStats {
  LatencyHistogram lateness, cost, query, warm;
  std::uint64_t ticks = 0, late_100us = 0, late_1ms = 0, skipped_deadlines = 0;
  std::uint64_t warm_skips = 0, warm_overruns = 0;
  std::uint64_t contact_ticks = 0, lost_trace_samples = 0, pop_throughs = 0, judged_ticks = 0;
  int blocks = 0;

  void add(const TickTiming& t) {
    add_histogram(lateness, t.lateness_ns);
    add_histogram(cost, t.cost_ns);
    add_histogram(warm, t.warm_ns);
    ticks += t.lateness_ns.count();
    late_100us += t.late_100us;
    late_1ms += t.late_1ms;
    skipped_deadlines += t.skipped_deadlines;
    warm_skips += t.warm_skips;
    warm_overruns += t.warm_overruns;
    ++blocks;
  }
  void add(const ArmStats& s) {
    add_histogram(lateness, s.lateness);
    add_histogram(cost, s.cost);
    add_histogram(query, s.query);
    add_histogram(warm, s.warm);
    ticks += s.ticks;
    late_100us += s.late_100us;
    late_1ms += s.late_1ms;
    skipped_deadlines += s.skipped_deadlines;
    warm_skips += s.warm_skips;
    warm_overruns += s.warm_overruns;
    contact_ticks += s.contact_ticks;
    lost_trace_samples += s.lost_trace_samples;
    pop_throughs += s.pop_throughs;
    judged_ticks += s.judged_ticks;
    blocks += s.blocks;
  }
  double percent(std::uint64_t n) const {
    return ticks > 0 ? 100.0 * static_cast<double>(n) / static_cast<double>(ticks) : 0.0;
  }
};

// How a bare timer block got scheduled.
struct BareScheduling {
  bool realtime = false, pinned = false, memory_locked = false;
};

// A thread that waits for the 1 kHz deadlines exactly as ServoLoop::run does, with an empty
// tick, until `stop`: the same timer slack, SCHED_FIFO priority and pinning, the same two
// sleep_until_deadline calls around the place of the detector's warm-up, the same deadline
// advance and skip after an overrun of a whole period; memory locked as ServoLoop::start
// locks it. Its lateness is the floor this machine sets under the loop.
TickTiming bare_timer_block(const ServoConfig& config, double seconds, BareScheduling& sched) {
  TickTiming timing;
  sched.memory_locked = config.lock_memory && mlockall(MCL_CURRENT) == 0;
  std::atomic<bool> stop{false};
  std::thread t([&] {
    if (config.realtime) {
      sched_param param{};
      param.sched_priority =
          std::clamp(config.realtime_priority, sched_get_priority_min(SCHED_FIFO), sched_get_priority_max(SCHED_FIFO));
      sched.realtime = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param) == 0;
    }
#if defined(__linux__)
    if (config.cpu >= 0 && config.cpu < CPU_SETSIZE) {
      cpu_set_t set;
      CPU_ZERO(&set);
      CPU_SET(config.cpu, &set);
      sched.pinned = pthread_setaffinity_np(pthread_self(), sizeof set, &set) == 0;
    }
#endif
    use_least_timer_slack();
    const auto period = static_cast<std::int64_t>(std::llround(1e9 / std::max(1.0, config.rate_hz)));
    std::int64_t deadline = monotonic_ns();
    while (!stop.load(std::memory_order_acquire)) {
      sleep_until_deadline(deadline - config.spin_ns, 0);
      sleep_until_deadline(deadline, config.spin_ns);  // the rest of the spin
      const std::int64_t wake = monotonic_ns();
      const std::int64_t end = monotonic_ns();  // the empty tick
      timing.record(static_cast<std::uint64_t>(end - wake),
                    static_cast<std::uint64_t>(std::max<std::int64_t>(0, wake - deadline)));
      deadline += period;
      if (end > deadline + period) {
        const std::int64_t behind = (end - deadline) / period;
        timing.skipped_deadlines += static_cast<std::uint64_t>(behind);
        deadline += behind * period;
      }
    }
  });
  std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
  stop.store(true, std::memory_order_release);
  t.join();
  if (sched.memory_locked) munlockall();
  return timing;
}

// TRACE.csv of one loop block: `path` with the block, arm and load condition before its extension.
std::string block_trace_path(const std::string& path, int block, Arm arm, bool cpu_load) {
  if (path.empty()) return {};
  const std::filesystem::path p(path);
  const std::string name = fmt::format("{}-{:03}-{}-{}{}", p.stem().string(), block, kArmTags[arm],
                                       cpu_load ? "cpu-load" : "no-load", p.extension().string());
  return (p.parent_path() / name).string();
}

std::string us(std::uint64_t ns) { return fmt::format("{:.1f}", static_cast<double>(ns) / 1000.0); }
std::string quantiles(const LatencyHistogram& h) {
  const LatencySummary s = summarize(h);
  return fmt::format("{} / {} / {} / {}", us(s.p50), us(s.p99), us(s.p999), us(s.max));
}

// The targets (issue 24): what the loop may add to the bare timer in the same load condition.
constexpr double kTargetP999ExcessUs = 20.0;
constexpr double kTargetLateExcessPoints = 0.05;

}  // namespace

int run_servo_benchmark(const ServoBenchOptions& o) {
  const auto bad = [](const std::string& why) {
    std::cerr << "tangible-bench servo: " << why << "\n";
    return 2;
  };
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  if (!(o.seconds > 0) || !std::isfinite(o.seconds)) return bad("--seconds must be above 0");
  if (!(o.block_seconds > 0) || !std::isfinite(o.block_seconds)) return bad("--block-seconds must be above 0");
  if (o.model_path.empty() && !(o.millions > 0)) return bad("--millions must be above 0");
  if (o.load_threads < -1 || o.cpu_load_threads < -1) return bad("thread counts are -1 (one per core) or more");
  if (o.load_mib < 1) return bad("--load-mib must be at least 1");
  if (o.cpu >= static_cast<int>(cores)) return bad(fmt::format("--cpu {}: this machine has {} cores", o.cpu, cores));

  // Every arm gets the same number of blocks in each load condition: rounds of six blocks (bare,
  // loop, loop + render; then again with the load condition flipped), the block length
  // adjusted so that the rounds add up to `seconds` per arm.
  const auto rounds = std::max<long long>(1, std::llround(o.seconds / (2.0 * o.block_seconds)));
  const double block_seconds = o.seconds / (2.0 * static_cast<double>(rounds));
  const int blocks = static_cast<int>(6 * rounds);

  Expected<HapticModel> loaded = [&]() -> Expected<HapticModel> {
    if (!o.model_path.empty()) return load_haptic_model(o.model_path, PrepOptions{});
    Expected<TriangleMesh> base = read_mesh(o.base_mesh);
    if (!base) return base.error();
    return benchmark_model(*base, o.millions, o.work_dir);
  }();
  if (!loaded) return bad(loaded.error().message());
  auto model = std::make_shared<const HapticModel>(std::move(*loaded));
  const HapticMesh& mesh = model->mesh;
  // The mesh fitted into the Touch's 160 mm wide workspace.
  const float diagonal = (mesh.bbox_max() - mesh.bbox_min()).norm();
  DeviceMapping mapping = DeviceMapping::identity(160.0f / std::max(diagonal, 1e-12f));
  mapping.world_t_device = 0.5f * (mesh.bbox_min() + mesh.bbox_max());

  ServoConfig config;
  config.realtime = o.realtime;
  config.cpu = o.cpu;
  config.trace_capacity = 1u << 16;
  config.lock_memory = true;
  config.warm_detector = o.warm_detector;
  // One loop for both loop arms, restarted for each block (start() prepares it afresh: timing,
  // tick count, contact state; the world stays), with the project's default force parameters.
  BlockDevice device;
  ServoLoop loop(device, config);
  loop.publish(std::make_unique<ServoWorld>(model, mapping, ForceParams{}));
  const PopThroughOracle oracle(mesh);

  const unsigned stream_count = o.load_threads < 0 ? cores : static_cast<unsigned>(o.load_threads);
  const unsigned spin_count = o.cpu_load_threads < 0 ? cores : static_cast<unsigned>(o.cpu_load_threads);
  std::vector<std::vector<std::uint64_t>> buffers(stream_count);
  for (unsigned i = 0; i < stream_count; ++i) buffers[i].assign((o.load_mib << 20) / sizeof(std::uint64_t), i + 1);

  // [arm][0: no load, 1: CPU load]
  std::array<std::array<ArmStats, 2>, 3> stats;
  // The bare timer again, [0: even rounds, 1: odd rounds][load]: the bare timer against itself,
  // how far apart two sets of blocks of the same arm and condition come out in this run.
  std::array<std::array<ArmStats, 2>, 2> bare_halves;
  BareScheduling bare_sched{true, true, true};
  std::string trace_error;
  std::mt19937_64 seeds(o.seed);
  for (int block = 0; block < blocks; ++block) {
    const auto arm = static_cast<Arm>(block % 3);
    const bool cpu_load = block % 2 == 1;
    const std::uint64_t block_seed = seeds();  // drawn for every block, so a block's strikes do not depend on the arms
    ArmStats& s = stats[arm][cpu_load ? 1 : 0];

    Background beside;
    if (arm == kLoopRender)
      for (unsigned i = 0; i < stream_count; ++i)
        beside.add([&buffer = buffers[i]](const std::atomic<bool>& stop, std::atomic<std::uint64_t>& sink) {
          stream_memory(buffer, stop, sink);
        });
    if (cpu_load)
      for (unsigned i = 0; i < spin_count; ++i) beside.add(spin_arithmetic);

    if (arm == kBare) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));  // the threads beside under way
      BareScheduling got;
      const TickTiming timing = bare_timer_block(config, block_seconds, got);
      s.add(timing);
      bare_halves[(block / 6) % 2][cpu_load ? 1 : 0].add(timing);
      bare_sched.realtime = bare_sched.realtime && got.realtime;
      bare_sched.pinned = bare_sched.pinned && got.pinned;
      bare_sched.memory_locked = bare_sched.memory_locked && got.memory_locked;
      continue;
    }

    SimDeviceOptions sim;
    sim.script = strike_script(mesh, mapping, block_seconds + 1.0, block_seed);
    device.set(std::make_unique<SimDevice>(std::move(sim)));
    const std::uint64_t lost_before = loop.lost_trace_samples();
    const std::uint64_t contact_before = loop.contact_ticks();
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    if (Status started = loop.start(); !started) return bad(started.error().message());
    TraceWriterOptions trace_options;
    trace_options.path = block_trace_path(o.trace_path, block, arm, cpu_load);
    trace_options.oracle = &oracle;
    TraceWriter writer(*loop.trace(), trace_options);
    writer.start();
    std::this_thread::sleep_for(std::chrono::duration<double>(block_seconds));
    loop.stop();
    beside.stop();
    if (Status written = writer.finish(); !written && trace_error.empty()) trace_error = written.error().message();
    s.add(loop.timing());
    const TraceSummary& trace = writer.summary();
    add_histogram(s.query, trace.query_ns);
    s.contact_ticks += loop.contact_ticks() - contact_before;
    s.lost_trace_samples += loop.lost_trace_samples() - lost_before;
    s.pop_throughs += trace.pop_throughs;
    s.judged_ticks += trace.judged_ticks;
  }

  const SchedulingReport sched = loop.scheduling();
  const auto scheduling = [&](bool realtime, bool pinned) {
    return fmt::format("{}{}", realtime ? fmt::format("SCHED_FIFO {}", config.realtime_priority) : "normal scheduling",
                       pinned ? fmt::format(", pinned to CPU {}", o.cpu) : "");
  };
  const std::string loop_sched = scheduling(sched.realtime, sched.pinned);
  const std::string bare_sched_text = scheduling(bare_sched.realtime, bare_sched.pinned);
  std::cout << fmt::format(
      "# servo benchmark: {} faces, {:.0f} s per arm in blocks of {:.2f} s ({} blocks; bare timer, loop, loop + render "
      "traffic in turn; CPU load on every other block), render traffic {} memory-streaming threads ({} MiB each), CPU "
      "load {} busy arithmetic threads, {} cores, servo thread {}{}, memory {}, force params god-object "
      "(ForceParams{{}}), detector warm-up {}\n\n",
      mesh.face_count(), o.seconds, block_seconds, blocks, stream_count, o.load_mib, spin_count, cores, loop_sched,
      bare_sched_text == loop_sched ? " (bare timer alike)" : fmt::format(", bare timer thread {}", bare_sched_text),
      sched.memory_locked && bare_sched.memory_locked ? "locked (mlockall)" : "not locked",
      o.warm_detector ? "on" : "off (--no-warm)");

  // [arm][0: no load, 1: CPU load, 2: both]
  std::array<std::array<ArmStats, 3>, 3> rows;
  for (int arm = 0; arm < 3; ++arm) {
    rows[arm][0] = stats[arm][0];
    rows[arm][1] = stats[arm][1];
    rows[arm][2].add(stats[arm][0]);
    rows[arm][2].add(stats[arm][1]);
  }

  MarkdownTable lateness({{"arm"},
                          {"CPU load"},
                          {"ticks", Align::kRight},
                          {"late > 100 us", Align::kRight},
                          {"late > 100 us %", Align::kRight},
                          {"late > 1 ms", Align::kRight},
                          {"late > 1 ms %", Align::kRight},
                          {"deadlines skipped", Align::kRight},
                          {"lateness p50 us", Align::kRight},
                          {"p99 us", Align::kRight},
                          {"p99.9 us", Align::kRight},
                          {"max us", Align::kRight}});
  for (int arm = 0; arm < 3; ++arm)
    for (int load = 0; load < 3; ++load) {
      const ArmStats& r = rows[arm][load];
      const LatencySummary l = summarize(r.lateness);
      lateness.add_row({kArmNames[arm], kLoadNames[load], fmt::format("{}", r.ticks), fmt::format("{}", r.late_100us),
                        fmt::format("{:.3f}", r.percent(r.late_100us)), fmt::format("{}", r.late_1ms),
                        fmt::format("{:.3f}", r.percent(r.late_1ms)), fmt::format("{}", r.skipped_deadlines), us(l.p50),
                        us(l.p99), us(l.p999), us(l.max)});
    }
  std::cout << "Lateness (wake-up minus deadline) per arm and load condition, and both conditions together:\n\n"
            << lateness;

  MarkdownTable excess({{"arm"},
                        {"CPU load"},
                        {"p99.9 us, bare / arm", Align::kRight},
                        {"Δ p99.9 us", Align::kRight},
                        {fmt::format("Δ p99.9 <= {:.0f} us", kTargetP999ExcessUs)},
                        {"late > 100 us %, bare / arm", Align::kRight},
                        {"Δ pp", Align::kRight},
                        {fmt::format("Δ <= {:.2f} pp", kTargetLateExcessPoints)}});
  int met = 0, judged = 0;
  const auto verdict = [&](bool ok) {
    ++judged;
    met += ok ? 1 : 0;
    return std::string(ok ? "met" : "not met");
  };
  for (int arm : {kLoop, kLoopRender})
    for (int load = 0; load < 2; ++load) {
      const ArmStats& b = rows[kBare][load];
      const ArmStats& r = rows[arm][load];
      const double bare_p999 = static_cast<double>(b.lateness.quantile(0.999)) / 1000.0;
      const double arm_p999 = static_cast<double>(r.lateness.quantile(0.999)) / 1000.0;
      const double d_p999 = arm_p999 - bare_p999;
      const double d_late = r.percent(r.late_100us) - b.percent(b.late_100us);
      excess.add_row({kArmNames[arm], kLoadNames[load], fmt::format("{:.1f} / {:.1f}", bare_p999, arm_p999),
                      fmt::format("{:+.1f}", d_p999), verdict(d_p999 <= kTargetP999ExcessUs),
                      fmt::format("{:.3f} / {:.3f}", b.percent(b.late_100us), r.percent(r.late_100us)),
                      fmt::format("{:+.3f}", d_late), verdict(d_late <= kTargetLateExcessPoints)});
    }
  if (rounds >= 2)
    for (int load = 0; load < 2; ++load) {
      const ArmStats& b = bare_halves[0][load];
      const ArmStats& r = bare_halves[1][load];
      const double b_p999 = static_cast<double>(b.lateness.quantile(0.999)) / 1000.0;
      const double r_p999 = static_cast<double>(r.lateness.quantile(0.999)) / 1000.0;
      excess.add_row({"bare timer, odd rounds over even", kLoadNames[load],
                      fmt::format("{:.1f} / {:.1f}", b_p999, r_p999), fmt::format("{:+.1f}", r_p999 - b_p999),
                      "(no target)", fmt::format("{:.3f} / {:.3f}", b.percent(b.late_100us), r.percent(r.late_100us)),
                      fmt::format("{:+.3f}", r.percent(r.late_100us) - b.percent(b.late_100us)), "(no target)"});
    }
  std::cout << "\nThe loop's excess over the bare timer in the same load condition, against the targets (issue 24: "
               "at most 20 us more p99.9 lateness, at most 0.05 percentage points more ticks late > 100 us); last, "
               "the bare timer's odd rounds of blocks over its even rounds, the same figures between two halves of "
               "one arm: differences of that size are this run's noise, not the loop:\n\n"
            << excess << fmt::format("\nTargets met: {} of {}.\n", met, judged);

  MarkdownTable work({{"arm"},
                      {"CPU load"},
                      {"tick cost p50 / p99 / p99.9 / max us", Align::kRight},
                      {"collision query p50 / p99 / p99.9 / max us", Align::kRight},
                      {"warm-up p50 / p99 / p99.9 / max us", Align::kRight},
                      {"warm-ups / skipped / past the deadline", Align::kRight},
                      {"contact %", Align::kRight},
                      {"pop-throughs (of ticks judged)", Align::kRight},
                      {"lost trace samples", Align::kRight}});
  for (int arm : {kLoop, kLoopRender})
    for (int load = 0; load < 3; ++load) {
      const ArmStats& r = rows[arm][load];
      work.add_row({kArmNames[arm], kLoadNames[load], quantiles(r.cost), quantiles(r.query),
                    o.warm_detector ? quantiles(r.warm) : std::string("off"),
                    fmt::format("{} / {} / {}", r.warm.count(), r.warm_skips, r.warm_overruns),
                    fmt::format("{:.1f}", r.percent(r.contact_ticks)),
                    fmt::format("{} (of {})", r.pop_throughs, r.judged_ticks),
                    fmt::format("{}", r.lost_trace_samples)});
    }
  std::cout << "\nThe loop arms' work: tick cost (wake-up to the device write returning), the collision query (trace "
               "rows), the detector's warm-up in the spin, contact share, pop-throughs by the oracle, lost trace "
               "samples:\n\n"
            << work << std::flush;

  if (!trace_error.empty()) return bad(trace_error);
  return 0;
}

}  // namespace tangible::bench
