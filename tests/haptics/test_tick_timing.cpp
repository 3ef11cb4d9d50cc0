// Tick timing histograms against sorted brute force, and the lateness counts.
#include <algorithm>
#include <cstdio>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "tangible/haptics/device_mapping.h"
#include "tangible/haptics/tick_timing.h"

namespace tangible {
namespace {

TEST(LatencyHistogram, QuantilesWithinBucketErrorOfSortedValues) {
  std::mt19937_64 rng(5);
  std::lognormal_distribution<double> dist(9.0, 1.2);  // around 8 us, long tail
  std::vector<std::uint64_t> values;
  LatencyHistogram h;
  for (int i = 0; i < 100000; ++i) {
    const auto v = static_cast<std::uint64_t>(dist(rng));
    values.push_back(v);
    h.record(v);
  }
  std::sort(values.begin(), values.end());
  for (double q : {0.5, 0.9, 0.99, 0.999}) {
    const auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(values.size()))) - 1;
    const double exact = static_cast<double>(values[rank]);
    const double got = static_cast<double>(h.quantile(q));
    EXPECT_GE(got, exact) << q;
    EXPECT_LE(got, exact * (1.0 + 1.0 / 32) + 1) << q;
  }
  EXPECT_EQ(h.max(), values.back());
  EXPECT_EQ(h.count(), values.size());
  EXPECT_EQ(h.quantile(1.0), values.back());
}

TEST(LatencyHistogram, BucketsCoverEveryValueOnce) {
  for (std::uint64_t v : {0ull, 1ull, 63ull, 64ull, 65ull, 127ull, 128ull, 1000ull, 123456789ull, ~0ull}) {
    const std::size_t i = LatencyHistogram::index(v);
    ASSERT_LT(i, LatencyHistogram::kBuckets);
    EXPECT_GE(LatencyHistogram::upper_bound(i), v);
    if (i > 0) {
      EXPECT_LT(LatencyHistogram::upper_bound(i - 1), v);
    }
  }
}

TEST(TickTiming, CountsLateTicksAtBothThresholds) {
  TickTiming t;
  t.record(1000, 50'000);
  t.record(1000, 100'000);  // exactly 100 us: not more than
  t.record(1000, 100'001);
  t.record(1000, 2'000'000);
  EXPECT_EQ(t.late_100us, 2u);
  EXPECT_EQ(t.late_1ms, 1u);
  EXPECT_EQ(t.lateness_ns.max(), 2'000'000u);
}

TEST(DeviceMapping, PositionsRoundTripAndForcesOnlyRotate) {
  DeviceMapping m;
  m.mm_per_world_unit = 40.0f;
  m.world_R_device = Eigen::AngleAxisf(0.7f, Vec3f(1, 2, 3).normalized()).toRotationMatrix();
  m.world_t_device = Vec3f(0.5f, -2.0f, 3.0f);
  ASSERT_TRUE(m.valid());
  const Vec3f p_mm(12.0f, -30.0f, 5.0f);
  const Vec3f w = m.world_from_device(p_mm);
  EXPECT_TRUE(m.device_from_world(w).isApprox(p_mm, 1e-5f));
  // 40 mm at the device is one world unit.
  EXPECT_NEAR((m.world_from_device(Vec3f(40, 0, 0)) - m.world_from_device(Vec3f::Zero())).norm(), 1.0f, 1e-5f);
  const Vec3f f(0.0f, 0.0f, 2.0f);
  EXPECT_NEAR(m.device_force_from_world(f).norm(), 2.0f, 1e-5f);
  EXPECT_TRUE(m.world_force_from_device(m.device_force_from_world(f)).isApprox(f, 1e-5f));
}

TEST(DeviceMapping, RejectsNonSimilarities) {
  DeviceMapping m;
  EXPECT_TRUE(m.valid());
  m.world_R_device(0, 0) = 2.0f;
  EXPECT_FALSE(m.valid());
  m = DeviceMapping::identity(0.0f);
  EXPECT_FALSE(m.valid());
  m = DeviceMapping{};
  m.world_R_device = -Eigen::Matrix3f::Identity();  // a reflection
  EXPECT_FALSE(m.valid());
}

// The warm-up gate: nothing fits a tick that is due; a warm-up of 80 us (that fitted) holds back
// the next one where 50 us are left, until its guess has decayed by an eighth a tick below 50 us
// (4 ticks); one that fits after a shorter warm-up still keeps the longer recent cost in mind.
TEST(WarmGate, HoldsAWarmUpBackWhereRecentOnesWouldOverrun) {
  WarmGate gate;
  EXPECT_TRUE(gate.fits(1000));
  EXPECT_FALSE(gate.fits(0));
  gate.reset();
  gate.ran(80'000, 100'000);
  int held = 0;
  while (!gate.fits(50'000) && held < 100) ++held;
  EXPECT_EQ(held, 4);        // 70 -> 61.25 -> 53.6 -> 46.9 us
  gate.ran(10'000, 50'000);  // the guess is the larger of the decayed one and this
  EXPECT_FALSE(gate.fits(40'000));
  EXPECT_TRUE(gate.fits(45'000));
}

// Warm-ups that each run past their deadline (80 us where 50 are left, every time): the holds
// double after each overrun up to 64 ticks, so over 1000 ticks a few dozen overrun, not the
// one in five the decaying guess alone would let through; and one that fits ends the back-off.
TEST(WarmGate, BacksOffWhileWarmUpsKeepOverrunning) {
  WarmGate gate;
  int overruns = 0;
  for (int tick = 0; tick < 1000; ++tick)
    if (gate.fits(50'000)) {
      gate.ran(80'000, 50'000);
      ++overruns;
    }
  std::printf("[ timing ] %d of 1000 warm-ups let through, each past its deadline\n", overruns);
  EXPECT_GE(overruns, 5);   // it keeps trying
  EXPECT_LE(overruns, 25);  // 1000 / 64 once the hold is at its longest, plus the first doublings
  gate.reset();
  gate.ran(80'000, 50'000);  // overran: held one tick
  EXPECT_FALSE(gate.fits(1'000'000));
  EXPECT_TRUE(gate.fits(1'000'000));
  gate.ran(10'000, 1'000'000);  // fitted: no hold after it
  EXPECT_TRUE(gate.fits(1'000'000));
}

}  // namespace
}  // namespace tangible
