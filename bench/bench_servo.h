// The servo loop benchmark (issue 5 sec. 5, issue 24): the real-time 1 kHz loop on a large
// mesh judged against what this machine allows, measured in the same run. Three arms take
// turns in short blocks: a bare timer thread (the loop's wait, an empty tick), the loop, and
// the loop with memory-streaming threads beside it (the renderer's stand-in); each block runs
// with or without a busy arithmetic thread per core beside it, alternating by block, so that
// whatever the machine does meanwhile falls on every arm and condition alike.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace tangible::bench {

struct ServoBenchOptions {
  std::string model_path;                        // mesh or .tgc cache; empty: made from base_mesh (bench_inputs)
  std::string base_mesh;                         // real mesh to subdivide when model_path is empty
  double millions = 10;                          // faces of the model made from base_mesh
  std::string work_dir = "/tmp/tangible-bench";  // where made models are cached
  double seconds = 60;                           // per arm, both load conditions together
  double block_seconds = 3;    // one block: one arm in one load condition (rounded so the arms get `seconds`)
  int load_threads = -1;       // memory-streaming threads of the render-traffic arm; -1: one per core
  std::size_t load_mib = 256;  // buffer each memory-streaming thread sweeps, MiB
  int cpu_load_threads = -1;   // busy arithmetic threads in the CPU-loaded blocks; -1: one per core
  bool realtime = true;        // ask for SCHED_FIFO for the servo and bare timer threads
  int cpu = -1;                // pin the servo and bare timer threads; -1: no pinning
  std::string trace_path;      // optional TRACE.csv per loop block: the block, arm and load before its extension
  std::uint64_t seed = 1;      // the strike positions (each block its own)
  bool warm_detector = true;   // ServoConfig::warm_detector
};

// Prints the setting line, then markdown tables: per arm and load condition (and per arm both
// together) the ticks, late > 100 us and > 1 ms (count and %), lateness p50 / p99 / p99.9 /
// max; per loop arm and load condition its excess over the bare timer in the same condition
// against the targets (p99.9 lateness at most 20 us more, late > 100 us at most 0.05
// percentage points more), met or not, and the same figures for the bare timer's odd rounds of
// blocks over its even rounds (the run's own noise); and the loop arms' tick cost, collision
// query, warm-up, contact share, pop-throughs and lost trace samples. Returns 0 when it ran
// (targets met or not), 2 on bad input (options, model, a trace that could not be written).
int run_servo_benchmark(const ServoBenchOptions& options);

}  // namespace tangible::bench
