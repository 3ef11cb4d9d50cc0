// The memory latency a cold 1 kHz tick pays on this machine: chains of dependent loads at
// random over buffers the size of the benchmark meshes, on 4 KiB and on 2 MiB pages, back
// to back and paced at 1 kHz with the caches kept cold. A tick of the collide benchmark
// divided by this latency (at its mesh's size) is about how many loads it waited for one
// after the other, a figure that carries over to other machines where times do not.
#pragma once

#include <cstddef>
#include <vector>

namespace tangible::bench {

struct LatencyBenchOptions {
  std::vector<double> sizes_mib{16, 64, 256, 1024, 2048};
  unsigned paced_chains = 2000;  // one chain per 1 ms tick
  unsigned loads_per_paced_chain = 16;
  unsigned back_to_back_chains = 200;
  unsigned loads_per_back_to_back_chain = 4096;
};

// ns per load, and how much of the buffer the kernel put on huge pages.
struct ColdLoadCost {
  double huge_mib = 0;
  double back_to_back_p50 = 0;
  double paced_p50 = 0, paced_p90 = 0, paced_p99 = 0;
  // Paced as the collide benchmark's warmed rows: the tick's chain first walked in the spin
  // 100 us before the deadline (untimed), then timed again from the deadline: a line warmed
  // there and read back, while the other thread streams.
  double warmed_p50 = 0, warmed_p90 = 0;
};

// One row of the table: a buffer of `bytes` (rounded down to 2 MiB, at least 2 MiB), on huge
// pages or kept off them. All zero when the buffer cannot be mapped.
ColdLoadCost measure_cold_load(std::size_t bytes, bool huge_pages, const LatencyBenchOptions& options);

// MiB of the mappings that overlap [begin, end) that the kernel backs with huge pages
// (/proc/self/smaps: a range advised for them is its own mapping, apart from its ends).
double huge_mib_in(const void* begin, const void* end);

int run_latency_benchmark(const LatencyBenchOptions& options);

}  // namespace tangible::bench
