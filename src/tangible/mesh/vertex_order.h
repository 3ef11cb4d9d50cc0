// Vertex numbering for locality: the 1 kHz loop walks faces that lie next to each other, and
// reads their corners' positions, normals and vertex-face lists by vertex id.
#pragma once

#include <cstdint>
#include <vector>

#include "tangible/mesh/triangle_mesh.h"

namespace tangible {

// Renumbers the vertices in the order the faces first use them (faces and their order stay),
// so the corners of faces that are close in the face list are close in every per-vertex
// array. Reconstructions and subdivided meshes list faces with good locality but append
// vertices in other orders (docs/experiments/2026-12-collision-layout.md). Unreferenced
// vertices go last, in their old order.
// Returns new id -> old id.
std::vector<std::uint32_t> order_vertices_by_first_use(TriangleMesh& mesh);

}  // namespace tangible
