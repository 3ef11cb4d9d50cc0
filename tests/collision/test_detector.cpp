// The hybrid detector (Fig. 5) with its pop-through guard: first contact, tracking, release,
// the Fig. 7 case, thin walls, ridges, creases, holes and fast motion, judged by the oracle.
#include "tangible/collision/hybrid_detector.h"

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <random>

#include <gtest/gtest.h>

#include "../support/counting_allocator.h"
#include "collision_fixtures.h"
#include "tangible/mesh/generate.h"

namespace tangible {
namespace {

struct Scene {
  explicit Scene(const TriangleMesh& raw, std::uint32_t faces_per_cell = 8)
      : model(test::make_model(raw, faces_per_cell)), oracle(model.mesh) {}
  HapticModel model;
  PopThroughOracle oracle;
  DetectorOptions options(bool guard) const {
    DetectorOptions o;
    o.guard = guard;
    return o;
  }
  test::RunStats run(const std::vector<Vec3f>& hips, bool guard = true) {
    HybridDetector d(model.mesh, model.grid, options(guard));
    return test::run_and_judge(d, oracle, hips);
  }
};

std::vector<Vec3f> line(const Vec3f& from, const Vec3f& to, int steps) {
  std::vector<Vec3f> out;
  for (int i = 0; i <= steps; ++i)
    out.push_back(from + (to - from) * (static_cast<float>(i) / static_cast<float>(steps)));
  return out;
}

void append(std::vector<Vec3f>& a, const std::vector<Vec3f>& b) { a.insert(a.end(), b.begin() + 1, b.end()); }

TEST(HybridDetector, FreeSpaceStaysFree) {
  Scene s(test::make_sheet(4, 0, 0, 1, 0));
  HybridDetector d(s.model.mesh, s.model.grid);
  d.reset(Vec3f(0.2f, 0.2f, 0.3f));
  for (const Vec3f& p : line(Vec3f(0.2f, 0.2f, 0.3f), Vec3f(0.8f, 0.7f, 0.01f), 20)) {
    const ContactReport r = d.detect(p);
    EXPECT_FALSE(r.contact);
    EXPECT_EQ(r.path, DetectPath::kFree);
    EXPECT_EQ(r.proxy, p);
    EXPECT_EQ(r.primitive.kind, PrimitiveKind::kNone);
  }
}

TEST(HybridDetector, EntersThroughTheFrontFaceAndTracks) {
  Scene s(test::make_sheet(4, 0, 0, 1, 0));
  HybridDetector d(s.model.mesh, s.model.grid);
  d.reset(Vec3f(0.3f, 0.4f, 0.1f));
  ContactReport r = d.detect(Vec3f(0.3f, 0.4f, -0.05f));
  EXPECT_TRUE(r.contact);
  EXPECT_EQ(r.path, DetectPath::kEntered);
  EXPECT_EQ(r.primitive.kind, PrimitiveKind::kFace);
  EXPECT_NEAR(r.depth, 0.05f, 1e-6f);
  EXPECT_LT((r.proxy - Vec3f(0.3f, 0.4f, 0)).norm(), 1e-6f);
  EXPECT_NEAR(r.normal.z(), 1.0f, 1e-6f);
  EXPECT_GE(r.cells_visited, 1u);
  EXPECT_GE(r.faces_tested, 1u);
  EXPECT_GE(r.iterations, 1u);
  r = d.detect(Vec3f(0.6f, 0.45f, -0.07f));
  EXPECT_TRUE(r.contact);
  EXPECT_EQ(r.path, DetectPath::kTracked);
  EXPECT_EQ(r.cells_visited, 0u);
  EXPECT_LT((r.proxy - Vec3f(0.6f, 0.45f, 0)).norm(), 1e-6f);
}

TEST(HybridDetector, LeavingTheSurfaceEndsContact) {
  Scene s(test::make_sheet(4, 0, 0, 1, 0));
  HybridDetector d(s.model.mesh, s.model.grid);
  d.reset(Vec3f(0.3f, 0.4f, 0.1f));
  ASSERT_TRUE(d.detect(Vec3f(0.3f, 0.4f, -0.05f)).contact);
  const ContactReport r = d.detect(Vec3f(0.35f, 0.4f, 0.02f));
  EXPECT_FALSE(r.contact);
  EXPECT_EQ(r.path, DetectPath::kReleased);
  EXPECT_EQ(r.proxy, Vec3f(0.35f, 0.4f, 0.02f));
  EXPECT_FALSE(d.in_contact());
  EXPECT_FALSE(d.detect(Vec3f(0.36f, 0.4f, 0.2f)).contact);
}

// Fig. 7: the segment intersects the mesh but neither end is inside.
TEST(HybridDetector, Fig7CrossingAnOpenSheetFromItsBackIsNoCollision) {
  TriangleMesh two = test::make_sheet(4, 0, 0, 1, 0);
  const TriangleMesh far =
      test::make_sheet(1, 3, 0, 1, 1);  // only widens the box, so the paper's HIP-in-box test passes
  for (const std::uint32_t f : far.faces) two.faces.push_back(f + two.vertex_count());
  two.positions.insert(two.positions.end(), far.positions.begin(), far.positions.end());
  Scene s(two);
  for (const bool guard : {true, false}) {
    HybridDetector d(s.model.mesh, s.model.grid, s.options(guard));
    d.reset(Vec3f(0.3f, 0.4f, -0.1f));
    const ContactReport r = d.detect(Vec3f(0.32f, 0.41f, 0.1f));
    EXPECT_FALSE(r.contact) << "guard " << guard;
    EXPECT_GE(r.faces_tested, 1u);
    EXPECT_FALSE(s.oracle.is_pop_through(Vec3f(0.3f, 0.4f, -0.1f), Vec3f(0.32f, 0.41f, 0.1f), false, r.proxy));
  }
}

TEST(HybridDetector, StrikeThroughAThinSlabInOneTickKeepsContactOnTheFront) {
  Scene s(test::make_slab(6, 1, 0.01f));
  const std::vector<Vec3f> strike{Vec3f(0.41f, 0.52f, 0.2f), Vec3f(0.42f, 0.52f, -0.6f), Vec3f(0.43f, 0.52f, -0.7f)};
  HybridDetector d(s.model.mesh, s.model.grid);
  d.reset(strike[0]);
  const ContactReport r = d.detect(strike[1]);
  EXPECT_TRUE(r.contact);
  EXPECT_NEAR(r.proxy.z(), 0.005f, 1e-6f);  // on the top face
  EXPECT_NEAR(r.depth, 0.605f, 1e-5f);
  EXPECT_EQ(s.run(strike).pop_throughs, 0u);
  // The paper's Fig. 5 as written: the HIP ended outside the bounding box, so no contact.
  EXPECT_GT(s.run(strike, /*guard=*/false).pop_throughs, 0u);
}

TEST(HybridDetector, PressingThroughAThinSlabAndSlidingNeverPopsThrough) {
  Scene s(test::make_slab(8, 1, 0.01f));
  std::vector<Vec3f> hips =
      line(Vec3f(0.37f, 0.41f, 0.05f), Vec3f(0.37f, 0.41f, -0.3f), 70);  // 5 mm steps of 10 mm wall
  append(hips, line(hips.back(), Vec3f(0.83f, 0.77f, -0.05f), 200));
  append(hips, line(hips.back(), Vec3f(0.2f, 0.6f, -0.004f), 200));
  const test::RunStats guarded = s.run(hips);
  EXPECT_EQ(guarded.pop_throughs, 0u) << guarded.first_failure;
  EXPECT_GE(guarded.contact_ticks, guarded.ticks - 11);  // contact from the first tick under the top
  // Fig. 5 as written loses the contact where the walk reaches the slab's edge deep down.
  const test::RunStats paper = s.run(hips, false);
  std::printf("[ detector ] thin slab: guard %u pop-throughs, paper Fig. 5 %u of %u ticks\n", guarded.pop_throughs,
              paper.pop_throughs, paper.ticks);
}

// A knife fin: two sheets meeting at a rim, sharing its vertices. The HIP enters the +x side
// near the rim, presses past the back side and slides along: the nearest feature is then the
// back side, which is what pushes a HIP through without the guard.
TEST(HybridDetector, ThinWallNearAKnifeRimNeverPopsThrough) {
  Scene s(test::make_fin(8, 1, 1, 0.05f));
  std::vector<Vec3f> hips = line(Vec3f(0.05f, 0.9f, 0.5f), Vec3f(-0.02f, 0.9f, 0.5f), 30);  // in, and past the back
  append(hips, line(hips.back(), Vec3f(-0.02f, 0.85f, 0.8f), 100));
  append(hips, line(hips.back(), Vec3f(-0.02f, 1.05f, 0.6f), 100));  // over the rim, still behind the front
  append(hips, line(hips.back(), Vec3f(-0.02f, 0.9f, 0.3f), 100));   // down the back side, in free space
  append(hips, line(hips.back(), Vec3f(0.08f, 1.1f, 0.3f), 50));
  append(hips, line(hips.back(), Vec3f(0.01f, 0.95f, 0.2f), 50));  // onto the front again
  append(hips, line(hips.back(), Vec3f(-0.03f, 0.99f, 0.9f), 100));
  const test::RunStats guarded = s.run(hips);
  EXPECT_EQ(guarded.pop_throughs, 0u) << guarded.first_failure;
  EXPECT_GT(guarded.contact_ticks, guarded.ticks / 2);
  const test::RunStats paper = s.run(hips, false);
  std::printf("[ detector ] knife rim: guard %u pop-throughs, paper Fig. 5 %u of %u ticks\n", guarded.pop_throughs,
              paper.pop_throughs, paper.ticks);
  EXPECT_GT(paper.pop_throughs, 0u) << "the scene no longer exercises the failure the guard is for";
}

TEST(HybridDetector, SharpRidgeSlideNeverPopsThrough) {
  for (const float turn : {100.0f, 150.0f, 170.0f}) {
    Scene s(test::make_hinge(6, 6, 1, 0.5f, turn));
    // Press in beside the ridge from the flat side, slide over it and along it.
    std::vector<Vec3f> hips = line(Vec3f(0.5f, -0.1f, 0.05f), Vec3f(0.5f, -0.03f, -0.04f), 20);
    append(hips, line(hips.back(), Vec3f(0.6f, 0.05f, -0.06f), 100));
    append(hips, line(hips.back(), Vec3f(0.1f, 0.01f, -0.02f), 100));
    append(hips, line(hips.back(), Vec3f(0.8f, -0.2f, -0.2f), 100));
    const test::RunStats r = s.run(hips);
    EXPECT_EQ(r.pop_throughs, 0u) << "turn " << turn << ": " << r.first_failure;
    EXPECT_GT(r.contact_ticks, 0u);
  }
}

TEST(HybridDetector, ConvexRidgeSlideCarriesTheProxyOver) {
  Scene s(test::make_hinge(6, 6, 1, 0.5f, 40));
  HybridDetector d(s.model.mesh, s.model.grid);
  const float th = 40.0f * 3.14159265f / 180.0f;
  const float depth = 0.01f;
  // Along the surface at constant depth: flat part, then the sloped part.
  std::vector<Vec3f> hips{Vec3f(0.5f, -0.3f, 0.05f)};
  for (int i = 0; i <= 60; ++i) hips.push_back(Vec3f(0.5f, -0.3f + 0.005f * static_cast<float>(i), -depth));
  for (int i = 0; i <= 60; ++i) {
    const float sl = 0.005f * static_cast<float>(i);
    hips.push_back(Vec3f(0.5f, sl * std::cos(th) - depth * std::sin(th), -sl * std::sin(th) - depth * std::cos(th)));
  }
  test::RunStats stats = test::run_and_judge(d, s.oracle, hips);
  EXPECT_EQ(stats.pop_throughs, 0u) << stats.first_failure;
  EXPECT_EQ(stats.contact_ticks, stats.ticks);
  EXPECT_GT(d.proxy().y(), 0.2f);  // on the slope now
}

TEST(HybridDetector, CreaseSlideKeepsTheProxyInTheCrease) {
  Scene s(test::make_hinge(8, 4, 1, 0.5f, -60));
  HybridDetector d(s.model.mesh, s.model.grid);
  d.reset(Vec3f(0.05f, 0.02f, 0.1f));
  d.detect(Vec3f(0.05f, -0.01f, -0.01f));
  int on_crease = 0;
  for (int i = 0; i <= 80; ++i) {
    const ContactReport r = d.detect(Vec3f(0.05f + 0.01f * static_cast<float>(i), 0.02f, -0.05f));
    ASSERT_TRUE(r.contact) << i;
    EXPECT_LT(std::abs(r.proxy.y()) + std::abs(r.proxy.z()), 1e-5f);
    on_crease += r.primitive.kind != PrimitiveKind::kFace ? 1 : 0;
  }
  EXPECT_EQ(on_crease, 81);
}

TEST(HybridDetector, SlidingOverAHoleDoesNotFallIn) {
  Scene s(test::make_sheet(8, 0, 0, 1, 0, 3, 5));  // hole [0.375, 0.625]^2
  HybridDetector d(s.model.mesh, s.model.grid);
  std::vector<Vec3f> hips = line(Vec3f(0.1f, 0.5f, 0.05f), Vec3f(0.1f, 0.5f, -0.02f), 10);
  append(hips, line(hips.back(), Vec3f(0.9f, 0.5f, -0.02f), 160));
  const test::RunStats stats = test::run_and_judge(d, s.oracle, hips);
  EXPECT_EQ(stats.pop_throughs, 0u) << stats.first_failure;
  // Replay and look at every tick in contact.
  d.reset(hips[0]);
  int rim_ticks = 0, contact = 0;
  for (std::size_t i = 1; i < hips.size(); ++i) {
    const ContactReport r = d.detect(hips[i]);
    if (!r.contact) {
      EXPECT_GT(hips[i].z(), 0.0f) << "contact lost at tick " << i;
      continue;
    }
    ++contact;
    EXPECT_GE(r.proxy.z(), -1e-6f) << "proxy fell in at tick " << i;
    EXPECT_GE(r.normal.z(), 0.0f) << "force would pull down at tick " << i;
    if (hips[i].x() > 0.4f && hips[i].x() < 0.6f) {
      EXPECT_NE(r.primitive.kind, PrimitiveKind::kFace);
      rim_ticks += 1;
    }
  }
  EXPECT_GT(rim_ticks, 20);
  EXPECT_GT(contact, 150);
}

// The same at 15 median edges a tick, past seed_trigger_edges: above the hole there is no face
// for a grid seed, and the proxy still stays on the rim.
TEST(HybridDetector, AFastSlideOverAHoleDoesNotFallIn) {
  Scene s(test::make_sheet(96, 0, 0, 1, 0, 36, 60));  // hole [0.375, 0.625]^2
  std::vector<Vec3f> hips = line(Vec3f(0.1f, 0.5f, 0.05f), Vec3f(0.1f, 0.5f, -0.02f), 10);
  append(hips, line(hips.back(), Vec3f(0.9f, 0.5f, -0.02f), 5));
  struct Seeds {
    float above, foot;  // seed_trigger_edges, foot_seed_trigger_edges
  };
  for (const Seeds seeds : {Seeds{12, 0}, Seeds{0, 4}, Seeds{12, 4}, Seeds{0, 0}}) {
    DetectorOptions o;
    o.seed_trigger_edges = seeds.above;
    o.foot_seed_trigger_edges = seeds.foot;
    HybridDetector d(s.model.mesh, s.model.grid, o);
    d.reset(hips[0]);
    int seeded = 0, foot_seeded = 0;
    for (std::size_t i = 1; i < hips.size(); ++i) {
      const Vec3f last = d.proxy();
      const ContactReport r = d.detect(hips[i]);
      EXPECT_FALSE(s.oracle.is_pop_through(last, hips[i], r.contact, r.proxy)) << "tick " << i;
      const bool over_hole = hips[i].x() > 0.375f && hips[i].x() < 0.625f;
      if (r.seed_face != kInvalidId) {
        ++seeded;
        foot_seeded += r.foot_seeded ? 1 : 0;
        EXPECT_FALSE(over_hole) << "a seed over the hole at tick " << i;  // no face above the HIP there
      }
      if (hips[i].z() > 0) continue;
      ASSERT_TRUE(r.contact) << "contact lost at tick " << i << ", seed triggers " << seeds.above << ", " << seeds.foot;
      EXPECT_GE(r.proxy.z(), -1e-6f) << "proxy fell in at tick " << i;
      EXPECT_GE(r.normal.z(), 0.0f) << "force would pull down at tick " << i;
    }
    // x = 0.26, 0.74 and 0.9 (0.16 a tick, 15 median edges) are seeded by the walk above the HIP;
    // 0.26 and 0.9 by the foot's cube too (at 0.74 the last depth is that of the proxy held on
    // the near rim, 0.2 behind it, so the expected foot lies far above the sheet, beyond the
    // cubes);
    // 0.42 and 0.58 lie over the hole.
    EXPECT_EQ(seeded, seeds.above > 0 ? 3 : seeds.foot > 0 ? 2 : 0);
    EXPECT_EQ(foot_seeded, seeds.foot > 0 ? 2 : 0);
  }
}

// Guard step 4 looks for the surface above a HIP held on a rim; held still, it does not walk
// the same segment again, and the answer is the same.
TEST(HybridDetector, AHipHeldStillOnARimIsNotSearchedAgain) {
  Scene s(test::make_sheet(8, 0, 0, 1, 0, 3, 5));  // hole [0.375, 0.625]^2
  HybridDetector d(s.model.mesh, s.model.grid);
  std::vector<Vec3f> hips = line(Vec3f(0.1f, 0.5f, 0.05f), Vec3f(0.1f, 0.5f, -0.02f), 10);
  append(hips, line(hips.back(), Vec3f(0.5f, 0.5f, -0.02f), 80));
  d.reset(hips[0]);
  ContactReport first;
  for (std::size_t i = 1; i < hips.size(); ++i) first = d.detect(hips[i]);
  ASSERT_TRUE(first.contact);
  ASSERT_NE(first.primitive.kind, PrimitiveKind::kFace) << "not on the rim";
  const ContactReport held = d.detect(hips.back());
  EXPECT_TRUE(first.rim_searched);
  EXPECT_FALSE(held.rim_searched) << "the same search again";
  EXPECT_EQ(held.cells_visited, 0u);
  EXPECT_TRUE(held.contact);
  EXPECT_EQ(held.primitive, first.primitive);
  EXPECT_EQ(held.proxy, first.proxy);
  EXPECT_EQ(held.normal, first.normal);
  EXPECT_EQ(held.depth, first.depth);
  // Any change of the HIP asks again.
  const ContactReport moved = d.detect(hips.back() + Vec3f(1e-4f, 0, 0));
  EXPECT_TRUE(moved.contact);
  EXPECT_TRUE(moved.rim_searched);
}

// The tick's budget of Algorithm 1 passes: a HIP moved far over a sheet in one tick (no
// straight walk), away from its rims, is tracked over several ticks, each within the budget
// and starting where the last stopped, and ends on the primitive a detector without the budget
// finds in one.
TEST(HybridDetector, TrackingWorkPerTickIsBoundedAndCarriesOverToTheNextTick) {
  Scene s(test::make_sheet(64, 0, 0, 64, 0));
  DetectorOptions bounded;
  bounded.walk_trigger_edges = 0;
  bounded.seed_trigger_edges = 0;
  bounded.foot_seed_trigger_edges = 0;
  bounded.tick_iterations = 16;
  DetectorOptions unbounded = bounded;
  unbounded.tick_iterations = 0;
  const std::vector<Vec3f> press = line(Vec3f(10.6f, 32.3f, 0.05f), Vec3f(10.6f, 32.3f, -0.01f), 6);
  const Vec3f far_hip(50.6f, 32.3f, -0.01f);

  HybridDetector one(s.model.mesh, s.model.grid, unbounded);
  one.reset(press[0]);
  for (const Vec3f& h : press) one.detect(h);
  const ContactReport at_once = one.detect(far_hip);
  ASSERT_TRUE(at_once.contact);
  ASSERT_GT(at_once.iterations, 30u) << "the move needs a long crawl";
  EXPECT_NEAR(at_once.proxy.x(), 50.6f, 1e-4f);

  HybridDetector d(s.model.mesh, s.model.grid, bounded);
  d.reset(press[0]);
  for (const Vec3f& h : press) d.detect(h);
  ContactReport r;
  int ticks = 0;
  for (; ticks < 40; ++ticks) {
    const Vec3f last_proxy = d.proxy();
    r = d.detect(far_hip);
    ASSERT_TRUE(r.contact) << "tick " << ticks;
    EXPECT_FALSE(s.oracle.is_pop_through(last_proxy, far_hip, r.contact, r.proxy)) << "tick " << ticks;
    EXPECT_LE(r.iterations, 16u + 3u * bounded.constrained_iterations) << "tick " << ticks;
    if (r.primitive == at_once.primitive) break;
  }
  EXPECT_GT(ticks, 1) << "one tick's budget was enough: the test shows nothing";
  EXPECT_EQ(r.primitive, at_once.primitive);
  EXPECT_EQ(r.proxy, at_once.proxy);
}

// Noisy sphere of radius 1 seen as 80 mm across (mm_per_world_unit = 40): 2.5 and 10 mm per
// tick are 0.0625 and 0.25 world units, about 1.3 and 5 median edge lengths.
TEST(HybridDetector, FastMotionIntoAndAlongANoisySphereNeverPopsThrough) {
  Scene s(make_noisy_sphere(4, 0.05f, 21));
  const float mm_per_unit = 40.0f;
  const float edge = s.model.mesh.median_edge_length();
  std::mt19937 rng(4);
  std::normal_distribution<float> g(0, 1);
  std::uint32_t ticks = 0, contact = 0;
  for (const float mm_per_tick : {2.5f, 10.0f}) {
    const float step = mm_per_tick / mm_per_unit;
    for (int trial = 0; trial < 12; ++trial) {
      Vec3f dir(g(rng), g(rng), g(rng));
      dir.normalize();
      Vec3f side = dir.cross(Vec3f(g(rng), g(rng), g(rng))).normalized();
      // Straight in, through the centre and out the far side.
      std::vector<Vec3f> in = line(1.6f * dir, -1.6f * dir, static_cast<int>(3.2f / step));
      test::RunStats r = s.run(in);
      EXPECT_EQ(r.pop_throughs, 0u) << mm_per_tick << " mm/tick, straight in: " << r.first_failure;
      ticks += r.ticks;
      contact += r.contact_ticks;
      // Along the surface at two depths: a great circle at radius 1 - depth.
      for (const float depth : {0.03f, 0.12f}) {
        std::vector<Vec3f> along{1.3f * dir};
        const float dphi = step / (1 - depth);
        for (int k = 0; k < 400; ++k) {
          const float phi = dphi * static_cast<float>(k);
          along.push_back((1 - depth) * (std::cos(phi) * dir + std::sin(phi) * side));
        }
        r = s.run(along);
        EXPECT_EQ(r.pop_throughs, 0u) << mm_per_tick << " mm/tick, depth " << depth << ": " << r.first_failure;
        ticks += r.ticks;
        contact += r.contact_ticks;
      }
    }
    std::printf("[ detector ] noisy sphere, %.1f mm/tick = %.3f units = %.2f median edges: judged\n", mm_per_tick, step,
                step / edge);
  }
  std::printf("[ detector ] noisy sphere: %u ticks, %u in contact, 0 pop-throughs expected\n", ticks, contact);
  EXPECT_GT(contact, ticks / 3);
}

// A slide at `edges_per_tick` median edges per tick, `depth` under a smooth unit sphere, after
// a first tick from outside.
std::vector<Vec3f> sphere_slide(float edge, float edges_per_tick, float depth, int ticks) {
  const Vec3f dir = Vec3f(1, 0.3f, 0.2f).normalized();
  const Vec3f side = dir.cross(Vec3f(0.1f, 0.2f, 1)).normalized();
  const float dphi = edges_per_tick * edge / (1 - depth);
  std::vector<Vec3f> hips{1.3f * dir};
  for (int k = 0; k < ticks; ++k) {
    const float phi = dphi * static_cast<float>(k);
    hips.push_back((1 - depth) * (std::cos(phi) * dir + std::sin(phi) * side));
  }
  return hips;
}

struct SlideTotals {
  std::uint64_t iterations = 0, walk_steps = 0;
  std::uint32_t contact = 0, seeded = 0, foot_seeded = 0, pop_throughs = 0, not_closest = 0;
};

// Runs the detector over `hips`, judging every tick by the oracle and every contact's depth by
// the brute-force closest feature.
SlideTotals run_slide(Scene& s, const std::vector<Vec3f>& hips, const DetectorOptions& o) {
  HybridDetector d(s.model.mesh, s.model.grid, o);
  d.reset(hips[0]);
  SlideTotals t;
  for (std::size_t i = 1; i < hips.size(); ++i) {
    const Vec3f last = d.proxy();
    const ContactReport r = d.detect(hips[i]);
    t.iterations += r.iterations;
    t.walk_steps += r.walk_steps;
    t.contact += r.contact ? 1 : 0;
    t.seeded += r.seed_face != kInvalidId ? 1 : 0;
    t.foot_seeded += r.foot_seeded ? 1 : 0;
    t.pop_throughs += s.oracle.is_pop_through(last, hips[i], r.contact, r.proxy) ? 1 : 0;
    const test::ReferenceFeature ref = test::brute_force_closest(s.model.mesh, hips[i].cast<double>());
    if (r.contact && std::abs(static_cast<double>(r.depth) - ref.distance) > 1e-5) ++t.not_closest;
  }
  return t;
}

// A seeded 300-tick slide against the same slide walked: at most a quarter of the face steps,
// the same contacts, every depth the closest feature's, and nothing popped through.
void expect_seeded_slide_as_good(const SlideTotals& seeded, const SlideTotals& walked) {
  EXPECT_LT(seeded.walk_steps * 4, walked.walk_steps);
  EXPECT_EQ(seeded.contact, walked.contact);
  EXPECT_GE(seeded.contact, 295u);
  EXPECT_EQ(seeded.pop_throughs, 0u);
  EXPECT_EQ(walked.pop_throughs, 0u);
  EXPECT_EQ(seeded.not_closest, 0u);
}

// A fast slide (6 median edges per tick) just under a smooth sphere: with the straight walk
// Algorithm 1 starts next to the HIP and needs far fewer passes than from the last active
// primitive; the result is still the closest feature (brute force) and nothing pops through.
TEST(HybridDetector, FastSlideWalksFirstAndNeedsFarFewerTrackerIterations) {
  Scene s(make_noisy_sphere(5, 0.0f, 1));
  const std::vector<Vec3f> hips = sphere_slide(s.model.mesh.median_edge_length(), 6, 0.02f, 300);
  auto run = [&](float trigger) {
    DetectorOptions o;
    o.walk_trigger_edges = trigger;
    o.seed_trigger_edges = 0;
    o.foot_seed_trigger_edges = 0;
    return run_slide(s, hips, o);
  };
  const SlideTotals off = run(0), on = run(1.5f);
  std::printf(
      "[ detector ] fast slide, %.1f median edges/tick: %llu tracker passes without the walk, %llu with "
      "(%llu face steps)\n",
      static_cast<double>(6), static_cast<unsigned long long>(off.iterations),
      static_cast<unsigned long long>(on.iterations), static_cast<unsigned long long>(on.walk_steps));
  EXPECT_EQ(off.walk_steps, 0u);
  EXPECT_GT(on.walk_steps, 5u * 290u);
  EXPECT_EQ(on.pop_throughs, 0u);
  EXPECT_EQ(off.pop_throughs, 0u);
  EXPECT_EQ(on.contact, off.contact);
  EXPECT_GE(on.contact, 295u);
  EXPECT_EQ(on.not_closest, 0u);
  EXPECT_LT(on.iterations * 3, off.iterations);
}

// A slow slide (half a median edge per tick): with the default trigger the walk crosses onto
// the next face by its neighbour id, where Algorithm 1 alone goes face, edge, face; fewer
// passes, the same contacts, every depth the closest feature's.
TEST(HybridDetector, ASlowSlideWalksOntoTheNextFaceWithFewerTrackerPasses) {
  Scene s(make_noisy_sphere(5, 0.0f, 1));
  const std::vector<Vec3f> hips = sphere_slide(s.model.mesh.median_edge_length(), 0.5f, 0.02f, 300);
  auto run = [&](float trigger) {
    DetectorOptions o;
    if (trigger >= 0) o.walk_trigger_edges = trigger;
    return run_slide(s, hips, o);
  };
  const SlideTotals off = run(0), on = run(-1);  // -1: the default trigger
  std::printf(
      "[ detector ] slow slide, 0.5 median edges/tick: %llu tracker passes without the walk, %llu with "
      "(%llu face steps)\n",
      static_cast<unsigned long long>(off.iterations), static_cast<unsigned long long>(on.iterations),
      static_cast<unsigned long long>(on.walk_steps));
  EXPECT_EQ(off.walk_steps, 0u);
  EXPECT_GT(on.walk_steps, 100u);
  EXPECT_EQ(on.contact, off.contact);
  EXPECT_GE(on.contact, 295u);
  EXPECT_EQ(on.pop_throughs, 0u);
  EXPECT_EQ(on.not_closest, 0u);
  EXPECT_EQ(off.not_closest, 0u);
  EXPECT_LT(on.iterations * 2, off.iterations);
}

// Faster still (20 median edges per tick, past seed_trigger_edges): tracking starts from the
// grid seed next to the HIP instead of walking the faces in between; the contacts are the
// same closest features as with the walk alone, and nothing pops through.
TEST(HybridDetector, FasterSlideStartsFromAGridSeedNextToTheHip) {
  Scene s(make_noisy_sphere(5, 0.0f, 1));
  const std::vector<Vec3f> hips = sphere_slide(s.model.mesh.median_edge_length(), 20, 0.02f, 300);
  DetectorOptions walk_only, seed_above;  // the foot's cube off in both: this is the walk's seed
  walk_only.seed_trigger_edges = 0;
  walk_only.foot_seed_trigger_edges = 0;
  seed_above.foot_seed_trigger_edges = 0;
  const SlideTotals walked = run_slide(s, hips, walk_only), seeded = run_slide(s, hips, seed_above);
  std::printf(
      "[ detector ] slide, 20 median edges/tick: %llu face steps with the walk alone, %llu after %u grid "
      "seeds\n",
      static_cast<unsigned long long>(walked.walk_steps), static_cast<unsigned long long>(seeded.walk_steps),
      seeded.seeded);
  EXPECT_EQ(walked.seeded, 0u);
  EXPECT_GE(seeded.seeded, 290u);
  expect_seeded_slide_as_good(seeded, walked);
}

// A slide of 6 median edges per tick (a slow hand on a fine mesh: past foot_seed_trigger_edges,
// below seed_trigger_edges) under a smooth sphere: tracking starts from the face SurfaceCells
// keeps for the cube of the HIP's expected foot, instead of walking every face in between; the
// contacts are the same closest features as with the walk alone, and nothing pops through.
TEST(HybridDetector, ASlowSlideStartsFromTheCubeOfTheHipsExpectedFoot) {
  Scene s(make_noisy_sphere(5, 0.0f, 1));
  const std::vector<Vec3f> hips = sphere_slide(s.model.mesh.median_edge_length(), 6, 0.02f, 300);
  DetectorOptions walk_only, foot;  // foot: the defaults (foot seed on, after 4 edges)
  walk_only.foot_seed_trigger_edges = 0;
  const SlideTotals walked = run_slide(s, hips, walk_only), seeded = run_slide(s, hips, foot);
  std::printf(
      "[ detector ] slide, 6 median edges/tick: %llu face steps with the walk alone, %llu after %u foot "
      "seeds\n",
      static_cast<unsigned long long>(walked.walk_steps), static_cast<unsigned long long>(seeded.walk_steps),
      seeded.foot_seeded);
  EXPECT_EQ(walked.seeded, 0u);
  EXPECT_GE(seeded.foot_seeded, 290u);
  EXPECT_EQ(seeded.seeded, seeded.foot_seeded);  // 6 edges: the walk along the normal never starts
  expect_seeded_slide_as_good(seeded, walked);
  EXPECT_EQ(walked.not_closest, 0u);
}

// A fast slide along the top of a slab thinner than the seed's reach, then on through it: the
// seed never lands on the bottom face (the walk up from the HIP meets it from its front), even
// where the HIP has gone below it, so the proxy stays on the top.
TEST(HybridDetector, AGridSeedOnAThinSlabStaysOnTheTop) {
  Scene s(test::make_slab(120, 1, 0.01f));
  const float edge = s.model.mesh.median_edge_length();
  std::vector<Vec3f> hips = line(Vec3f(0.1f, 0.13f, 0.02f), Vec3f(0.1f, 0.13f, 0.001f), 4);
  append(hips, line(hips.back(), Vec3f(0.9f, 0.87f, 0.001f), 8));  // about 16 median edges a tick
  append(hips, line(hips.back(), Vec3f(0.12f, 0.5f, -0.003f), 6));
  append(hips, line(hips.back(), Vec3f(0.8f, 0.3f, -0.003f), 6));
  // One tick down past the bottom (z = -0.005): the walk up from the HIP meets the bottom first.
  hips.push_back(Vec3f(0.6f, 0.35f, -0.012f));
  // The grid seed alone (the foot's cube off), then with the defaults (the foot's cube first).
  for (const bool foot : {false, true}) {
    DetectorOptions o;
    if (!foot) o.foot_seed_trigger_edges = 0;
    HybridDetector d(s.model.mesh, s.model.grid, o);
    d.reset(hips[0]);
    std::uint32_t seeded = 0, foot_seeded = 0, pop_throughs = 0;
    for (std::size_t i = 1; i < hips.size(); ++i) {
      const Vec3f last = d.proxy();
      const ContactReport r = d.detect(hips[i]);
      if (r.seed_face != kInvalidId) ++seeded;
      if (r.foot_seeded) ++foot_seeded;
      pop_throughs += s.oracle.is_pop_through(last, hips[i], r.contact, r.proxy) ? 1 : 0;
      if (i >= 4) {
        ASSERT_TRUE(r.contact) << "tick " << i << (foot ? ", foot seed on" : "");
        EXPECT_NEAR(r.proxy.z(), 0.005f, 1e-6f) << "tick " << i << (foot ? ", foot seed on" : "");
      }
    }
    std::printf("[ detector ] thin slab, %.1f median edges/tick: %u seeds, %u of them from the foot's cube\n",
                static_cast<double>((hips[10] - hips[9]).norm() / edge), seeded, foot_seeded);
    EXPECT_GE(seeded, 21u);  // the last tick too: its seed is the top face
    if (!foot) {
      EXPECT_EQ(foot_seeded, 0u);
    }
    EXPECT_EQ(pop_throughs, 0u);
  }
}

// The seeds are for moves across the surface. Two sheets, the lower 5 median edges under the
// upper: a push 4.5 edges straight down into the upper one (past the foot seed's trigger) keeps
// tracking on the active primitive, where the whole motion would have looked up the foot's cube
// and found the lower sheet's face there; a slide of 30 edges across the upper sheet, 0.02
// edges under it, starts from the foot's cube. Both end on the upper sheet's closest point.
TEST(HybridDetector, APushIntoTheSurfaceSeedsNothingAndASlideAcrossDoes) {
  TriangleMesh sheets = test::make_sheet(200, -1, -1, 2, 0);
  const float edge = 2.0f / 200;
  const TriangleMesh lower = test::make_sheet(200, -1, -1, 2, -5 * edge);
  const auto offset = static_cast<std::uint32_t>(sheets.vertex_count());
  sheets.positions.insert(sheets.positions.end(), lower.positions.begin(), lower.positions.end());
  for (const std::uint32_t v : lower.faces) sheets.faces.push_back(offset + v);
  Scene s(sheets);
  ASSERT_NEAR(s.model.mesh.median_edge_length(), edge, 0.5f * edge);
  for (const bool across : {false, true}) {
    HybridDetector d(s.model.mesh, s.model.grid);
    const Vec3f start(0.013f, 0.021f, 0.5f * edge);
    d.reset(start);
    ASSERT_TRUE(d.detect(Vec3f(start.x(), start.y(), -0.02f * edge)).contact);
    const Vec3f to =
        across ? Vec3f(start.x() + 30 * edge, start.y(), -0.02f * edge) : Vec3f(start.x(), start.y(), -4.5f * edge);
    const ContactReport r = d.detect(to);
    ASSERT_TRUE(r.contact) << across;
    EXPECT_EQ(r.seed_face != kInvalidId, across);
    EXPECT_EQ(r.foot_seeded, across);
    EXPECT_EQ(r.cells_visited, 0u) << across;  // no grid walk: the push tracks, the slide's seed is the foot's cube
    EXPECT_NEAR(r.proxy.z(), 0.0f, 1e-6f);
    EXPECT_NEAR(r.proxy.x(), to.x(), 1e-5f);
    EXPECT_NEAR(r.proxy.y(), to.y(), 1e-5f);
  }
}

// A fast slide onto a step: the sheet rises by 1.3 cubes (a wall turned 69 degrees from the
// sheet) between two ticks, so the expected foot (the HIP out along the normal by the last
// depth) lies in an empty cube under the raised part. With one cube looked up the tick walks
// from the active face and stops at the wall (a face turned more than 60 degrees from the
// side); nine cubes along the normal (the default) find the raised sheet one cube farther out,
// seed there, and the proxy is the mesh's closest point to the HIP, on the raised sheet.
TEST(HybridDetector, TheFootSeedFindsTheSurfaceWhereItRoseWithinTheTick) {
  TriangleMesh step = test::make_sheet(200, -1, -1, 2, 0);
  const float edge = 2.0f / 200, rise = 2.6f * edge, x_step = 0.2f;
  for (std::size_t v = 0; v < step.positions.size(); v += 3)
    if (step.positions[v] > x_step) step.positions[v + 2] = rise;
  Scene s(step);
  ASSERT_NEAR(s.model.mesh.median_edge_length(), edge, 0.5f * edge);
  auto slide = [&](const Vec3f& from, const Vec3f& to, std::uint32_t probes, float probe_trigger) {
    DetectorOptions o;
    o.seed_trigger_edges = 0;  // the foot seed or the walk, nothing else
    o.foot_seed_probes = probes;
    o.foot_probe_trigger_edges = probe_trigger;
    HybridDetector d(s.model.mesh, s.model.grid, o, &s.model.surface_cells);
    d.reset(Vec3f(from.x(), from.y(), 0.5f * edge));
    EXPECT_TRUE(d.detect(from).contact);
    return d.detect(to);
  };
  const float trigger = DetectorOptions{}.foot_probe_trigger_edges;
  const Vec3f from(x_step - 15.3f * edge, 0.013f, -5 * edge), to(x_step + 15.2f * edge, 0.013f, -5 * edge);
  const ContactReport one = slide(from, to, 1, trigger), nine = slide(from, to, 9, trigger);
  ASSERT_TRUE(one.contact);
  EXPECT_FALSE(one.foot_seeded);
  EXPECT_LT(one.proxy.x(), x_step + edge);  // held at the wall
  ASSERT_TRUE(nine.contact);
  EXPECT_TRUE(nine.foot_seeded);
  EXPECT_EQ(nine.cells_visited, 0u);
  const test::ReferenceFeature closest = test::brute_force_closest(s.model.mesh, to.cast<double>());
  EXPECT_LT((nine.proxy.cast<double>() - closest.point).norm(), 1e-5);
  EXPECT_NEAR(nine.proxy.z(), rise, 1e-6f);
  // A move of 10 edges, 1 edge deep, under foot_probe_trigger_edges: only the expected foot's
  // cube is looked up, where the whole batch (its trigger at 0) finds the raised sheet.
  ASSERT_LT(10.0f, trigger);
  const Vec3f near_from(x_step - 3.9f * edge, 0.013f, -edge), near_to(x_step + 6.1f * edge, 0.013f, -edge);
  const ContactReport gated = slide(near_from, near_to, 9, trigger), ungated = slide(near_from, near_to, 9, 0);
  ASSERT_TRUE(gated.contact);
  EXPECT_FALSE(gated.foot_seeded);
  ASSERT_TRUE(ungated.contact);
  EXPECT_TRUE(ungated.foot_seeded);
  EXPECT_NEAR(ungated.proxy.z(), rise, 1e-6f);
}

// A fast slide into a concave corner: the sheet turns up into a wall 70 degrees from it, and
// within one tick the HIP moves 35 edges across and ends 3.6 edges behind the wall. Every seed
// the tick finds lies on the wall: with seed_min_normal_dot 0.5 (60 degrees) none is taken and
// the tick walks from the flat; with the default (0: up to 90 degrees) it starts from the
// foot's cubes. Both end on the wall's point closest to the HIP.
TEST(HybridDetector, ASeedMayLieOnASurfaceThatTurnedUpTo90Degrees) {
  TriangleMesh corner = test::make_sheet(200, -1, -1, 2, 0);
  const float edge = 2.0f / 200, x_bend = 0.2f, wall = 70.0f * 3.14159265f / 180.0f, slope = std::tan(wall);
  for (std::size_t v = 0; v < corner.positions.size(); v += 3)
    if (corner.positions[v] > x_bend) corner.positions[v + 2] = slope * (corner.positions[v] - x_bend);
  Scene s(corner);
  const Vec3f from(x_bend - 15.3f * edge, 0.013f, -5 * edge), to(x_bend + 20.2f * edge, 0.013f, 45 * edge);
  auto slide = [&](float min_normal_dot) {
    DetectorOptions o;
    o.seed_min_normal_dot = min_normal_dot;
    HybridDetector d(s.model.mesh, s.model.grid, o, &s.model.surface_cells);
    d.reset(Vec3f(from.x(), from.y(), 0.5f * edge));
    EXPECT_TRUE(d.detect(from).contact);
    return d.detect(to);
  };
  ASSERT_GE(DetectorOptions{}.seed_min_normal_dot, 0.0f);  // never the back of a thin wall
  ASSERT_LT(DetectorOptions{}.seed_min_normal_dot, std::cos(wall));
  const ContactReport within_60 = slide(0.5f), within_90 = slide(DetectorOptions{}.seed_min_normal_dot);
  ASSERT_TRUE(within_60.contact);
  EXPECT_EQ(within_60.seed_face, kInvalidId);
  ASSERT_TRUE(within_90.contact);
  EXPECT_TRUE(within_90.foot_seeded);
  EXPECT_EQ(within_90.cells_visited, 0u);                 // no grid seed either
  EXPECT_LT(within_90.walk_steps, within_60.walk_steps);  // 6 face steps against 64 here
  const test::ReferenceFeature closest = test::brute_force_closest(s.model.mesh, to.cast<double>());
  EXPECT_GT(closest.point.x(), x_bend + edge);  // on the wall
  EXPECT_LT((within_90.proxy.cast<double>() - closest.point).norm(), 1e-5);
  EXPECT_LT((within_60.proxy.cast<double>() - closest.point).norm(), 1e-5);
}

// The program's detectors take the model's surface cells (built in preprocessing, kept in the
// cache) instead of building their own: the same arrays, shared, and the same ticks as a
// detector that built its cubes itself. Cubes of another size, or the foot seed off, do not
// take them.
TEST(HybridDetector, SharesTheModelsSurfaceCellsAndTicksAsWithItsOwn) {
  Scene s(make_noisy_sphere(5, 0.0f, 1));
  const SurfaceCells& cells = s.model.surface_cells;
  ASSERT_FALSE(cells.empty());
  HybridDetector shared(s.model.mesh, s.model.grid, {}, &cells), own(s.model.mesh, s.model.grid);
  EXPECT_EQ(shared.surface_cells().arrays().slots.data(), cells.arrays().slots.data());
  EXPECT_NE(own.surface_cells().arrays().slots.data(), cells.arrays().slots.data());
  DetectorOptions coarser, off;
  coarser.foot_cell_edges = 3;
  off.foot_seed_trigger_edges = 0;
  const HybridDetector other_size(s.model.mesh, s.model.grid, coarser, &cells),
      unseeded(s.model.mesh, s.model.grid, off, &cells);
  EXPECT_NE(other_size.surface_cells().arrays().slots.data(), cells.arrays().slots.data());
  EXPECT_EQ(other_size.surface_cells().arrays().asked_cell_size, 3 * s.model.mesh.median_edge_length());
  EXPECT_TRUE(unseeded.surface_cells().empty());
  const std::vector<Vec3f> hips = sphere_slide(s.model.mesh.median_edge_length(), 6, 0.02f, 300);
  std::uint32_t foot_seeded = 0;
  for (const Vec3f& hip : hips) {
    const ContactReport a = shared.detect(hip), b = own.detect(hip);
    ASSERT_EQ(a.contact, b.contact);
    ASSERT_EQ(a.primitive.kind, b.primitive.kind);
    ASSERT_EQ(a.primitive.id, b.primitive.id);
    ASSERT_EQ(a.proxy, b.proxy);
    ASSERT_EQ(a.foot_seeded, b.foot_seeded);
    foot_seeded += a.foot_seeded ? 1 : 0;
  }
  EXPECT_GE(foot_seeded, 290u);
}

// A slide of 6 median edges a tick 0.002 under the top of a slab 0.01 thick, thinner than the
// foot seed's cubes, placed (by a lone triangle below it that sets the cubes' origin) so that
// every cube along the way keeps a bottom face, its centroid nearer the cube's centre than the
// top's. The seed turned away from the side is refused, so the proxy stays on the top; taken,
// it would put the proxy on the bottom, through the slab.
TEST(HybridDetector, AFootSeedOnTheBackOfAThinSlabIsRefused) {
  const float thickness = 0.01f, zb = -0.5f * thickness, zt = 0.5f * thickness;
  TriangleMesh slab = test::make_slab(120, 1, thickness);
  DetectorOptions o;  // the foot seed on, as by default
  const float cube = o.foot_cell_edges * Scene(slab).model.mesh.median_edge_length();
  ASSERT_LT(thickness, cube);
  // The cubes' layer [L, L + cube) then holds both faces, its centre nearer the bottom. The
  // cubes start half a cube below the lowest vertex: the lone triangle at L - cube / 2 puts a
  // layer boundary at L.
  const float layer = zb + 0.75f * thickness - 0.75f * cube, lowest = layer - 0.5f * cube;
  const auto v = static_cast<std::uint32_t>(slab.positions.size() / 3);
  for (const float p : {-2.0f, -2.0f, lowest, -1.9f, -2.0f, lowest, -2.0f, -1.9f, lowest}) slab.positions.push_back(p);
  for (const std::uint32_t i : {v, v + 1, v + 2}) slab.faces.push_back(i);
  Scene s(slab);
  ASSERT_EQ(o.foot_cell_edges * s.model.mesh.median_edge_length(), cube);
  const float edge = s.model.mesh.median_edge_length();
  std::vector<Vec3f> hips = line(Vec3f(0.1f, 0.5f, 0.02f), Vec3f(0.1f, 0.5f, zt - 0.002f), 4);
  append(hips, line(hips.back(), Vec3f(0.1f + 14 * 6 * edge, 0.5f, zt - 0.002f), 14));
  HybridDetector d(s.model.mesh, s.model.grid, o);
  std::uint32_t back_kept = 0;
  for (std::size_t i = 5; i < hips.size(); ++i) {
    const FaceId f = d.surface_cells().face_near(Vec3f(hips[i].x(), hips[i].y(), zt));
    back_kept += f != kInvalidId && s.model.mesh.face_normal(f).z() < -0.9f ? 1 : 0;
  }
  ASSERT_EQ(back_kept, 14u);  // the cubes at the top's foot points keep bottom faces
  d.reset(hips[0]);
  std::uint32_t pop_throughs = 0, foot_seeded = 0;
  for (std::size_t i = 1; i < hips.size(); ++i) {
    const Vec3f last = d.proxy();
    const ContactReport r = d.detect(hips[i]);
    pop_throughs += s.oracle.is_pop_through(last, hips[i], r.contact, r.proxy) ? 1 : 0;
    foot_seeded += r.foot_seeded ? 1 : 0;
    if (i >= 4) {
      ASSERT_TRUE(r.contact) << "tick " << i;
      EXPECT_NEAR(r.proxy.z(), zt, 1e-6f) << "tick " << i;
    }
  }
  std::printf("[ detector ] thin slab under cubes of %.4f: %u of %zu foot points keep a bottom face, %u foot seeds\n",
              static_cast<double>(cube), back_kept, hips.size() - 5, foot_seeded);
  EXPECT_EQ(foot_seeded, 0u);  // every one refused
  EXPECT_EQ(pop_throughs, 0u);
}

TEST(HybridDetector, InvalidHipReportsNoContactAndKeepsTheState) {
  Scene s(test::make_sheet(4, 0, 0, 1, 0));
  HybridDetector d(s.model.mesh, s.model.grid);
  d.reset(Vec3f(0.3f, 0.4f, 0.1f));
  ASSERT_TRUE(d.detect(Vec3f(0.3f, 0.4f, -0.05f)).contact);
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  for (const Vec3f& bad : {Vec3f(nan, 0, 0), Vec3f(0, inf, 0), Vec3f(0, 0, -inf)}) {
    const ContactReport r = d.detect(bad);
    EXPECT_FALSE(r.contact);
    EXPECT_EQ(r.path, DetectPath::kInvalidInput);
    EXPECT_TRUE(d.in_contact());
  }
  const ContactReport r = d.detect(Vec3f(0.31f, 0.4f, -0.05f));
  EXPECT_TRUE(r.contact);
  EXPECT_EQ(r.path, DetectPath::kTracked);
}

bool same_report(const ContactReport& a, const ContactReport& b) {
  return a.contact == b.contact && a.primitive == b.primitive && a.hip == b.hip && a.proxy == b.proxy &&
         a.depth == b.depth && a.normal == b.normal && a.primitive_normal == b.primitive_normal &&
         a.support_vertices == b.support_vertices && a.support_weights == b.support_weights &&
         a.iterations == b.iterations && a.walk_steps == b.walk_steps && a.cells_visited == b.cells_visited &&
         a.faces_tested == b.faces_tested && a.iteration_bound_hit == b.iteration_bound_hit &&
         a.rim_searched == b.rim_searched && a.seed_face == b.seed_face && a.foot_seeded == b.foot_seeded &&
         a.reseated == b.reseated && a.path == b.path;
}

struct WarmedRun {
  std::uint32_t differ = 0, contact = 0, rim_searched = 0, constrained = 0;
  std::size_t allocations = 0;
};

// `hips` through a detector never warmed and one warmed before every tick, at the HIP
// extrapolated from the last two or at a wrong guess (the mirror image through the origin,
// tripled): every report compared field by field.
WarmedRun run_warmed(Scene& s, const std::vector<Vec3f>& hips, bool good_guess) {
  HybridDetector plain(s.model.mesh, s.model.grid), warmed(s.model.mesh, s.model.grid);
  plain.reset(hips[0]);
  warmed.reset(hips[0]);
  WarmedRun r;
  test::CountAllocations counting;
  for (std::size_t i = 1; i < hips.size(); ++i) {
    const Vec3f guess = i >= 2 ? Vec3f(2 * hips[i - 1] - hips[i - 2]) : hips[i - 1];
    warmed.warm(good_guess ? guess : Vec3f(-3 * guess));
    const ContactReport a = plain.detect(hips[i]), b = warmed.detect(hips[i]);
    r.differ += same_report(a, b) ? 0 : 1;
    r.contact += a.contact ? 1 : 0;
    r.rim_searched += a.rim_searched ? 1 : 0;
    r.constrained += a.path == DetectPath::kConstrained ? 1 : 0;
  }
  r.allocations = counting.stop().news;
  if (warmed.in_contact() != plain.in_contact() || warmed.proxy() != plain.proxy()) ++r.differ;
  return r;
}

// warm() is a tick whose result is thrown away: a detector warmed before every tick reports
// every tick exactly as one never warmed, and allocates nothing. The paths cover every piece of
// state warm() puts back: contact in and out and slides under a noisy sphere (seeds, the
// straight walk), a slide onto a hole's rim (the rim search and its memory), and a press
// through a thin slab and along it (the proxy held on a crossed face).
TEST(HybridDetector, WarmingLeavesEveryTickAsItWas) {
  Scene sphere(make_noisy_sphere(3, 0.05f, 2));
  std::vector<Vec3f> round;
  for (int k = 0; k < 3000; ++k) {
    const float phi = 0.01f * static_cast<float>(k);
    const float r = 0.9f + 0.25f * std::sin(0.037f * static_cast<float>(k));  // in and out of contact
    round.push_back(Vec3f(r * std::cos(phi), r * std::sin(phi), 0.2f * std::sin(0.05f * static_cast<float>(k))));
  }
  for (const Vec3f& p : sphere_slide(sphere.model.mesh.median_edge_length(), 20, 0.05f, 300)) round.push_back(p);
  for (const Vec3f& p : sphere_slide(sphere.model.mesh.median_edge_length(), 0.5f, 0.02f, 300)) round.push_back(p);
  Scene holed(test::make_sheet(8, 0, 0, 1, 0, 3, 5));  // hole [0.375, 0.625]^2
  std::vector<Vec3f> rim = line(Vec3f(0.1f, 0.5f, 0.05f), Vec3f(0.1f, 0.5f, -0.02f), 10);
  append(rim, line(rim.back(), Vec3f(0.5f, 0.5f, -0.02f), 80));
  for (int k = 0; k < 5; ++k) rim.push_back(rim.back());  // held still on the rim
  append(rim, line(rim.back(), Vec3f(0.9f, 0.55f, -0.02f), 80));
  Scene slab(test::make_slab(8, 1, 0.01f));
  std::vector<Vec3f> through = line(Vec3f(0.37f, 0.41f, 0.05f), Vec3f(0.37f, 0.41f, -0.3f), 70);
  append(through, line(through.back(), Vec3f(0.83f, 0.77f, -0.05f), 200));
  struct Case {
    const char* name;
    Scene& scene;
    const std::vector<Vec3f>& hips;
  };
  WarmedRun all;
  for (const Case& c : {Case{"sphere", sphere, round}, Case{"rim", holed, rim}, Case{"slab", slab, through}})
    for (const bool good_guess : {true, false}) {
      const WarmedRun r = run_warmed(c.scene, c.hips, good_guess);
      EXPECT_EQ(r.differ, 0u) << c.name << ", " << (good_guess ? "extrapolated" : "wrong") << " guesses";
      EXPECT_EQ(r.allocations, 0u) << c.name;
      all.contact += r.contact;
      all.rim_searched += r.rim_searched;
      all.constrained += r.constrained;
    }
  std::printf("[ detector ] warmed and unwarmed alike: %u contact ticks, %u rim searches, %u held on a crossed face\n",
              all.contact, all.rim_searched, all.constrained);
  EXPECT_GT(all.contact, 1000u);
  EXPECT_GT(all.rim_searched, 0u);
  EXPECT_GT(all.constrained, 0u);
}

TEST(HybridDetector, TickAllocatesNothing) {
  Scene s(make_noisy_sphere(4, 0.05f, 2));       // fine enough that 20 edges a tick are mostly across the surface
  HybridDetector d(s.model.mesh, s.model.grid);  // the foot seed on, as by default: its probe runs in the tick
  std::vector<Vec3f> hips;
  for (int k = 0; k < 5000; ++k) {
    const float phi = 0.01f * static_cast<float>(k);
    const float r = 0.9f + 0.25f * std::sin(0.037f * static_cast<float>(k));  // in and out of contact
    hips.push_back(Vec3f(r * std::cos(phi), r * std::sin(phi), 0.2f * std::sin(0.05f * static_cast<float>(k))));
  }
  // Then a fast slide under the surface, so the seeds and the straight walk run too.
  for (const Vec3f& p : sphere_slide(s.model.mesh.median_edge_length(), 20, 0.05f, 300)) hips.push_back(p);
  for (const Vec3f& p : sphere_slide(s.model.mesh.median_edge_length(), 6, 0.02f, 300)) hips.push_back(p);
  d.reset(hips[0]);
  std::uint32_t contact = 0, seeded = 0, foot_seeded = 0;
  test::CountAllocations counting;
  for (const Vec3f& p : hips) {
    const ContactReport r = d.detect(p);
    contact += r.contact ? 1 : 0;
    seeded += r.seed_face != kInvalidId ? 1 : 0;
    foot_seeded += r.foot_seeded ? 1 : 0;
  }
  EXPECT_EQ(counting.stop().news, 0u);
  EXPECT_GT(contact, 500u);
  EXPECT_LT(contact, 4800u);
  EXPECT_GT(seeded, 100u);
  std::printf("[ detector ] %u seeded ticks, %u of them from the foot's cube\n", seeded, foot_seeded);
  EXPECT_GT(foot_seeded, 50u);
  EXPECT_LT(foot_seeded, seeded);  // the walk above the HIP seeds the others
}

}  // namespace
}  // namespace tangible
