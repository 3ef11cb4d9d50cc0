// The paper's collision detection (Sec. 3.3, Fig. 5), as written: a grid walk finds the first
// contact, tracking of the active primitive (Algorithm 1) keeps it. The preset `paper`; it can
// pop through, and is kept to compare against the god-object (god_object.h).
#pragma once

#include "tangible/collision/active_primitive_tracker.h"
#include "tangible/collision/contact_report.h"
#include "tangible/mesh/haptic_mesh.h"
#include "tangible/spatial/uniform_grid.h"

namespace tangible {

// What one tick does. State: the previous HIP, the contact flag and the active primitive.
//  No contact before: if the HIP lies in a grid cell (the paper's "inside the bounding box of
//  the mesh": the box the grid partitions, the mesh's padded to whole cells), the segment
//  previous HIP -> HIP is walked through the grid leaves in order (Sec. 3.3.1); the faces of
//  each leaf are tested (watertight, ray_triangle.h, either side) and the walk stops at the
//  first leaf with a hit inside it. The hit nearest the previous HIP is the start primitive, and Algorithm 1
//  from it decides: the HIP criterion, (projection - HIP) . normal >= 0, is a collision (a
//  crossing alone is not, Fig. 7).
//  Contact before: Algorithm 1 from the active primitive. A collision keeps the contact, with
//  the proxy at the HIP's projection; none ends it.
// Known to pop through: a strike past a thin part in one tick, a HIP pressed deeper than half a
// thin wall (its nearest feature is then the back side), a slide over a knife ridge. The
// god-object's tests and `tangible-bench stress` count how often.
// Per tick: at most one grid walk (bounded by the cells its segment crosses, at most
// max_faces_per_cell tests each) and one Algorithm 1 run of at most kMaxIterations passes.
// detect() is noexcept and allocates nothing. One detector per servo thread.
class HybridDetector {
 public:
  // `mesh` and `grid` (built over the same positions and faces) must outlive the detector.
  HybridDetector(const HapticMesh& mesh, const UniformGrid& grid);

  // Starts in free space with the HIP at `hip`.
  void reset(const Vec3f& hip) noexcept;
  // One tick: the HIP in world coordinates. The first call after construction acts as reset.
  ContactReport detect(const Vec3f& hip) noexcept;
  // A tick at `predicted_hip` whose result is thrown away (the state is put back): it brings
  // the lines the next real tick reads into the caches.
  void warm(const Vec3f& predicted_hip) noexcept;

  bool in_contact() const { return in_contact_; }
  PrimitiveRef active_primitive() const { return active_; }
  Vec3f proxy() const { return proxy_; }
  Vec3f last_hip() const { return last_hip_; }
  const HapticMesh& mesh() const { return *mesh_; }

 private:
  bool first_hit(const Vec3f& p0, const Vec3f& p1, FaceId& face, ContactReport& report) const noexcept;
  bool track(PrimitiveRef start, const Vec3f& hip, ContactReport& report) noexcept;
  ContactReport finish(ContactReport report) noexcept;

  const HapticMesh* mesh_;
  const UniformGrid* grid_;
  ActivePrimitiveTracker tracker_;
  bool started_ = false;
  bool in_contact_ = false;
  PrimitiveRef active_;
  Vec3f proxy_ = Vec3f::Zero();
  Vec3f last_hip_ = Vec3f::Zero();
};

}  // namespace tangible
