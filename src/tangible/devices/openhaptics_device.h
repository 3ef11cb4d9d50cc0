// The Geomagic Touch (the paper's device) through the OpenHaptics HD API, loaded at run time
// with dlopen("libHD.so"), so tangible builds and runs without the proprietary SDK.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>

#include "tangible/devices/device.h"
#include "tangible/haptics/state_channel.h"

namespace tangible {

struct OpenHapticsOptions {
  std::string library = "libHD.so";  // dlopen name or path
  std::string device_name;           // empty: HD_DEFAULT_DEVICE
};

// The HD scheduler owns the device's servo thread: an asynchronous scheduler callback (HD's
// own 1 kHz thread) reads position and buttons into one seqlock and sends the force from
// another, inside hdBeginFrame/hdEndFrame. The servo loop's read()/write() only touch those
// seqlocks, so the two 1 kHz clocks meet without a lock (at the cost of up to a tick of
// latency). Limits come from the device (usable workspace, nominal max force and stiffness).
// open() gives a clear Error when libHD.so or a symbol is missing, or when hdInitDevice fails.
class OpenHapticsDevice final : public Device {
 public:
  explicit OpenHapticsDevice(OpenHapticsOptions options = {});
  ~OpenHapticsDevice() override;

  std::string name() const override { return "openhaptics"; }
  Status open() override;
  void close() noexcept override;
  DeviceLimits limits() const override { return limits_; }
  void read(DeviceState& out) noexcept override;
  void write(const DeviceCommand& command) noexcept override;
  DeviceStats stats() const noexcept override;

  struct Api;  // the resolved HD entry points (openhaptics_device.cpp)

 private:
  static unsigned int callback(void* self);
  unsigned int on_scheduler_tick() noexcept;

  struct Reading {
    std::array<float, 3> position_mm{};
    std::uint32_t buttons = 0;
    std::uint64_t count = 0;
  };
  OpenHapticsOptions options_;
  std::unique_ptr<Api> api_;
  void* library_ = nullptr;
  unsigned int device_ = 0;
  unsigned long schedule_ = 0;
  bool scheduled_ = false;
  bool initialized_ = false;
  bool scheduler_started_ = false;
  DeviceLimits limits_;
  StateChannel<Reading> reading_;
  StateChannel<std::array<float, 3>> force_;
  std::uint64_t last_count_ = 0;
  std::atomic<std::uint64_t> readings_{0}, missed_{0}, hd_errors_{0};
};

}  // namespace tangible
