// The paper's detector (Fig. 5, Algorithm 1) as written: first contact, tracking, release,
// the Fig. 7 case; and the scenes where it pops through (thin walls, knife rims, ridges, fast
// motion), which the default response, the god-object, holds, judged by the oracle.
#include "tangible/collision/hybrid_detector.h"

#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "../support/counting_allocator.h"
#include "collision_fixtures.h"
#include "tangible/collision/contact_detector.h"
#include "tangible/mesh/generate.h"

namespace tangible {
namespace {

struct Scene {
  explicit Scene(const TriangleMesh& raw, std::uint32_t faces_per_cell = 8)
      : model(test::make_model(raw, faces_per_cell)), oracle(model.mesh) {}
  HapticModel model;
  PopThroughOracle oracle;
  test::RunStats run(const std::vector<Vec3f>& hips, CollisionResponse response = CollisionResponse::kGodObject) {
    CollisionOptions o;
    o.response = response;
    ContactDetector d(model.mesh, model.grid, o);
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

// Prints both and returns the paper's count.
std::uint32_t compare(const char* what, const test::RunStats& god, const test::RunStats& paper) {
  std::printf("[ detector ] %s: god-object %u pop-throughs, paper %u, of %u ticks\n", what, god.pop_throughs,
              paper.pop_throughs, paper.ticks);
  return paper.pop_throughs;
}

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
  HybridDetector d(s.model.mesh, s.model.grid);
  d.reset(Vec3f(0.3f, 0.4f, -0.1f));
  const ContactReport r = d.detect(Vec3f(0.32f, 0.41f, 0.1f));
  EXPECT_FALSE(r.contact);
  EXPECT_GE(r.faces_tested, 1u);
  EXPECT_FALSE(s.oracle.is_pop_through(Vec3f(0.3f, 0.4f, -0.1f), Vec3f(0.32f, 0.41f, 0.1f), false, r.proxy));
}

// A strike that ends beyond a thin slab in one tick: the HIP lies outside the grid's box, so
// Fig. 5 looks for no contact; the god-object stops on the top.
TEST(CollisionResponses, AStrikeThroughAThinSlabIsMissedWhereTheGodObjectStopsOnTheTop) {
  Scene s(test::make_slab(6, 1, 0.01f));
  const std::vector<Vec3f> strike{Vec3f(0.41f, 0.52f, 0.2f), Vec3f(0.42f, 0.52f, -0.6f), Vec3f(0.43f, 0.52f, -0.7f)};
  HybridDetector d(s.model.mesh, s.model.grid);
  d.reset(strike[0]);
  EXPECT_FALSE(d.detect(strike[1]).contact);
  EXPECT_GT(s.run(strike, CollisionResponse::kPaper).pop_throughs, 0u);
  const test::RunStats god = s.run(strike);
  EXPECT_EQ(god.pop_throughs + god.path_pop_throughs, 0u);
}

// Pressed through a 10 mm slab in 5 mm steps and slid along.
TEST(CollisionResponses, PressingThroughAThinSlabAndSlidingNeverPopsThroughTheGodObject) {
  Scene s(test::make_slab(8, 1, 0.01f));
  std::vector<Vec3f> hips = line(Vec3f(0.37f, 0.41f, 0.05f), Vec3f(0.37f, 0.41f, -0.3f), 70);
  append(hips, line(hips.back(), Vec3f(0.83f, 0.77f, -0.05f), 200));
  append(hips, line(hips.back(), Vec3f(0.2f, 0.6f, -0.004f), 200));
  const test::RunStats god = s.run(hips), paper = s.run(hips, CollisionResponse::kPaper);
  EXPECT_EQ(god.pop_throughs, 0u) << god.first_failure;
  EXPECT_EQ(god.path_pop_throughs, 0u);
  EXPECT_GE(god.contact_ticks, god.ticks - 11);  // contact from the first tick under the top
  compare("thin slab", god, paper);
}

// A knife fin: two sheets meeting at a rim, sharing its vertices. The HIP enters the +x side
// near the rim, presses past the back side and slides along: the nearest feature is then the
// back side, which pushes a HIP through in Fig. 5.
TEST(CollisionResponses, AKnifeRimPopsThroughWhereTheGodObjectHolds) {
  Scene s(test::make_fin(8, 1, 1, 0.05f));
  std::vector<Vec3f> hips = line(Vec3f(0.05f, 0.9f, 0.5f), Vec3f(-0.02f, 0.9f, 0.5f), 30);  // in, and past the back
  append(hips, line(hips.back(), Vec3f(-0.02f, 0.85f, 0.8f), 100));
  append(hips, line(hips.back(), Vec3f(-0.02f, 1.05f, 0.6f), 100));  // over the rim, still behind the front
  append(hips, line(hips.back(), Vec3f(-0.02f, 0.9f, 0.3f), 100));   // down the back side, in free space
  append(hips, line(hips.back(), Vec3f(0.08f, 1.1f, 0.3f), 50));
  append(hips, line(hips.back(), Vec3f(0.01f, 0.95f, 0.2f), 50));  // onto the front again
  append(hips, line(hips.back(), Vec3f(-0.03f, 0.99f, 0.9f), 100));
  const test::RunStats god = s.run(hips), paper = s.run(hips, CollisionResponse::kPaper);
  EXPECT_EQ(god.pop_throughs, 0u) << god.first_failure;
  EXPECT_EQ(god.path_pop_throughs, 0u);
  EXPECT_GT(god.contact_ticks, god.ticks / 3);
  EXPECT_GT(compare("knife rim", god, paper), 0u) << "the scene no longer shows the paper's failure";
}

// Sharp ridges of 100 to 170 degrees, pressed beside and slid over and along.
TEST(CollisionResponses, SharpRidgeSlidesNeverPopThroughTheGodObject) {
  for (const float turn : {100.0f, 150.0f, 170.0f}) {
    Scene s(test::make_hinge(6, 6, 1, 0.5f, turn));
    std::vector<Vec3f> hips = line(Vec3f(0.5f, -0.1f, 0.05f), Vec3f(0.5f, -0.03f, -0.04f), 20);
    append(hips, line(hips.back(), Vec3f(0.6f, 0.05f, -0.06f), 100));
    append(hips, line(hips.back(), Vec3f(0.1f, 0.01f, -0.02f), 100));
    append(hips, line(hips.back(), Vec3f(0.8f, -0.2f, -0.2f), 100));
    const test::RunStats god = s.run(hips), paper = s.run(hips, CollisionResponse::kPaper);
    EXPECT_EQ(god.pop_throughs, 0u) << "turn " << turn << ": " << god.first_failure;
    EXPECT_EQ(god.path_pop_throughs, 0u) << "turn " << turn;
    EXPECT_GT(god.contact_ticks, 0u);
    char what[32];
    std::snprintf(what, sizeof what, "ridge of %.0f degrees", static_cast<double>(turn));
    compare(what, god, paper);
  }
}

// A slide over an open hole (left open: make_model fills none): the god-object goes around
// the real rim, as a finger would, slowly and at 15 median edges a tick.
TEST(CollisionResponses, ASlideOverAnOpenHoleNeverFallsIntoIt) {
  for (const std::uint32_t n : {8u, 96u}) {
    const std::int32_t lo = static_cast<std::int32_t>(3 * n / 8), hi = static_cast<std::int32_t>(5 * n / 8);
    Scene s(test::make_sheet(n, 0, 0, 1, 0, lo, hi));  // hole [0.375, 0.625]^2
    std::vector<Vec3f> hips = line(Vec3f(0.1f, 0.5f, 0.05f), Vec3f(0.1f, 0.5f, -0.02f), 10);
    append(hips, line(hips.back(), Vec3f(0.9f, 0.5f, -0.02f), n == 8 ? 160 : 5));
    const test::RunStats god = s.run(hips);
    EXPECT_EQ(god.pop_throughs, 0u) << n << ": " << god.first_failure;
    EXPECT_EQ(god.path_pop_throughs, 0u) << n;
    ContactDetector d(s.model.mesh, s.model.grid);
    d.reset(hips[0]);
    for (std::size_t i = 1; i < hips.size(); ++i) {
      const ContactReport r = d.detect(hips[i]);
      if (!r.contact) continue;
      EXPECT_GE(r.proxy.z(), -1e-6f) << n << ": proxy fell in at tick " << i;
      EXPECT_GE(r.normal.z(), 0.0f) << n << ": force would pull down at tick " << i;
    }
  }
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
         a.iterations == b.iterations && a.cells_visited == b.cells_visited && a.faces_tested == b.faces_tested &&
         a.path == b.path;
}

// In and out of a noisy sphere, and along under it.
std::vector<Vec3f> round_the_sphere(int ticks) {
  std::vector<Vec3f> hips;
  for (int k = 0; k < ticks; ++k) {
    const float phi = 0.01f * static_cast<float>(k);
    const float r = 0.9f + 0.25f * std::sin(0.037f * static_cast<float>(k));
    hips.push_back(Vec3f(r * std::cos(phi), r * std::sin(phi), 0.2f * std::sin(0.05f * static_cast<float>(k))));
  }
  return hips;
}

// warm() is a tick whose result is thrown away: a detector warmed before every tick, at the HIP
// extrapolated from the last two or at a wrong guess, reports every tick exactly as one never
// warmed, and allocates nothing.
TEST(HybridDetector, WarmingLeavesEveryTickAsItWas) {
  Scene s(make_noisy_sphere(3, 0.05f, 2));
  const std::vector<Vec3f> hips = round_the_sphere(3000);
  for (const bool good_guess : {true, false}) {
    HybridDetector plain(s.model.mesh, s.model.grid), warmed(s.model.mesh, s.model.grid);
    plain.reset(hips[0]);
    warmed.reset(hips[0]);
    std::uint32_t differ = 0, contact = 0;
    test::CountAllocations counting;
    for (std::size_t i = 1; i < hips.size(); ++i) {
      const Vec3f guess = i >= 2 ? Vec3f(2 * hips[i - 1] - hips[i - 2]) : hips[i - 1];
      warmed.warm(good_guess ? guess : Vec3f(-3 * guess));
      const ContactReport a = plain.detect(hips[i]), b = warmed.detect(hips[i]);
      differ += same_report(a, b) ? 0 : 1;
      contact += a.contact ? 1 : 0;
    }
    EXPECT_EQ(counting.stop().news, 0u);
    EXPECT_EQ(differ, 0u) << (good_guess ? "extrapolated" : "wrong") << " guesses";
    EXPECT_GT(contact, 1000u);
  }
}

TEST(HybridDetector, TickAllocatesNothing) {
  Scene s(make_noisy_sphere(4, 0.05f, 2));
  HybridDetector d(s.model.mesh, s.model.grid);
  const std::vector<Vec3f> hips = round_the_sphere(5000);
  d.reset(hips[0]);
  std::uint32_t contact = 0;
  test::CountAllocations counting;
  for (const Vec3f& p : hips) contact += d.detect(p).contact ? 1 : 0;
  EXPECT_EQ(counting.stop().news, 0u);
  EXPECT_GT(contact, 500u);
  EXPECT_LT(contact, 4800u);
}

}  // namespace
}  // namespace tangible
