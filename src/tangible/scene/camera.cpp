#include "tangible/scene/camera.h"

#include <Eigen/LU>
#include <cmath>

namespace tangible {

Eigen::Vector2d distort_normalized(const Intrinsics& k, const Eigen::Vector2d& ideal) {
  const double k1 = k.distortion[0], k2 = k.distortion[1], p1 = k.distortion[2], p2 = k.distortion[3];
  const double x = ideal.x(), y = ideal.y();
  const double r2 = x * x + y * y;
  const double radial = 1.0 + r2 * (k1 + k2 * r2);
  return {x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x),
          y * radial + 2.0 * p2 * x * y + p1 * (r2 + 2.0 * y * y)};
}

Eigen::Vector2d undistort_normalized(const Intrinsics& k, const Eigen::Vector2d& distorted) {
  if (!k.has_distortion()) return distorted;
  const double k1 = k.distortion[0], k2 = k.distortion[1], p1 = k.distortion[2], p2 = k.distortion[3];
  Eigen::Vector2d p = distorted;
  for (int iteration = 0; iteration < 50; ++iteration) {
    const double x = p.x(), y = p.y(), r2 = x * x + y * y;
    const double radial = 1.0 + r2 * (k1 + k2 * r2);
    const double dradial = 2.0 * (k1 + 2.0 * k2 * r2);  // d radial / d x = x * dradial
    Eigen::Matrix2d j;
    j(0, 0) = radial + x * x * dradial + 2.0 * p1 * y + 6.0 * p2 * x;
    j(0, 1) = x * y * dradial + 2.0 * p1 * x + 2.0 * p2 * y;
    j(1, 0) = x * y * dradial + 2.0 * p2 * y + 2.0 * p1 * x;
    j(1, 1) = radial + y * y * dradial + 2.0 * p2 * x + 6.0 * p1 * y;
    const Eigen::Vector2d step = j.inverse() * (distort_normalized(k, p) - distorted);
    p -= step;
    if (step.squaredNorm() < 1e-28) break;
  }
  return p;
}

Eigen::Vector2d ViewCamera::pixel_from_camera(const Vec3d& p) const {
  const Eigen::Vector2d d = distort_normalized(k_, Eigen::Vector2d(p.x() / p.z(), p.y() / p.z()));
  return {k_.fx * d.x() + k_.cx, k_.fy * d.y() + k_.cy};
}

Eigen::Vector2d ViewCamera::ideal_from_distorted_pixel(const Eigen::Vector2d& pixel) const {
  const Eigen::Vector2d n = undistort_normalized(k_, {(pixel.x() - k_.cx) / k_.fx, (pixel.y() - k_.cy) / k_.fy});
  return {k_.fx * n.x() + k_.cx, k_.fy * n.y() + k_.cy};
}

}  // namespace tangible
