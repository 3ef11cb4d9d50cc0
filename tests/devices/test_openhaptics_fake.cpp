// The OpenHaptics path with a fake libHD.so (fake_hd.cpp): dlopen, dlsym of every HD function,
// limits from the device, positions in and forces out through HD's scheduler thread, and what
// a real Touch asks of it: calibration, the error stack, stale forces, the shutdown order.
// Every test also checks that the fake saw no frame call from the wrong thread or outside a
// frame. Most step the fake's scheduler one tick at a time (manual mode), for exact counts.
#include <dlfcn.h>
#include <stdlib.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "../haptics/haptics_fixtures.h"
#include "../support/counting_allocator.h"
#include "tangible/devices/openhaptics_device.h"
#include "tangible/haptics/servo_loop.h"

namespace tangible {
namespace {

constexpr unsigned int kWarmMotors = 0x0200, kExceededMaxVelocity = 0x0203, kDeviceFault = 0x0300, kCommError = 0x0302;
constexpr unsigned int kCalibrationOk = 0x5000, kCalibrationNeedsUpdate = 0x5001, kCalibrationNeedsManualInput = 0x5002;

// The fake's control functions, from the same instance the device loads.
struct FakeHd {
  void* handle = nullptr;
  void (*reset)() = nullptr;
  void (*set_position)(double, double, double) = nullptr;
  double (*force)(int) = nullptr;
  double (*force_at)(int, int) = nullptr;
  int (*frames)() = nullptr;
  void (*set_manual)(int) = nullptr;
  int (*step)(int) = nullptr;
  void (*set_stalled)(int) = nullptr;
  void (*push_error)(unsigned int, int) = nullptr;
  int (*pending_errors)() = nullptr;
  void (*set_warm_motors)(int) = nullptr;
  void (*set_init_error)(unsigned int) = nullptr;
  void (*set_calibration)(unsigned int) = nullptr;
  unsigned int (*calibration)() = nullptr;
  void (*inkwell)() = nullptr;
  int (*calibration_updates)() = nullptr;
  int (*callbacks_done)() = nullptr;
  int (*violations)() = nullptr;
  int (*violation_text)(char*, int) = nullptr;
  int (*log_text)(char*, int) = nullptr;

  bool load() {
    handle = dlopen(TANGIBLE_FAKE_HD_PATH, RTLD_NOW);
    if (handle == nullptr) return false;
    bool ok = true;
    const auto get = [&](auto& fn, const char* name) {
      fn = reinterpret_cast<std::remove_reference_t<decltype(fn)>>(dlsym(handle, name));
      ok = ok && fn != nullptr;
    };
    get(reset, "fake_hd_reset");
    get(set_position, "fake_hd_set_position");
    get(force, "fake_hd_force");
    get(force_at, "fake_hd_force_at");
    get(frames, "fake_hd_frames");
    get(set_manual, "fake_hd_set_manual");
    get(step, "fake_hd_step");
    get(set_stalled, "fake_hd_set_stalled");
    get(push_error, "fake_hd_push_error");
    get(pending_errors, "fake_hd_pending_errors");
    get(set_warm_motors, "fake_hd_set_warm_motors");
    get(set_init_error, "fake_hd_set_init_error");
    get(set_calibration, "fake_hd_set_calibration");
    get(calibration, "fake_hd_calibration");
    get(inkwell, "fake_hd_inkwell");
    get(calibration_updates, "fake_hd_calibration_updates");
    get(callbacks_done, "fake_hd_callbacks_done");
    get(violations, "fake_hd_violations");
    get(violation_text, "fake_hd_violation");
    get(log_text, "fake_hd_log");
    return ok;
  }
  std::string first_violation() const {
    char text[512] = {};
    violation_text(text, sizeof text);
    return text;
  }
  std::string log() const {
    char text[1024] = {};
    log_text(text, sizeof text);
    return text;
  }
};

class OpenHapticsFake : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(fake_.load()) << dlerror();
    fake_.reset();
    options_.library = TANGIBLE_FAKE_HD_PATH;
  }
  void TearDown() override {
    if (fake_.violations) {
      EXPECT_EQ(fake_.violations(), 0) << fake_.first_violation();
    }
    if (fake_.handle) dlclose(fake_.handle);
  }
  // Manual mode: one write, then one tick of HD's scheduler.
  void tick(OpenHapticsDevice& device, float force_z, int ticks = 1) {
    for (int i = 0; i < ticks; ++i) {
      DeviceCommand c;
      c.force_N = Vec3f(0, 0, force_z);
      device.write(c);
      ASSERT_EQ(fake_.step(1), 0);
    }
  }

