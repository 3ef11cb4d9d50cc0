// An independent judge of collision detection: tells, per tick, whether the cursor popped
// through the surface. Shares no code with the detector (own BVH, exact predicates, side test).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "tangible/core/types.h"
#include "tangible/mesh/haptic_mesh.h"

namespace tangible {

enum class PopThrough : std::uint8_t {
  kNone = 0,
  kCrossedWithoutContact = 1,  // the motion last proxy -> HIP crossed a front face, no contact reported
  kProxyOnFarSide = 2,         // contact reported, but the proxy ended behind the surface it was on
  kPathThroughSurface = 3,     // check_path: the proxy's path entered a face and ended behind it
};
const char* to_string(PopThrough verdict);

struct PopThroughCheck {
  PopThrough verdict = PopThrough::kNone;
  FaceId face = kInvalidId;  // the front face crossed, or the face the proxy ended behind
};

// Definitions (positions are the floats the detector reports; all orientation decisions are
// exact for float inputs: filtered double determinants, exact expansions when in doubt):
//  * A segment p -> q crosses face (a, b, c) from the front when orient(a, b, c, p) >= 0 >=
//    orient(a, b, c, q), not both 0, and the line pq meets the closed triangle. So a motion
//    that starts on the surface and goes in counts, and one that ends on it counts.
//  * kCrossedWithoutContact: no contact reported and last_proxy -> HIP crosses a front face.
//  * kProxyOnFarSide: contact reported; S = the faces within `tolerance` of the last proxy
//    (the surface it was on), or, when it was in free space, the first front face crossed
//    by last proxy -> proxy; G = the faces within `tolerance` of the new proxy. Flagged when
//    the new proxy is behind the plane of every face of S by more than `tolerance`, the
//    spring HIP -> proxy points to the back of every face of S (the force would push the HIP
//    on through the surface it was on), and every face of G is turned more than 120 degrees
//    from every face of S (n_g . n_s < -1/2: the proxy is on the other side of a thin wall
//    or a knife ridge, not on a neighbouring slope). A proxy that slid over a convex ridge
//    is behind the old plane, but its spring points out of the old side and its face is a
//    neighbouring slope; one that moved onto a face of S or across a concave edge is not
//    behind every plane of S.
// Thread-safe (const); the queries allocate nothing. Cost per check: a few BVH traversals.
class PopThroughOracle {
 public:
  // Copies `positions` (3 floats per vertex) and `faces` (3 vertex ids per face, front side
  // where (b - a) x (c - a) points). tolerance <= 0: 1e-6 of the bounding-box diagonal.
  PopThroughOracle(std::span<const float> positions, std::span<const std::uint32_t> faces, double tolerance = 0);
  // Reads only the mesh's positions and faces.
  explicit PopThroughOracle(const HapticMesh& mesh, double tolerance = 0);

  PopThroughCheck check(const Vec3f& last_proxy, const Vec3f& hip, bool contact_reported, const Vec3f& proxy) const;
  bool is_pop_through(const Vec3f& last_proxy, const Vec3f& hip, bool contact_reported, const Vec3f& proxy) const {
    return check(last_proxy, hip, contact_reported, proxy).verdict != PopThrough::kNone;
  }

  // The rule the god-object is held to, for any response: per tick, the path last proxy ->
  // proxy, and in a free tick last proxy -> HIP too, enters no face from its front side
  // (exact, as above) with its end more than path_tolerance() (1e-5 of the bounding-box
  // diagonal) behind that face's plane.
  PopThroughCheck check_path(const Vec3f& last_proxy, const Vec3f& hip, bool contact_reported,
                             const Vec3f& proxy) const;
  bool passes_through(const Vec3f& last_proxy, const Vec3f& hip, bool contact_reported, const Vec3f& proxy) const {
    return check_path(last_proxy, hip, contact_reported, proxy).verdict != PopThrough::kNone;
  }
  // The face of that rule p -> q enters first (smallest parameter), or kInvalidId.
  FaceId path_crossing(const Vec3f& p, const Vec3f& q) const;
  double path_tolerance() const { return 1e-5 * diagonal_; }

  // The front face that p -> q crosses first (smallest parameter; ties to the smaller id),
  // or kInvalidId. `t` gets the crossing's segment parameter (approximate, for ordering).
  FaceId first_front_crossing(const Vec3f& p, const Vec3f& q, double* t = nullptr) const;
  // Every face p -> q crosses from the front, in no particular order (for tests).
  std::uint32_t count_front_crossings(const Vec3f& p, const Vec3f& q) const;

  double tolerance() const { return tolerance_; }
  std::uint32_t face_count() const { return static_cast<std::uint32_t>(faces_.size() / 3); }

 private:
  struct Node {
    float lo[3], hi[3];
    std::uint32_t first;  // inner: index of the left child (right = first + 1); leaf: first face slot
    std::uint32_t count;  // 0 for an inner node
  };
  void build();
  template <typename BoxTest, typename Visit>
  void traverse(BoxTest&& box_test, Visit&& visit) const;
  // The front crossing of p -> q with the smallest parameter among the faces accept(f) keeps.
  template <typename Accept>
  FaceId first_crossing(const Vec3f& p, const Vec3f& q, Accept&& accept, double* t = nullptr) const;
  Vec3f corner(std::uint32_t f, int i) const;
  int faces_near(const Vec3d& p, std::uint32_t* out, int capacity) const;
  Vec3d unit_normal(std::uint32_t f) const {
    return {unit_normals_[3 * f], unit_normals_[3 * f + 1], unit_normals_[3 * f + 2]};
  }

  std::vector<float> positions_;
  std::vector<std::uint32_t> faces_;
  std::vector<double> unit_normals_;  // 3 per face, zero for a zero-area face
  std::vector<std::uint32_t> order_;  // face ids in leaf order
  std::vector<Node> nodes_;
  double tolerance_ = 0;
  double diagonal_ = 0;
};

}  // namespace tangible
