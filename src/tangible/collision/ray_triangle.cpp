#include "tangible/collision/ray_triangle.h"

#include <cmath>

namespace tangible {

// Woop, Benthin, Wald 2013, Sec. 3: permute the axes so that the direction's largest
// component is z (swapping x and y when it is negative keeps the winding), shear the
// triangle into the ray's frame and evaluate the three 2D edge functions there.
SegmentQuery make_segment_query(const Vec3f& p0, const Vec3f& p1) noexcept {
  SegmentQuery q;
  q.origin = p0.cast<double>();
  q.direction = p1.cast<double>() - q.origin;
  const Vec3d& d = q.direction;
  if (!q.origin.allFinite() || !d.allFinite() || d.isZero(0.0)) return q;
  const Vec3d ad = d.cwiseAbs();
  q.kz = ad.x() >= ad.y() ? (ad.x() >= ad.z() ? 0 : 2) : (ad.y() >= ad.z() ? 1 : 2);
  q.kx = (q.kz + 1) % 3;
  q.ky = (q.kx + 1) % 3;
  if (d[q.kz] < 0) std::swap(q.kx, q.ky);
  q.sx = d[q.kx] / d[q.kz];
  q.sy = d[q.ky] / d[q.kz];
  q.sz = 1.0 / d[q.kz];
  q.valid = true;
  return q;
}

bool intersect_segment_triangle(const SegmentQuery& q, const Vec3f& a, const Vec3f& b, const Vec3f& c, SegmentHit& hit,
                                double t_min, double t_max) noexcept {
  if (!q.valid) return false;
  const Vec3d A = a.cast<double>() - q.origin;
  const Vec3d B = b.cast<double>() - q.origin;
  const Vec3d C = c.cast<double>() - q.origin;
  const double ax = A[q.kx] - q.sx * A[q.kz], ay = A[q.ky] - q.sy * A[q.kz];
  const double bx = B[q.kx] - q.sx * B[q.kz], by = B[q.ky] - q.sy * B[q.kz];
  const double cx = C[q.kx] - q.sx * C[q.kz], cy = C[q.ky] - q.sy * C[q.kz];
  // U belongs to edge bc (weight of a), V to edge ca, W to edge ab.
  const double u = cx * by - cy * bx;
  const double v = ax * cy - ay * cx;
  const double w = bx * ay - by * ax;
  if ((u < 0 || v < 0 || w < 0) && (u > 0 || v > 0 || w > 0)) return false;
  const double det = u + v + w;
  if (det == 0 || !std::isfinite(det)) return false;
  const double az = q.sz * A[q.kz], bz = q.sz * B[q.kz], cz = q.sz * C[q.kz];
  const double t_scaled = u * az + v * bz + w * cz;
  if (det > 0 ? (t_scaled < t_min * det || t_scaled > t_max * det) : (t_scaled > t_min * det || t_scaled < t_max * det))
    return false;
  const double inv = 1.0 / det;
  hit.t = t_scaled * inv;
  hit.b0 = u * inv;
  hit.b1 = v * inv;
  hit.b2 = w * inv;
  // The transform to the ray frame preserves orientation, and det = -(normal . direction)
  // there, up to a positive factor: det > 0 means the segment runs against the normal.
  hit.front = det > 0;
  return true;
}

}  // namespace tangible