  FakeHd fake_;
  OpenHapticsOptions options_;
};

TEST_F(OpenHapticsFake, ExchangesPositionAndForceThroughTheHdScheduler) {
  fake_.set_position(1.5, -2.0, 3.25);
  OpenHapticsDevice device(options_);
  ASSERT_TRUE(device.open());
  const DeviceLimits limits = device.limits();
  EXPECT_FLOAT_EQ(limits.max_force_N, 0.9f);  // the continuous force, not the 2.5 N peak
  EXPECT_FLOAT_EQ(limits.max_stiffness_N_per_mm, 0.8f);
  EXPECT_EQ(limits.workspace_min_mm, Vec3f(-100, -50, -40));
  EXPECT_EQ(limits.workspace_max_mm, Vec3f(100, 50, 40));
  EXPECT_TRUE(limits.reports_workspace);

  DeviceState s;
  for (int i = 0; i < 200 && !s.valid; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
    device.read(s);
  }
  ASSERT_TRUE(s.valid);
  EXPECT_EQ(s.position_mm, Vec3f(1.5f, -2.0f, 3.25f));
  EXPECT_EQ(s.buttons, 1u);
  // Renewed every millisecond, as the servo loop does, until the force is through its ramp.
  DeviceCommand c;
  c.force_N = Vec3f(0, 0, 0.75f);
  for (int i = 0; i < 2000 && fake_.force(2) < 0.75; ++i) {
    device.write(c);
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  EXPECT_DOUBLE_EQ(fake_.force(2), 0.75);
  EXPECT_EQ(device.condition(), "");
  device.close();
  EXPECT_DOUBLE_EQ(fake_.force(2), 0.0);  // zero force on close
}

TEST_F(OpenHapticsFake, TheEnvironmentNamesTheLibrary) {
  ASSERT_EQ(unsetenv("TANGIBLE_HD_LIBRARY"), 0);
  EXPECT_EQ(OpenHapticsDevice().library_path(), "libHD.so");
  ASSERT_EQ(setenv("TANGIBLE_HD_LIBRARY", TANGIBLE_FAKE_HD_PATH, 1), 0);
  OpenHapticsDevice device;  // no library in the options
  EXPECT_EQ(device.library_path(), TANGIBLE_FAKE_HD_PATH);
  EXPECT_FALSE(device.is_open());
  EXPECT_TRUE(device.open());
  EXPECT_TRUE(device.is_open());
  device.close();
  EXPECT_FALSE(device.is_open());
  ASSERT_EQ(unsetenv("TANGIBLE_HD_LIBRARY"), 0);
}

TEST_F(OpenHapticsFake, AMissingDeviceIsAClearError) {
  fake_.set_init_error(0x0302);
  OpenHapticsDevice device(options_);
  const Status s = device.open();
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().message().find("no haptic device found"), std::string::npos) << s.error().message();
  EXPECT_NE(s.error().message().find("0x0302"), std::string::npos) << s.error().message();
  EXPECT_EQ(fake_.pending_errors(), 0);
}

