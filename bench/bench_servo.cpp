#include "bench_servo.h"

#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <iostream>
#include <memory>
#include <random>
#include <thread>
#include <vector>

#include <fmt/format.h>

#include "bench_inputs.h"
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
void stream_memory(std::vector<std::uint64_t>& buffer, const std::atomic<bool>& stop, std::atomic<std::uint64_t>& sink) {
  std::uint64_t sum = 0;
  while (!stop.load(std::memory_order_relaxed)) {
    for (std::size_t i = 0; i < buffer.size(); i += 8) {
      buffer[i] += sum;
      sum += buffer[i] ^ i;
    }
  }
  sink.fetch_add(sum);
}

// A thread that only waits for 1 kHz deadlines the way the loop does (same sleep and spin,
// same scheduling), recording its lateness: the floor the machine sets under any loop.
TickTiming bare_timer(double seconds, const ServoConfig& config) {
  TickTiming timing;
  std::thread t([&] {
    use_least_timer_slack();  // as the servo thread
    if (config.realtime) {
      sched_param param{};
      param.sched_priority = config.realtime_priority;
      pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);
    }
#if defined(__linux__)
    if (config.cpu >= 0) {
      cpu_set_t set;
      CPU_ZERO(&set);
      CPU_SET(config.cpu, &set);
      pthread_setaffinity_np(pthread_self(), sizeof set, &set);
    }
#endif
    const std::int64_t period = 1'000'000;
    std::int64_t deadline = monotonic_ns() + period;
    const auto ticks = static_cast<std::int64_t>(seconds * 1000.0);
    for (std::int64_t i = 0; i < ticks; ++i) {
      sleep_until_deadline(deadline, config.spin_ns);
      const std::int64_t wake = monotonic_ns();
      timing.record(0, static_cast<std::uint64_t>(std::max<std::int64_t>(0, wake - deadline)));
      deadline += period;
      if (wake > deadline + period) deadline += (wake - deadline) / period * period;
    }
  });
  t.join();
  return timing;
}

std::string ns(std::uint64_t v) { return fmt::format("{:.1f}", static_cast<double>(v) / 1000.0); }

}  // namespace

