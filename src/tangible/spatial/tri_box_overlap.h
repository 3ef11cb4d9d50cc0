// Exact triangle / axis-aligned box overlap (separating axes, Akenine-Moller 2001): the test
// that decides which grid cells a face belongs to (paper Sec. 3.2).
#pragma once

#include "tangible/core/types.h"

namespace tangible {

// One triangle, set up once to be tested against many boxes (the grid build tests each face
// against the cells of its bounding box). overlaps() is true when the closed triangle and the
// closed box [box_min, box_max] share a point; touching (a vertex on a face, an edge along an
// edge) counts as overlap. Degenerate triangles (segments, points) are handled. No epsilon:
// the 13 axes are evaluated in double, whose rounding (about 1e-16 relative) lies far below
// the spacing of float inputs.
//
// This is exactly the paper's membership rule (Sec. 3.2, after [11]): "a vertex of the polygon
// is in the cell, an edge intersects the cell's box, or the cell's box intersects the polygon"
// is the same as "the closed triangle overlaps the closed box", since the first two cases are
// points of the triangle inside the box.
class TriangleBoxTest {
 public:
  TriangleBoxTest(const Vec3d& a, const Vec3d& b, const Vec3d& c) noexcept;
  bool overlaps(const Vec3d& box_min, const Vec3d& box_max) const noexcept;

 private:
  static constexpr int kMaxAxes = 10;  // the normal and the 9 edge x box-axis products
  Vec3d origin_;                       // vertex a; axes are projected relative to it
  Vec3d b_, c_;                        // the other corners, for the exact corner-inside test
  Vec3d tri_min_, tri_max_;            // the triangle's bounding box (the 3 box axes)
  Vec3d axis_[kMaxAxes];
  Vec3d abs_axis_[kMaxAxes];
  double proj_min_[kMaxAxes];  // the triangle's projection on each axis, relative to a
  double proj_max_[kMaxAxes];
  int axis_count_ = 0;  // zero axes (degenerate edges, zero area) never separate: left out
};

// The same test for one box: TriangleBoxTest(a, b, c).overlaps(box_min, box_max).
bool triangle_overlaps_box(const Vec3d& box_min, const Vec3d& box_max, const Vec3d& a, const Vec3d& b,
                           const Vec3d& c) noexcept;

inline bool triangle_overlaps_box(const Vec3d& box_min, const Vec3d& box_max, const Vec3f& a, const Vec3f& b,
                                  const Vec3f& c) noexcept {
  return triangle_overlaps_box(box_min, box_max, Vec3d(a.cast<double>()), Vec3d(b.cast<double>()),
                               Vec3d(c.cast<double>()));
}

}  // namespace tangible
