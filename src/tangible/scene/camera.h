// One view's camera: world <-> camera frames and camera -> pixel through the lens model
// (COLMAP's formulas; RADIAL is also MVE's and Bundler's). Double precision throughout.
#pragma once

#include <Eigen/Core>

#include "tangible/core/types.h"
#include "tangible/io/scene_data.h"

namespace tangible {

// The lens distortion of ideal normalised coordinates (x / z, y / z), with (k1 k2 p1 p2) =
// Intrinsics::distortion and r^2 = x^2 + y^2:
//   xd = x (1 + k1 r^2 + k2 r^4) + 2 p1 x y + p2 (r^2 + 2 x^2)
//   yd = y (1 + k1 r^2 + k2 r^4) + 2 p2 x y + p1 (r^2 + 2 y^2)
// This one formula is every model tangible reads, since a model's unused parameters are zero:
// SIMPLE_RADIAL (k), RADIAL (k1 k2; MVE/Bundler), OPENCV (k1 k2 p1 p2); the pinholes: none.
Eigen::Vector2d distort_normalized(const Intrinsics& k, const Eigen::Vector2d& ideal);
// The inverse by Newton's method (to 1e-14, at most 50 steps); for the distortions of real
// lenses inside the image it converges from the distorted point itself.
Eigen::Vector2d undistort_normalized(const Intrinsics& k, const Eigen::Vector2d& distorted);

class ViewCamera {
 public:
  ViewCamera() = default;
  ViewCamera(const Intrinsics& intrinsics, const Eigen::Matrix3d& camera_R_world, const Vec3d& camera_t_world)
      : k_(intrinsics), camera_R_world_(camera_R_world), camera_t_world_(camera_t_world) {}
  // The camera of the view's photo, and the one its sparse observations were measured in.
  static ViewCamera of_photo(const View& view) { return {view.camera, view.camera_R_world, view.camera_t_world}; }
  static ViewCamera of_features(const View& view) {
    return {view.features_camera, view.camera_R_world, view.camera_t_world};
  }

  const Intrinsics& intrinsics() const { return k_; }
  const Eigen::Matrix3d& camera_R_world() const { return camera_R_world_; }
  const Vec3d& camera_t_world() const { return camera_t_world_; }
  Vec3d center() const { return -(camera_R_world_.transpose() * camera_t_world_); }

  Vec3d camera_from_world(const Vec3d& p) const { return camera_R_world_ * p + camera_t_world_; }
  Vec3d world_from_camera(const Vec3d& p) const { return camera_R_world_.transpose() * (p - camera_t_world_); }

  // Pixel of a camera-space point (z > 0) through the lens model: where the photo file shows it.
  Eigen::Vector2d pixel_from_camera(const Vec3d& p) const;
  // Pixel in the undistorted photo (pinhole part only): where the photo is shown.
  Eigen::Vector2d ideal_pixel_from_camera(const Vec3d& p) const {
    return {k_.fx * p.x() / p.z() + k_.cx, k_.fy * p.y() / p.z() + k_.cy};
  }
  // The camera-space point at depth z on the ray through an ideal (undistorted) pixel.
  Vec3d camera_from_ideal_pixel(const Eigen::Vector2d& pixel, double z) const {
    return {(pixel.x() - k_.cx) / k_.fx * z, (pixel.y() - k_.cy) / k_.fy * z, z};
  }
  // A pixel of the distorted photo file to the undistorted photo.
  Eigen::Vector2d ideal_from_distorted_pixel(const Eigen::Vector2d& pixel) const;

  // Inside the image rectangle [0, W] x [0, H] (continuous coordinates).
  bool in_image(const Eigen::Vector2d& pixel) const {
    return pixel.x() >= 0 && pixel.y() >= 0 && pixel.x() <= k_.width && pixel.y() <= k_.height;
  }

 private:
  Intrinsics k_;
  Eigen::Matrix3d camera_R_world_ = Eigen::Matrix3d::Identity();
  Vec3d camera_t_world_ = Vec3d::Zero();
};

}  // namespace tangible
