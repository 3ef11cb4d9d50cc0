// The default collision response: a god-object proxy (Zilles and Salisbury 1995; Ruspini,
// Kolarov and Khatib 1997; the finger-proxy of CHAI3D) on the paper's grid.
#pragma once

#include <cstdint>

#include "tangible/collision/contact_report.h"
#include "tangible/core/types.h"
#include "tangible/mesh/haptic_mesh.h"
#include "tangible/spatial/clear_blocks.h"
#include "tangible/spatial/uniform_grid.h"

namespace tangible {

struct GodObjectOptions {
  // Ruspini's force shading: after the first contact of a tick the goal is the HIP projected
  // onto the plane through the contact with the vertex normals interpolated there, so the
  // proxy (and with it the spring) follows the smooth normal, not the facets.
  bool force_shading = false;
  // Coulomb friction in the proxy step (a friction cone): the proxy stays while the goal is
  // within atan(mu_s) of the contact normal, and trails it at atan(mu_d) while sliding.
  float static_friction = 0;
  float dynamic_friction = 0;
};

// What one tick does, with the HIP as goal and the proxy P as where the last tick left it:
//  1. The segment P -> goal is walked through the grid cells it crosses (3D DDA, the paper's
//     Sec. 3.3.1) for the first face it enters from the front (exact plane sides in double).
//     None: P moves to the goal; there is no contact (the only way a contact ends).
//  2. A hit: P moves along that segment up to the point a small offset (1e-3 of a median edge)
//     in front of the face's plane, so every later segment starts in free space, and the
//     face's plane, moved out by the offset, becomes a constraint.
//  3. The new target is the point closest to the goal that lies in front of every constraint
//     (one plane: a plane, two: a line, three: a point), moved back toward P by friction; with
//     force shading, the goal itself is first projected onto the shaded plane.
//  4. Steps 1-3 repeat from P toward the target, at most kMaxSubSteps times.
//  5. When P took more than one segment, the chord from the tick's first P to the last is
//     walked too and P stops in front of the first face it enters: the proxy's move over the
//     tick is a single checked segment, which is what an observer of the ticks sees.
//  6. In contact, P stops on that segment after at most 1.5 x the HIP's step + 0.05 median
//     edge: the proxy slides at most a little faster than the hand, and never jumps.
// Constraints live for one tick: one the goal has left is not met again by step 1.
// The proxy is kept in double; every query is a grid walk over a segment of about the
// tick's motion, so a tick's cost does not grow with the mesh. detect() is noexcept and
// allocates nothing.
// A face a segment p -> q enters from its front: where (p + t (q - p)) and the barycentrics
// of that point on the face's corners.
struct ProxyHit {
  FaceId face = kInvalidId;
  double t = 0;
  Vec3d barycentric = Vec3d::Zero();
};

class GodObject {
 public:
  // `mesh` and `grid` (built over the same positions and faces) must outlive the proxy.
  GodObject(const HapticMesh& mesh, const UniformGrid& grid, const GodObjectOptions& options = {});

  void reset(const Vec3f& hip) noexcept;
  ContactReport detect(const Vec3f& hip) noexcept;
  // The same tick with another structure answering the segment queries:
  // first_hit(const Vec3d& p, const Vec3d& q, ProxyHit& hit, ContactReport& report) -> bool, the
  // first face p -> q enters from its front. For comparisons (the benchmark runs the step on
  // Embree's queries); detect() is this with the grid walk.
  template <typename FirstHit>
  ContactReport detect_with(const Vec3f& hip, FirstHit&& first_hit) noexcept;
  template <typename FirstHit>
  void warm_with(const Vec3f& predicted_hip, FirstHit&& first_hit) noexcept;
  // A tick at `predicted_hip` whose result is thrown away (the state is put back): it brings
  // the lines the next real tick reads into the caches.
  void warm(const Vec3f& predicted_hip) noexcept;

  bool in_contact() const { return in_contact_; }
  Vec3f proxy() const { return proxy_.cast<float>(); }
  Vec3f last_hip() const { return last_hip_; }
  double offset() const { return offset_; }
  const HapticMesh& mesh() const { return *mesh_; }

  static constexpr int kMaxSubSteps = 4;

 private:
  using Hit = ProxyHit;
  struct Plane {
    Vec3d n = Vec3d::Zero();  // unit; free where n . x >= d
    double d = 0;
  };
  bool first_front_hit(const Vec3d& p, const Vec3d& q, Hit& hit, ContactReport& report) const noexcept;
  bool test_face(FaceId f, const Vec3d& p, const Vec3d& q, Hit& hit) const noexcept;
  Vec3d closest_feasible(const Vec3d& goal, const Vec3d& fallback, const Plane* planes, int count) const noexcept;
  Vec3d stop_before(const Vec3d& p, const Vec3d& q, const Hit& hit) const noexcept;
  // Step 6: the point of start -> p at most the step cap from start (p itself when nearer).
  Vec3d capped_step(const Vec3d& start, const Vec3d& p, const Vec3d& hip) const noexcept;
  Vec3d shaded_normal(const Hit& hit, const Vec3d& face_normal) const noexcept;
  Vec3d face_normal(FaceId f) const noexcept;
  Plane constraint_of(FaceId f, const Vec3d& unit_normal) const noexcept;  // the face's plane moved out by the offset
  Vec3d friction(const Vec3d& p, const Vec3d& target, double normal_depth) noexcept;

  const HapticMesh* mesh_;
  const UniformGrid* grid_;
  GodObjectOptions options_;
  ClearBlocks clear_;
  double offset_ = 0;
  double rounding_ = 0;      // a few float steps of the coordinates (test_face's margin)
  double length_scale_ = 0;  // the median edge: what "tiny" is measured against
  double step_slack_ = 0;    // step 6: the cap's slack (world units)
  bool started_ = false;
  bool in_contact_ = false;
  bool sliding_ = false;
  FaceId face_ = kInvalidId;  // the last face that constrained the proxy
  Vec3d proxy_ = Vec3d::Zero();
  Vec3f last_hip_ = Vec3f::Zero();
};

}  // namespace tangible

#include "tangible/collision/god_object_step.inl"
