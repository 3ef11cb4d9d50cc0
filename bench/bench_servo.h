// The servo loop benchmark (issue 5 sec. 5): the real-time 1 kHz loop on a large mesh for a
// minute while other threads keep every core busy streaming memory, as the renderer would.
#pragma once

#include <cstdint>
#include <string>

namespace tangible::bench {

struct ServoBenchOptions {
  std::string model_path;        // mesh or .tgc cache; empty: made from base_mesh (bench_inputs)
  std::string base_mesh;         // real mesh to subdivide when model_path is empty
  double millions = 10;          // faces of the model made from base_mesh
  std::string work_dir = "/tmp/tangible-bench";  // where made models are cached
  double seconds = 60;
  double baseline_seconds = 10;  // first, a bare timer thread (same wait, no work) under the same load
  int load_threads = -1;         // memory-streaming threads; -1: one per core
  std::size_t load_bytes = std::size_t{256} << 20;  // buffer each load thread sweeps
  bool realtime = true;          // ask for SCHED_FIFO for the servo thread
  int cpu = -1;                  // pin the servo thread; -1: no pinning
  std::string trace_path;        // optional TRACE.csv of the run
  std::uint64_t seed = 1;        // the strike positions
  bool warm_detector = true;     // ServoConfig::warm_detector
};

// Prints the setting and a markdown table (ticks, rate, late > 100 us in % and count, late
// > 1 ms, lost trace samples, tick cost and collision query p50/p99/p99.9/max, contact share,
// pop-throughs) with the targets, beside the same lateness figures for a bare timer thread:
// what the machine itself allows. Returns 0 when it ran (targets met or not), 2 on bad input.
int run_servo_benchmark(const ServoBenchOptions& options);

}  // namespace tangible::bench
