// Closes the small holes that reconstructions leave (paper Sec. 3.2 lists holes among the
// defects): boundary loops of a few edges become a fan of faces, so a proxy sliding over them
// stays on the surface instead of falling in.
#pragma once

#include <cstdint>
#include <vector>

#include "tangible/mesh/haptic_mesh.h"
#include "tangible/mesh/triangle_mesh.h"

namespace tangible {

struct HoleFill {
  std::uint32_t holes = 0;               // loops closed
  std::vector<float> new_positions;      // 3 floats per added vertex (the loops' centroids)
  std::vector<std::uint32_t> new_faces;  // 3 vertex ids per added face; added vertices are numbered
                                         // from mesh.vertex_count() on
};

// The boundary loops of `mesh` with at most `max_edges` edges, each traced through its
// kEdgeBoundary edges against the direction of their faces (so the added faces continue the
// neighbours' orientation). A loop through a vertex where two loops touch, or that does not
// close within max_edges, is left open. A loop of 3 edges becomes one face, a longer one a
// fan around its centroid. A loop is left open too when a fill face would have collinear
// corners (exact test) or be turned 90 degrees or more from the face across its loop edge
// (the outer rim of a small patch, whose cap would fold back over it).
HoleFill find_small_holes(const HapticMesh& mesh, std::uint32_t max_edges);

// The mesh's vertices and faces with the fill appended.
TriangleMesh with_holes_filled(const HapticMesh& mesh, const HoleFill& fill);

}  // namespace tangible
