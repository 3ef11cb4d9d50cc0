#include "haptics_fixtures.h"

#include <algorithm>

#include <tbb/global_control.h>

#include "tangible/mesh/generate.h"

namespace tangible::test {

#if defined(__SANITIZE_THREAD__)
// Debian's libtbb is not built with TSan: its task handoff is invisible to TSan, which then
// reports every parallel preprocessing step of the fixtures. One TBB thread under TSan keeps
// the reports to the threads these tests are about.
static tbb::global_control g_one_tbb_thread(tbb::global_control::max_allowed_parallelism, 1);
#endif

HapticModel make_sheet_model(std::uint32_t n, float half, float z) {
  TriangleMesh m;
  const float step = 2.0f * half / static_cast<float>(n);
  for (std::uint32_t j = 0; j <= n; ++j) {
    for (std::uint32_t i = 0; i <= n; ++i) {
      m.positions.insert(m.positions.end(),
                         {-half + step * static_cast<float>(i), -half + step * static_cast<float>(j), z});
    }
  }
  const auto id = [n](std::uint32_t i, std::uint32_t j) { return j * (n + 1) + i; };
  for (std::uint32_t j = 0; j < n; ++j) {
    for (std::uint32_t i = 0; i < n; ++i) {
      m.faces.insert(m.faces.end(), {id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      m.faces.insert(m.faces.end(), {id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  }
  return preprocess(m, PrepOptions{});
}

std::shared_ptr<const HapticModel> shared_sheet_model(std::uint32_t n, float half, float z) {
  return std::make_shared<const HapticModel>(make_sheet_model(n, half, z));
}

ServoConfig sheet_run_config() {
  ServoConfig c;
  c.start_ramp_ms = 20;
  c.realtime = false;
  return c;
}

std::unique_ptr<ServoWorld> sheet_world() {
  return std::make_unique<ServoWorld>(shared_sheet_model(), DeviceMapping::identity(), ForceParams::paper());
}

std::shared_ptr<const HapticModel> shared_sphere_model(std::uint32_t subdivisions) {
  return std::make_shared<const HapticModel>(preprocess(make_noisy_sphere(subdivisions, 0.01f, 7), PrepOptions{}));
}

Status RecordingDevice::open() {
  events.push_back("open");
  return {};
}

void RecordingDevice::close() noexcept { events.push_back("close"); }

void RecordingDevice::read(DeviceState& out) noexcept {
  if (script.empty()) {
    out = next;
  } else {
    out.position_mm = script[std::min(reads, script.size() - 1)];
    out.valid = out.fresh = true;
  }
  ++reads;
}

void RecordingDevice::write(const DeviceCommand& command) noexcept {
  last_force = command.force_N;
  ++writes;
  const bool zero = command.force_N.isZero(0.0f);
  if (record_writes && zero != last_was_zero_) events.push_back(zero ? "write zero" : "write force");
  last_was_zero_ = zero;
}

}  // namespace tangible::test
