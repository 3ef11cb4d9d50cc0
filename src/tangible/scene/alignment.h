// How well a reconstruction's cameras fit its photos: the reprojection error of the sparse
// points at their observed positions, overall and per view (`tangible check-alignment`).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "tangible/io/scene_data.h"

namespace tangible {

struct ErrorStats {
  std::uint64_t count = 0;
  double mean_px = 0, median_px = 0, p95_px = 0, max_px = 0;  // nearest-rank percentiles
};

struct ViewAlignment {
  std::uint32_t view = 0;  // index into Scene::views
  std::uint32_t id = 0;
  std::string name;
  std::uint32_t width = 0, height = 0;  // the image size the pixels refer to
  ErrorStats errors;                    // over the view's observations
};

struct AlignmentReport {
  std::uint64_t points = 0;         // sparse points with at least one usable observation
  std::uint64_t observations = 0;   // observations measured
  std::uint64_t behind_camera = 0;  // observations whose point lies behind its camera (left out)
  // COLMAP's definition, so the figure compares with what COLMAP reports for its model: the
  // mean over points of each point's mean error over its observations.
  double mean_px = 0;
  ErrorStats all;                    // over all observations (mean_px there: per observation)
  std::vector<ViewAlignment> views;  // registered views, in scene order
};

// Projects each sparse point through the camera its observations were measured with
// (View::features_camera, lens distortion included) and measures the distance in pixels of
// that image. Needs neither the photos nor the mesh.
AlignmentReport compute_alignment(const Scene& scene);

// Nearest-rank statistics of a list of errors (sorted in place).
ErrorStats error_stats(std::vector<double>& errors);

}  // namespace tangible