TEST_F(OpenHapticsFake, SendsNoForceUntilTheCalibrationIsOk) {
  fake_.set_manual(1);
  fake_.set_calibration(kCalibrationNeedsUpdate);
  OpenHapticsDevice device(options_);
  ASSERT_TRUE(device.open());
  tick(device, 1.0f);  // checks (needs update: no force), then updates
  EXPECT_EQ(fake_.force(2), 0.0);
  EXPECT_EQ(fake_.calibration_updates(), 1);
  EXPECT_EQ(fake_.calibration(), kCalibrationOk);
  DeviceState s;
  device.read(s);
  EXPECT_TRUE(s.fresh);
  EXPECT_FALSE(s.valid);  // an uncalibrated position is not one to render at

  // Calibrated: the force ramps in over kResumeTicks and then is what was asked.
  double before = 0.0;
  for (std::uint32_t i = 0; i < OpenHapticsDevice::kResumeTicks; ++i) {
    tick(device, 1.0f);
    EXPECT_GT(fake_.force(2), before);
    before = fake_.force(2);
  }
  EXPECT_NEAR(fake_.force(2), 1.0, 1e-6);
  device.read(s);
  EXPECT_TRUE(s.valid);
  EXPECT_EQ(device.condition(), "");
  EXPECT_EQ(fake_.calibration_updates(), 1);  // only when HD asked
  device.close();
}

TEST_F(OpenHapticsFake, AsksForTheInkwellAndSendsNoForceUntilItIsUsed) {
  fake_.set_manual(1);
  fake_.set_calibration(kCalibrationNeedsManualInput);
  OpenHapticsDevice device(options_);
  ASSERT_TRUE(device.open());
  tick(device, 1.0f, 100);
  for (int f = 0; f < fake_.frames(); ++f) EXPECT_EQ(fake_.force_at(f, 2), 0.0) << "frame " << f;
  EXPECT_EQ(fake_.calibration_updates(), 0);  // nothing to update before the user acts
  EXPECT_NE(device.condition().find("inkwell"), std::string::npos) << device.condition();
  DeviceState s;
  device.read(s);
  EXPECT_FALSE(s.valid);

  fake_.inkwell();
  tick(device, 1.0f, 1 + static_cast<int>(OpenHapticsDevice::kResumeTicks) + 1);
  EXPECT_EQ(fake_.calibration(), kCalibrationOk);
  EXPECT_EQ(fake_.calibration_updates(), 1);
  EXPECT_NEAR(fake_.force(2), 1.0, 1e-6);
  EXPECT_EQ(device.condition(), "");
  device.close();
}

// A device fault (or a lost USB link, HD_COMM_ERROR) ends the callback, once, with zero force,
// and the device says so: invalid readings, failed(), silent, a message naming the error.
TEST_F(OpenHapticsFake, ADeviceFaultEndsTheCallbackWithZeroForceAndIsReported) {
  for (const unsigned int code : {kDeviceFault, kCommError}) {
    SCOPED_TRACE(code);
    fake_.reset();
    fake_.set_manual(1);
    OpenHapticsDevice device(options_);
    ASSERT_TRUE(device.open());
    tick(device, 0.5f, static_cast<int>(OpenHapticsDevice::kResumeTicks) + 2);
    ASSERT_NEAR(fake_.force(2), 0.5, 1e-6);
    DeviceState s;
    device.read(s);
    ASSERT_TRUE(s.valid);

    // Several errors at once, the fault among them: all are read in the same tick.
    fake_.push_error(kExceededMaxVelocity, 0);
    fake_.push_error(code, 42);
    fake_.push_error(kExceededMaxVelocity, 0);
    const int frames_before = fake_.frames();
    tick(device, 0.5f);
    EXPECT_EQ(fake_.pending_errors(), 0);
    EXPECT_EQ(fake_.callbacks_done(), 1);
    EXPECT_EQ(fake_.frames(), frames_before + 2);  // the tick's frame, then one of zero force
    EXPECT_EQ(fake_.force(2), 0.0);
    EXPECT_TRUE(device.failed());
    EXPECT_GE(device.hd_errors(), 3u);

    tick(device, 0.5f, 5);  // the scheduler no longer calls it
    EXPECT_EQ(fake_.frames(), frames_before + 2);
    device.read(s);
    EXPECT_FALSE(s.valid);
    EXPECT_FALSE(s.fresh);
    EXPECT_TRUE(device.stats().silent);
    EXPECT_FALSE(device.wait_for_reading(1'000'000));
    const std::string why = device.condition();
    EXPECT_NE(why.find(code == kDeviceFault ? "HD_DEVICE_FAULT" : "HD_COMM_ERROR"), std::string::npos) << why;
    EXPECT_NE(why.find("internal error 42"), std::string::npos) << why;
    device.close();
    // A callback that ended itself is not unscheduled again.
    EXPECT_EQ(fake_.log(),
              "hdInitDevice,hdEnable,hdScheduleAsynchronous,hdStartScheduler,hdStopScheduler,hdDisableDevice");
  }
}

