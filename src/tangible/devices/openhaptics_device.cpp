#include "tangible/devices/openhaptics_device.h"

#include <dlfcn.h>
#if defined(__linux__)
#include <linux/futex.h>
#include <sys/syscall.h>
#include <unistd.h>
#endif
#include <time.h>

#include <algorithm>
#include <chrono>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <thread>
#include <type_traits>

namespace tangible {
namespace {

// From the OpenHaptics HD API reference (hdDefines.h, hdScheduler.h): only what this file uses.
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
constexpr HDerror kHdWarmMotors = 0x0200;  // force errors: 0x0200 .. 0x0204
constexpr HDerror kHdForceError = 0x0204;
constexpr HDerror kHdDeviceFault = 0x0300;
constexpr HDerror kHdCommError = 0x0302;
constexpr HDerror kHdCommConfigError = 0x0303;
constexpr HDerror kHdTimerError = 0x0304;
constexpr HDerror kHdInvalidPriority = 0x0500;
constexpr HDerror kHdSchedulerFull = 0x0501;
constexpr HHD kHdInvalidHandle = 0xFFFFFFFFu;
constexpr HDenum kHdCurrentButtons = 0x2000;
constexpr HDenum kHdCurrentPosition = 0x2050;
constexpr HDenum kHdUsableWorkspaceDimensions = 0x2551;
constexpr HDenum kHdCalibrationStyle = 0x2555;
constexpr HDenum kHdNominalMaxStiffness = 0x2602;
constexpr HDenum kHdNominalMaxForce = 0x2603;
constexpr HDenum kHdNominalMaxContinuousForce = 0x2604;
constexpr HDenum kHdCurrentForce = 0x2700;
constexpr HDenum kHdForceOutput = 0x4000;
constexpr HDenum kHdCalibrationOk = 0x5000;
constexpr HDenum kHdCalibrationNeedsUpdate = 0x5001;
constexpr HDenum kHdCalibrationNeedsManualInput = 0x5002;
constexpr int kHdCalibrationEncoderReset = 1 << 0;
constexpr int kHdCalibrationAuto = 1 << 1;
constexpr int kHdCalibrationInkwell = 1 << 2;
constexpr HDCallbackCode kHdCallbackDone = 0;
constexpr HDCallbackCode kHdCallbackContinue = 1;
constexpr unsigned short kHdDefaultSchedulerPriority = 0xFFFF / 2;

// A bound on the errors one tick reads: the stack is drained until empty, but a library that
// never empties it must not hold the callback forever.
constexpr int kMaxErrorsPerTick = 64;

// hduIsSchedulerError, plus a device fault: the link to the device is gone or unusable.
bool is_fatal(HDerror code) noexcept {
  return code == kHdDeviceFault || code == kHdCommError || code == kHdCommConfigError || code == kHdTimerError ||
         code == kHdInvalidPriority || code == kHdSchedulerFull;
}
// hduIsForceError: the device refused or cut the force (hot motors, a safety limit).
bool is_force_error(HDerror code) noexcept { return code >= kHdWarmMotors && code <= kHdForceError; }

const char* error_name(HDerror code) noexcept {
  switch (code) {
    case 0x0200: return "HD_WARM_MOTORS";
    case 0x0201: return "HD_EXCEEDED_MAX_FORCE";
    case 0x0202: return "HD_EXCEEDED_MAX_FORCE_IMPULSE";
    case 0x0203: return "HD_EXCEEDED_MAX_VELOCITY";
    case 0x0204: return "HD_FORCE_ERROR";
    case 0x0300: return "HD_DEVICE_FAULT";
    case 0x0302: return "HD_COMM_ERROR";
    case 0x0303: return "HD_COMM_CONFIG_ERROR";
    case 0x0304: return "HD_TIMER_ERROR";
    case 0x0500: return "HD_INVALID_PRIORITY";
    case 0x0501: return "HD_SCHEDULER_FULL";
    default: return "HD error";
  }
}

std::string hex(unsigned int code) {
  char text[16];
  std::snprintf(text, sizeof text, "0x%04x", code);
  return text;
}

// The futex under wait_for_reading(): the callback bumps the word and wakes the waiters.
static_assert(sizeof(std::atomic<std::uint32_t>) == sizeof(std::uint32_t) &&
              std::atomic<std::uint32_t>::is_always_lock_free);
void futex_wait(std::atomic<std::uint32_t>& word, std::uint32_t expected, std::int64_t timeout_ns) noexcept {
#if defined(__linux__)
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(timeout_ns / 1'000'000'000);
  ts.tv_nsec = static_cast<long>(timeout_ns % 1'000'000'000);
  syscall(SYS_futex, reinterpret_cast<std::uint32_t*>(&word), FUTEX_WAIT_PRIVATE, expected, &ts, nullptr, 0);
#else
  (void)word, (void)expected;
  std::this_thread::sleep_for(std::chrono::nanoseconds(std::min<std::int64_t>(timeout_ns, 100'000)));
#endif
}
void futex_wake_all(std::atomic<std::uint32_t>& word) noexcept {
#if defined(__linux__)
  syscall(SYS_futex, reinterpret_cast<std::uint32_t*>(&word), FUTEX_WAKE_PRIVATE, INT_MAX, nullptr, nullptr, 0);
#else
  (void)word;
#endif
}

std::int64_t now_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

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
  HDenum (*hdCheckCalibration)() = nullptr;
  void (*hdUpdateCalibration)(HDenum) = nullptr;
  void (*hdStartScheduler)() = nullptr;
  void (*hdStopScheduler)() = nullptr;
  HDSchedulerHandle (*hdScheduleAsynchronous)(HDSchedulerCallback, void*, unsigned short) = nullptr;
  void (*hdUnschedule)(HDSchedulerHandle) = nullptr;

  // Pops errors until the stack is empty (or the bound); returns the first one.
  HDErrorInfo drain() const noexcept {
    HDErrorInfo first{kHdSuccess, 0, 0};
    for (int i = 0; i < kMaxErrorsPerTick; ++i) {
      const HDErrorInfo e = hdGetError();
      if (e.errorCode == kHdSuccess) break;
      if (first.errorCode == kHdSuccess) first = e;
    }
    return first;
  }
};

OpenHapticsDevice::OpenHapticsDevice(OpenHapticsOptions options) : options_(std::move(options)) {}

OpenHapticsDevice::~OpenHapticsDevice() { close(); }

std::string OpenHapticsDevice::library_path() const {
  if (!options_.library.empty()) return options_.library;
  const char* env = std::getenv("TANGIBLE_HD_LIBRARY");
  return env != nullptr && *env != '\0' ? env : "libHD.so";
}

Status OpenHapticsDevice::open() {
  close();
  const std::string who = "openhaptics";
  const std::string path = library_path();
  // Kept loaded for the life of the process (RTLD_NODELETE, and never dlclose'd): libHD starts
  // threads and registers handlers that must not outlive its code.
  if (library_ == nullptr) library_ = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL | RTLD_NODELETE);
  if (library_ == nullptr) {
    const char* why = dlerror();
    return make_error(who + ": cannot load " + path + " (" + (why ? why : "not found") +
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
  resolve(api->hdCheckCalibration, "hdCheckCalibration");
  resolve(api->hdUpdateCalibration, "hdUpdateCalibration");
  resolve(api->hdStartScheduler, "hdStartScheduler");
  resolve(api->hdStopScheduler, "hdStopScheduler");
  resolve(api->hdScheduleAsynchronous, "hdScheduleAsynchronous");
  resolve(api->hdUnschedule, "hdUnschedule");
  if (!missing.empty()) return make_error(who + ": " + path + " lacks the HD API functions " + missing);

  api_ = std::move(api);  // before the scheduler can call back into us
  const Api& hd = *api_;
  hd.drain();  // nothing left from an earlier session
  device_ = hd.hdInitDevice(options_.device_name.empty() ? nullptr : options_.device_name.c_str());
  const HDErrorInfo init_error = hd.drain();
  if (device_ == kHdInvalidHandle || init_error.errorCode != kHdSuccess) {
    api_.reset();
    return make_error(who + ": no haptic device found (hdInitDevice error " + hex(init_error.errorCode) +
                      "): is the Touch connected, configured (Touch_Setup) and powered?");
  }
  initialized_ = true;
  hd.hdMakeCurrentDevice(device_);

  double workspace[6] = {};
  double max_force = 0, continuous_force = 0, max_stiffness = 0;
  int styles = 0;
  hd.hdGetDoublev(kHdUsableWorkspaceDimensions, workspace);
  hd.hdGetDoublev(kHdNominalMaxForce, &max_force);
  hd.hdGetDoublev(kHdNominalMaxContinuousForce, &continuous_force);
  hd.hdGetDoublev(kHdNominalMaxStiffness, &max_stiffness);
  hd.hdGetIntegerv(kHdCalibrationStyle, &styles);
  limits_ = DeviceLimits{};
  if (workspace[3] > workspace[0] && workspace[4] > workspace[1] && workspace[5] > workspace[2]) {
    limits_.workspace_min_mm = Vec3d(workspace[0], workspace[1], workspace[2]).cast<float>();
    limits_.workspace_max_mm = Vec3d(workspace[3], workspace[4], workspace[5]).cast<float>();
    limits_.reports_workspace = true;
  }
  // The clamp holds to what the motors sustain: a contact lasts seconds, the peak force only
  // a moment (held longer, the Touch warms its motors and HD_WARM_MOTORS cuts the force).
  if (continuous_force > 0) {
    limits_.max_force_N = static_cast<float>(max_force > 0 ? std::min(continuous_force, max_force) : continuous_force);
  } else if (max_force > 0) {
    limits_.max_force_N = static_cast<float>(max_force);
  }
  if (max_stiffness > 0) limits_.max_stiffness_N_per_mm = static_cast<float>(max_stiffness);
  // As the HD examples choose: auto calibration where the device has it, else the inkwell,
  // else an encoder reset.
  calibration_style_ = (styles & kHdCalibrationAuto)           ? kHdCalibrationAuto
                       : (styles & kHdCalibrationInkwell)      ? kHdCalibrationInkwell
                       : (styles & kHdCalibrationEncoderReset) ? kHdCalibrationEncoderReset
                                                               : kHdCalibrationInkwell;

  // Everything the callback touches, reset before it can run.
  force_.publish(Command{});
  command_sequence_ = 0;
  reading_.publish(Reading{});
  last_reading_ = Reading{};
  last_count_ = 0;
  reads_without_fresh_ = 0;
  servo_gain_ = 1.0f;
  last_command_ = Command{};
  stale_ = udp::FadeGate(kStaleHoldTicks, kStaleFadeTicks);
  hold_ticks_ = 0;
  gain_ = 0.0f;
  callback_count_ = 0;
  device_ticks_.store(0);
  failed_.store(false);
  done_.store(false);
  holding_.store(false);
  silent_.store(false);
  calibration_.store(0);
  fault_code_.store(0);
  fault_internal_.store(0);
  last_force_error_.store(0);

  hd.hdEnable(kHdForceOutput);
  schedule_ = hd.hdScheduleAsynchronous(&OpenHapticsDevice::callback, this, kHdDefaultSchedulerPriority);
  scheduled_ = true;
  if (const HDErrorInfo e = hd.drain(); e.errorCode != kHdSuccess) {
    close();
    return make_error(who + ": the HD scheduler did not take the servo callback (error " + hex(e.errorCode) + ")");
  }
  hd.hdStartScheduler();
  scheduler_started_ = true;
  if (const HDErrorInfo e = hd.drain(); e.errorCode != kHdSuccess) {
    close();
    return make_error(who + ": the HD scheduler did not start (error " + hex(e.errorCode) + ")");
  }
  return {};
}

// The order of the HD examples: stop the scheduler, unschedule the callback, disable the device.
void OpenHapticsDevice::close() noexcept {
  if (api_) {
    const Api& hd = *api_;
    force_.publish(Command{{0.0f, 0.0f, 0.0f}, ++command_sequence_});
    if (scheduler_started_ && !done_.load(std::memory_order_acquire)) {  // two frames to send the zero
      const std::uint64_t seen = device_ticks();
      const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(50);
      while (device_ticks() < seen + 2 && !done_.load(std::memory_order_acquire) &&
             std::chrono::steady_clock::now() < until)
        std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
    if (scheduler_started_) hd.hdStopScheduler();
    // A callback that returned HD_CALLBACK_DONE is no longer scheduled.
    if (scheduled_ && !done_.load(std::memory_order_acquire)) hd.hdUnschedule(schedule_);
    if (initialized_) hd.hdDisableDevice(device_);
    hd.drain();
    scheduler_started_ = scheduled_ = initialized_ = false;
    api_.reset();
  }
  done_.store(true, std::memory_order_release);  // wait_for_reading() returns from here on
  tick_word_.fetch_add(1);
  futex_wake_all(tick_word_);
}

unsigned int OpenHapticsDevice::callback(void* self) {
  return static_cast<OpenHapticsDevice*>(self)->on_scheduler_tick();
}

void OpenHapticsDevice::publish_reading(const double position[3], int buttons, bool calibrated) noexcept {
  Reading r;
  r.position_mm = {static_cast<float>(position[0]), static_cast<float>(position[1]), static_cast<float>(position[2])};
  r.buttons = static_cast<std::uint32_t>(buttons);
  r.calibrated = calibrated ? 1u : 0u;
  r.count = ++callback_count_;
  reading_.publish(r);
  device_ticks_.store(callback_count_, std::memory_order_release);
  tick_word_.fetch_add(1);  // seq_cst, as waiters_ below: a waiter either sees the new word or is woken
  if (waiters_.load() != 0) futex_wake_all(tick_word_);
}

void OpenHapticsDevice::fail(unsigned int code, int internal) noexcept {
  fault_code_.store(code, std::memory_order_relaxed);
  fault_internal_.store(internal, std::memory_order_relaxed);
  failed_.store(true, std::memory_order_release);
  done_.store(true, std::memory_order_release);
  tick_word_.fetch_add(1);
  futex_wake_all(tick_word_);
}

// HD's servo thread: one frame, position and buttons out, the safe force in; then the errors
// and the calibration. No allocation, no lock, no output.
unsigned int OpenHapticsDevice::on_scheduler_tick() noexcept {
  const Api& hd = *api_;
  Command command;
  const bool renewed = force_.try_read(command) && command.sequence != last_command_.sequence;
  if (renewed) last_command_ = command;
  const std::array<float, 3> f = stale_.apply(renewed, last_command_.force_N);

  hd.hdBeginFrame(device_);
  double position[3] = {};
  int buttons = 0;
  hd.hdGetDoublev(kHdCurrentPosition, position);
  hd.hdGetIntegerv(kHdCurrentButtons, &buttons);
  const HDenum calibration = hd.hdCheckCalibration();
  const bool calibrated = calibration == kHdCalibrationOk;
  if (!calibrated || hold_ticks_ > 0) {
    gain_ = 0.0f;
  } else {
    gain_ = std::min(1.0f, gain_ + 1.0f / static_cast<float>(kResumeTicks));
  }
  if (hold_ticks_ > 0) --hold_ticks_;
  const double force[3] = {f[0] * gain_, f[1] * gain_, f[2] * gain_};
  hd.hdSetDoublev(kHdCurrentForce, force);
  hd.hdEndFrame(device_);

  bool fatal = false, force_error = false;
  HDErrorInfo fault{kHdSuccess, 0, 0};
  for (int i = 0; i < kMaxErrorsPerTick; ++i) {  // until the stack is empty
    const HDErrorInfo e = hd.hdGetError();
    if (e.errorCode == kHdSuccess) break;
    hd_errors_.fetch_add(1, std::memory_order_relaxed);
    if (is_fatal(e.errorCode)) {
      if (!fatal) fault = e;
      fatal = true;
    } else if (is_force_error(e.errorCode)) {
      force_error = true;
      last_force_error_.store(e.errorCode, std::memory_order_relaxed);
    }
  }
  if (fatal) {  // one zero-force frame (best effort: the device may be gone), then end
    static constexpr double zero[3] = {0.0, 0.0, 0.0};
    hd.hdBeginFrame(device_);
    hd.hdSetDoublev(kHdCurrentForce, zero);
    hd.hdEndFrame(device_);
    hd.drain();
    calibration_.store(calibration, std::memory_order_relaxed);
    fail(fault.errorCode, fault.internalErrorCode);
    return kHdCallbackDone;
  }
  if (force_error) {
    force_errors_.fetch_add(1, std::memory_order_relaxed);
    hold_ticks_ = kForceErrorHoldTicks;
    gain_ = 0.0f;
  }
  holding_.store(hold_ticks_ > 0, std::memory_order_relaxed);
  calibration_.store(calibration, std::memory_order_relaxed);
  // As the HD calibration example does, outside the frame: HD asks, we update; an inkwell
  // device asks for manual input (the stylus in the inkwell) first, which condition() reports.
  // Its errors, if any, are read with the next frame's.
  if (calibration == kHdCalibrationNeedsUpdate) hd.hdUpdateCalibration(calibration_style_);
  publish_reading(position, buttons, calibrated);
  return kHdCallbackContinue;
}

void OpenHapticsDevice::read(DeviceState& out) noexcept {
  Reading r;
  if (reading_.try_read(r)) last_reading_ = r;  // else the callback is mid-publish: the last good one
  r = last_reading_;
  const bool failed = failed_.load(std::memory_order_acquire);
  out.position_mm = Vec3f(r.position_mm[0], r.position_mm[1], r.position_mm[2]);
  out.buttons = r.buttons;
  out.fresh = !failed && r.count != last_count_;
  out.valid = !failed && r.count > 0 && r.calibrated != 0;
  last_count_ = r.count;
  if (out.fresh) {
    readings_.fetch_add(1, std::memory_order_relaxed);
    reads_without_fresh_ = 0;
  } else {
    missed_.fetch_add(1, std::memory_order_relaxed);
    if (reads_without_fresh_ < kSilentTicks) ++reads_without_fresh_;
  }
  const bool silent = failed || reads_without_fresh_ >= kSilentTicks;
  if (silent != silent_.load(std::memory_order_relaxed)) {
    if (silent) silent_episodes_.fetch_add(1, std::memory_order_relaxed);
    silent_.store(silent, std::memory_order_relaxed);
  }
}

void OpenHapticsDevice::write(const DeviceCommand& command) noexcept {
  const float step = 1.0f / static_cast<float>(kStaleFadeTicks);
  if (reads_without_fresh_ > kStaleHoldTicks) {
    const float faded = 1.0f - static_cast<float>(reads_without_fresh_ - kStaleHoldTicks) * step;
    servo_gain_ = std::clamp(faded, 0.0f, servo_gain_);
  } else {
    servo_gain_ = std::min(1.0f, servo_gain_ + step);
  }
  const Vec3f f = command.force_N * servo_gain_;
  force_.publish(Command{{f.x(), f.y(), f.z()}, ++command_sequence_});
}

bool OpenHapticsDevice::wait_for_reading(std::int64_t timeout_ns) noexcept {
  const std::int64_t until = now_ns() + timeout_ns;
  waiters_.fetch_add(1);
  bool got = false;
  for (;;) {
    const std::uint32_t word = tick_word_.load();
    if (done_.load(std::memory_order_acquire)) break;
    if (device_ticks_.load(std::memory_order_acquire) != last_count_) {
      got = true;
      break;
    }
    const std::int64_t left = until - now_ns();
    if (left <= 0) break;
    futex_wait(tick_word_, word, left);  // returns at once when the word has moved on
  }
  waiters_.fetch_sub(1);
  return got;
}

DeviceStats OpenHapticsDevice::stats() const noexcept {
  DeviceStats s;
  s.readings = readings_.load(std::memory_order_relaxed);
  s.missed_ticks = missed_.load(std::memory_order_relaxed);
  s.bad_packets = hd_errors_.load(std::memory_order_relaxed);
  s.silent = silent_.load(std::memory_order_relaxed) || failed();
  s.silent_episodes = silent_episodes_.load(std::memory_order_relaxed);
  return s;
}

std::string OpenHapticsDevice::condition() const {
  if (failed()) {
    const unsigned int code = fault_code_.load(std::memory_order_relaxed);
    return std::string("the device failed (") + error_name(code) + " " + hex(code) + ", internal error " +
           std::to_string(fault_internal_.load(std::memory_order_relaxed)) +
           "): forces are off; check the cable and power, then start again";
  }
  if (!api_) return "not open";
  switch (calibration_.load(std::memory_order_relaxed)) {
    case kHdCalibrationNeedsManualInput:
      return calibration_style_ == kHdCalibrationEncoderReset
                 ? "calibration needs manual input: hold the arm in its reset position"
                 : "calibration needs manual input: put the stylus in the inkwell";
    case kHdCalibrationNeedsUpdate: return "calibrating";
    case kHdCalibrationOk: break;
    default: return device_ticks() == 0 ? "waiting for the HD scheduler" : "calibrating";
  }
  if (holding_.load(std::memory_order_relaxed)) {
    const unsigned int code = last_force_error_.load(std::memory_order_relaxed);
    return code == kHdWarmMotors ? "the motors are warm (HD_WARM_MOTORS): forces are off until they cool"
                                 : std::string("forces are off for a moment after ") + error_name(code);
  }
  if (silent_.load(std::memory_order_relaxed)) return "the HD scheduler has stopped calling back";
  return {};
}

}  // namespace tangible
