// The mouse as a 3-DoF device for the viewer: the image-plane position from the pointer, the
// depth from the wheel or keys; no force output, the force is shown visually instead.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>

#include "tangible/devices/device.h"
#include "tangible/haptics/state_channel.h"

namespace tangible {

// Threads: the UI thread (one) calls the set_/move_ functions; the servo thread reads and
// writes; any thread reads displayed_force_N(). Both directions go through seqlocks, so a
// reading never mixes two pointer updates. Positions are clamped to the workspace box.
class MouseDevice final : public Device {
 public:
  explicit MouseDevice(const DeviceLimits& limits = DeviceLimits::geomagic_touch());

  std::string name() const override { return "mouse"; }
  Status open() override { return {}; }
  void close() noexcept override {}
  DeviceLimits limits() const override { return limits_; }
  void read(DeviceState& out) noexcept override;
  void write(const DeviceCommand& command) noexcept override;

  // UI thread. x, y in device mm across the image plane (the viewer maps pixels to mm).
  void set_pointer_mm(float x_mm, float y_mm) noexcept;
  void set_depth_mm(float z_mm) noexcept;
  void move_depth_mm(float dz_mm) noexcept;  // wheel or keys
  void set_buttons(std::uint32_t buttons) noexcept;
  Vec3f position_mm() const noexcept;  // as last set (UI thread)

  // The force the loop last commanded (N, device frame), for drawing.
  Vec3f displayed_force_N() const noexcept;

 private:
  struct Input {
    std::array<float, 3> position_mm{};
    std::uint32_t buttons = 0;
  };
  void publish_input() noexcept;

  DeviceLimits limits_;
  Input ui_;  // the UI thread's copy
  StateChannel<Input> input_;
  StateChannel<std::array<float, 3>> force_;
};

}  // namespace tangible
