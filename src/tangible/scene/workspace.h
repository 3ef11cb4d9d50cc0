// The three workspaces of the paper's Fig. 3: the haptic device's box (mm, N), the world of the
// reconstruction, and the camera of the current view, with one uniform scale between them.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "tangible/core/types.h"
#include "tangible/scene/camera.h"
#include "tangible/scene/registration.h"

namespace tangible {

// The device's usable box in its own frame (mm): x to the user's right, y up, z toward the
// user. The default is the Geomagic Touch's usable 160 x 120 x 70 mm about its origin.
struct DeviceBox {
  Vec3d center_mm = Vec3d::Zero();
  Vec3d size_mm = Vec3d(160, 120, 70);
};

// The camera-space box of the visible mesh: the vertices of `subset` (face ids) whose camera
// z lies in `depth` and whose ideal pixel is inside the image. False when there is none.
bool visible_box_in_camera(const ViewCamera& camera, std::span<const float> positions,
                           std::span<const std::uint32_t> faces, std::span<const FaceId> subset,
                           const DepthRange& depth, Vec3d& lo, Vec3d& hi);

class WorkspaceMap;

// The vertices of `subset` in front of the camera whose ideal pixel lies in the middle fifth
// of the image on both axes, in camera coordinates (once per view: ViewSetup::center_points).
std::vector<Vec3d> points_at_image_center(const ViewCamera& camera, std::span<const float> positions,
                                          std::span<const std::uint32_t> faces, std::span<const FaceId> subset);

// Where the visible surface lies along device z (mm, toward the user) at the centre of the
// view: over the points at the image centre (above), the nearest (largest z), the median and
// the farthest (smallest z). A device script or a user's hand starts in free space above
// `nearest`.
struct SurfaceDepthMm {
  double nearest = 0, median = 0, farthest = 0;
  std::uint32_t vertices = 0;  // how many vertices the figures are over; 0: none at the centre
};
SurfaceDepthMm surface_depth_at_center(const WorkspaceMap& map, std::span<const Vec3d> center_points);

// device -> camera: p_camera = c + s * D * (p_device - device_center), D = diag(1, -1, -1)
// (device x -> image right, device y -> image up, device z -> toward the viewer), s world
// units per mm; camera -> world through the view's pose. All maps are rigid plus one uniform
// scale, so shapes keep their proportions.
class WorkspaceMap {
 public:
  WorkspaceMap() = default;

  // The device box maps onto a camera-space box centred on the visible box, large enough to
  // hold it on every axis (s = the largest ratio of visible extent to device size), and moved
  // away from the camera if needed so that it lies in front of it (its near face at least at
  // half the visible box's nearest z).
  static WorkspaceMap fit(const ViewCamera& camera, const Vec3d& visible_lo, const Vec3d& visible_hi,
                          const DeviceBox& box = {});

  // The fitted map zoomed by `zoom` (> 0; 1 = the fit) about an ideal pixel: the box shrinks by
  // 1 / zoom toward the point on that pixel's ray at the fitted box centre's depth, which stays
  // at the same device position. Zooms are absolute, not cumulative.
  WorkspaceMap zoomed(double zoom, const Eigen::Vector2d& ideal_pixel) const;

  Vec3d camera_from_device(const Vec3d& p_mm) const;
  Vec3d device_from_camera(const Vec3d& p_camera) const;
  Vec3d world_from_device(const Vec3d& p_mm) const { return camera_.world_from_camera(camera_from_device(p_mm)); }
  Vec3d device_from_world(const Vec3d& p_world) const { return device_from_camera(camera_.camera_from_world(p_world)); }
  // Where the undistorted photo shows a device position (the proxy on screen).
  Eigen::Vector2d ideal_pixel_from_device(const Vec3d& p_mm) const {
    return camera_.ideal_pixel_from_camera(camera_from_device(p_mm));
  }

  // Directions and forces: rotation only (a force in newtons stays in newtons).
  Vec3d device_from_world_direction(const Vec3d& v) const;
  Vec3d world_from_device_direction(const Vec3d& v) const;
  // A spring's force at the device for a world-space displacement (proxy - device point):
  // stiffness_N_per_mm * (displacement in mm, device axes). The stiffness stays N/mm at the
  // device whatever the scene's scale and the zoom.
  Vec3d device_spring_force_N(const Vec3d& world_displacement, double stiffness_N_per_mm) const {
    return stiffness_N_per_mm * mm_per_world_unit() * device_from_world_direction(world_displacement);
  }

  double mm_per_world_unit() const { return 1.0 / world_units_per_mm_; }
  double world_units_per_mm() const { return world_units_per_mm_; }
  double zoom() const { return zoom_; }
  const Vec3d& box_center_camera() const { return center_camera_; }
  // Half extents of the mapped box along the camera axes.
  Vec3d box_half_extent_camera() const { return 0.5 * world_units_per_mm_ * box_.size_mm; }
  const DeviceBox& device_box() const { return box_; }
  const ViewCamera& camera() const { return camera_; }

  // The same maps as 4 x 4 matrices (p_world = world_T_device * [p_mm; 1]).
  Eigen::Matrix4d world_T_device() const;
  Eigen::Matrix4d device_T_world() const;

 private:
  ViewCamera camera_;
  DeviceBox box_;
  Vec3d center_camera_ = Vec3d::Zero();
  double world_units_per_mm_ = 1;
  double zoom_ = 1;
  Vec3d fit_center_camera_ = Vec3d::Zero();  // the fit, so zooms are absolute
  double fit_world_units_per_mm_ = 1;
};

}  // namespace tangible