TEST_F(OpenHapticsFake, WarmMotorsGiveZeroForceUntilTheyClear) {
  fake_.set_manual(1);
  OpenHapticsDevice device(options_);
  ASSERT_TRUE(device.open());
  tick(device, 0.5f, static_cast<int>(OpenHapticsDevice::kResumeTicks) + 2);
  ASSERT_NEAR(fake_.force(2), 0.5, 1e-6);

  fake_.set_warm_motors(1);
  tick(device, 0.5f);  // this frame carried a force: HD_WARM_MOTORS
  const int warm_from = fake_.frames();
  tick(device, 0.5f, 150);  // within the hold (after it, a probing force would warm them again)
  for (int f = warm_from; f < fake_.frames(); ++f) ASSERT_EQ(fake_.force_at(f, 2), 0.0) << "frame " << f;
  EXPECT_NE(device.condition().find("HD_WARM_MOTORS"), std::string::npos) << device.condition();
  EXPECT_FALSE(device.failed());  // the callback goes on
  DeviceState s;
  device.read(s);
  EXPECT_TRUE(s.valid);  // positions still flow

  // Cooled: after the hold the force ramps back.
  fake_.set_warm_motors(0);
  tick(device, 0.5f, static_cast<int>(OpenHapticsDevice::kForceErrorHoldTicks + OpenHapticsDevice::kResumeTicks) + 2);
  EXPECT_NEAR(fake_.force(2), 0.5, 1e-6);
  EXPECT_EQ(device.condition(), "");
  device.close();
}

// The 1 kHz path allocates nothing: HD's callback (calibration, errors, the fade, the hold)
// and the servo side's read, write and wait.
TEST_F(OpenHapticsFake, TheCallbackAndTheServoSideAllocateNothing) {
  fake_.set_manual(1);
  fake_.set_calibration(kCalibrationNeedsUpdate);
  OpenHapticsDevice device(options_);
  ASSERT_TRUE(device.open());
  tick(device, 0.5f, 3);
  fake_.push_error(kExceededMaxVelocity, 0);  // a force-error hold inside the counted ticks
  test::CountAllocations counting(test::CountAllocations::Scope::kAllThreads);
  DeviceState s;
  for (int i = 0; i < 200; ++i) {
    if (i % 3 != 0) {  // every third tick without a renewal: the hold-then-fade runs too
      DeviceCommand c;
      c.force_N = Vec3f(0, 0, 0.5f);
      device.write(c);
    }
    fake_.step(1);
    device.wait_for_reading(0);
    device.read(s);
  }
  const test::AllocationCounts counted = counting.stop();
  EXPECT_EQ(counted.news, 0u);
  EXPECT_EQ(counted.deletes, 0u);
  EXPECT_TRUE(s.valid);
  device.close();
}

