#include "tangible/scene/workspace.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace tangible {
namespace {

// camera_R_device = diag(1, -1, -1): device y up is image up (camera -y), device z toward the
// viewer is camera -z. It is its own inverse.
Vec3d flip(const Vec3d& v) { return {v.x(), -v.y(), -v.z()}; }

}  // namespace

bool visible_box_in_camera(const ViewCamera& camera, std::span<const float> positions,
                           std::span<const std::uint32_t> faces, std::span<const FaceId> subset,
                           const DepthRange& depth, Vec3d& lo, Vec3d& hi) {
  lo = Vec3d::Constant(std::numeric_limits<double>::infinity());
  hi = -lo;
  bool any = false;
  for (const FaceId f : subset) {
    for (std::uint32_t c = 0; c < 3; ++c) {
      const std::size_t v = faces[3 * std::size_t{f} + c];
      const Vec3d p = camera.camera_from_world(Vec3d(positions[3 * v], positions[3 * v + 1], positions[3 * v + 2]));
      if (p.z() < depth.z_near || p.z() > depth.z_far) continue;
      if (!camera.in_image(camera.ideal_pixel_from_camera(p))) continue;
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
      any = true;
    }
  }
  return any;
}

std::vector<Vec3d> points_at_image_center(const ViewCamera& camera, std::span<const float> positions,
                                          std::span<const std::uint32_t> faces, std::span<const FaceId> subset) {
  const double w = camera.intrinsics().width, h = camera.intrinsics().height;
  std::vector<Vec3d> out;
  std::vector<bool> seen(positions.size() / 3, false);
  for (const FaceId f : subset)
    for (std::uint32_t c = 0; c < 3; ++c) {
      const std::size_t v = faces[3 * std::size_t{f} + c];
      if (seen[v]) continue;
      seen[v] = true;
      const Vec3d p = camera.camera_from_world(Vec3d(positions[3 * v], positions[3 * v + 1], positions[3 * v + 2]));
      if (!(p.z() > 0)) continue;
      const Eigen::Vector2d px = camera.ideal_pixel_from_camera(p);
      if (std::abs(px.x() - 0.5 * w) > 0.1 * w || std::abs(px.y() - 0.5 * h) > 0.1 * h) continue;
      out.push_back(p);
    }
  return out;
}

SurfaceDepthMm surface_depth_at_center(const WorkspaceMap& map, std::span<const Vec3d> center_points) {
  std::vector<double> z;
  z.reserve(center_points.size());
  for (const Vec3d& p : center_points) z.push_back(map.device_from_camera(p).z());
  SurfaceDepthMm out;
  if (z.empty()) return out;
  out.vertices = static_cast<std::uint32_t>(z.size());
  const auto [lo, hi] = std::minmax_element(z.begin(), z.end());
  out.farthest = *lo;
  out.nearest = *hi;
  std::nth_element(z.begin(), z.begin() + static_cast<std::ptrdiff_t>(z.size() / 2), z.end());
  out.median = z[z.size() / 2];
  return out;
}

WorkspaceMap WorkspaceMap::fit(const ViewCamera& camera, const Vec3d& visible_lo, const Vec3d& visible_hi,
                               const DeviceBox& box) {
  WorkspaceMap m;
  m.camera_ = camera;
  m.box_ = box;
  const Vec3d extent = (visible_hi - visible_lo).cwiseMax(Vec3d::Zero());
  double s = 0;
  for (int i = 0; i < 3; ++i) s = std::max(s, extent[i] / box.size_mm[i]);
  if (!(s > 0)) s = std::max(visible_hi.z(), 1e-9) * 1e-3;  // a single point: 1 mm = 1/1000 of its depth
  Vec3d c = 0.5 * (visible_lo + visible_hi);
  // In front of the camera: the near face no closer than half the nearest visible depth.
  const double half_depth = 0.5 * s * box.size_mm.z();
  const double near_face = std::max(c.z() - half_depth, 0.5 * std::max(visible_lo.z(), 0.0));
  if (near_face > c.z() - half_depth) c.z() = near_face + half_depth;
  m.center_camera_ = m.fit_center_camera_ = c;
  m.world_units_per_mm_ = m.fit_world_units_per_mm_ = s;
  return m;
}

WorkspaceMap WorkspaceMap::zoomed(double zoom, const Eigen::Vector2d& ideal_pixel) const {
  WorkspaceMap m = *this;
  const Vec3d fixed = camera_.camera_from_ideal_pixel(ideal_pixel, fit_center_camera_.z());
  m.zoom_ = zoom;
  m.world_units_per_mm_ = fit_world_units_per_mm_ / zoom;
  m.center_camera_ = fixed + (fit_center_camera_ - fixed) / zoom;
  return m;
}

Vec3d WorkspaceMap::camera_from_device(const Vec3d& p_mm) const {
  return center_camera_ + world_units_per_mm_ * flip(p_mm - box_.center_mm);
}

Vec3d WorkspaceMap::device_from_camera(const Vec3d& p_camera) const {
  return box_.center_mm + flip(p_camera - center_camera_) / world_units_per_mm_;
}

Vec3d WorkspaceMap::device_from_world_direction(const Vec3d& v) const { return flip(camera_.camera_R_world() * v); }

Vec3d WorkspaceMap::world_from_device_direction(const Vec3d& v) const {
  return camera_.camera_R_world().transpose() * flip(v);
}

Eigen::Matrix4d WorkspaceMap::world_T_device() const {
  // p_world = R^T (c + s D (p - b) - t) = (s R^T D) p + R^T (c - s D b - t)
  const Eigen::Matrix3d rt = camera_.camera_R_world().transpose();
  const Eigen::Matrix3d d = Eigen::Vector3d(1, -1, -1).asDiagonal();
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() = world_units_per_mm_ * rt * d;
  m.topRightCorner<3, 1>() =
      rt * (center_camera_ - world_units_per_mm_ * flip(box_.center_mm) - camera_.camera_t_world());
  return m;
}

Eigen::Matrix4d WorkspaceMap::device_T_world() const {
  // p = b + D (R x + t - c) / s
  const Eigen::Matrix3d d = Eigen::Vector3d(1, -1, -1).asDiagonal();
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() = d * camera_.camera_R_world() / world_units_per_mm_;
  m.topRightCorner<3, 1>() = box_.center_mm + flip(camera_.camera_t_world() - center_camera_) / world_units_per_mm_;
  return m;
}

}  // namespace tangible
