// The Force Dimension path with a fake libdhd.so (fake_dhd.cpp): dlopen, dlsym of every DHD
// function, units (m -> mm) and frames (DHD's x toward the user, y right, z up -> tangible's x
// right, y up, z toward the user), limits by device type, the errors a user meets, and the
// servo loop pressing into a sheet through it.
#include <dlfcn.h>
#include <stdlib.h>

#include <chrono>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "../haptics/haptics_fixtures.h"
#include "../support/counting_allocator.h"
#include "tangible/devices/dhd_device.h"
#include "tangible/haptics/servo_loop.h"

namespace tangible {
namespace {

// The fake's control functions, from the same instance the device loads.
struct FakeDhd {
  void* handle = nullptr;
  void (*reset)() = nullptr;
  void (*set_device_count)(int) = nullptr;
  void (*set_system_type)(int) = nullptr;
  void (*set_max_force)(double) = nullptr;
  void (*set_position)(double, double, double) = nullptr;
  void (*set_buttons)(unsigned int) = nullptr;
  void (*fail_after)(int) = nullptr;
  double (*force)(int) = nullptr;
  double (*max_force_sent)() = nullptr;
  int (*forces)() = nullptr;
  int (*nonzero_forces)() = nullptr;
  int (*is_open)() = nullptr;
  int (*force_enabled)() = nullptr;
  int (*closes)() = nullptr;

  bool load() {
    handle = dlopen(TANGIBLE_FAKE_DHD_PATH, RTLD_NOW);
    if (handle == nullptr) return false;
    bool ok = true;
    const auto get = [&](auto& fn, const char* name) {
      fn = reinterpret_cast<std::remove_reference_t<decltype(fn)>>(dlsym(handle, name));
      ok = ok && fn != nullptr;
    };
    get(reset, "fake_dhd_reset");
    get(set_device_count, "fake_dhd_set_device_count");
    get(set_system_type, "fake_dhd_set_system_type");
    get(set_max_force, "fake_dhd_set_max_force");
    get(set_position, "fake_dhd_set_position");
    get(set_buttons, "fake_dhd_set_buttons");
    get(fail_after, "fake_dhd_fail_after");
    get(force, "fake_dhd_force");
    get(max_force_sent, "fake_dhd_max_force_sent");
    get(forces, "fake_dhd_forces");
    get(nonzero_forces, "fake_dhd_nonzero_forces");
    get(is_open, "fake_dhd_is_open");
    get(force_enabled, "fake_dhd_force_enabled");
    get(closes, "fake_dhd_closes");
    return ok;
  }
};

class DhdFake : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(fake_.load()) << dlerror();
    fake_.reset();
    options_.library = TANGIBLE_FAKE_DHD_PATH;
  }
  void TearDown() override {
    if (fake_.handle) dlclose(fake_.handle);
  }
  FakeDhd fake_;
  DhdOptions options_;
};

TEST_F(DhdFake, ReadsMillimetresAndSendsNewtonsInTangiblesFrame) {
  fake_.set_position(0.010, 0.020, 0.030);  // m: 10 mm toward the user, 20 mm right, 30 mm up
  fake_.set_buttons(0b101);
  DhdDevice device(options_);
  ASSERT_TRUE(device.open());
  EXPECT_EQ(device.model(), "omega.3");
  EXPECT_EQ(device.system_type(), 33);
  const DeviceLimits limits = device.limits();
  EXPECT_EQ(limits.workspace_min_mm, Vec3f(-75, -75, -75));
  EXPECT_EQ(limits.workspace_max_mm, Vec3f(75, 75, 75));
  EXPECT_TRUE(limits.reports_workspace);  // the device type's
  EXPECT_FLOAT_EQ(limits.max_force_N, 12.0f);
  EXPECT_FLOAT_EQ(limits.max_stiffness_N_per_mm, 5.0f);
  EXPECT_TRUE(fake_.force_enabled());

  DeviceState s;
  device.read(s);
  EXPECT_TRUE(s.valid);
  EXPECT_TRUE(s.fresh);
  EXPECT_TRUE(s.position_mm.isApprox(Vec3f(20, 30, 10))) << s.position_mm.transpose();  // right, up, toward the user
  EXPECT_EQ(s.buttons, 0b101u);

  DeviceCommand c;
  c.force_N = Vec3f(1.0f, 2.0f, 3.0f);  // right, up, toward the user
  device.write(c);
  EXPECT_DOUBLE_EQ(fake_.force(0), 3.0);  // DHD x: toward the user
  EXPECT_DOUBLE_EQ(fake_.force(1), 1.0);  // y: right
  EXPECT_DOUBLE_EQ(fake_.force(2), 2.0);  // z: up
  EXPECT_EQ(device.stats().readings, 1u);
  EXPECT_EQ(device.condition(), "");

  device.close();
  EXPECT_EQ(fake_.force(0), 0.0);  // zero force, forces off, closed
  EXPECT_FALSE(fake_.force_enabled());
  EXPECT_FALSE(fake_.is_open());
  device.close();  // twice: nothing more
  EXPECT_EQ(fake_.closes(), 1);
}

TEST_F(DhdFake, LimitsFollowTheDeviceTypeAndTheSdkForceLimit) {
  fake_.set_system_type(60);  // DHD_DEVICE_FALCON
  fake_.set_max_force(5.0);
  DhdDevice device(options_);
  ASSERT_TRUE(device.open());
  EXPECT_EQ(device.model(), "falcon");
  EXPECT_EQ(device.limits().workspace_max_mm, Vec3f(40, 40, 40));
  EXPECT_FLOAT_EQ(device.limits().max_force_N, 5.0f);  // under the Falcon's 8 N
  EXPECT_FLOAT_EQ(device.limits().max_stiffness_N_per_mm, 3.0f);
  device.close();
}