// The servo side stops renewing its force: HD holds it two ticks, then fades it to zero.
TEST_F(OpenHapticsFake, AStaleForceFadesToZeroWithinAFewTicks) {
  fake_.set_manual(1);
  OpenHapticsDevice device(options_);
  ASSERT_TRUE(device.open());
  tick(device, 0.8f, static_cast<int>(OpenHapticsDevice::kResumeTicks) + 2);
  const int last_renewed = fake_.frames() - 1;
  ASSERT_NEAR(fake_.force_at(last_renewed, 2), 0.8, 1e-6);
  ASSERT_EQ(fake_.step(10), 0);  // no write()
  const int hold = static_cast<int>(OpenHapticsDevice::kStaleHoldTicks);
  const int fade = static_cast<int>(OpenHapticsDevice::kStaleFadeTicks);
  for (int k = 1; k <= hold; ++k) EXPECT_NEAR(fake_.force_at(last_renewed + k, 2), 0.8, 1e-6) << k;
  for (int k = hold + 1; k <= 10; ++k) {
    EXPECT_LT(fake_.force_at(last_renewed + k, 2), fake_.force_at(last_renewed + k - 1, 2) + 1e-9) << k;
    if (k <= hold + fade - 1) {
      EXPECT_GT(fake_.force_at(last_renewed + k, 2), 0.0) << k;
    }
  }
  EXPECT_LT(fake_.force_at(last_renewed + hold + 1, 2), 0.8);
  for (int k = hold + fade; k <= 10; ++k) EXPECT_EQ(fake_.force_at(last_renewed + k, 2), 0.0) << k;
  // Renewed again: it comes back.
  tick(device, 0.8f, fade + 1);
  EXPECT_NEAR(fake_.force(2), 0.8, 1e-6);
  device.close();
}

// HD's scheduler stalls (a starved thread, a hung driver): readings stop being fresh, the
// device turns silent and says why; the servo thread's wait times out instead of hanging.
TEST_F(OpenHapticsFake, AStalledSchedulerIsReportedSilent) {
  OpenHapticsDevice device(options_);
  ASSERT_TRUE(device.open());
  DeviceState s;
  ASSERT_TRUE(device.wait_for_reading(100'000'000));
  device.read(s);
  ASSERT_TRUE(s.valid);
  fake_.set_stalled(1);
  std::this_thread::sleep_for(std::chrono::milliseconds(5));
  device.read(s);
  for (std::uint32_t i = 0; i <= OpenHapticsDevice::kSilentTicks; ++i) {
    device.read(s);
    EXPECT_FALSE(s.fresh);
  }
  EXPECT_TRUE(device.stats().silent);
  EXPECT_EQ(device.stats().silent_episodes, 1u);
  EXPECT_NE(device.condition().find("stopped calling back"), std::string::npos) << device.condition();
  EXPECT_FALSE(device.wait_for_reading(5'000'000));

  fake_.set_stalled(0);
  ASSERT_TRUE(device.wait_for_reading(100'000'000));
  device.read(s);
  EXPECT_TRUE(s.fresh);
  EXPECT_FALSE(device.stats().silent);
  device.close();
}

// Reads that find no new reading (HD's scheduler has stalled) hold the force kStaleHoldTicks
// reads, then fade it on the servo side; fresh readings ramp it back.
TEST_F(OpenHapticsFake, ReadsWithoutANewReadingFadeTheForceOnTheServoSide) {
  fake_.set_manual(1);
  OpenHapticsDevice device(options_);
  ASSERT_TRUE(device.open());
  DeviceState s;
  const auto servo_tick = [&](int stale_reads) -> double {  // one fresh read, `stale_reads` more, a write, a frame
    device.read(s);
    EXPECT_TRUE(s.fresh);
    for (int i = 0; i < stale_reads; ++i) {
      device.read(s);
      EXPECT_FALSE(s.fresh);
    }
    DeviceCommand c;
    c.force_N = Vec3f(0, 0, 0.8f);
    device.write(c);
    EXPECT_EQ(fake_.step(1), 0);
    return fake_.force(2);
  };
  ASSERT_EQ(fake_.step(1), 0);  // a first reading
  for (std::uint32_t i = 0; i < OpenHapticsDevice::kResumeTicks + 2; ++i) servo_tick(0);
  ASSERT_NEAR(fake_.force(2), 0.8, 1e-6);
  const int hold = static_cast<int>(OpenHapticsDevice::kStaleHoldTicks);
  const double step = 1.0 / OpenHapticsDevice::kStaleFadeTicks;
  EXPECT_NEAR(servo_tick(hold), 0.8, 1e-6);                       // held
  EXPECT_NEAR(servo_tick(hold + 2), 0.8 * (1 - 2 * step), 1e-6);  // fading
  EXPECT_NEAR(servo_tick(0), 0.8 * (1 - step), 1e-6);             // and back, a step a tick
  EXPECT_NEAR(servo_tick(0), 0.8, 1e-6);
  EXPECT_EQ(servo_tick(hold + static_cast<int>(OpenHapticsDevice::kStaleFadeTicks)), 0.0);  // faded out
  device.close();
}

