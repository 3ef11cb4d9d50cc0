// The relief of each view (scene/relief.h) on a real scene: how much of the photo the mesh
// alone and the relief make tangible, what building the relief costs at the depth map's size
// and at the photo's (against the same grid of floats filled by the machine with nothing else
// to do), and what the view's model for --haptics view costs with the relief (the grid apart)
// and without it, and to load from its per-view cache (against reading the cache's bytes once),
// per view.
#pragma once

#include <string>

namespace tangible::bench {

struct ReliefBenchOptions {
  std::string scene;       // an MVE scene (its views' depth-L*.mvei) or a COLMAP model (fill alone)
  bool full_size = true;   // also build each relief at the photo's own size
  bool preprocess = true;  // also build each view's model with and without its relief
};

int run_relief_benchmark(const ReliefBenchOptions& options);

}  // namespace tangible::bench
