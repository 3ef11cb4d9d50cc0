// What every mesh a reader accepts must satisfy (mesh_file.h's contract): whole triangles,
// every index in range, finite positions.
#pragma once

#include <cmath>

#include "fuzz_check.h"
#include "tangible/mesh/triangle_mesh.h"

namespace tangible::fuzz {

inline void check_mesh(const TriangleMesh& mesh) {
  TANGIBLE_FUZZ_CHECK(mesh.positions.size() % 3 == 0);
  TANGIBLE_FUZZ_CHECK(mesh.faces.size() % 3 == 0);
  for (const std::uint32_t v : mesh.faces) TANGIBLE_FUZZ_CHECK(v < mesh.vertex_count());
  for (const float x : mesh.positions) TANGIBLE_FUZZ_CHECK(std::isfinite(x));
}

}  // namespace tangible::fuzz