// The order of the HD examples, with a zero force sent before the scheduler stops; libHD
// stays loaded after the device is gone.
TEST_F(OpenHapticsFake, ShutsDownInTheHdOrderAndKeepsLibHdLoaded) {
  {
    OpenHapticsDevice device(options_);
    ASSERT_TRUE(device.open());
    DeviceCommand c;
    c.force_N = Vec3f(0, 0, 0.5f);
    for (int i = 0; i < 200 && fake_.force(2) == 0.0; ++i) {
      device.write(c);
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    ASSERT_GT(fake_.force(2), 0.0);
    device.close();
    EXPECT_EQ(fake_.force(2), 0.0);
    EXPECT_EQ(fake_.log(),
              "hdInitDevice,hdEnable,hdScheduleAsynchronous,hdStartScheduler,hdStopScheduler,hdUnschedule,"
              "hdDisableDevice");
    device.close();  // twice: nothing more
    EXPECT_EQ(fake_.log(),
              "hdInitDevice,hdEnable,hdScheduleAsynchronous,hdStartScheduler,hdStopScheduler,hdUnschedule,"
              "hdDisableDevice");
  }
  dlclose(fake_.handle);
  fake_.handle = nullptr;
  EXPECT_NE(dlopen(TANGIBLE_FAKE_HD_PATH, RTLD_NOW | RTLD_NOLOAD), nullptr);  // still mapped
  ASSERT_TRUE(fake_.load());
  dlclose(fake_.handle);  // the NOLOAD reference
}

// One clock: a thread that waits on the device ticks once per HD callback, woken by it.
TEST_F(OpenHapticsFake, RealThreadWaitsOnTheDeviceClock) {
  OpenHapticsDevice device(options_);
  ASSERT_TRUE(device.open());
  const std::uint64_t ticks_before = device.device_ticks();  // at most the first reading's tick
  DeviceState first;
  ASSERT_TRUE(device.wait_for_reading(50'000'000));
  device.read(first);  // from here on each wait needs a new tick
  int fresh = 0, woken = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < 200; ++i) {
    if (device.wait_for_reading(50'000'000)) ++woken;
    DeviceState s;
    device.read(s);
    fresh += s.fresh ? 1 : 0;
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const std::uint64_t ticks = device.device_ticks() - ticks_before;
  device.close();
  EXPECT_EQ(woken, 200);
  EXPECT_EQ(fresh, 200);
  EXPECT_GE(ticks, 200u);
  EXPECT_GT(seconds, 0.15);  // each wait ended on a tick of the fake's ~1 ms clock
}

// The servo loop through the fake for a short real run: the stylus 1 mm under a sheet gets a
// force that pushes it out, within the device's continuous force, and zero after stop.
TEST_F(OpenHapticsFake, RealThreadServoLoopRendersThroughTheHdScheduler) {
  fake_.set_position(0.0, 0.0, 2.0);
  OpenHapticsDevice device(options_);
  ServoLoop loop(device, test::sheet_run_config());
  loop.publish(test::sheet_world());
  ASSERT_TRUE(loop.start());
  EXPECT_TRUE(loop.clock().device_clock);
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  fake_.set_position(0.0, 0.0, -1.0);
  double max_z = 0.0;
  int pushing = 0;
  for (int i = 0; i < 300; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
    const double z = fake_.force(2);
    max_z = std::max(max_z, z);
    pushing += z > 0.1 ? 1 : 0;
    EXPECT_LE(std::abs(fake_.force(0)) + std::abs(fake_.force(1)), 1e-3);
  }
  EXPECT_TRUE(loop.running());
  EXPECT_FALSE(device.failed());
  loop.stop();
  EXPECT_EQ(fake_.force(2), 0.0);
  // Loose counts: on a busy machine neither thread keeps its millisecond.
  EXPECT_GT(loop.contact_ticks(), 50u);
  EXPECT_GT(pushing, 50);
  EXPECT_LE(max_z, device.limits().max_force_N + 1e-5);
  EXPECT_GT(device.stats().readings, 50u);
  EXPECT_EQ(device.hd_errors(), 0u);
  EXPECT_EQ(fake_.log(),
            "hdInitDevice,hdEnable,hdScheduleAsynchronous,hdStartScheduler,hdStopScheduler,hdUnschedule,"
            "hdDisableDevice");
}

// One clock: about a second of the real servo loop on the fake's scheduler. Every servo tick
// follows a callback and serves its reading (none twice); while the scheduler is stalled the
// loop still ticks, at the timeout rate, and the force it leaves for HD fades, so the first
// frame after the stall carries none. Nothing allocates on any thread meanwhile.
TEST_F(OpenHapticsFake, RealThreadServoTicksFollowTheHdCallback) {
  fake_.set_position(0.0, 0.0, 2.0);
  OpenHapticsDevice device(options_);
  const ServoConfig c = test::sheet_run_config();
  ServoLoop loop(device, c);
  loop.publish(test::sheet_world());
  ASSERT_TRUE(loop.start());
  ASSERT_TRUE(loop.clock().device_clock);
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  fake_.set_position(0.0, 0.0, -1.0);                           // 1 mm into the sheet: a force every tick from here
  std::this_thread::sleep_for(std::chrono::milliseconds(100));  // through the start ramp

  test::CountAllocations counting(test::CountAllocations::Scope::kAllThreads);
  const std::uint64_t ticks_0 = loop.ticks(), callbacks_0 = device.device_ticks();
  const std::uint64_t timeouts_0 = loop.clock().timeouts;
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));
  const std::uint64_t ticks_1 = loop.ticks(), callbacks_1 = device.device_ticks();
  const std::uint64_t timeouts_1 = loop.clock().timeouts;
  const double pushing_before_stall = fake_.force(2);

  fake_.set_stalled(1);
  std::this_thread::sleep_for(std::chrono::milliseconds(5));  // a callback under way ends
  const int stalled_at_frame = fake_.frames();
  const std::uint64_t ticks_2 = loop.ticks();
  const auto stall_start = std::chrono::steady_clock::now();
  std::this_thread::sleep_for(std::chrono::milliseconds(150));
  const std::uint64_t ticks_3 = loop.ticks();
  const double stall_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - stall_start).count();
  const int frames_in_stall = fake_.frames() - stalled_at_frame;
  fake_.set_stalled(0);
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  const double pushing_after_stall = fake_.force(2);
  const test::AllocationCounts counted = counting.stop();
  loop.stop();

  RecordProperty("callbacks", std::to_string(callbacks_1 - callbacks_0));
  RecordProperty("servo_ticks", std::to_string(ticks_1 - ticks_0));
  RecordProperty("stall_ticks", std::to_string(ticks_3 - ticks_2));
  RecordProperty("stall_ms", std::to_string(stall_ms));
  // Steady: one servo tick per callback, give or take the few a busy machine makes it miss.
  const double callbacks = static_cast<double>(callbacks_1 - callbacks_0);
  const double ticks = static_cast<double>(ticks_1 - ticks_0);
  EXPECT_GT(callbacks, 500);  // the fake's ~1 ms clock
  EXPECT_NEAR(ticks, callbacks, 5 + 0.01 * callbacks);
  EXPECT_LE(timeouts_1 - timeouts_0, 5u);
  // Every tick read once: a fresh reading, or none after a timeout; never one already served.
  const DeviceStats stats = device.stats();
  EXPECT_EQ(stats.readings + stats.missed_ticks, loop.ticks());
  EXPECT_NEAR(static_cast<double>(stats.missed_ticks), static_cast<double>(loop.clock().timeouts), 3);
  EXPECT_GT(pushing_before_stall, 0.1);

  // Stalled: ticks at the timeout rate (fewer where the thread wakes late), and no frames.
  const double timeout_ms = c.device_clock_timeout_periods * 1000.0 / c.rate_hz;
  const double stall_ticks = static_cast<double>(ticks_3 - ticks_2);
  EXPECT_EQ(frames_in_stall, 0);
  EXPECT_LE(stall_ticks, stall_ms / timeout_ms + 2);
  EXPECT_GE(stall_ticks, stall_ms / timeout_ms / 3);
  EXPECT_GE(static_cast<double>(loop.clock().timeouts - timeouts_1), stall_ticks - 2);
  EXPECT_GE(static_cast<double>(loop.timing().late_1ms), stall_ticks - 2);  // each came two periods late
  // The force had faded by the end of the stall: the first frame after it is zero, and
  // fresh readings bring the force back.
  EXPECT_EQ(fake_.force_at(stalled_at_frame, 2), 0.0);
  EXPECT_GT(pushing_after_stall, 0.1);

  EXPECT_EQ(counted.news, 0u);
  EXPECT_EQ(counted.deletes, 0u);
  EXPECT_FALSE(device.failed());
  EXPECT_EQ(fake_.force(2), 0.0);  // zero on stop
}

