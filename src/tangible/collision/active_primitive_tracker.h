// Tracking of the active primitive (paper Sec. 3.3.2, Algorithm 1 / Fig. 8): from a start
// primitive, walk to the face, edge or vertex the HIP projects onto, then apply the HIP criterion.
#pragma once

#include <array>
#include <cstdint>

#include "tangible/collision/visited_set.h"
#include "tangible/core/types.h"
#include "tangible/mesh/haptic_mesh.h"

namespace tangible {

struct TrackResult {
  PrimitiveRef primitive;            // kNone when the start primitive or the HIP was invalid
  bool collision = false;            // HIP criterion: (projection - HIP) . normal >= 0
  bool converged = false;            // the choice stopped changing (the paper's exit)
  bool repeated = false;             // stopped because a primitive came back (imperfect meshes)
  std::uint32_t iterations = 0;      // passes of the repeat-until loop, <= kMaxIterations
  Vec3d projection = Vec3d::Zero();  // of the HIP onto the primitive
  double distance = 0;               // |HIP - projection| (the paper's distmin)
  Vec3d normal = Vec3d::Zero();      // the primitive's normal from the HapticMesh (unit)
  // The projection as a combination of mesh vertices: a face's 3 corners, an edge's 2 ends
  // (third id kInvalidId) or the vertex itself. For force shading.
  std::array<VertexId, 3> support_vertices{kInvalidId, kInvalidId, kInvalidId};
  std::array<double, 3> support_weights{};
};

// Algorithm 1, exactly as Fig. 8, with the neighbourhoods of Sec. 3.2 (a face: its 3 edges
// and 3 vertices; an edge or a vertex: its incident faces and all their edges and vertices),
// walked through the HapticMesh's CSR arrays. Each iteration: among the polygons of A whose
// plane projection of the HIP is inside, the smallest |distance|; if there is none, among
// the edges of A whose projection is inside the segment and all vertices of A, the smallest
// distance. Ties go to the smaller (distance, kind face < edge < vertex, id).
// For imperfect meshes: the loop is bounded (kMaxIterations), stops when a primitive repeats
// and then keeps the best visited one, and never indexes outside the CSR ranges. A face
// whose projection is not inside (a bounded stop) projects to its closest point.
// The HIP criterion uses the face's normal computed in double from its corners (the same
// direction as the stored face normal, and a sign that agrees with segment tests), the edge
// normal or the vertex normal. Allocation-free after construction; not thread-safe (one
// tracker per servo thread).
class ActivePrimitiveTracker {
 public:
  // `mesh` must outlive the tracker.
  explicit ActivePrimitiveTracker(const HapticMesh& mesh);

  // Each pass moves about one neighbourhood (an edge length), so the bound is what a fast
  // slide may cover in one tick. `max_iterations` > 0 lowers it for this call.
  static constexpr std::uint32_t kMaxIterations = 256;
  TrackResult track(PrimitiveRef start, const Vec3f& hip, std::uint32_t max_iterations = 0) noexcept;

  const HapticMesh& mesh() const { return *mesh_; }

 private:
  struct Candidate {
    PrimitiveRef ref;
    double distance;  // squared
  };
  Candidate select(PrimitiveRef current, const Vec3d& hip) const noexcept;
  double distance_to(PrimitiveRef p, const Vec3d& hip) const noexcept;
  void finish(PrimitiveRef p, const Vec3d& hip, TrackResult& r) const noexcept;
  bool is_valid(PrimitiveRef p) const noexcept;

  const HapticMesh* mesh_;
  VisitedSet seen_;  // primitives of the current track()
};

}  // namespace tangible
