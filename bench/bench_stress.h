// The pop-through stress run (issue 8): a million ticks of random trajectories per mesh through
// the servo loop's detector and force model, judged every tick by the independent oracle.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace tangible::bench {

struct StressBenchOptions {
  std::uint64_t ticks = 1'000'000;                   // per mesh, shared out between the trajectory kinds
  std::uint64_t seed = 1;
  std::vector<std::string> meshes{"monstree", "sample"};
  std::string monstree_path;                         // the shared MVE mesh (skipped when absent)
  std::uint64_t sample_triangles = 300'000;          // make_sample_scene's size
  double device_box_mm = 160;                        // the Touch's box spans the mesh's bounding-box diagonal
  double sliding_mm_per_tick = 1;                    // force steps are checked below this HIP speed
  bool check_force_step = false;                     // a step above the bound fails the run too
};

// Prints one table row per mesh and trajectory kind. 0: no pop-through and no NaN force (and,
// with check_force_step, no force step above the bound while sliding); 1: one of these
// appeared; 2: a mesh could not be made.
int run_stress_benchmark(const StressBenchOptions& options);

}  // namespace tangible::bench
