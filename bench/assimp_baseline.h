// Assimp as the baseline for mesh reading in the prep benchmark (bench/ only: Assimp is no
// dependency of the library). Link with find_package(assimp) and the target assimp::assimp.
#pragma once

#include <cstddef>
#include <string>

#include "tangible/core/expected.h"

namespace tangible {

struct AssimpReadResult {
  std::size_t vertices;  // summed over the scene's meshes, as Assimp delivers them
  std::size_t faces;     // triangles after aiProcess_Triangulate
  double seconds;        // wall time of Importer::ReadFile alone
};

// Reads PATH with Assimp::Importer::ReadFile and aiProcess_Triangulate only, the work
// comparable to read_mesh (no normals, no vertex joining, no validation passes).
Expected<AssimpReadResult> read_with_assimp(const std::string& path);

}  // namespace tangible
