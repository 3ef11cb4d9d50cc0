// The relief of each view (scene/relief.h) on a real scene: how much of the photo the mesh
// alone and the relief make tangible, what building the relief costs at the depth map's size
// and at the photo's, and what preprocessing it as a haptic model costs (the grid apart), per
// view, against the same grid of floats filled by the machine with nothing else to do.
#pragma once

#include <string>

namespace tangible::bench {

struct ReliefBenchOptions {
  std::string scene;       // an MVE scene (its views' depth-L*.mvei) or a COLMAP model (fill alone)
  bool full_size = true;   // also build each relief at the photo's own size
  bool preprocess = true;  // also preprocess each relief as a haptic model
};

int run_relief_benchmark(const ReliefBenchOptions& options);

}  // namespace tangible::bench
