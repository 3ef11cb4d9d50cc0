// Proof that the steady-state servo tick allocates nothing, with the tests' counting
// operator new and delete (support/counting_allocator.h).
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <new>
#include <thread>

#include <gtest/gtest.h>

#include "../support/counting_allocator.h"
#include "haptics_fixtures.h"
#include "tangible/devices/sim_device.h"
#include "tangible/devices/udp_device.h"
#include "tangible/haptics/servo_loop.h"

namespace tangible {
namespace {

// Down onto the sphere's top, then circles over it, pressed 0.2 mm in: entering, tracking
// across faces, edges and vertices, leaving and re-entering.
Trajectory sphere_script() {
  Trajectory t;
  t.frame = TrajectoryFrame::kDevice;
  for (int i = 0; i <= 6000; ++i) {
    const double ms = i;
    const float a = static_cast<float>(ms * 2e-3 * 3.14159265);
    const float r = 0.5f;
    const float lift = (i / 1500) % 2 == 0 ? 0.0f : 0.6f;  // off the surface every other 1.5 s
    const float z = std::sqrt(1.0f - r * r) - 0.2f + lift;
    t.t_ms.push_back(ms);
    t.points.emplace_back(r * std::cos(a), r * std::sin(a),
                          i < 100 ? 1.5f - (1.5f - z) * static_cast<float>(i) / 100.0f : z);
  }
  return t;
}

TEST(ServoAllocation, SteadyStateTickAllocatesNothing) {
  SimDeviceOptions o;
  o.script = sphere_script();
  o.kinematic = true;
  SimDevice device(o);
  ASSERT_TRUE(device.open());
  ServoConfig c;
  c.trace_capacity = 1024;  // overflows: the lost-sample path is exercised too
  ServoLoop loop(device, c);
  loop.prepare(device.limits());
  loop.publish(
      std::make_unique<ServoWorld>(test::shared_sphere_model(4), DeviceMapping::identity(), ForceParams::smooth()));
  DeviceState in;
  DeviceCommand out;
  for (int i = 0; i < 50; ++i) {  // warm-up: the world is adopted on the first tick
    device.read(in);
    loop.tick(in, out);
    device.write(out);
  }
  test::CountAllocations counting;
  for (int i = 0; i < 5000; ++i) {
    device.read(in);
    loop.tick(in, out);
    device.write(out);
  }
  const test::AllocationCounts counted = counting.stop();
  EXPECT_EQ(counted.news, 0u);
  EXPECT_EQ(counted.deletes, 0u);
  EXPECT_GT(loop.contact_ticks(), 2000u);  // the ticks did real work
  EXPECT_GT(loop.lost_trace_samples(), 0u);
}

TEST(ServoAllocation, UdpTickAllocatesNothing) {
  UdpDeviceOptions uo;
  uo.port = 0;
  UdpDevice device(uo);
  ASSERT_TRUE(device.open());
  Expected<UdpDeviceEndpoint> peer = UdpDeviceEndpoint::connect("127.0.0.1", device.port());
  ASSERT_TRUE(peer);
  ServoLoop loop(device);
  loop.prepare(device.limits());
  loop.publish(
      std::make_unique<ServoWorld>(test::shared_sheet_model(), DeviceMapping::identity(), ForceParams::paper()));
  DeviceState in;
  DeviceCommand out;
  std::uint64_t forces = 0;
  const auto one = [&](int i) {
    if (i % 10 != 3) peer->send_state(Vec3f(0, 0, i < 20 ? 1.0f : -1.0f), 0);  // every 10th lost
    device.read(in);
    loop.tick(in, out);
    device.write(out);
    if (peer->receive_force().norm() > 0) ++forces;
  };
  for (int i = 0; i < 50; ++i) one(i);
  test::CountAllocations counting;
  for (int i = 50; i < 3050; ++i) one(i);
  const test::AllocationCounts counted = counting.stop();
  EXPECT_EQ(counted.news, 0u);
  EXPECT_EQ(counted.deletes, 0u);
  EXPECT_GT(forces, 2500u);
}

// The real servo thread: every allocation in the process is counted for 300 ms while this
// thread only sleeps.
TEST(ServoAllocation, ServoThreadAllocatesNothing) {
  SimDeviceOptions o;
  o.script = sphere_script();
  SimDevice device(o);
  ServoLoop loop(device);
  loop.publish(
      std::make_unique<ServoWorld>(test::shared_sphere_model(4), DeviceMapping::identity(), ForceParams::smooth()));
  ASSERT_TRUE(loop.start());
  ASSERT_TRUE(loop.wait_acknowledged(1, std::chrono::milliseconds(500)));
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  const std::uint64_t ticks_before = loop.ticks();
  test::CountAllocations counting(test::CountAllocations::Scope::kAllThreads);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const test::AllocationCounts counted = counting.stop();
  const std::uint64_t ticks = loop.ticks() - ticks_before;
  loop.stop();
  EXPECT_EQ(counted.news, 0u);
  EXPECT_EQ(counted.deletes, 0u);
  EXPECT_GT(ticks, 250u);
}

}  // namespace
}  // namespace tangible
