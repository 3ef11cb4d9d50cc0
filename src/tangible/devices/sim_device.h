// A simulated device: a hand (mass-spring-damper) pulled toward a scripted target and pushed
// back by the rendered force, so tests can show that the force holds the cursor on a surface.
#pragma once

#include <atomic>
#include <cstdint>

#include "tangible/devices/device.h"
#include "tangible/io/csv.h"

namespace tangible {

// The user's hand holding the stylus, in device mm and N: m x'' = k (target - x) - c x' + F.
struct SimHandParams {
  float mass_kg = 0.1f;              // hand and stylus
  float stiffness_N_per_mm = 0.2f;   // how hard the hand pulls toward where it means to go
  float damping_N_s_per_mm = 0.01f;  // about critical for the hand alone
};

class SimHand {
 public:
  explicit SimHand(const SimHandParams& params = {}) : p_(params) {}
  void reset(const Vec3f& position_mm) noexcept {
    x_ = position_mm;
    v_.setZero();
  }
  // One semi-implicit Euler step of `dt_s`: pulled toward `target_mm`, pushed by `force_N`.
  void step(const Vec3f& target_mm, const Vec3f& force_N, float dt_s) noexcept {
    const Vec3f f = p_.stiffness_N_per_mm * (target_mm - x_) - p_.damping_N_s_per_mm * v_ + force_N;
    v_ += (1000.0f / p_.mass_kg) * f * dt_s;  // N / kg = m/s^2 = 1000 mm/s^2
    x_ += v_ * dt_s;
  }
  const Vec3f& position_mm() const noexcept { return x_; }
  const Vec3f& velocity_mm_per_s() const noexcept { return v_; }
  const SimHandParams& params() const noexcept { return p_; }

 private:
  SimHandParams p_;
  Vec3f x_ = Vec3f::Zero();
  Vec3f v_ = Vec3f::Zero();
};

struct SimDeviceOptions {
  Trajectory script;  // device frame (mm); see to_device_frame in haptics if it is in world units
  SimHandParams hand;
  bool kinematic = false;  // true: the cursor is exactly the script (no hand, force ignored)
  double period_ms = 1.0;  // the script advances this much per read(): one servo tick
  DeviceLimits limits = DeviceLimits::geomagic_touch();
};

// Procedural scripts (device mm, sampled every `step_ms`).
// Straight from `from_mm` to `to_mm` in `move_ms`, then still for `hold_ms`.
Trajectory make_press_script(const Vec3f& from_mm, const Vec3f& to_mm, double move_ms, double hold_ms,
                             double step_ms = 1.0);
// `turns` circles of `radius_mm` around `center_mm` in the plane z = center.z, each `period_ms` long.
Trajectory make_circle_script(const Vec3f& center_mm, float radius_mm, double period_ms, double turns,
                              double step_ms = 1.0);

// The script advances one period per read() (a simulated clock: deterministic, whatever the
// real timing). The force written acts on the hand during the next read().
class SimDevice final : public Device {
 public:
  explicit SimDevice(SimDeviceOptions options);

  std::string name() const override { return "sim"; }
  Status open() override;
  void close() noexcept override { open_ = false; }
  bool is_open() const noexcept override { return open_; }
  DeviceLimits limits() const override { return options_.limits; }
  void read(DeviceState& out) noexcept override;
  void write(const DeviceCommand& command) noexcept override;
  DeviceStats stats() const noexcept override;

  // The script has been played to its end (any thread).
  bool ends_by_itself() const noexcept override { return true; }
  bool finished() const noexcept override { return finished_.load(std::memory_order_acquire); }
  double script_duration_ms() const noexcept { return options_.script.duration_ms(); }
  // Servo thread, or after the loop stopped.
  const SimHand& hand() const noexcept { return hand_; }
  Vec3f target_mm() const noexcept { return target_; }
  Vec3f last_force_N() const noexcept { return force_; }
  float max_force_N() const noexcept { return max_force_; }

 private:
  SimDeviceOptions options_;
  SimHand hand_;
  bool open_ = false;
  std::uint64_t reads_ = 0;
  std::size_t hint_ = 0;
  Vec3f target_ = Vec3f::Zero();
  Vec3f force_ = Vec3f::Zero();
  float max_force_ = 0;
  std::atomic<std::uint64_t> readings_{0};
  std::atomic<bool> finished_{false};
};

}  // namespace tangible
