// The collision benchmark: the god-object on the grid against the same step on Embree's
// queries, and the paper's hybrid detector against brute force, Embree and a grid scan, back to
// back and paced at 1 kHz.
#pragma once

#include <string>
#include <vector>

namespace tangible::bench {

struct CollideBenchOptions {
  std::string base_mesh;
  std::vector<double> sizes_millions{0.1, 1, 5, 10, 20};
  std::string work_dir = "/tmp/tangible-bench";
  std::string out_dir = ".";               // collide.dat, collide.png
  unsigned ticks_back_to_back = 20000;     // per trajectory
  unsigned ticks_paced = 3000;             // per trajectory (3 s each)
  double brute_force_max_millions = 0.15;  // brute force only on meshes up to this size
  double grid_scan_max_millions = 1e9;     // the grid scan only up to this size (tens of ms a tick at 10M)
  bool paced = true;
  // The warmed rows: this long before each deadline the loop spins instead of sleeping and warms
  // the method at the extrapolated HIP there (ServoConfig::spin_ns); <= 0: no warmed rows.
  double warm_spin_us = 100.0;
  bool plot = true;
  std::string plot_script = TANGIBLE_BENCH_COLLIDE_PLOT;  // the gnuplot script (bench/collide_plot.gp)
  bool huge_pages = false;  // the model copied onto huge pages (CacheMemory::kHugePages), not mapped
};

int run_collide_benchmark(const CollideBenchOptions& options);

}  // namespace tangible::bench
