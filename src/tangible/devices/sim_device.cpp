#include "tangible/devices/sim_device.h"

#include <cmath>
#include <numbers>

namespace tangible {

Trajectory make_press_script(const Vec3f& from_mm, const Vec3f& to_mm, double move_ms, double hold_ms, double step_ms) {
  Trajectory t;
  t.frame = TrajectoryFrame::kDevice;
  const double total = move_ms + hold_ms;
  const auto steps = static_cast<std::size_t>(std::ceil(total / step_ms));
  for (std::size_t i = 0; i <= steps; ++i) {
    const double ms = std::min(total, static_cast<double>(i) * step_ms);
    const float a = move_ms > 0 ? static_cast<float>(std::min(1.0, ms / move_ms)) : 1.0f;
    t.t_ms.push_back(ms);
    t.points.push_back(from_mm + a * (to_mm - from_mm));
  }
  return t;
}

Trajectory make_circle_script(const Vec3f& center_mm, float radius_mm, double period_ms, double turns, double step_ms) {
  Trajectory t;
  t.frame = TrajectoryFrame::kDevice;
  const double total = period_ms * turns;
  const auto steps = static_cast<std::size_t>(std::ceil(total / step_ms));
  for (std::size_t i = 0; i <= steps; ++i) {
    const double ms = std::min(total, static_cast<double>(i) * step_ms);
    const double angle = 2.0 * std::numbers::pi * ms / period_ms;
    t.t_ms.push_back(ms);
    t.points.push_back(center_mm + Vec3f(radius_mm * static_cast<float>(std::cos(angle)),
                                         radius_mm * static_cast<float>(std::sin(angle)), 0.0f));
  }
  return t;
}

SimDevice::SimDevice(SimDeviceOptions options) : options_(std::move(options)), hand_(options_.hand) {}

Status SimDevice::open() {
  if (options_.script.size() == 0) return make_error("sim: the script has no samples");
  if (options_.script.frame != TrajectoryFrame::kDevice) {
    return make_error("sim: the script must be in device millimetres (map a world trajectory to the device first)");
  }
  reads_ = 0;
  hint_ = 0;
  force_.setZero();
  finished_.store(false);
  open_ = true;
  return {};
}

void SimDevice::read(DeviceState& out) noexcept {
  const double t = options_.script.t_ms.front() + static_cast<double>(reads_) * options_.period_ms;
  target_ = sample_trajectory(options_.script, t, &hint_);
  if (options_.kinematic || reads_ == 0) {
    hand_.reset(target_);
  } else {
    hand_.step(target_, force_, static_cast<float>(options_.period_ms * 1e-3));
  }
  ++reads_;
  if (t >= options_.script.t_ms.back()) finished_.store(true, std::memory_order_release);
  out.position_mm = hand_.position_mm();
  out.buttons = 0;
  out.fresh = true;
  out.valid = true;
  readings_.fetch_add(1, std::memory_order_relaxed);
}

void SimDevice::write(const DeviceCommand& command) noexcept {
  force_ = command.force_N.allFinite() ? command.force_N : Vec3f::Zero();
  max_force_ = std::max(max_force_, force_.norm());
}

DeviceStats SimDevice::stats() const noexcept {
  DeviceStats s;
  s.readings = readings_.load(std::memory_order_relaxed);
  return s;
}

}  // namespace tangible
