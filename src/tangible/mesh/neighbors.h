// The neighbour sets of a primitive exactly as the paper defines them (Sec. 3.2, Fig. 4):
// a face: its 3 edges and 3 vertices; a vertex or an edge: its faces and their edges and vertices.
#pragma once

#include <vector>

#include "tangible/core/types.h"
#include "tangible/mesh/haptic_mesh.h"

namespace tangible {

struct NeighborSet {
  std::vector<FaceId> faces;
  std::vector<EdgeId> edges;
  std::vector<VertexId> vertices;
};

// Sorted, without duplicates and without the primitive itself. For tests and tools: the
// tracker walks the same sets through the CSR arrays without building them.
NeighborSet collect_neighbors(const HapticMesh& mesh, PrimitiveRef primitive);

}  // namespace tangible
