// Segment-triangle intersection for the first-contact search: a segment through an edge or a
// vertex shared by two triangles always hits at least one of them (it never slips between).
#pragma once

#include "tangible/core/types.h"

namespace tangible {

// The segment p0 -> p1, prepared once (Woop, Benthin, Wald 2013, "Watertight Ray/Triangle
// Intersection", JCGT 2(1)) and then tested against many triangles. Everything is double:
// the float inputs are exact in double and the t-range decision near the endpoints needs it.
struct SegmentQuery {
  Vec3d origin = Vec3d::Zero();
  Vec3d direction = Vec3d::Zero();  // p1 - p0
  int kx = 0, ky = 1, kz = 2;       // permuted axes, kz = largest |direction| component
  double sx = 0, sy = 0, sz = 0;    // shear and scale that map direction to (0, 0, 1)
  bool valid = false;               // false for a zero-length or non-finite segment
};

SegmentQuery make_segment_query(const Vec3f& p0, const Vec3f& p1) noexcept;

struct SegmentHit {
  double t = 0;                   // hit point = p0 + t (p1 - p0)
  double b0 = 0, b1 = 0, b2 = 0;  // barycentrics of corners a, b, c; they sum to 1
  bool front = false;             // direction . normal < 0: the segment enters the front side
};

// Tests the segment against triangle (a, b, c), whose front is where (b - a) x (c - a) points
// (mesh/conventions.h). Edges and vertices count as inside. The edge functions of two
// triangles that share an edge are the same numbers with opposite signs, which is what makes
// the test watertight. Hits with t in [t_min, t_max] count (t_min < 0 and t_max > 1 let a
// caller accept a hit a hair before p0 or past p1, e.g. a proxy or a HIP lying on the
// surface). No hit for a triangle seen edge-on (zero determinant).
bool intersect_segment_triangle(const SegmentQuery& query, const Vec3f& a, const Vec3f& b, const Vec3f& c,
                                SegmentHit& hit, double t_min = 0, double t_max = 1) noexcept;

}  // namespace tangible
