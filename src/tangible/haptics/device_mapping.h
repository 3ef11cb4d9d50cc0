// The map between a haptic device's frame (mm) and the world (the reconstruction's units):
// a similarity world_T_device, positions device -> world and forces world -> device.
#pragma once

#include <cmath>

#include <Eigen/Core>

#include "tangible/core/types.h"

namespace tangible {

// world = world_R_device * (device_mm / mm_per_world_unit) + world_t_device.
// Forces are in N in both frames: only the rotation applies to them. The scene module makes
// one per view (the workspace map of Fig. 3); a mesh without a scene uses identity().
struct DeviceMapping {
  float mm_per_world_unit = 1.0f;
  Eigen::Matrix3f world_R_device = Eigen::Matrix3f::Identity();  // orthonormal, det +1
  Vec3f world_t_device = Vec3f::Zero();                          // the device origin in the world

  // Device frame = world frame, 1 mm per world unit by default.
  static DeviceMapping identity(float mm_per_world_unit = 1.0f) {
    DeviceMapping m;
    m.mm_per_world_unit = mm_per_world_unit;
    return m;
  }

  Vec3f world_from_device(const Vec3f& p_mm) const noexcept {
    return world_R_device * (p_mm / mm_per_world_unit) + world_t_device;
  }
  Vec3f device_from_world(const Vec3f& p_world) const noexcept {
    return world_R_device.transpose() * (p_world - world_t_device) * mm_per_world_unit;
  }
  Vec3f device_force_from_world(const Vec3f& f_world_N) const noexcept {
    return world_R_device.transpose() * f_world_N;
  }
  Vec3f world_force_from_device(const Vec3f& f_device_N) const noexcept { return world_R_device * f_device_N; }

  // A usable similarity: finite, positive scale, rotation orthonormal with det +1 (to 1e-4).
  bool valid() const noexcept {
    if (!(mm_per_world_unit > 0.0f) || !std::isfinite(mm_per_world_unit)) return false;
    if (!world_R_device.allFinite() || !world_t_device.allFinite()) return false;
    const float orthogonality =
        (world_R_device.transpose() * world_R_device - Eigen::Matrix3f::Identity()).cwiseAbs().maxCoeff();
    return orthogonality < 1e-4f && std::abs(world_R_device.determinant() - 1.0f) < 1e-4f;
  }
};

}  // namespace tangible
