// The servo loop: the tick pipeline, the safety stage, world handoff, and the real thread.
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <thread>

#include <gtest/gtest.h>

#include "../support/test_support.h"
#include "haptics_fixtures.h"
#include "tangible/collision/pop_through_oracle.h"
#include "tangible/devices/sim_device.h"
#include "tangible/haptics/servo_loop.h"
#include "tangible/haptics/trace_writer.h"

namespace tangible {
namespace {

using test::RecordingDevice;

ServoConfig quiet_config() {
  ServoConfig c;
  c.start_ramp_ms = 0;
  c.contact_ramp_ms = 0;
  c.realtime = false;
  return c;
}

DeviceState at(const Vec3f& p) {
  DeviceState s;
  s.position_mm = p;
  s.valid = true;
  s.fresh = true;
  return s;
}

// Ticks until the HIP is at `p` (from above the sheet), returns the force of the last tick.
Vec3f tick_to(ServoLoop& loop, const Vec3f& p) {
  DeviceCommand out;
  loop.tick(at(Vec3f(p.x(), p.y(), 5.0f)), out);
  loop.tick(at(p), out);
  return out.force_N;
}

TEST(ServoLoop, PressingIntoASheetGivesTheSpringForce) {
  RecordingDevice device;
  ServoLoop loop(device, quiet_config());
  loop.prepare(device.limits());
  loop.publish(
      std::make_unique<ServoWorld>(test::shared_sheet_model(), DeviceMapping::identity(), ForceParams::paper()));
  const Vec3f f = tick_to(loop, Vec3f(1.0f, 2.0f, -1.5f));
  // 0.5 N/mm x 1.5 mm along +z (the face normal), 1 mm per world unit.
  EXPECT_NEAR(f.z(), 0.75f, 1e-4f);
  EXPECT_NEAR(f.head<2>().norm(), 0.0f, 1e-5f);
  const ServoSnapshot s = loop.state().read();
  EXPECT_TRUE(s.contact);
  EXPECT_EQ(s.primitive_kind, PrimitiveKind::kFace);
  EXPECT_NEAR(s.proxy[2], 0.0f, 1e-5f);
  EXPECT_EQ(s.generation, 1u);
  EXPECT_EQ(loop.acknowledged_generation(), 1u);
}

TEST(ServoLoop, MappingScalesDepthAndRotatesTheForceBack) {
  RecordingDevice device;
  ServoLoop loop(device, quiet_config());
  loop.prepare(device.limits());
  // Device x axis = world z axis; 10 mm per world unit.
  DeviceMapping m = DeviceMapping::identity(10.0f);
  m.world_R_device << 0, 0, 1, 0, 1, 0, -1, 0, 0;  // world = R device: device x -> world -z? check below
  ASSERT_TRUE(m.valid());
  loop.publish(std::make_unique<ServoWorld>(test::shared_sheet_model(), m, ForceParams::paper()));
  // A device point 1.5 mm "into" the sheet along the device direction that maps to world -z.
  const Vec3f into_device = m.world_R_device.transpose() * Vec3f(0, 0, -1);
  DeviceCommand out;
  loop.tick(at(5.0f * -into_device), out);
  loop.tick(at(1.5f * into_device), out);
  // Depth 0.15 world units = 1.5 mm at the device: 0.75 N, pushing back against into_device.
  EXPECT_NEAR(out.force_N.norm(), 0.75f, 1e-3f);
  EXPECT_NEAR(out.force_N.dot(-into_device), 0.75f, 1e-3f);
  const ServoSnapshot s = loop.state().read();
  EXPECT_NEAR(s.force_world_N[2], 0.75f, 1e-3f);  // the world force is along the face normal
}

TEST(ServoLoop, ForceIsClampedToTheDeviceMaximum) {
  RecordingDevice device;
  device.limits_.max_force_N = 0.5f;
  ServoLoop loop(device, quiet_config());
  loop.prepare(device.limits());
  loop.publish(
      std::make_unique<ServoWorld>(test::shared_sheet_model(), DeviceMapping::identity(), ForceParams::paper()));
  const Vec3f f = tick_to(loop, Vec3f(0, 0, -3.0f));  // 1.5 N asked
  EXPECT_NEAR(f.norm(), 0.5f, 1e-5f);
  EXPECT_EQ(loop.safety().clamped_forces, 1u);
}

TEST(ServoLoop, StiffnessIsScaledToTheDeviceMaximum) {
  RecordingDevice device;
  device.limits_.max_stiffness_N_per_mm = 0.25f;
  ServoLoop loop(device, quiet_config());
  loop.prepare(device.limits());
  loop.publish(
      std::make_unique<ServoWorld>(test::shared_sheet_model(), DeviceMapping::identity(), ForceParams::paper()));
  EXPECT_NEAR(tick_to(loop, Vec3f(0, 0, -2.0f)).z(), 0.5f, 1e-4f);  // 0.25 N/mm, not 0.5
}

TEST(ServoLoop, NonFinitePositionGivesZeroForceAndIsCounted) {
  RecordingDevice device;
  ServoLoop loop(device, quiet_config());
  loop.prepare(device.limits());
  loop.publish(
      std::make_unique<ServoWorld>(test::shared_sheet_model(), DeviceMapping::identity(), ForceParams::paper()));
  ASSERT_GT(tick_to(loop, Vec3f(0, 0, -1.0f)).norm(), 0.1f);
  DeviceCommand out;
  out.force_N = Vec3f::Ones();
  loop.tick(at(Vec3f(0, std::numeric_limits<float>::quiet_NaN(), -1.0f)), out);
  EXPECT_EQ(out.force_N, Vec3f::Zero());
  EXPECT_EQ(loop.safety().invalid_positions, 1u);
}

TEST(ServoLoop, NoPositionYetGivesZeroForce) {
  RecordingDevice device;
  ServoLoop loop(device, quiet_config());
  loop.prepare(device.limits());
  loop.publish(
      std::make_unique<ServoWorld>(test::shared_sheet_model(), DeviceMapping::identity(), ForceParams::paper()));
  DeviceState never;  // valid = false: the device has not reported yet (a position of 0 means nothing)
  never.position_mm = Vec3f(0, 0, -1.0f);
  DeviceCommand out;
  loop.tick(never, out);
  EXPECT_EQ(out.force_N, Vec3f::Zero());
  EXPECT_FALSE(loop.state().read().contact);
}

TEST(ServoLoop, StartRampRisesLinearly) {
  RecordingDevice device;
  ServoConfig c = quiet_config();
  c.start_ramp_ms = 10;
  ServoLoop loop(device, c);
  loop.prepare(device.limits());
  loop.publish(
      std::make_unique<ServoWorld>(test::shared_sheet_model(), DeviceMapping::identity(), ForceParams::paper()));
  DeviceCommand out;
  loop.tick(at(Vec3f(0, 0, 5)), out);
  std::vector<float> f;
  for (int i = 0; i < 12; ++i) {
    loop.tick(at(Vec3f(0, 0, -1.0f)), out);
    f.push_back(out.force_N.z());
  }
  // Tick k (from 1) of the loop: factor min(1, k / 10); the press starts at tick 2.
  for (int i = 0; i < 12; ++i)
    EXPECT_NEAR(f[static_cast<std::size_t>(i)], 0.5f * std::min(1.0f, static_cast<float>(i + 2) / 10.0f), 1e-5f) << i;
}

TEST(ServoLoop, ContactRampRestartsAtEachContact) {
  RecordingDevice device;
  ServoConfig c = quiet_config();
  c.contact_ramp_ms = 4;
  ServoLoop loop(device, c);
  loop.prepare(device.limits());
  loop.publish(
      std::make_unique<ServoWorld>(test::shared_sheet_model(), DeviceMapping::identity(), ForceParams::paper()));
  DeviceCommand out;
  for (int round = 0; round < 2; ++round) {
    loop.tick(at(Vec3f(0, 0, 5)), out);
    EXPECT_EQ(out.force_N, Vec3f::Zero());
    for (int k = 1; k <= 6; ++k) {
      loop.tick(at(Vec3f(0, 0, -2.0f)), out);
      EXPECT_NEAR(out.force_N.z(), 1.0f * std::min(1.0f, static_cast<float>(k) / 4.0f), 1e-5f) << round << " " << k;
    }
  }
}

TEST(ServoLoop, SimulatedHandIsHeldOnTheSurface) {
  // The hand aims 5 mm below the sheet; the rendered spring stops it where the two springs
  // balance: k_hand (target - z) = k_surface z  =>  z = -5 k_hand / (k_hand + k_surface).
  SimDeviceOptions o;
  o.script = make_press_script(Vec3f(0, 0, 10), Vec3f(0, 0, -5), 300, 1200);
  SimDevice device(o);
  ASSERT_TRUE(device.open());
  ServoLoop loop(device, quiet_config());
  loop.prepare(device.limits());
  loop.publish(
      std::make_unique<ServoWorld>(test::shared_sheet_model(), DeviceMapping::identity(), ForceParams::paper()));
  DeviceState in;
  DeviceCommand out;
  while (!device.finished()) {
    device.read(in);
    loop.tick(in, out);
    device.write(out);
  }
  const float k_hand = o.hand.stiffness_N_per_mm, k_surface = ForceParams::paper().stiffness_N_per_mm;
  const float expected = -5.0f * k_hand / (k_hand + k_surface);
  EXPECT_NEAR(device.hand().position_mm().z(), expected, 0.05f);
  EXPECT_NEAR(device.last_force_N().z(), -k_surface * expected, 0.03f);
  EXPECT_TRUE(loop.state().read().contact);

  // Without force the same hand goes through to the target.
  SimDevice free_device(o);
  ASSERT_TRUE(free_device.open());
  while (!free_device.finished()) {
    free_device.read(in);
    free_device.write(DeviceCommand{});
  }
  EXPECT_NEAR(free_device.hand().position_mm().z(), -5.0f, 0.05f);
}

TEST(ServoLoop, NewWorldIsTakenAndTheOldOneFreedOnlyAfterAcknowledgement) {
  RecordingDevice device;
  ServoLoop loop(device, quiet_config());
  loop.prepare(device.limits());
  auto first_model = test::shared_sheet_model(4, 50.0f, 0.0f);
  auto second_model = test::shared_sheet_model(4, 50.0f, -1.0f);
  std::weak_ptr<const HapticModel> first_alive = first_model;
  EXPECT_EQ(loop.publish(
                std::make_unique<ServoWorld>(std::move(first_model), DeviceMapping::identity(), ForceParams::paper())),
            1u);
  DeviceCommand out;
  loop.tick(at(Vec3f(0, 0, 5)), out);
  EXPECT_EQ(loop.acknowledged_generation(), 1u);
  EXPECT_EQ(loop.publish(
                std::make_unique<ServoWorld>(std::move(second_model), DeviceMapping::identity(), ForceParams::paper())),
            2u);
  EXPECT_FALSE(first_alive.expired());  // not yet taken: the loop still reads the first
  loop.tick(at(Vec3f(0, 0, -0.5f)), out);
  EXPECT_EQ(loop.acknowledged_generation(), 2u);
  EXPECT_EQ(out.force_N, Vec3f::Zero());  // z = -0.5 is above the second sheet (z = -1)
  EXPECT_FALSE(first_alive.expired());    // retired, waiting for the owner
  loop.collect_retired();
  EXPECT_TRUE(first_alive.expired());
}

TEST(ServoLoop, WorldPublishedTwiceBeforeATickDropsTheUntakenOne) {
  RecordingDevice device;
  ServoLoop loop(device, quiet_config());
  loop.prepare(device.limits());
  auto a = test::shared_sheet_model(2, 10.0f, 0.0f);
  std::weak_ptr<const HapticModel> a_alive = a;
  loop.publish(std::make_unique<ServoWorld>(std::move(a), DeviceMapping::identity(), ForceParams::paper()));
  loop.publish(std::make_unique<ServoWorld>(test::shared_sheet_model(2, 10.0f, 1.0f), DeviceMapping::identity(),
                                            ForceParams::paper()));
  EXPECT_TRUE(a_alive.expired());
  DeviceCommand out;
  loop.tick(at(Vec3f(0, 0, 5)), out);
  EXPECT_EQ(loop.acknowledged_generation(), 2u);
}

TEST(ServoLoop, TraceSamplesMatchTheTicks) {
  RecordingDevice device;
  ServoConfig c = quiet_config();
  c.trace_capacity = 64;
  ServoLoop loop(device, c);
  loop.prepare(device.limits());
  loop.publish(
      std::make_unique<ServoWorld>(test::shared_sheet_model(), DeviceMapping::identity(), ForceParams::paper()));
  DeviceCommand out;
  for (int i = 0; i < 100; ++i) loop.tick(at(Vec3f(0, 0, i % 2 == 0 ? 1.0f : -1.0f)), out);
  EXPECT_EQ(loop.lost_trace_samples(), 100u - 64u);
  std::vector<TraceSample> samples(128);
  ASSERT_EQ(loop.trace()->pop(std::span<TraceSample>(samples)), 64u);
  EXPECT_EQ(samples[0].row.tick, 0u);
  EXPECT_EQ(samples[1].row.contact, true);
  EXPECT_EQ(samples[1].row.primitive_kind, PrimitiveKind::kFace);
  EXPECT_FLOAT_EQ(samples[1].row.hip[2], -1.0f);
  EXPECT_DOUBLE_EQ(samples[3].row.t_ms, 3.0);
  EXPECT_EQ(loop.contact_ticks(), 50u);
}

// The real thread at 1 kHz for a short while: rate, trace drained with nothing lost, and on
// stop the order zero force -> join -> close.
TEST(ServoLoop, RealThreadRunsAtOneKilohertzAndStopsSafely) {
  RecordingDevice device;
  device.script = {Vec3f(0, 0, 1.0f), Vec3f(0, 0, 0.5f), Vec3f(0, 0, -1.0f)};  // then held 1 mm in
  ServoConfig c;
  c.start_ramp_ms = 20;
  ServoLoop loop(device, c);
  auto model = test::shared_sheet_model();
  loop.publish(std::make_unique<ServoWorld>(model, DeviceMapping::identity(), ForceParams::paper()));
  ASSERT_TRUE(loop.start());
  const PopThroughOracle oracle(model->mesh);
  TraceWriterOptions to;
  to.oracle = &oracle;
  TraceWriter writer(*loop.trace(), to);
  writer.start();
  std::this_thread::sleep_for(std::chrono::milliseconds(600));
  EXPECT_TRUE(loop.running());
  loop.stop();
  ASSERT_TRUE(writer.finish());
  const std::vector<std::string> expected{"open", "write force", "write zero", "close"};
  EXPECT_EQ(device.events, expected);
  EXPECT_EQ(device.last_force, Vec3f::Zero());
  EXPECT_NEAR(loop.measured_rate_hz(), 1000.0, 50.0);  // deadlines are skipped only after a whole-period stall
  EXPECT_GT(loop.ticks(), 500u);
  EXPECT_EQ(loop.lost_trace_samples(), 0u);
  EXPECT_EQ(writer.summary().samples, loop.ticks());
  EXPECT_EQ(writer.summary().contact_ticks, loop.contact_ticks());
  EXPECT_EQ(writer.summary().pop_throughs, 0u);
  EXPECT_EQ(loop.timing().cost_ns.count(), loop.ticks());
  EXPECT_TRUE(loop.scheduling().started);
}

// The real thread warms the detector in its spin before each deadline (ServoConfig::
// warm_detector) once it has two positions, and not when told not to; the ticks are the same
// either way (warm() leaves the detector as it was: HybridDetector.WarmingLeavesEveryTickAsItWas).
TEST(ServoLoop, TheRealThreadWarmsTheDetectorInItsSpin) {
  for (const bool warm : {true, false}) {
    RecordingDevice device;
    for (int k = 0; k <= 400; ++k)  // in through the sheet, then a slide 1 mm under it
      device.script.push_back(k < 20 ? Vec3f(0, 0, 1.0f - 0.1f * static_cast<float>(k))
                                     : Vec3f(0.002f * static_cast<float>(k - 20), 0, -1.0f));
    ServoConfig c = quiet_config();
    c.warm_detector = warm;
    ServoLoop loop(device, c);
    loop.publish(
        std::make_unique<ServoWorld>(test::shared_sheet_model(), DeviceMapping::identity(), ForceParams::paper()));
    ASSERT_TRUE(loop.start());
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    loop.stop();
    const std::uint64_t warmed = loop.timing().warm_ns.count();
    std::printf("[ servo ] warm %s: %llu ticks, %llu warm-ups, %llu skipped, %llu past the deadline, %llu in contact\n",
                warm ? "on" : "off", static_cast<unsigned long long>(loop.ticks()),
                static_cast<unsigned long long>(warmed), static_cast<unsigned long long>(loop.timing().warm_skips),
                static_cast<unsigned long long>(loop.timing().warm_overruns),
                static_cast<unsigned long long>(loop.contact_ticks()));
    EXPECT_GT(loop.ticks(), 150u);
    EXPECT_GT(loop.contact_ticks(), 100u);
    if (warm) {
      EXPECT_GT(warmed, loop.ticks() / 10);  // skipped only where the sleep overshot or left too little time
      EXPECT_LT(warmed, loop.ticks());       // never before the first two positions
      EXPECT_LE(warmed + loop.timing().warm_skips, loop.ticks());
    } else {
      EXPECT_EQ(warmed, 0u);
      EXPECT_EQ(loop.timing().warm_skips, 0u);
    }
  }
}

TEST(ServoLoop, WorldSwapWhileRunningIsAcknowledged) {
  RecordingDevice device;
  device.next = at(Vec3f(0, 0, 2.0f));
  ServoLoop loop(device, quiet_config());
  auto a = test::shared_sheet_model(4, 50.0f, 0.0f);
  std::weak_ptr<const HapticModel> a_alive = a;
  loop.publish(std::make_unique<ServoWorld>(std::move(a), DeviceMapping::identity(), ForceParams::paper()));
  ASSERT_TRUE(loop.start());
  ASSERT_TRUE(loop.wait_acknowledged(1, std::chrono::milliseconds(500)));
  const std::uint64_t g = loop.publish(std::make_unique<ServoWorld>(test::shared_sheet_model(4, 50.0f, 3.0f),
                                                                    DeviceMapping::identity(), ForceParams::paper()));
  ASSERT_TRUE(loop.wait_acknowledged(g, std::chrono::milliseconds(500)));
  EXPECT_TRUE(a_alive.expired());  // freed by wait_acknowledged, on this thread
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  // z = 2 is under the new sheet (z = 3), but the cursor never crossed it: no contact (the new
  // world's detector starts where the device is, it does not walk from the old proxy).
  EXPECT_FALSE(loop.state().read().contact);
  EXPECT_EQ(loop.state().read().generation, g);
  loop.stop();
}

TEST(TraceWriter, WritesTheTraceFileAtomically) {
  test::TempDir dir;
  RecordingDevice device;
  ServoLoop loop(device, quiet_config());
  loop.prepare(device.limits());
  loop.publish(
      std::make_unique<ServoWorld>(test::shared_sheet_model(), DeviceMapping::identity(), ForceParams::paper()));
  TraceWriterOptions to;
  to.path = dir.file("TRACE.csv");
  TraceWriter writer(*loop.trace(), to);
  writer.start();
  DeviceCommand out;
  for (int i = 0; i < 300; ++i) loop.tick(at(Vec3f(0.1f * static_cast<float>(i % 10), 0, i < 150 ? 1.0f : -1.0f)), out);
  ASSERT_TRUE(writer.finish());
  Expected<std::vector<TraceRow>> rows = read_trace_csv(to.path);
  ASSERT_TRUE(rows) << rows.error().message();
  ASSERT_EQ(rows->size(), 300u);
  EXPECT_EQ((*rows)[299].tick, 299u);
  EXPECT_FALSE((*rows)[100].contact);
  EXPECT_TRUE((*rows)[200].contact);
  EXPECT_NEAR((*rows)[200].force[2], 0.5f, 1e-5f);
  EXPECT_EQ(writer.summary().contact_ticks, 150u);
  EXPECT_FALSE(std::filesystem::exists(to.path + ".tmp-" + std::to_string(getpid())));
}

TEST(TraceWriter, UnwritablePathIsAnErrorAndNothingIsLost) {
  RecordingDevice device;
  ServoLoop loop(device, quiet_config());
  loop.prepare(device.limits());
  TraceWriterOptions to;
  to.path = "/nonexistent-dir/TRACE.csv";
  TraceWriter writer(*loop.trace(), to);
  writer.start();
  DeviceCommand out;
  for (int i = 0; i < 50; ++i) loop.tick(at(Vec3f::Zero()), out);
  const Status s = writer.finish();
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().message().find("/nonexistent-dir/TRACE.csv"), std::string::npos);
  EXPECT_EQ(writer.summary().samples, 50u);
}

}  // namespace
}  // namespace tangible
