// The benchmark meshes: the real shared mesh subdivided 1-to-4 until it has enough faces, cut
// to the size asked (first faces in file order), with about 1 % of vertices split into exact
// duplicates as reconstruction seams have them. Kept in a work folder for reuse.
#pragma once

#include <cstdint>
#include <string>

#include "tangible/core/expected.h"
#include "tangible/io/mesh_file.h"
#include "tangible/prep/cache.h"
#include "tangible/prep/haptic_model.h"

namespace tangible::bench {

// Paths of the PLY and the cache for a size in the work folder.
std::string input_path(const std::string& work_dir, std::uint64_t faces);
std::string cache_path(const std::string& work_dir, std::uint64_t faces);

// Writes the benchmark PLY for `faces` faces.
Status make_input(const TriangleMesh& base, std::uint64_t faces, const std::string& path);

// The preprocessed model for a size: loaded from its cache when present, else made (PLY,
// preprocessing, cache), and then loaded from it (so that `memory` holds either way).
Expected<HapticModel> benchmark_model(const TriangleMesh& base, double millions, const std::string& work_dir,
                                      CacheMemory memory = CacheMemory::kMapped);

}  // namespace tangible::bench
