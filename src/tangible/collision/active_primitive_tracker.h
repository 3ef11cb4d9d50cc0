// Tracking of the active primitive (paper Sec. 3.3.2, Algorithm 1 / Fig. 8): from a start
// primitive, walk to the face, edge or vertex the HIP projects onto, then apply the HIP criterion.
#pragma once

#include <array>
#include <cstdint>

#include "tangible/collision/visited_set.h"
#include "tangible/core/types.h"
#include "tangible/mesh/haptic_mesh.h"

namespace tangible {

struct TrackerOptions {
  // Bound on the repeat-until loop. Each iteration moves about one neighbourhood (an edge
  // length), so the bound is what a fast slide may cover in one tick.
  std::uint32_t max_iterations = 256;
  // With a reference normal (the side the proxy is on), candidates whose normal n has
  // n . reference < min_normal_dot * |n| are left out of A: the walk cannot turn onto the back
  // of a thin wall or the far flank of a sharp ridge within one tick (cos 120 degrees).
  float min_normal_dot = -0.5f;
  // Bound on walk_toward's face steps.
  std::uint32_t max_walk_steps = 256;
};

struct TrackResult {
  PrimitiveRef primitive;            // kNone when the start primitive or the HIP was invalid
  bool collision = false;            // HIP criterion: (projection - HIP) . normal >= 0
  bool converged = false;            // the choice stopped changing (the paper's exit)
  bool repeated = false;             // stopped because a primitive came back (imperfect meshes)
  std::uint32_t iterations = 0;      // passes of the repeat-until loop, <= max_iterations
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
// For imperfect meshes: the loop is bounded (max_iterations), stops when a primitive repeats
// and then keeps the best visited one, and never indexes outside the CSR ranges. A face
// whose projection is not inside (a bounded stop) projects to its closest point.
// The HIP criterion uses the face's normal computed in double from its corners (the same
// direction as the stored face normal, and a sign that agrees with segment tests), the edge
// normal or the vertex normal. Allocation-free after construction; not thread-safe (one
// tracker per servo thread).
class ActivePrimitiveTracker {
 public:
  // `mesh` must outlive the tracker.
  explicit ActivePrimitiveTracker(const HapticMesh& mesh, const TrackerOptions& options = {});

  // `reference_normal` (unit, or null): the side the proxy is on; see min_normal_dot.
  // `max_iterations` > 0 lowers the bound for this call.
  TrackResult track(PrimitiveRef start, const Vec3f& hip, const Vec3f* reference_normal = nullptr,
                    std::uint32_t max_iterations = 0) noexcept;

  // A cheap start for track() after a fast slide: point location by a straight walk over the
  // faces (as in triangulations): project the HIP onto the current face's plane; while the
  // projection is outside, cross the edge with the most negative barycentric to the other face
  // of that manifold edge. Stops inside, at a boundary or non-manifold edge, at a face turned
  // past min_normal_dot from `reference`, at a face already walked, or after max_walk_steps.
  // An edge or vertex start begins at its first allowed incident face. Returns the face
  // reached, or `start` itself when no step was taken (kNone for an invalid start or HIP).
  // `steps` (or null) gets the faces crossed. Allocation-free.
  PrimitiveRef walk_toward(PrimitiveRef start, const Vec3f& hip, const Vec3f* reference = nullptr,
                           std::uint32_t* steps = nullptr) noexcept;

  const HapticMesh& mesh() const { return *mesh_; }
  const TrackerOptions& options() const { return options_; }

 private:
  struct Candidate {
    PrimitiveRef ref;
    double distance;  // squared
  };
  Candidate select(PrimitiveRef current, const Vec3d& hip, const Vec3f* reference) const noexcept;
  bool allowed(PrimitiveRef p, const Vec3f* reference) const noexcept;
  double distance_to(PrimitiveRef p, const Vec3d& hip) const noexcept;
  void finish(PrimitiveRef p, const Vec3d& hip, TrackResult& r) const noexcept;
  bool is_valid(PrimitiveRef p) const noexcept;

  const HapticMesh* mesh_;
  TrackerOptions options_;
  VisitedSet seen_;  // primitives of the current track() or faces of the current walk_toward()
};

}  // namespace tangible