int run_servo_benchmark(const ServoBenchOptions& o) {
  Expected<HapticModel> loaded = [&]() -> Expected<HapticModel> {
    if (!o.model_path.empty()) return load_haptic_model(o.model_path, PrepOptions{});
    Expected<TriangleMesh> base = read_mesh(o.base_mesh);
    if (!base) return base.error();
    return benchmark_model(*base, o.millions, o.work_dir);
  }();
  if (!loaded) {
    std::cerr << "tangible-bench servo: " << loaded.error().message() << "\n";
    return 2;
  }
  auto model = std::make_shared<const HapticModel>(std::move(*loaded));
  const HapticMesh& mesh = model->mesh;
  // The mesh fitted into the Touch's 160 mm wide workspace.
  const float diagonal = (mesh.bbox_max() - mesh.bbox_min()).norm();
  DeviceMapping mapping = DeviceMapping::identity(160.0f / std::max(diagonal, 1e-12f));
  mapping.world_t_device = 0.5f * (mesh.bbox_min() + mesh.bbox_max());

  SimDeviceOptions sim;
  sim.script = strike_script(mesh, mapping, o.seconds + 1.0, o.seed);
  SimDevice device(sim);
  ServoConfig config;
  config.realtime = o.realtime;
  config.cpu = o.cpu;
  config.trace_capacity = 1u << 16;
  config.lock_memory = true;
  config.warm_detector = o.warm_detector;
  ServoLoop loop(device, config);
  loop.publish(std::make_unique<ServoWorld>(model, mapping, ForceParams::paper()));
  const PopThroughOracle oracle(mesh);

  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  const unsigned load_count = o.load_threads < 0 ? cores : static_cast<unsigned>(o.load_threads);
  std::atomic<bool> stop_load{false};
  std::atomic<std::uint64_t> sink{0};
  std::vector<std::vector<std::uint64_t>> buffers(load_count);
  std::vector<std::thread> load;
  for (unsigned i = 0; i < load_count; ++i) {
    buffers[i].assign(o.load_bytes / sizeof(std::uint64_t), i + 1);
    load.emplace_back(stream_memory, std::ref(buffers[i]), std::cref(stop_load), std::ref(sink));
  }

  const TickTiming bare = o.baseline_seconds > 0 ? bare_timer(o.baseline_seconds, config) : TickTiming{};

  if (Status started = loop.start(); !started) {
    stop_load = true;
    for (auto& t : load) t.join();
    std::cerr << "tangible-bench servo: " << started.error().message() << "\n";
    return 2;
  }
  TraceWriterOptions trace_options;
  trace_options.path = o.trace_path;
  trace_options.oracle = &oracle;
  TraceWriter writer(*loop.trace(), trace_options);
  writer.start();
  std::this_thread::sleep_for(std::chrono::duration<double>(o.seconds));
  loop.stop();
  stop_load = true;
  for (auto& t : load) t.join();
  const Status written = writer.finish();
  if (!written) std::cerr << "tangible-bench servo: " << written.error().message() << "\n";

  const TickTiming& timing = loop.timing();
  const LatencySummary cost = summarize(timing.cost_ns);
  const LatencySummary late = summarize(timing.lateness_ns);
  const TraceSummary& trace = writer.summary();
  const LatencySummary query = summarize(trace.query_ns);
  const std::uint64_t ticks = loop.ticks();
  const double late_share = ticks > 0 ? 100.0 * static_cast<double>(timing.late_100us) / static_cast<double>(ticks) : 0.0;
  const SchedulingReport sched = loop.scheduling();

  std::cout << fmt::format(
      "# servo benchmark: {} faces, {:.0f} s at 1 kHz, {} memory-streaming load threads ({} MiB each) on {} cores, "
      "servo thread {}{}, memory {}\n\n",
      mesh.face_count(), o.seconds, load_count, o.load_bytes >> 20, cores,
      sched.realtime ? fmt::format("SCHED_FIFO {}", sched.priority) : "normal scheduling",
      sched.pinned ? fmt::format(", pinned to CPU {}", o.cpu) : "", sched.memory_locked ? "locked (mlockall)" : "not locked");
  const std::uint64_t bare_ticks = bare.lateness_ns.count();
  const double bare_share =
      bare_ticks > 0 ? 100.0 * static_cast<double>(bare.late_100us) / static_cast<double>(bare_ticks) : 0.0;
  const LatencySummary bare_late = summarize(bare.lateness_ns);
  const auto verdict = [](bool met) { return met ? "met" : "MISSED"; };
  std::cout << fmt::format("| metric | servo loop | target | bare timer thread ({:.0f} s, no work) |\n|---|---:|---|---:|\n",
                           o.baseline_seconds);
  std::cout << fmt::format("| ticks | {} | | {} |\n", ticks, bare_ticks);
  std::cout << fmt::format("| rate | {:.2f} Hz | 1000 Hz | |\n", loop.measured_rate_hz());
  std::cout << fmt::format("| late > 100 us | {} ({:.4f} %) | <= 0.1 % {} | {} ({:.4f} %) |\n", timing.late_100us,
                           late_share, verdict(late_share <= 0.1), bare.late_100us, bare_share);
  std::cout << fmt::format("| late > 1 ms | {} | 0 {} | {} |\n", timing.late_1ms, verdict(timing.late_1ms == 0), bare.late_1ms);
  std::cout << fmt::format("| deadlines skipped | {} | | |\n", timing.skipped_deadlines);
  std::cout << fmt::format("| lost trace samples | {} | 0 {} | |\n", loop.lost_trace_samples(),
                           verdict(loop.lost_trace_samples() == 0));
  std::cout << fmt::format("| lateness p50 / p99 / p99.9 / max, us | {} / {} / {} / {} | | {} / {} / {} / {} |\n",
                           ns(late.p50), ns(late.p99), ns(late.p999), ns(late.max), ns(bare_late.p50), ns(bare_late.p99),
                           ns(bare_late.p999), ns(bare_late.max));
  std::cout << fmt::format("| tick cost p50 / p99 / p99.9 / max, us | {} / {} / {} / {} | | |\n", ns(cost.p50), ns(cost.p99),
                           ns(cost.p999), ns(cost.max));
  std::cout << fmt::format("| collision query p50 / p99 / p99.9 / max, us | {} / {} / {} / {} | | |\n", ns(query.p50),
                           ns(query.p99), ns(query.p999), ns(query.max));
  const LatencySummary warm = summarize(timing.warm_ns);
  std::cout << fmt::format("| detector warm-up in the spin p50 / p99 / p99.9 / max, us | {} | | |\n",
                           o.warm_detector ? fmt::format("{} / {} / {} / {} ({} warm-ups, {} skipped, {} past the deadline)",
                                                         ns(warm.p50), ns(warm.p99), ns(warm.p999), ns(warm.max),
                                                         timing.warm_ns.count(), timing.warm_skips, timing.warm_overruns)
                                           : std::string("off (--no-warm)"));
  std::cout << fmt::format("| contact ticks | {} ({:.1f} %) | | |\n", loop.contact_ticks(),
                           ticks > 0 ? 100.0 * static_cast<double>(loop.contact_ticks()) / static_cast<double>(ticks) : 0.0);
  std::cout << fmt::format("| pop-throughs | {} (of {} ticks judged) | 0 {} | |\n", trace.pop_throughs, trace.judged_ticks,
                           verdict(trace.pop_throughs == 0));
  std::cout << std::flush;
  return written ? 0 : 1;
}

}  // namespace tangible::bench
