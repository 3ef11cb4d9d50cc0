// A Force Dimension device (omega, sigma, delta, and the Novint Falcon through the same SDK)
// through the DHD C API, loaded at run time with dlopen("libdhd.so"), so tangible builds and
// runs without the SDK.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>

#include "tangible/devices/device.h"

namespace tangible {

struct DhdOptions {
  // dlopen name or path; empty: $TANGIBLE_DHD_LIBRARY where set, else "libdhd.so".
  std::string library;
};

// The DHD API is polled: read() asks for the position (dhdGetPosition) and buttons, write()
// sends the force (dhdSetForce), both on the servo thread, as the SDK's own examples do in
// their haptic loop, so the servo loop's clock is the only one. Frames: DHD's x points toward
// the user, y to the right, z up; tangible's device frame has x right, y up, z toward the user
// (DeviceBox), so positions and forces are turned by that axis permutation (a rotation), and
// metres become millimetres. Limits: the workspace and the force and stiffness of the device
// type (dhdGetSystemType; the values CHAI3D uses for each; reports_workspace), the force lowered to the SDK's own
// limit where one is set (dhdGetMaxForce). After kFailAfterErrors calls in a row that fail
// (a lost USB link), the device counts as failed: readings turn invalid, no force is sent,
// stats().silent is set and condition() names the SDK's error. close() sends zero force,
// disables forces and closes the device; libdhd stays loaded. open() gives a clear Error when
// the library is absent, a symbol is missing, no device is connected or it cannot be opened.
class DhdDevice final : public Device {
 public:
  static constexpr std::uint32_t kFailAfterErrors = 10;

  explicit DhdDevice(DhdOptions options = {});
  ~DhdDevice() override;

  std::string name() const override { return "dhd"; }
  Status open() override;
  void close() noexcept override;
  bool is_open() const noexcept override { return open_; }
  DeviceLimits limits() const override { return limits_; }
  void read(DeviceState& out) noexcept override;
  void write(const DeviceCommand& command) noexcept override;
  DeviceStats stats() const noexcept override;

  // After open(): the SDK's name for the device ("omega.3") and its type (DHD_DEVICE_*).
  const std::string& model() const noexcept { return model_; }
  int system_type() const noexcept { return system_type_; }
  // Any thread: the device stopped answering (see kFailAfterErrors).
  bool failed() const noexcept override { return failed_.load(std::memory_order_acquire); }
  // Control thread: empty while all is well; otherwise what went wrong.
  std::string condition() const override;
  // The library path open() uses (the option, the environment variable, or the default).
  std::string library_path() const;

  struct Api;  // the resolved DHD entry points (dhd_device.cpp)

 private:
  void count_error() noexcept;

  DhdOptions options_;
  std::unique_ptr<Api> api_;
  void* library_ = nullptr;  // never dlclose'd
  char id_ = -1;
  bool open_ = false;
  int system_type_ = 0;
  std::string model_;
  DeviceLimits limits_;

  // Servo thread only.
  Vec3f last_position_mm_ = Vec3f::Zero();
  std::uint32_t last_buttons_ = 0;
  bool has_position_ = false;
  std::uint32_t errors_in_a_row_ = 0;

  std::atomic<bool> failed_{false};
  std::atomic<int> last_error_{0};  // DHD's error number, from the servo thread (errors are per thread)
  std::atomic<std::uint64_t> readings_{0}, missed_{0}, errors_{0}, forces_sent_{0};
};

}  // namespace tangible
