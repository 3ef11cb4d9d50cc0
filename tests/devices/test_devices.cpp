// The simulated hand, the sim and mouse devices, and the OpenHaptics loader without the SDK.
#include <gtest/gtest.h>

#include "tangible/devices/mouse_device.h"
#include "tangible/devices/openhaptics_device.h"
#include "tangible/devices/sim_device.h"

namespace tangible {
namespace {

TEST(SimHand, SettlesOnTheTargetWithoutForce) {
  SimHand hand;
  hand.reset(Vec3f::Zero());
  for (int i = 0; i < 2000; ++i) hand.step(Vec3f(3, -2, 1), Vec3f::Zero(), 1e-3f);
  EXPECT_TRUE(hand.position_mm().isApprox(Vec3f(3, -2, 1), 1e-3f));
  EXPECT_LT(hand.velocity_mm_per_s().norm(), 1e-2f);
}

TEST(SimHand, ConstantForceShiftsTheBalanceByForceOverStiffness) {
  SimHand hand;
  hand.reset(Vec3f::Zero());
  for (int i = 0; i < 3000; ++i) hand.step(Vec3f::Zero(), Vec3f(0, 0, 0.4f), 1e-3f);
  EXPECT_NEAR(hand.position_mm().z(), 0.4f / hand.params().stiffness_N_per_mm, 1e-3f);
}

TEST(SimDevice, PlaysTheScriptOneTickPerRead) {
  SimDeviceOptions o;
  o.script = make_press_script(Vec3f(0, 0, 10), Vec3f(0, 0, 0), 10, 5);
  o.kinematic = true;
  SimDevice device(o);
  ASSERT_TRUE(device.open());
  DeviceState s;
  device.read(s);
  EXPECT_FLOAT_EQ(s.position_mm.z(), 10.0f);
  device.read(s);
  EXPECT_FLOAT_EQ(s.position_mm.z(), 9.0f);
  for (int i = 0; i < 13; ++i) device.read(s);  // t = 2 .. 14 ms
  EXPECT_FALSE(device.finished());
  device.read(s);  // t = 15 ms: the end
  EXPECT_TRUE(device.finished());
  EXPECT_FLOAT_EQ(s.position_mm.z(), 0.0f);
  EXPECT_TRUE(s.valid && s.fresh);
}

TEST(SimDevice, RefusesAWorldFrameScript) {
  SimDeviceOptions o;
  o.script = make_press_script(Vec3f::Zero(), Vec3f::Ones(), 1, 1);
  o.script.frame = TrajectoryFrame::kWorld;
  SimDevice device(o);
  const Status s = device.open();
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().message().find("device millimetres"), std::string::npos);
}

TEST(CircleScript, StaysOnTheCircle) {
  const Trajectory t = make_circle_script(Vec3f(1, 2, 3), 4.0f, 100, 2);
  EXPECT_DOUBLE_EQ(t.duration_ms(), 200.0);
  for (std::size_t i = 0; i < t.size(); ++i) {
    EXPECT_NEAR((t.points[i] - Vec3f(1, 2, 3)).norm(), 4.0f, 1e-4f);
    EXPECT_FLOAT_EQ(t.points[i].z(), 3.0f);
  }
}

TEST(MouseDevice, PointerAndDepthReachTheServoSideClamped) {
  MouseDevice mouse;
  mouse.set_pointer_mm(10, -20);
  mouse.move_depth_mm(5);
  mouse.move_depth_mm(-2);
  DeviceState s;
  mouse.read(s);
  EXPECT_EQ(s.position_mm, Vec3f(10, -20, 3));
  mouse.set_pointer_mm(1000, 0);  // beyond the 160 mm wide workspace
  mouse.read(s);
  EXPECT_FLOAT_EQ(s.position_mm.x(), DeviceLimits::geomagic_touch().workspace_max_mm.x());
  DeviceCommand c;
  c.force_N = Vec3f(0, 0.5f, 0);
  mouse.write(c);
  EXPECT_EQ(mouse.displayed_force_N(), Vec3f(0, 0.5f, 0));
}

TEST(OpenHapticsDevice, AbsentLibraryIsAClearError) {
  OpenHapticsOptions o;
  o.library = "libHD-not-installed-here.so";
  OpenHapticsDevice device(o);
  const Status s = device.open();
  ASSERT_FALSE(s);
  const std::string m = s.error().message();
  EXPECT_NE(m.find("openhaptics: cannot load libHD-not-installed-here.so"), std::string::npos) << m;
  EXPECT_NE(m.find("udp"), std::string::npos) << m;  // says what to do instead
  device.close();                                    // harmless after a failed open
}

TEST(OpenHapticsDevice, LibraryWithoutTheHdApiIsAClearError) {
  OpenHapticsOptions o;
  o.library = "libm.so.6";  // loads, but has no hdInitDevice
  OpenHapticsDevice device(o);
  const Status s = device.open();
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().message().find("lacks the HD API functions hdInitDevice"), std::string::npos)
      << s.error().message();
}

}  // namespace
}  // namespace tangible
