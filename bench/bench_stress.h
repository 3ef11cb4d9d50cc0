// The pop-through stress run (issue 8): a million ticks of random trajectories per mesh through
// the servo loop's detector and force model, judged every tick by the independent oracle.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace tangible::bench {

struct StressBenchOptions {
  std::uint64_t ticks = 1'000'000;  // per mesh, shared out between the trajectory kinds
  std::uint64_t seed = 1;
  // "monstree", "sample", or a size such as "5M": the monstree mesh subdivided to that many
  // million faces (bench_inputs.h, made once in work_dir).
  std::vector<std::string> meshes{"monstree", "sample"};
  std::string work_dir = "/tmp/tangible-bench";
  std::string monstree_path;                 // the shared MVE mesh (skipped when absent)
  std::uint64_t sample_triangles = 300'000;  // make_sample_scene's size
  double device_box_mm = 160;                // the Touch's box spans the mesh's bounding-box diagonal
  double sliding_mm_per_tick = 1;            // the largest spring step is taken below this HIP speed
  std::vector<std::string> presets{"god-object", "smooth", "paper"};  // each runs every trajectory
};

// Prints one table row per mesh, preset and trajectory kind, and one of proxy and spring steps per
// mesh and preset, and whether the god-object presets met their targets (no pop-through, 99.9 %
// of the proxy steps within 1.5 x the HIP's + 0.05 median edge). 0: no pop-through and no NaN
// force in a god-object preset; 1: one appeared; 2: a mesh could not be made.
int run_stress_benchmark(const StressBenchOptions& options);

}  // namespace tangible::bench
