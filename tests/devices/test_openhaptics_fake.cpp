// The OpenHaptics path with a fake libHD.so: dlopen, dlsym of every HD function, limits from
// the device, positions in and forces out through HD's scheduler thread.
#include <dlfcn.h>

#include <chrono>
#include <thread>

#include <gtest/gtest.h>

#include "tangible/devices/openhaptics_device.h"

namespace tangible {
namespace {

TEST(OpenHapticsDevice, ExchangesPositionAndForceThroughTheHdScheduler) {
  void* fake = dlopen(TANGIBLE_FAKE_HD_PATH, RTLD_NOW);  // the same instance the device loads
  ASSERT_NE(fake, nullptr) << dlerror();
  auto set_position = reinterpret_cast<void (*)(double, double, double)>(dlsym(fake, "fake_hd_set_position"));
  auto force = reinterpret_cast<double (*)(int)>(dlsym(fake, "fake_hd_force"));
  auto frames = reinterpret_cast<int (*)()>(dlsym(fake, "fake_hd_frames"));
  ASSERT_TRUE(set_position && force && frames);
  set_position(1.5, -2.0, 3.25);

  OpenHapticsOptions o;
  o.library = TANGIBLE_FAKE_HD_PATH;
  OpenHapticsDevice device(o);
  ASSERT_TRUE(device.open());
  const DeviceLimits limits = device.limits();
  EXPECT_FLOAT_EQ(limits.max_force_N, 2.5f);
  EXPECT_FLOAT_EQ(limits.max_stiffness_N_per_mm, 0.8f);
  EXPECT_EQ(limits.workspace_max_mm, Vec3f(100, 50, 40));

  DeviceState s;
  for (int i = 0; i < 200 && !s.valid; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
    device.read(s);
  }
  ASSERT_TRUE(s.valid);
  EXPECT_EQ(s.position_mm, Vec3f(1.5f, -2.0f, 3.25f));
  EXPECT_EQ(s.buttons, 1u);
  DeviceCommand c;
  c.force_N = Vec3f(0, 0, 0.75f);
  device.write(c);
  const int frames_then = frames();
  while (frames() < frames_then + 3) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  EXPECT_DOUBLE_EQ(force(2), 0.75);
  device.close();
  EXPECT_DOUBLE_EQ(force(2), 0.0);  // zero force on close
  dlclose(fake);
}

}  // namespace
}  // namespace tangible
