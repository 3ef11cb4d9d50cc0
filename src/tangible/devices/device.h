// The one interface every haptic device implements: position (mm) and buttons in, force (N)
// out, and the device's own limits with their units, in the manner of CHAI3D's generic device.
#pragma once

#include <cstdint>
#include <string>

#include "tangible/core/expected.h"
#include "tangible/core/types.h"

namespace tangible {

// What the device tells about itself (valid after open()).
struct DeviceLimits {
  Vec3f workspace_min_mm = Vec3f(-80.0f, -60.0f, -35.0f);  // the box the handle can reach
  Vec3f workspace_max_mm = Vec3f(80.0f, 60.0f, 35.0f);
  float max_force_N = 3.3f;             // peak force the device may be sent
  float max_stiffness_N_per_mm = 1.0f;  // stiffest spring it renders stably
  // True when the box above is the device's own (OpenHaptics' usable workspace, a Force
  // Dimension type's); false when it is only this default (sim, udp, mouse), which the verbs
  // then leave to --workspace or the Touch's box.
  bool reports_workspace = false;
  // The Geomagic Touch (the paper's device): 160 x 120 x 70 mm, 3.3 N peak, about 1 N/mm.
  static DeviceLimits geomagic_touch() { return {}; }
};

// One reading. `position_mm` is the latest known position; `fresh` is false when the device
// delivered nothing new this tick (a lost network packet, a silent device); `valid` is false
// until the device has reported a position at all (the loop then renders nothing).
struct DeviceState {
  Vec3f position_mm = Vec3f::Zero();
  std::uint32_t buttons = 0;
  bool fresh = false;
  bool valid = false;
};

struct DeviceCommand {
  Vec3f force_N = Vec3f::Zero();  // device frame
};

// Health counters, readable from any thread while the loop runs.
struct DeviceStats {
  std::uint64_t readings = 0;         // fresh readings
  std::uint64_t missed_ticks = 0;     // ticks without a fresh reading
  std::uint64_t lost_packets = 0;     // network devices: gaps in sequence numbers
  std::uint64_t late_packets = 0;     // network devices: arrived after a newer one, dropped
  std::uint64_t bad_packets = 0;      // network devices: wrong size or version, dropped
  std::uint64_t silent_episodes = 0;  // times the device went silent
  bool silent = false;                // no reading for the silence timeout
};

// Threading: open() and close() on a normal thread; read() and write() on the servo thread
// only, noexcept, without allocation, lock or blocking; stats() and name() from any thread.
// The safety rules (clamp to max_force_N, NaN => zero, ramps, zero on stop) are applied by
// the servo loop in front of write() for every device (haptics/servo_loop.h).
class Device {
 public:
  virtual ~Device() = default;

  // A short name for messages: "sim", "udp:7000", "openhaptics".
  virtual std::string name() const = 0;
  // A clear Error when the device is absent or cannot be used.
  virtual Status open() = 0;
  // Sends zero force and releases the device. Safe to call twice, or without open().
  virtual void close() noexcept = 0;
  // Between a successful open() and close(). The servo loop's start() opens only a device
  // that is not open, so a caller may open it first to read its limits(). A device that does
  // not tell says false and is opened by start() as before.
  virtual bool is_open() const noexcept { return false; }
  virtual DeviceLimits limits() const = 0;

  virtual void read(DeviceState& out) noexcept = 0;
  virtual void write(const DeviceCommand& command) noexcept = 0;

  // One clock. A device whose SDK runs its own servo thread (OpenHaptics' scheduler) says so
  // here, and the servo loop then ticks on that clock: wait_for_reading() blocks the servo
  // thread until the device has a reading newer than the last read() gave, at most
  // timeout_ns; true when there is one, false on timeout or once the device has failed or is
  // closed. Servo thread; no allocation, no lock. A device without its own clock (the
  // default) is polled on the loop's clock and never waited on.
  virtual bool has_own_clock() const noexcept { return false; }
  virtual bool wait_for_reading(std::int64_t timeout_ns) noexcept {
    (void)timeout_ns;
    return false;
  }

  virtual DeviceStats stats() const noexcept { return {}; }

  // A device that plays a script (the sim) ends by itself, and says so once it has: a run
  // without --seconds then stops there instead of waiting for Ctrl-C. Any thread.
  virtual bool ends_by_itself() const noexcept { return false; }
  virtual bool finished() const noexcept { return false; }

  // A network device names its protocol ("udp"; empty for the others): stats() then counts its
  // packets, and a run in which not one state arrived has failed, for which no_state_hint()
  // says what should have been sending. Any thread.
  virtual std::string network_protocol() const { return {}; }
  virtual std::string no_state_hint() const { return {}; }

  // A device that has stopped working (a fault, a lost link) says so (any thread); condition()
  // then says why, and while it works, what it waits for (calibration, warm motors). Empty
  // when all is well. Control thread.
  virtual bool failed() const noexcept { return false; }
  virtual std::string condition() const { return {}; }
};

}  // namespace tangible
