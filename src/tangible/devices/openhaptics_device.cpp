#include "tangible/devices/openhaptics_device.h"

#include <dlfcn.h>

#include <chrono>
#include <cstdio>
#include <thread>
#include <cstring>
#include <type_traits>

namespace tangible {
namespace {

// From the OpenHaptics HD API reference (hdDefines.h): only what this file uses.
using HHD = unsigned int;
using HDenum = unsigned int;
using HDerror = unsigned int;
using HDCallbackCode = unsigned int;
using HDSchedulerHandle = unsigned long;
using HDSchedulerCallback = HDCallbackCode (*)(void*);
struct HDErrorInfo {
  HDerror errorCode;
  int internalErrorCode;
  HHD hHD;
};
constexpr HDerror kHdSuccess = 0x0000;
constexpr HHD kHdInvalidHandle = 0xFFFFFFFFu;
constexpr HDenum kHdCurrentButtons = 0x2000;
constexpr HDenum kHdCurrentPosition = 0x2050;
constexpr HDenum kHdUsableWorkspaceDimensions = 0x2551;
constexpr HDenum kHdNominalMaxStiffness = 0x2602;
constexpr HDenum kHdNominalMaxForce = 0x2603;
constexpr HDenum kHdCurrentForce = 0x2700;
constexpr HDenum kHdForceOutput = 0x4000;
constexpr HDCallbackCode kHdCallbackContinue = 1;
constexpr unsigned short kHdDefaultSchedulerPriority = 0xFFFF / 2;

}  // namespace

struct OpenHapticsDevice::Api {
  HHD (*hdInitDevice)(const char*) = nullptr;
  void (*hdDisableDevice)(HHD) = nullptr;
  void (*hdMakeCurrentDevice)(HHD) = nullptr;
  void (*hdBeginFrame)(HHD) = nullptr;
  void (*hdEndFrame)(HHD) = nullptr;
  void (*hdGetDoublev)(HDenum, double*) = nullptr;
  void (*hdGetIntegerv)(HDenum, int*) = nullptr;
  void (*hdSetDoublev)(HDenum, const double*) = nullptr;
  void (*hdEnable)(HDenum) = nullptr;
  HDErrorInfo (*hdGetError)() = nullptr;
  void (*hdStartScheduler)() = nullptr;
  void (*hdStopScheduler)() = nullptr;
  HDSchedulerHandle (*hdScheduleAsynchronous)(HDSchedulerCallback, void*, unsigned short) = nullptr;
  void (*hdUnschedule)(HDSchedulerHandle) = nullptr;
};

OpenHapticsDevice::OpenHapticsDevice(OpenHapticsOptions options) : options_(std::move(options)) {}

OpenHapticsDevice::~OpenHapticsDevice() { close(); }

Status OpenHapticsDevice::open() {
  close();
  const std::string who = "openhaptics";
  library_ = dlopen(options_.library.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (library_ == nullptr) {
    const char* why = dlerror();
    return make_error(who + ": cannot load " + options_.library + " (" + (why ? why : "not found") +
                      "): install the OpenHaptics runtime for the Geomagic Touch, or bridge the device over UDP "
                      "(--device udp:PORT, docs/udp-protocol.md)");
  }
  auto api = std::make_unique<Api>();
  std::string missing;
  const auto resolve = [&](auto& fn, const char* symbol) {
    void* p = dlsym(library_, symbol);
    if (p == nullptr) {
      if (!missing.empty()) missing += ", ";
      missing += symbol;
    }
    fn = reinterpret_cast<std::remove_reference_t<decltype(fn)>>(p);
  };
  resolve(api->hdInitDevice, "hdInitDevice");
  resolve(api->hdDisableDevice, "hdDisableDevice");
  resolve(api->hdMakeCurrentDevice, "hdMakeCurrentDevice");
  resolve(api->hdBeginFrame, "hdBeginFrame");
  resolve(api->hdEndFrame, "hdEndFrame");
  resolve(api->hdGetDoublev, "hdGetDoublev");
  resolve(api->hdGetIntegerv, "hdGetIntegerv");
  resolve(api->hdSetDoublev, "hdSetDoublev");
  resolve(api->hdEnable, "hdEnable");
  resolve(api->hdGetError, "hdGetError");
  resolve(api->hdStartScheduler, "hdStartScheduler");
  resolve(api->hdStopScheduler, "hdStopScheduler");
  resolve(api->hdScheduleAsynchronous, "hdScheduleAsynchronous");
  resolve(api->hdUnschedule, "hdUnschedule");
  if (!missing.empty()) {
    dlclose(library_);
    library_ = nullptr;
    return make_error(who + ": " + options_.library + " lacks the HD API functions " + missing);
  }

  api_ = std::move(api);  // before the scheduler can call back into us
  const Api& hd = *api_;
  device_ = hd.hdInitDevice(options_.device_name.empty() ? nullptr : options_.device_name.c_str());
  const HDErrorInfo init_error = hd.hdGetError();
  if (device_ == kHdInvalidHandle || init_error.errorCode != kHdSuccess) {
    api_.reset();
    dlclose(library_);
    library_ = nullptr;
    char code[16];
    std::snprintf(code, sizeof code, "0x%04x", init_error.errorCode);
    return make_error(who + ": no haptic device found (hdInitDevice error " + code +
                      "): is the Touch connected, configured (Touch_Setup) and powered?");
  }
  initialized_ = true;
  hd.hdMakeCurrentDevice(device_);
  double workspace[6] = {};
  double max_force = 0, max_stiffness = 0;
  hd.hdGetDoublev(kHdUsableWorkspaceDimensions, workspace);
  hd.hdGetDoublev(kHdNominalMaxForce, &max_force);
  hd.hdGetDoublev(kHdNominalMaxStiffness, &max_stiffness);
  if (workspace[3] > workspace[0] && workspace[4] > workspace[1] && workspace[5] > workspace[2]) {
    limits_.workspace_min_mm = Vec3f(static_cast<float>(workspace[0]), static_cast<float>(workspace[1]), static_cast<float>(workspace[2]));
    limits_.workspace_max_mm = Vec3f(static_cast<float>(workspace[3]), static_cast<float>(workspace[4]), static_cast<float>(workspace[5]));
  }
  if (max_force > 0) limits_.max_force_N = static_cast<float>(max_force);
  if (max_stiffness > 0) limits_.max_stiffness_N_per_mm = static_cast<float>(max_stiffness);
  force_.publish({0.0f, 0.0f, 0.0f});
  reading_.publish(Reading{});
  last_count_ = 0;
  hd.hdEnable(kHdForceOutput);
  schedule_ = hd.hdScheduleAsynchronous(&OpenHapticsDevice::callback, this, kHdDefaultSchedulerPriority);
  scheduled_ = true;
  hd.hdStartScheduler();
  scheduler_started_ = true;
  const HDErrorInfo start_error = hd.hdGetError();
  if (start_error.errorCode != kHdSuccess) {
    close();
    char code[16];
    std::snprintf(code, sizeof code, "0x%04x", start_error.errorCode);
    return make_error(who + ": the HD scheduler did not start (error " + std::string(code) + ")");
  }
  return {};
}

void OpenHapticsDevice::close() noexcept {
  if (api_) {
    force_.publish({0.0f, 0.0f, 0.0f});
    if (scheduler_started_) {  // let two frames send the zero before the scheduler stops
      const std::uint64_t seen = reading_.read().count;
      const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(50);
      while (reading_.read().count < seen + 2 && std::chrono::steady_clock::now() < until)
        std::this_thread::sleep_for(std::chrono::microseconds(200));
      api_->hdStopScheduler();
    }
    if (scheduled_) api_->hdUnschedule(schedule_);
    if (initialized_) api_->hdDisableDevice(device_);
    scheduler_started_ = scheduled_ = initialized_ = false;
    api_.reset();
  }
  if (library_ != nullptr) {
    dlclose(library_);
    library_ = nullptr;
  }
}

unsigned int OpenHapticsDevice::callback(void* self) { return static_cast<OpenHapticsDevice*>(self)->on_scheduler_tick(); }

// HD's servo thread: one frame, position and buttons out, the latest force in.
unsigned int OpenHapticsDevice::on_scheduler_tick() noexcept {
  const Api& api = *api_;
  api.hdBeginFrame(device_);
  double position[3] = {};
  int buttons = 0;
  api.hdGetDoublev(kHdCurrentPosition, position);
  api.hdGetIntegerv(kHdCurrentButtons, &buttons);
  const std::array<float, 3> f = force_.read();
  const double force[3] = {f[0], f[1], f[2]};
  api.hdSetDoublev(kHdCurrentForce, force);
  api.hdEndFrame(device_);
  if (api.hdGetError().errorCode != kHdSuccess) hd_errors_.fetch_add(1, std::memory_order_relaxed);
  Reading r = reading_.read();
  r.position_mm = {static_cast<float>(position[0]), static_cast<float>(position[1]), static_cast<float>(position[2])};
  r.buttons = static_cast<std::uint32_t>(buttons);
  ++r.count;
  reading_.publish(r);
  return kHdCallbackContinue;
}

void OpenHapticsDevice::read(DeviceState& out) noexcept {
  const Reading r = reading_.read();
  out.position_mm = Vec3f(r.position_mm[0], r.position_mm[1], r.position_mm[2]);
  out.buttons = r.buttons;
  out.fresh = r.count != last_count_;
  out.valid = r.count > 0;
  if (out.fresh) {
    readings_.fetch_add(1, std::memory_order_relaxed);
  } else {
    missed_.fetch_add(1, std::memory_order_relaxed);
  }
  last_count_ = r.count;
}

void OpenHapticsDevice::write(const DeviceCommand& command) noexcept {
  force_.publish({command.force_N.x(), command.force_N.y(), command.force_N.z()});
}

DeviceStats OpenHapticsDevice::stats() const noexcept {
  DeviceStats s;
  s.readings = readings_.load(std::memory_order_relaxed);
  s.missed_ticks = missed_.load(std::memory_order_relaxed);
  s.bad_packets = hd_errors_.load(std::memory_order_relaxed);
  return s;
}

}  // namespace tangible
