// Closest points and distances between a point and the mesh's primitives (triangle, segment,
// plane), in double, with the region of the triangle the closest point lies in.
#pragma once

#include <array>
#include <cstdint>

#include "tangible/core/types.h"

namespace tangible {

// Where on a triangle the closest point lies. Edge i joins corners i and (i + 1) % 3
// (mesh/conventions.h); vertex i is corner i.
enum class TriangleRegion : std::uint8_t { kInterior, kEdge, kVertex };

struct TrianglePoint {
  Vec3d point = Vec3d::Zero();
  std::array<double, 3> barycentric{};  // of corners a, b, c; they sum to 1
  TriangleRegion region = TriangleRegion::kInterior;
  std::uint8_t index = 0;  // edge or vertex index for kEdge / kVertex
  double distance_squared = 0;
};

// Closest point of triangle (a, b, c) to p (Voronoi regions, Ericson, Real-Time Collision
// Detection, Sec. 5.1.5). A degenerate triangle gives its closest edge or vertex.
TrianglePoint closest_point_on_triangle(const Vec3d& p, const Vec3d& a, const Vec3d& b, const Vec3d& c) noexcept;

struct SegmentPoint {
  Vec3d point = Vec3d::Zero();  // clamped to the segment
  double t = 0;                 // clamped parameter: point = a + t (b - a)
  bool inside = false;          // the orthogonal projection of p lies on the segment (0 <= t <= 1)
  double distance_squared = 0;
};

// Closest point of segment a-b to p, and whether the projection of p falls inside it
// (the projection criterion of Algorithm 1 for a line segment). A zero-length segment: a.
SegmentPoint closest_point_on_segment(const Vec3d& p, const Vec3d& a, const Vec3d& b) noexcept;

// Signed distance of p to the plane through `on_plane` with unit normal `unit_normal`:
// positive on the side the normal points to.
double signed_distance_to_plane(const Vec3d& p, const Vec3d& on_plane, const Vec3d& unit_normal) noexcept;

struct PlaneProjection {
  Vec3d point = Vec3d::Zero();          // p projected onto the triangle's plane
  double signed_distance = 0;           // along the unit normal (b - a) x (c - a) / |...|
  std::array<double, 3> barycentric{};  // of the projected point
  bool inside = false;                  // all barycentrics >= 0 (edges count as inside)
  bool valid = false;                   // false for a zero-area or non-finite triangle
};

// The projection criterion of Algorithm 1 for a polygon: p projected onto the plane of
// (a, b, c), with the barycentrics of the projected point. Barycentrics are computed from p
// directly (the component along the normal drops out), so they carry no projection error.
PlaneProjection project_onto_triangle_plane(const Vec3d& p, const Vec3d& a, const Vec3d& b, const Vec3d& c) noexcept;

}  // namespace tangible
