#include "tangible/scene/registration.h"

#include <algorithm>
#include <limits>

namespace tangible {

Eigen::Matrix4d modelview_matrix(const ViewCamera& camera) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() = camera.camera_R_world();
  m.topRightCorner<3, 1>() = camera.camera_t_world();
  return m;
}

namespace {

void set_depth_rows(Eigen::Matrix4d& p, double z_near, double z_far) {
  p(2, 2) = (z_far + z_near) / (z_far - z_near);
  p(2, 3) = -2.0 * z_far * z_near / (z_far - z_near);
  p(3, 2) = 1.0;
}

}  // namespace

Eigen::Matrix4d projection_matrix_eq3(double f, double pp_x, double pp_y, double width, double height, double z_near,
                                      double z_far) {
  const double aspect = width / height;                    // eq. 4
  const double alpha_x = aspect > 1 ? 1.0 : 1.0 / aspect;  // eq. 5
  const double alpha_y = aspect > 1 ? aspect : 1.0;        // eq. 6
  Eigen::Matrix4d p = Eigen::Matrix4d::Zero();             // eq. 3
  p(0, 0) = 2.0 * f * alpha_x;
  p(0, 2) = 2.0 * (pp_x - 0.5);
  p(1, 1) = 2.0 * f * alpha_y;
  p(1, 2) = 2.0 * (pp_y - 0.5);
  set_depth_rows(p, z_near, z_far);
  return p;
}

Eigen::Matrix4d projection_matrix(const Intrinsics& k, double z_near, double z_far) {
  const double w = k.width, h = k.height;
  Eigen::Matrix4d p = Eigen::Matrix4d::Zero();
  p(0, 0) = 2.0 * k.fx / w;
  p(0, 2) = 2.0 * k.cx / w - 1.0;
  p(1, 1) = 2.0 * k.fy / h;
  p(1, 2) = 2.0 * k.cy / h - 1.0;
  set_depth_rows(p, z_near, z_far);
  return p;
}

Eigen::Matrix4d opengl_projection_matrix(const Intrinsics& k, double z_near, double z_far) {
  Eigen::Matrix4d p = projection_matrix(k, z_near, z_far);
  p.row(1) = -p.row(1);  // Sec. 3.1: image y down (MVE, COLMAP) -> OpenGL y up
  return p;
}

std::optional<DepthRange> fit_depth_range(const ViewCamera& camera, std::span<const float> positions,
                                          std::span<const std::uint32_t> faces, std::span<const FaceId> subset,
                                          double margin) {
  double lo = std::numeric_limits<double>::infinity(), hi = 0;
  for (const FaceId f : subset) {
    for (std::uint32_t c = 0; c < 3; ++c) {
      const std::uint32_t v = faces[3 * std::size_t{f} + c];
      const Vec3d p(positions[3 * std::size_t{v}], positions[3 * std::size_t{v} + 1],
                    positions[3 * std::size_t{v} + 2]);
      const double z = camera.camera_from_world(p).z();
      if (z <= 0) continue;
      lo = std::min(lo, z);
      hi = std::max(hi, z);
    }
  }
  if (!(hi > 0)) return std::nullopt;
  const double pad = std::max(margin * (hi - lo), 1e-6 * hi);
  DepthRange range;
  range.z_far = hi + pad;
  range.z_near = std::max(lo - pad, range.z_far * 1e-4);
  return range;
}

double ndc_depth(double z_camera, const DepthRange& r) {
  const double a = (r.z_far + r.z_near) / (r.z_far - r.z_near);
  const double b = -2.0 * r.z_far * r.z_near / (r.z_far - r.z_near);
  return a + b / z_camera;
}

}  // namespace tangible