TEST_F(DhdFake, AnAbsentLibraryIsAClearError) {
  DhdOptions o;
  o.library = "/nonexistent/libdhd.so";
  DhdDevice device(o);
  const Status s = device.open();
  ASSERT_FALSE(s);
  const std::string m = s.error().message();
  EXPECT_NE(m.find("/nonexistent/libdhd.so not found"), std::string::npos) << m;
  EXPECT_NE(m.find("install the Force Dimension SDK"), std::string::npos) << m;
  EXPECT_NE(m.find("TANGIBLE_DHD_LIBRARY"), std::string::npos) << m;
  device.close();  // after a failed open: nothing to do
}

TEST_F(DhdFake, TheEnvironmentNamesTheLibrary) {
  ASSERT_EQ(unsetenv("TANGIBLE_DHD_LIBRARY"), 0);
  EXPECT_EQ(DhdDevice().library_path(), "libdhd.so");
  ASSERT_EQ(setenv("TANGIBLE_DHD_LIBRARY", TANGIBLE_FAKE_DHD_PATH, 1), 0);
  DhdDevice device;  // no library in the options
  EXPECT_EQ(device.library_path(), TANGIBLE_FAKE_DHD_PATH);
  EXPECT_TRUE(device.open());
  device.close();
  ASSERT_EQ(unsetenv("TANGIBLE_DHD_LIBRARY"), 0);
}

TEST_F(DhdFake, NoDeviceIsAClearError) {
  fake_.set_device_count(0);
  DhdDevice device(options_);
  const Status s = device.open();
  ASSERT_FALSE(s);
  const std::string m = s.error().message();
  EXPECT_NE(m.find("no Force Dimension device found"), std::string::npos) << m;
  EXPECT_NE(m.find("USB"), std::string::npos) << m;
  EXPECT_FALSE(fake_.is_open());
}

TEST_F(DhdFake, ReadAndWriteAllocateNothing) {
  DhdDevice device(options_);
  ASSERT_TRUE(device.open());
  DeviceState s;
  DeviceCommand c;
  c.force_N = Vec3f(0, 0, 1);
  test::CountAllocations counting;
  for (int i = 0; i < 200; ++i) {
    device.read(s);
    device.write(c);
  }
  const test::AllocationCounts counted = counting.stop();
  EXPECT_EQ(counted.news, 0u);
  EXPECT_EQ(counted.deletes, 0u);
  device.close();
}

// The USB link goes: after kFailAfterErrors failed calls the device counts as failed.
TEST_F(DhdFake, ALostLinkFailsTheDeviceAndSaysWhy) {
  fake_.set_position(0.0, 0.0, 0.0);
  DhdDevice device(options_);
  ASSERT_TRUE(device.open());
  DeviceState s;
  device.read(s);
  ASSERT_TRUE(s.valid);
  fake_.fail_after(0);
  for (std::uint32_t i = 0; i + 1 < DhdDevice::kFailAfterErrors; ++i) {
    device.read(s);
    EXPECT_FALSE(s.fresh);
    EXPECT_TRUE(s.valid);  // the last position still stands for a few ticks
  }
  EXPECT_FALSE(device.failed());
  device.read(s);
  EXPECT_TRUE(device.failed());
  EXPECT_FALSE(s.valid);
  EXPECT_TRUE(device.stats().silent);
  EXPECT_EQ(device.stats().bad_packets, DhdDevice::kFailAfterErrors);
  const int forces_then = fake_.forces();
  DeviceCommand c;
  c.force_N = Vec3f(0, 0, 1);
  device.write(c);  // nothing more is sent to a failed device
  EXPECT_EQ(fake_.forces(), forces_then);
  EXPECT_NE(device.condition().find("communication error"), std::string::npos) << device.condition();
  device.close();
}

// About a second of the fake's scripted press (4 mm above a sheet to 4 mm under it) through the
// servo loop's real thread: forces go out every tick and push back out of the sheet in contact.
TEST_F(DhdFake, RealThreadServoLoopPressesIntoASheet) {
  DhdDevice device(options_);
  ServoLoop loop(device, test::sheet_run_config());
  loop.publish(test::sheet_world());
  ASSERT_TRUE(loop.start());
  std::this_thread::sleep_for(std::chrono::milliseconds(900));  // 3.2 mm into the sheet by now
  const double pushing_out = fake_.force(0);                    // DHD x: toward the user, tangible +z
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  loop.stop();
  EXPECT_GT(pushing_out, 0.1);
  // Counts relative to the ticks the thread ran (fewer on a busy machine): one reading and
  // one force each, and contact through about the second half of the press.
  EXPECT_GT(loop.ticks(), 300u);
  EXPECT_EQ(device.stats().readings, loop.ticks());
  EXPECT_GE(static_cast<std::uint64_t>(fake_.forces()), loop.ticks());
  EXPECT_GT(loop.contact_ticks(), loop.ticks() / 4);
  EXPECT_GE(static_cast<std::uint64_t>(fake_.nonzero_forces()), loop.contact_ticks() / 2);
  EXPECT_LE(fake_.max_force_sent(), device.limits().max_force_N + 1e-4);
  EXPECT_FALSE(device.failed());
  EXPECT_EQ(fake_.force(0), 0.0);  // zero on stop
  EXPECT_FALSE(fake_.is_open());
}

}  // namespace
}  // namespace tangible
