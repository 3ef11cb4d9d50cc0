// Axis-aligned boxes: the bounding box of a point set, point containment, and the slab clip of
// a segment (Kay & Kajiya 1986) that the grid walk and the intersection test start from.
#pragma once

#include <algorithm>
#include <limits>

#include "tangible/core/types.h"

namespace tangible {

// Clips the segment p0 + t * d, t in [t0, t1], to the closed box [lo, hi] by slabs. On return
// [t0, t1] is the part inside (t0 == t1 when it only touches); false when it misses. An axis
// with d == 0 keeps the segment only if p0 lies within that slab. Computed in double so the
// grid walk agrees with the cells' double-precision bounds.
inline bool clip_segment_to_box(const Vec3d& p0, const Vec3d& d, const Vec3d& lo, const Vec3d& hi, double& t0,
                                double& t1) noexcept {
  for (int axis = 0; axis < 3; ++axis) {
    if (d[axis] == 0.0) {
      if (p0[axis] < lo[axis] || p0[axis] > hi[axis]) return false;
      continue;
    }
    double t_lo = (lo[axis] - p0[axis]) / d[axis];
    double t_hi = (hi[axis] - p0[axis]) / d[axis];
    if (t_lo > t_hi) std::swap(t_lo, t_hi);
    t0 = std::max(t0, t_lo);
    t1 = std::min(t1, t_hi);
    if (t0 > t1) return false;
  }
  return true;
}

// A closed box [min, max]. Default-constructed it is empty (min > max), so extend() starts it.
struct Aabb {
  Vec3f min = Vec3f::Constant(std::numeric_limits<float>::infinity());
  Vec3f max = Vec3f::Constant(-std::numeric_limits<float>::infinity());

  bool empty() const noexcept { return !(min.x() <= max.x() && min.y() <= max.y() && min.z() <= max.z()); }

  void extend(const Vec3f& p) noexcept {
    min = min.cwiseMin(p);
    max = max.cwiseMax(p);
  }
  void extend(const Aabb& other) noexcept {
    min = min.cwiseMin(other.min);
    max = max.cwiseMax(other.max);
  }

  // Closed: points on the faces are inside.
  bool contains(const Vec3f& p) const noexcept {
    return (p.array() >= min.array()).all() && (p.array() <= max.array()).all();
  }

  Vec3f extent() const noexcept { return empty() ? Vec3f::Zero() : Vec3f(max - min); }

  // The part of the segment p0 -> p1 inside the box as parameters 0 <= t0 <= t1 <= 1 of
  // p0 + t * (p1 - p0); false when the segment misses the box.
  bool clip_segment(const Vec3f& p0, const Vec3f& p1, float& t0, float& t1) const noexcept {
    if (empty()) return false;
    const Vec3d a = p0.cast<double>();
    double u0 = 0.0;
    double u1 = 1.0;
    if (!clip_segment_to_box(a, p1.cast<double>() - a, min.cast<double>(), max.cast<double>(), u0, u1)) return false;
    t0 = static_cast<float>(u0);
    t1 = static_cast<float>(u1);
    return true;
  }
};

}  // namespace tangible