// A device fault ends HD's callback, and every wait then returns at once: the loop still
// ticks only at the timeout rate (it sleeps the rest), until it is stopped.
TEST_F(OpenHapticsFake, RealThreadAFailedDeviceIsTickedAtTheTimeoutRate) {
  OpenHapticsDevice device(options_);
  ServoConfig c;
  c.realtime = false;
  ServoLoop loop(device, c);
  ASSERT_TRUE(loop.start());
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  fake_.push_error(kDeviceFault, 0);
  for (int i = 0; i < 200 && !device.failed(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  ASSERT_TRUE(device.failed());
  const std::uint64_t ticks_0 = loop.ticks();
  const auto t0 = std::chrono::steady_clock::now();
  std::this_thread::sleep_for(std::chrono::milliseconds(90));
  const std::uint64_t ticks = loop.ticks() - ticks_0;
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  loop.stop();
  const double timeout_ms = c.device_clock_timeout_periods * 1000.0 / c.rate_hz;
  EXPECT_LE(static_cast<double>(ticks), ms / timeout_ms + 2);
  EXPECT_GE(static_cast<double>(ticks), ms / timeout_ms / 3);
}

// Without the device clock the loop keeps its own (the poll of the earlier path). A device
// opened before start() (to read its limits) is not opened again, and stop() closes it.
TEST_F(OpenHapticsFake, RealThreadServoLoopCanKeepItsOwnClock) {
  OpenHapticsDevice device(options_);
  ASSERT_TRUE(device.open());
  ServoConfig c;
  c.realtime = false;
  c.follow_device_clock = false;
  ServoLoop loop(device, c);
  ASSERT_TRUE(loop.start());
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  loop.stop();
  EXPECT_FALSE(loop.clock().device_clock);
  EXPECT_EQ(loop.clock().timeouts, 0u);
  EXPECT_GT(loop.ticks(), 30u);
  EXPECT_FALSE(device.is_open());
  EXPECT_EQ(fake_.log(),
            "hdInitDevice,hdEnable,hdScheduleAsynchronous,hdStartScheduler,hdStopScheduler,hdUnschedule,"
            "hdDisableDevice");
}

}  // namespace
}  // namespace tangible
