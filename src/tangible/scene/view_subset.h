// Per-view clipping (paper Fig. 9b): the faces of the mesh inside a view's frustum, from one
// classification of each vertex against the frustum's planes; exact clipping only where needed.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "tangible/core/types.h"
#include "tangible/scene/camera.h"
#include "tangible/spatial/uniform_grid.h"

namespace tangible {

// A convex region as world-space half-spaces n . x + d >= 0 (plane = (n, d)).
struct Frustum {
  std::array<Eigen::Vector4d, 6> planes{};
  std::uint32_t count = 0;

  bool contains(const Vec3d& p) const {
    for (std::uint32_t i = 0; i < count; ++i)
      if (planes[i].head<3>().dot(p) + planes[i].w() < 0) return false;
    return true;
  }
};

// The view's frustum: the four planes through the camera centre and the borders of the
// undistorted image [0, W] x [0, H], the near plane z = z_near and, when finite, z = z_far.
Frustum view_frustum(const ViewCamera& camera, double z_near, double z_far = std::numeric_limits<double>::infinity());

// Exact test: the closed triangle and the frustum share a point (the triangle is clipped by
// each plane in turn, Sutherland-Hodgman; empty means outside).
bool triangle_intersects_frustum(const Frustum& frustum, const Vec3d& a, const Vec3d& b, const Vec3d& c);

enum class BoxSide : std::uint8_t { kOutside, kCrossing, kInside };
// kOutside when the closed box lies wholly outside one plane, kInside when wholly inside all.
// (Conservative: a box outside the frustum but not outside any single plane is kCrossing.)
BoxSide classify_box(const Frustum& frustum, const Vec3d& lo, const Vec3d& hi);

struct ViewSubsetStats {
  std::uint64_t faces_accepted = 0;  // a vertex inside the frustum: taken without a test
  std::uint64_t faces_rejected = 0;  // all three vertices outside one plane: dropped without a test
  std::uint64_t faces_tested = 0;    // clipped exactly (triangle_intersects_frustum)
};

// The faces (ids into `faces`: 3 vertex ids each; `positions`: 3 floats per vertex) that meet
// the frustum, sorted. Each vertex is classified once against the planes (an outcode); a face
// with a vertex inside is taken, one whose three vertices are outside a common plane is
// dropped, and only the rest are clipped exactly, so the result equals testing every face with
// triangle_intersects_frustum. Linear in V + F and parallel: cheaper than visiting the uniform
// grid's cells, which list most faces more than once and add a hash table of their own.
std::vector<FaceId> faces_in_frustum(std::span<const float> positions, std::span<const std::uint32_t> faces,
                                     const Frustum& frustum, ViewSubsetStats* stats = nullptr);

}  // namespace tangible
