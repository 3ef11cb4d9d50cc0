#include "tangible/spatial/tri_box_overlap.h"

#include <algorithm>

// Separating axis theorem for a triangle and a box, after T. Akenine-Moller, "Fast 3D
// Triangle-Box Overlap Testing", journal of graphics tools 6(1), 2001. The candidate axes are
// the 3 box axes, the triangle normal and the 9 cross products of a triangle edge with a box
// axis. Unlike the paper's float code this runs in double, projects relative to the triangle's
// first vertex (so float edge vectors stay exact), keeps each triangle's projections for many
// boxes, and treats both shapes as closed: an axis separates only when the projected
// intervals are strictly apart.

namespace tangible {

TriangleBoxTest::TriangleBoxTest(const Vec3d& a, const Vec3d& b, const Vec3d& c) noexcept
    : origin_(a), b_(b), c_(c), tri_min_(a.cwiseMin(b).cwiseMin(c)), tri_max_(a.cwiseMax(b).cwiseMax(c)) {
  const Vec3d e0 = b - a;
  const Vec3d e1 = c - a;
  const auto add_axis = [&](const Vec3d& axis) {
    if (axis.isZero(0.0)) return;
    const double p1 = axis.dot(e0);
    const double p2 = axis.dot(e1);
    axis_[axis_count_] = axis;
    abs_axis_[axis_count_] = axis.cwiseAbs();
    proj_min_[axis_count_] = std::min({0.0, p1, p2});
    proj_max_[axis_count_] = std::max({0.0, p1, p2});
    ++axis_count_;
  };
  add_axis(e0.cross(e1));  // the normal, the axis that rejects most boxes
  const Vec3d edges[3] = {e0, c - b, e1};
  for (const Vec3d& e : edges) {
    add_axis(Vec3d(0.0, -e.z(), e.y()));  // X x e
    add_axis(Vec3d(e.z(), 0.0, -e.x()));  // Y x e
    add_axis(Vec3d(-e.y(), e.x(), 0.0));  // Z x e
  }
}

bool TriangleBoxTest::overlaps(const Vec3d& box_min, const Vec3d& box_max) const noexcept {
  // Box axes: the triangle's bounding box against the box, exactly (no arithmetic).
  if ((tri_min_.array() > box_max.array()).any() || (tri_max_.array() < box_min.array()).any()) return false;
  // A triangle inside the box overlaps it; deciding this exactly here keeps rounding in the
  // other axes from ever rejecting it.
  if ((tri_min_.array() >= box_min.array()).all() && (tri_max_.array() <= box_max.array()).all()) return true;
  // So does one with a corner in the box, also decided exactly (a corner on a face of the box
  // must not be lost to rounding in the axis tests below).
  const auto inside = [&](const Vec3d& p) {
    return (p.array() >= box_min.array()).all() && (p.array() <= box_max.array()).all();
  };
  if (inside(origin_) || inside(b_) || inside(c_)) return true;
  const Vec3d centre = 0.5 * (box_min + box_max) - origin_;
  const Vec3d half = 0.5 * (box_max - box_min);
  for (int k = 0; k < axis_count_; ++k) {
    const double p = axis_[k].dot(centre);
    const double r = abs_axis_[k].dot(half);
    if (proj_min_[k] > p + r || proj_max_[k] < p - r) return false;
  }
  return true;
}

bool triangle_overlaps_box(const Vec3d& box_min, const Vec3d& box_max, const Vec3d& a, const Vec3d& b,
                           const Vec3d& c) noexcept {
  return TriangleBoxTest(a, b, c).overlaps(box_min, box_max);
}

}  // namespace tangible
