#include "tangible/devices/mouse_device.h"

#include <algorithm>

namespace tangible {

MouseDevice::MouseDevice(const DeviceLimits& limits) : limits_(limits) {
  const Vec3f center = 0.5f * (limits_.workspace_min_mm + limits_.workspace_max_mm);
  ui_.position_mm = {center.x(), center.y(), center.z()};
  publish_input();
  force_.publish({0.0f, 0.0f, 0.0f});
}

void MouseDevice::publish_input() noexcept {
  for (int i = 0; i < 3; ++i) {
    const auto k = static_cast<std::size_t>(i);
    ui_.position_mm[k] = std::clamp(ui_.position_mm[k], limits_.workspace_min_mm[i], limits_.workspace_max_mm[i]);
  }
  input_.publish(ui_);
}

void MouseDevice::set_pointer_mm(float x_mm, float y_mm) noexcept {
  ui_.position_mm[0] = x_mm;
  ui_.position_mm[1] = y_mm;
  publish_input();
}

void MouseDevice::set_depth_mm(float z_mm) noexcept {
  ui_.position_mm[2] = z_mm;
  publish_input();
}

void MouseDevice::move_depth_mm(float dz_mm) noexcept {
  ui_.position_mm[2] += dz_mm;
  publish_input();
}

void MouseDevice::set_buttons(std::uint32_t buttons) noexcept {
  ui_.buttons = buttons;
  publish_input();
}

Vec3f MouseDevice::position_mm() const noexcept { return {ui_.position_mm[0], ui_.position_mm[1], ui_.position_mm[2]}; }

void MouseDevice::read(DeviceState& out) noexcept {
  const Input in = input_.read();
  out.position_mm = Vec3f(in.position_mm[0], in.position_mm[1], in.position_mm[2]);
  out.buttons = in.buttons;
  out.fresh = true;
  out.valid = true;
}

void MouseDevice::write(const DeviceCommand& command) noexcept {
  force_.publish({command.force_N.x(), command.force_N.y(), command.force_N.z()});
}

Vec3f MouseDevice::displayed_force_N() const noexcept {
  const std::array<float, 3> f = force_.read();
  return {f[0], f[1], f[2]};
}

}  // namespace tangible
