// Meshes and devices built in code for the servo loop, device and trace tests.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "tangible/devices/device.h"
#include "tangible/haptics/servo_loop.h"
#include "tangible/prep/haptic_model.h"

namespace tangible::test {

// Square sheet [-half, half]^2 at height z, n x n squares of two triangles, front +z, preprocessed.
HapticModel make_sheet_model(std::uint32_t n, float half, float z);
std::shared_ptr<const HapticModel> shared_sheet_model(std::uint32_t n = 8, float half = 50.0f, float z = 0.0f);
// The config of the short real-thread runs over the shared sheet: a 20 ms start ramp, no
// SCHED_FIFO; and the world they publish: the sheet, the identity mapping, the paper's force.
ServoConfig sheet_run_config();
std::unique_ptr<ServoWorld> sheet_world();
// A noisy sphere of radius 1 (20 * 4^s faces), preprocessed.
std::shared_ptr<const HapticModel> shared_sphere_model(std::uint32_t subdivisions);

// A device whose positions the test sets and which records every call, in order.
class RecordingDevice final : public Device {
 public:
  std::string name() const override { return "recording"; }
  Status open() override;
  void close() noexcept override;
  DeviceLimits limits() const override { return limits_; }
  void read(DeviceState& out) noexcept override;
  void write(const DeviceCommand& command) noexcept override;

  DeviceLimits limits_;
  DeviceState next;           // what read() returns when `script` is empty
  std::vector<Vec3f> script;  // else: position of read k (the last one repeats); set before start
  std::size_t reads = 0;
  // "open", "close", and "write force" / "write zero" when the force turns on or off: only at
  // transitions, so the servo thread rarely touches it (joins order it with the test thread).
  std::vector<std::string> events;
  Vec3f last_force = Vec3f::Zero();
  std::uint64_t writes = 0;
  bool record_writes = true;  // false while a thread runs (events is not thread-safe)

 private:
  bool last_was_zero_ = true;
};

}  // namespace tangible::test
