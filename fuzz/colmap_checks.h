// What a COLMAP model the readers accept must satisfy: each image's keypoint range and each
// point's track range inside the shared arrays, one parameter set per camera model.
#pragma once

#include "fuzz_check.h"
#include "tangible/io/colmap_model.h"

namespace tangible::fuzz {

inline void check_colmap(const ColmapModel& m) {
  for (const auto& c : m.cameras) TANGIBLE_FUZZ_CHECK(c.params.size() == colmap_param_count(c.model));
  for (const auto& i : m.images)
    TANGIBLE_FUZZ_CHECK(static_cast<std::size_t>(i.first_keypoint) + i.keypoint_count <= m.keypoints.size());
  for (const auto& p : m.points)
    TANGIBLE_FUZZ_CHECK(static_cast<std::size_t>(p.first_track) + p.track_count <= m.tracks.size());
}

}  // namespace tangible::fuzz
