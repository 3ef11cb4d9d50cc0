// Replay: the simulated 1 kHz clock over a trajectory, the trace it writes, the counts it
// reports, against what the geometry says.
#include <gtest/gtest.h>

#include "../support/test_support.h"
#include "haptics_fixtures.h"
#include "tangible/haptics/replay.h"

namespace tangible {
namespace {

// Down through the sheet z = 0 at `speed` per ms from z = 2, to z = -depth, then back up.
Trajectory dive(double speed, double depth) {
  Trajectory t;
  t.t_ms = {0.0, (2.0 + depth) / speed, 2.0 * (2.0 + depth) / speed};
  t.points = {Vec3f(0.3f, 0.2f, 2.0f), Vec3f(0.3f, 0.2f, static_cast<float>(-depth)), Vec3f(0.3f, 0.2f, 2.0f)};
  return t;
}

TEST(Replay, CountsTicksAndContactsOfADive) {
  const HapticModel model = test::make_sheet_model(8, 5.0f, 0.0f);
  // 0.1 per ms from z = 2 to -1 and back: 61 ticks; the HIP is below z = 0 at ticks 21..39 (on
  // the surface is not in it: the god-object's path to it enters no face).
  Expected<ReplayResult> r = replay_trajectory(model, dive(0.1f, 1.0f), ReplayOptions{});
  ASSERT_TRUE(r) << r.error().message();
  EXPECT_EQ(r->ticks, 61u);
  std::uint64_t below = 0;
  for (int k = 0; k < 61; ++k) {
    const double z = k <= 30 ? 2.0 - 0.1 * k : -1.0 + 0.1 * (k - 30);
    if (z < -1e-6) ++below;
  }
  EXPECT_EQ(r->contact_ticks, below);
  EXPECT_EQ(r->pop_throughs, 0u);
  EXPECT_NEAR(r->max_step, 0.1, 1e-5);
  EXPECT_GT(r->query_ns.max, 0u);
  EXPECT_LE(r->query_ns.p50, r->query_ns.p99);
}

TEST(Replay, FastStrikeAtTheTouchsMaximumSpeedDoesNotPopThrough) {
  const HapticModel model = test::make_sheet_model(16, 50.0f, 0.0f);
  // 2.5 mm per tick (1 world unit = 1 mm here), 10 mm deep.
  Expected<ReplayResult> r = replay_trajectory(model, dive(2.5f, 10.0f), ReplayOptions{});
  ASSERT_TRUE(r);
  EXPECT_EQ(r->pop_throughs, 0u);
  EXPECT_GT(r->contact_ticks, 6u);
}

TEST(Replay, WritesOneTraceRowPerTick) {
  test::TempDir dir;
  const HapticModel model = test::make_sheet_model(8, 5.0f, 0.0f);
  ReplayOptions o;
  o.trace_path = dir.file("TRACE.csv");
  Expected<ReplayResult> r = replay_trajectory(model, dive(0.1f, 1.0f), o);
  ASSERT_TRUE(r);
  Expected<std::vector<TraceRow>> rows = read_trace_csv(o.trace_path);
  ASSERT_TRUE(rows) << rows.error().message();
  ASSERT_EQ(rows->size(), r->ticks);
  const TraceRow& deepest = (*rows)[30];
  EXPECT_DOUBLE_EQ(deepest.t_ms, 30.0);
  EXPECT_NEAR(deepest.hip[2], -1.0f, 1e-5f);
  EXPECT_TRUE(deepest.contact);
  EXPECT_EQ(deepest.primitive_kind, PrimitiveKind::kFace);
  // The god-object stops 1e-3 of a median edge (1.25 here) in front of the sheet.
  EXPECT_NEAR(deepest.proxy[2], 0.00125f, 1e-6f);
  EXPECT_NEAR(deepest.force[2], 0.5f * 1.00125f, 1e-4f);  // 0.5 N/mm x (1 mm + the offset)
  EXPECT_FALSE((*rows)[0].contact);
  EXPECT_EQ((*rows)[0].primitive_kind, PrimitiveKind::kNone);
  EXPECT_EQ((*rows)[0].primitive_id, kInvalidId);
}

TEST(Replay, RefusesADeviceFrameTrajectory) {
  const HapticModel model = test::make_sheet_model(2, 1.0f, 0.0f);
  Trajectory t = dive(0.1f, 1.0f);
  t.frame = TrajectoryFrame::kDevice;
  Expected<ReplayResult> r = replay_trajectory(model, t, ReplayOptions{});
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message().find("t_ms,x,y,z"), std::string::npos);
}

// The real reconstruction: strikes along the vertex normal at 20 random vertices, from 3
// median edges out to 2 in, at 1 and 4 median edges per tick (and a jump of one tick from
// each strike to the next); the oracle judges every tick.
TEST(Replay, RealMeshStrikesDoNotPopThrough) {
  TANGIBLE_REQUIRE_SHARED("monstree/surface-L3-clean.ply");
#if defined(__SANITIZE_THREAD__)
  GTEST_SKIP() << "single-threaded test on a 412k-face mesh: too slow under TSan, run in Release";
#endif
  Expected<HapticModel> model =
      load_haptic_model((test::shared_data() / "monstree/surface-L3-clean.ply").string(), PrepOptions{});
  ASSERT_TRUE(model) << model.error().message();
  const HapticMesh& mesh = model->mesh;
  const float edge = mesh.median_edge_length();
  for (float speed_edges : {1.0f, 4.0f}) {
    Trajectory t;
    double ms = 0;
    std::uint64_t state = 12345;
    for (int strike = 0; strike < 20; ++strike) {
      state = state * 6364136223846793005ull + 1442695040888963407ull;
      const auto v = static_cast<VertexId>((state >> 33) % mesh.vertex_count());
      const Vec3f p = mesh.position(v), n = mesh.vertex_normal(v);
      const double travel_ms = 5.0 / speed_edges;
      t.t_ms.insert(t.t_ms.end(), {ms, ms + travel_ms, ms + travel_ms + 5, ms + 2 * travel_ms + 5});
      t.points.insert(t.points.end(), {p + 3 * edge * n, p - 2 * edge * n, p - 2 * edge * n, p + 3 * edge * n});
      ms += 2 * travel_ms + 6;
    }
    Expected<ReplayResult> r = replay_trajectory(*model, t, ReplayOptions{});
    ASSERT_TRUE(r);
    EXPECT_EQ(r->pop_throughs, 0u) << "speed " << speed_edges << " edges/tick, first at tick "
                                   << r->first_pop_through_tick;
    EXPECT_GT(r->contact_ticks, 20u * 5u) << speed_edges;
  }
}

}  // namespace
}  // namespace tangible
