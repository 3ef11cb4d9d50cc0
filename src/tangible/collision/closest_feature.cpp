#include "tangible/collision/closest_feature.h"

#include <algorithm>
#include <cmath>

namespace tangible {
namespace {

TrianglePoint make_point(const Vec3d& p, const Vec3d& a, const Vec3d& b, const Vec3d& c, double wa, double wb,
                         double wc, TriangleRegion region, std::uint8_t index) {
  TrianglePoint r;
  r.barycentric = {wa, wb, wc};
  r.point = wa * a + wb * b + wc * c;
  r.region = region;
  r.index = index;
  r.distance_squared = (p - r.point).squaredNorm();
  return r;
}

}  // namespace

// Ericson, Real-Time Collision Detection (2005), Sec. 5.1.5: test the vertex regions, then
// the edge regions, with the barycentric form of the distance function.
TrianglePoint closest_point_on_triangle(const Vec3d& p, const Vec3d& a, const Vec3d& b, const Vec3d& c) noexcept {
  const Vec3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return make_point(p, a, b, c, 1, 0, 0, TriangleRegion::kVertex, 0);

  const Vec3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return make_point(p, a, b, c, 0, 1, 0, TriangleRegion::kVertex, 1);

  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double v = d1 - d3 > 0 ? d1 / (d1 - d3) : 0;
    return make_point(p, a, b, c, 1 - v, v, 0, TriangleRegion::kEdge, 0);  // edge ab
  }

  const Vec3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return make_point(p, a, b, c, 0, 0, 1, TriangleRegion::kVertex, 2);

  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double w = d2 - d6 > 0 ? d2 / (d2 - d6) : 0;
    return make_point(p, a, b, c, 1 - w, 0, w, TriangleRegion::kEdge, 2);  // edge ca
  }

  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double den = (d4 - d3) + (d5 - d6);
    const double w = den > 0 ? (d4 - d3) / den : 0;
    return make_point(p, a, b, c, 0, 1 - w, w, TriangleRegion::kEdge, 1);  // edge bc
  }

  const double sum = va + vb + vc;
  if (!(sum > 0)) {
    // Degenerate (zero-area) triangle: the best of its three edges.
    const SegmentPoint e0 = closest_point_on_segment(p, a, b);
    const SegmentPoint e1 = closest_point_on_segment(p, b, c);
    const SegmentPoint e2 = closest_point_on_segment(p, c, a);
    if (e0.distance_squared <= e1.distance_squared && e0.distance_squared <= e2.distance_squared)
      return make_point(p, a, b, c, 1 - e0.t, e0.t, 0, TriangleRegion::kEdge, 0);
    if (e1.distance_squared <= e2.distance_squared)
      return make_point(p, a, b, c, 0, 1 - e1.t, e1.t, TriangleRegion::kEdge, 1);
    return make_point(p, a, b, c, e2.t, 0, 1 - e2.t, TriangleRegion::kEdge, 2);
  }
  const double v = vb / sum, w = vc / sum;
  return make_point(p, a, b, c, 1 - v - w, v, w, TriangleRegion::kInterior, 0);
}

SegmentPoint closest_point_on_segment(const Vec3d& p, const Vec3d& a, const Vec3d& b) noexcept {
  SegmentPoint r;
  const Vec3d ab = b - a;
  const double len2 = ab.squaredNorm();
  double t = len2 > 0 ? (p - a).dot(ab) / len2 : 0;
  r.inside = len2 > 0 && t >= 0 && t <= 1;
  t = std::clamp(t, 0.0, 1.0);
  r.t = t;
  r.point = a + t * ab;
  r.distance_squared = (p - r.point).squaredNorm();
  return r;
}

double signed_distance_to_plane(const Vec3d& p, const Vec3d& on_plane, const Vec3d& unit_normal) noexcept {
  return (p - on_plane).dot(unit_normal);
}

PlaneProjection project_onto_triangle_plane(const Vec3d& p, const Vec3d& a, const Vec3d& b, const Vec3d& c) noexcept {
  PlaneProjection r;
  const Vec3d n = (b - a).cross(c - a);
  const double n2 = n.squaredNorm();
  if (!(n2 > 0) || !std::isfinite(n2)) return r;
  const double inv_n2 = 1.0 / n2;
  const double s = (p - a).dot(n);
  r.signed_distance = s / std::sqrt(n2);
  r.point = p - (s * inv_n2) * n;
  // Barycentric of corner i: signed area of the sub-triangle opposite it, over the whole.
  // ((c - b) x (p - b)) . n equals the same with p replaced by its projection.
  const double wa = (c - b).cross(p - b).dot(n) * inv_n2;
  const double wb = (a - c).cross(p - c).dot(n) * inv_n2;
  const double wc = 1.0 - wa - wb;
  r.barycentric = {wa, wb, wc};
  // wc from its own edge function, so that the inside test does not depend on rounding of 1 - wa - wb.
  const double wc_own = (b - a).cross(p - a).dot(n);
  r.inside = wa >= 0 && wb >= 0 && wc_own >= 0;
  r.valid = true;
  return r;
}

}  // namespace tangible
