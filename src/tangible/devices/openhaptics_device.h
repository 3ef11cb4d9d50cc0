// The Geomagic Touch (the paper's device) through the OpenHaptics HD API, loaded at run time
// with dlopen("libHD.so"), so tangible builds and runs without the proprietary SDK.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>

#include "tangible/devices/device.h"
#include "tangible/devices/udp_protocol.h"
#include "tangible/haptics/state_channel.h"

namespace tangible {

struct OpenHapticsOptions {
  // dlopen name or path; empty: $TANGIBLE_HD_LIBRARY where set, else "libHD.so".
  std::string library;
  std::string device_name;  // empty: HD_DEFAULT_DEVICE
};

// The HD scheduler owns the device's servo thread: an asynchronous scheduler callback (HD's
// own 1 kHz thread) runs one frame per tick. In the frame it reads position and buttons,
// checks the calibration and sends the force; after it, it drains HD's error stack and
// updates the calibration when HD asks for it. It talks to the servo loop through two
// seqlocks, each side taking one try per tick and keeping its last good copy when the other
// is mid-write (no thread ever waits on the other's seqlock).
//
// Safety in the callback, in front of whatever the servo loop asked for:
// - no force until hdCheckCalibration says HD_CALIBRATION_OK (positions are not valid
//   either); HD_CALIBRATION_NEEDS_MANUAL_INPUT is reported by condition() (the inkwell);
// - a force not renewed by write() for kStaleHoldTicks device ticks fades to zero over
//   kStaleFadeTicks (the UDP path's hold-then-fade rule: a stalled servo loop stops pushing);
// - on the servo side the same rule the other way: after kStaleHoldTicks read()s that found no
//   new reading (a stalled scheduler), write() fades the force over kStaleFadeTicks, and ramps
//   it back as fresh readings return, so a scheduler that resumes is not sent a force computed
//   at a position many milliseconds old;
// - a force error (HD_WARM_MOTORS, exceeded force, impulse or velocity) zeroes the force for
//   kForceErrorHoldTicks after the last one; it then ramps back over kResumeTicks;
// - a device fault or scheduler error (hduIsSchedulerError: a lost USB link, a timer error)
//   sends one zero-force frame and ends the callback (HD_CALLBACK_DONE): read() then gives
//   invalid readings, failed() is true, stats().silent is set and condition() says why.
//
// One clock: has_own_clock() is true, and wait_for_reading() lets the servo thread sleep until
// the callback publishes the next reading (a futex the callback wakes), so the servo loop ticks
// on HD's clock instead of beating against it. Limits come from the device: the usable
// workspace (HD_USABLE_WORKSPACE_DIMENSIONS; reports_workspace), the nominal continuous force
// (what the motors sustain; the peak is shorter-lived) and the nominal stiffness. libHD is never unloaded
// (RTLD_NODELETE, no dlclose): its threads and exit handlers must not outlive its code. open() gives a clear Error when
// libHD.so or a symbol is missing, or when hdInitDevice or the scheduler fails.
class OpenHapticsDevice final : public Device {
 public:
  static constexpr std::uint32_t kStaleHoldTicks = 2;
  static constexpr std::uint32_t kStaleFadeTicks = 4;
  static constexpr std::uint32_t kForceErrorHoldTicks = 200;
  static constexpr std::uint32_t kResumeTicks = 50;
  static constexpr std::uint32_t kSilentTicks = 50;  // servo reads without a fresh reading: silent

  explicit OpenHapticsDevice(OpenHapticsOptions options = {});
  ~OpenHapticsDevice() override;

  std::string name() const override { return "openhaptics"; }
  Status open() override;
  void close() noexcept override;
  bool is_open() const noexcept override { return api_ != nullptr; }
  DeviceLimits limits() const override { return limits_; }
  void read(DeviceState& out) noexcept override;
  void write(const DeviceCommand& command) noexcept override;
  DeviceStats stats() const noexcept override;

  bool has_own_clock() const noexcept override { return true; }
  // Servo thread: waits until the HD callback has published a reading newer than the last
  // read() returned, at most timeout_ns. True when there is one; false on timeout, when the
  // device has failed or is closed. No lock, no allocation (a futex wait on Linux).
  bool wait_for_reading(std::int64_t timeout_ns) noexcept override;
  // The library path open() uses (the option, the environment variable, or the default).
  std::string library_path() const;
  // Any thread: the callback has ended on a device fault or scheduler error.
  bool failed() const noexcept override { return failed_.load(std::memory_order_acquire); }
  // Control thread: empty while forces flow; otherwise what the user should know or do
  // ("put the stylus in the inkwell", "the motors are warm", "device fault ...").
  std::string condition() const override;
  // Any thread: ticks of HD's callback so far, and errors read from its error stack.
  std::uint64_t device_ticks() const noexcept { return device_ticks_.load(std::memory_order_acquire); }
  std::uint64_t hd_errors() const noexcept { return hd_errors_.load(std::memory_order_relaxed); }

  struct Api;  // the resolved HD entry points (openhaptics_device.cpp)

 private:
  static unsigned int callback(void* self);
  unsigned int on_scheduler_tick() noexcept;
  void publish_reading(const double position[3], int buttons, bool calibrated) noexcept;
  void fail(unsigned int code, int internal) noexcept;

  struct Reading {
    std::array<float, 3> position_mm{};
    std::uint32_t buttons = 0;
    std::uint32_t calibrated = 0;
    std::uint64_t count = 0;
  };
  struct Command {
    std::array<float, 3> force_N{};
    std::uint64_t sequence = 0;  // renewed by every write()
  };

  OpenHapticsOptions options_;
  std::unique_ptr<Api> api_;
  void* library_ = nullptr;  // never dlclose'd
  unsigned int device_ = 0;
  unsigned long schedule_ = 0;
  bool scheduled_ = false;
  bool initialized_ = false;
  bool scheduler_started_ = false;
  unsigned int calibration_style_ = 0;
  DeviceLimits limits_;

  StateChannel<Reading> reading_;  // HD thread -> servo thread
  StateChannel<Command> force_;    // servo thread -> HD thread

  // HD thread only.
  Command last_command_;
  udp::FadeGate stale_{kStaleHoldTicks, kStaleFadeTicks};
  std::uint32_t hold_ticks_ = 0;  // left of a force-error hold
  float gain_ = 0.0f;             // 0 until calibrated, 0 in a hold, then back to 1 over kResumeTicks
  std::uint64_t callback_count_ = 0;

  // Servo thread only.
  Reading last_reading_;
  std::uint64_t last_count_ = 0;
  std::uint64_t command_sequence_ = 0;
  std::uint32_t reads_without_fresh_ = 0;
  float servo_gain_ = 1.0f;  // the servo side's hold-then-fade after reads without a new reading

  // Shared.
  std::atomic<std::uint32_t> tick_word_{0};  // the futex: bumped by every callback tick
  std::atomic<std::uint32_t> waiters_{0};
  std::atomic<std::uint64_t> device_ticks_{0};
  std::atomic<bool> failed_{false}, done_{false}, holding_{false}, silent_{false};
  std::atomic<unsigned int> calibration_{0};  // the last hdCheckCalibration
  std::atomic<unsigned int> fault_code_{0}, last_force_error_{0};
  std::atomic<int> fault_internal_{0};
  std::atomic<std::uint64_t> readings_{0}, missed_{0}, hd_errors_{0}, force_errors_{0}, silent_episodes_{0};
};

}  // namespace tangible
