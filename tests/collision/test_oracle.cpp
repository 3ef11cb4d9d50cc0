// The pop-through oracle: exact crossings (shared edges, points on the plane), each verdict
// on hand-made cases, no false alarm on legitimate slides, BVH against brute force.
#include "tangible/collision/pop_through_oracle.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "collision_fixtures.h"
#include "tangible/collision/ray_triangle.h"
#include "tangible/mesh/generate.h"

namespace tangible {
namespace {

PopThroughOracle oracle_of(const TriangleMesh& m) { return PopThroughOracle(m.positions, m.faces); }

TEST(PopThroughOracle, FrontCrossingWithoutContactIsAPopThrough) {
  const PopThroughOracle o = oracle_of(test::make_sheet(4, 0, 0, 1, 0));
  const Vec3f above(0.3f, 0.4f, 0.1f), below(0.31f, 0.4f, -0.1f);
  EXPECT_EQ(o.check(above, below, false, below).verdict, PopThrough::kCrossedWithoutContact);
  EXPECT_EQ(o.check(above, below, true, Vec3f(0.31f, 0.4f, 0)).verdict, PopThrough::kNone);
  EXPECT_EQ(o.check(above, Vec3f(0.5f, 0.5f, 0.01f), false, Vec3f(0.5f, 0.5f, 0.01f)).verdict, PopThrough::kNone);
}

// The path rule: the proxy's path (and a free tick's path to the HIP) enters no face from its
// front with its end more than 1e-5 of the bounding-box diagonal behind that face's plane.
TEST(PopThroughOracle, PathRuleFlagsAPathThatEndsBehindAFaceItEntered) {
  const PopThroughOracle o = oracle_of(test::make_sheet(4, 0, 0, 1, 0));
  const double tol = o.path_tolerance();
  EXPECT_NEAR(tol, 1e-5 * std::sqrt(2.0), 1e-9);
  const Vec3f above(0.3f, 0.4f, 0.1f), below(0.31f, 0.4f, -0.1f);
  // A proxy that went through, in contact or not.
  EXPECT_EQ(o.check_path(above, below, true, below).verdict, PopThrough::kPathThroughSurface);
  EXPECT_EQ(o.check_path(above, below, false, below).verdict, PopThrough::kPathThroughSurface);
  // In contact the proxy stopped in front: its path is clear, wherever the HIP went.
  EXPECT_EQ(o.check_path(above, below, true, Vec3f(0.31f, 0.4f, 1e-4f)).verdict, PopThrough::kNone);
  // A free tick is judged on its path to the HIP too.
  EXPECT_EQ(o.check_path(above, below, false, above).verdict, PopThrough::kPathThroughSurface);
  // An end behind the plane by less than the tolerance is on the surface, not through it.
  const float hair = static_cast<float>(0.5 * tol);
  EXPECT_EQ(o.check_path(above, Vec3f(0.31f, 0.4f, -hair), true, Vec3f(0.31f, 0.4f, -hair)).verdict, PopThrough::kNone);
  // From behind out through the back is no crossing.
  EXPECT_EQ(o.check_path(below, above, false, above).verdict, PopThrough::kNone);
}

// A proxy that slides over a convex ridge and whose straight path cuts under it passes behind
// the first slope: the rule counts it (the god-object keeps its tick's move one checked chord).
TEST(PopThroughOracle, PathRuleCountsAChordUnderARidge) {
  const PopThroughOracle o = oracle_of(test::make_hinge(8, 4, 1, 0.5f, 60));
  const Vec3f on_flat(0.5f, -0.05f, 1e-4f);
  const float c = std::cos(60.0f * 3.14159265f / 180.0f), s = std::sin(60.0f * 3.14159265f / 180.0f);
  const Vec3f on_slope = Vec3f(0.5f, 0.1f * c, -0.1f * s) + 1e-4f * Vec3f(0, s, c);
  EXPECT_EQ(o.check_path(on_flat, on_slope, true, on_slope).verdict, PopThrough::kPathThroughSurface);
  const Vec3f over(0.5f, 0.0f, 0.05f);
  EXPECT_EQ(o.check_path(on_flat, over, true, over).verdict, PopThrough::kNone);
  EXPECT_EQ(o.check_path(over, on_slope, true, on_slope).verdict, PopThrough::kNone);
}

TEST(PopThroughOracle, BackToFrontCrossingIsNotAPopThrough) {
  const PopThroughOracle o = oracle_of(test::make_sheet(4, 0, 0, 1, 0));
  EXPECT_FALSE(o.is_pop_through(Vec3f(0.3f, 0.4f, -0.1f), Vec3f(0.3f, 0.4f, 0.1f), false, Vec3f(0.3f, 0.4f, 0.1f)));
}

TEST(PopThroughOracle, MotionStartingOrEndingOnTheSurfaceCounts) {
  const PopThroughOracle o = oracle_of(test::make_sheet(4, 0, 0, 1, 0));
  const Vec3f on(0.3f, 0.4f, 0);
  EXPECT_NE(o.first_front_crossing(on, Vec3f(0.3f, 0.45f, -0.1f)), kInvalidId);  // from the surface inwards
  EXPECT_EQ(o.first_front_crossing(on, Vec3f(0.3f, 0.45f, 0.1f)), kInvalidId);   // from it outwards
  EXPECT_NE(o.first_front_crossing(Vec3f(0.3f, 0.4f, 0.2f), on), kInvalidId);    // onto it
  EXPECT_EQ(o.first_front_crossing(on, Vec3f(0.4f, 0.4f, 0)), kInvalidId);       // along it
}

TEST(PopThroughOracle, SegmentsThroughSharedEdgesAndVerticesAreCaught) {
  const PopThroughOracle o = oracle_of(test::make_fan());
  for (int spoke = 0; spoke < 8; ++spoke) {
    const float a = 0.785398163f * static_cast<float>(spoke);
    const Vec3f on(std::cos(a) * 0.5f, std::sin(a) * 0.5f, 0);
    const Vec3f tilt(0.0625f * static_cast<float>(spoke % 3), -0.03125f * static_cast<float>(spoke % 2), 0.5f);
    const std::uint32_t n = o.count_front_crossings(on + tilt, on - tilt);
    EXPECT_GE(n, 1u) << spoke;
    EXPECT_LE(n, 2u) << spoke;
  }
  EXPECT_GE(o.count_front_crossings(Vec3f(0.125f, -0.25f, 1), Vec3f(-0.125f, 0.25f, -1)), 1u);  // through the centre
}

// An endpoint exactly on a tilted plane, and one float step in front of it: only exact
// arithmetic tells them apart.
TEST(PopThroughOracle, ExactPredicatesDecidePointsOnATiltedPlane) {
  const std::vector<float> pos{1, 0, 0, 0, 1, 0, 0, 0, 1};
  const std::vector<std::uint32_t> faces{0, 1, 2};  // plane x + y + z = 1, front towards +(1,1,1)
  const PopThroughOracle o(pos, faces);
  const Vec3f on(0.25f, 0.25f, 0.5f);
  const Vec3f start(1, 1, 1);
  EXPECT_NE(o.first_front_crossing(start, on), kInvalidId);
  const Vec3f just_in_front(0.25f, 0.25f, std::nextafter(0.5f, 1.0f));
  EXPECT_EQ(o.first_front_crossing(start, just_in_front), kInvalidId);
  const Vec3f just_behind(0.25f, 0.25f, std::nextafter(0.5f, 0.0f));
  EXPECT_NE(o.first_front_crossing(start, just_behind), kInvalidId);
}

TEST(PopThroughOracle, ProxyThatJumpedToTheBackOfAThinWallIsFlagged) {
  const PopThroughOracle o = oracle_of(test::make_slab(4, 1, 0.02f));
  const Vec3f last_proxy(0.4f, 0.4f, 0.01f);  // on the top face
  const Vec3f hip(0.41f, 0.4f, -0.006f);      // inside the slab, nearer the bottom
  const PopThroughCheck jump = o.check(last_proxy, hip, true, Vec3f(0.41f, 0.4f, -0.01f));
  EXPECT_EQ(jump.verdict, PopThrough::kProxyOnFarSide);
  EXPECT_EQ(o.check(last_proxy, hip, true, Vec3f(0.41f, 0.4f, 0.01f)).verdict, PopThrough::kNone);
  // Struck from free space: the first front face crossed is the top; a proxy on the bottom is a pop-through.
  EXPECT_EQ(o.check(Vec3f(0.4f, 0.4f, 0.2f), Vec3f(0.4f, 0.4f, -0.004f), true, Vec3f(0.4f, 0.4f, -0.01f)).verdict,
            PopThrough::kProxyOnFarSide);
}

TEST(PopThroughOracle, SlidesOverConvexRidgesAndConcaveCreasesAreNotFlagged) {
  for (const float turn : {40.0f, 90.0f, -60.0f}) {
    const PopThroughOracle o = oracle_of(test::make_hinge(4, 4, 1, 0.5f, turn));
    const float th = turn * 3.14159265f / 180.0f;
    const Vec3f last_proxy(0.5f, -0.05f, 0);
    const float s = 0.1f, d = 0.01f;
    const Vec3f on_slope(0.5f, s * std::cos(th), -s * std::sin(th));
    const Vec3f normal(0, std::sin(th), std::cos(th));
    const Vec3f hip = on_slope - d * normal;
    EXPECT_EQ(o.check(last_proxy, hip, true, on_slope).verdict, PopThrough::kNone) << turn;
  }
}

TEST(PopThroughOracle, BvhFindsWhatBruteForceFinds) {
  const TriangleMesh sphere = make_noisy_sphere(3, 0.05f, 8);
  const PopThroughOracle o = oracle_of(sphere);
  std::mt19937 rng(12);
  std::uniform_real_distribution<float> u(-1.3f, 1.3f);
  std::uint32_t total = 0;
  for (int k = 0; k < 300; ++k) {
    const Vec3f p(u(rng), u(rng), u(rng)), q(u(rng), u(rng), u(rng));
    const SegmentQuery sq = make_segment_query(p, q);
    std::uint32_t brute = 0;
    for (std::uint32_t f = 0; f < sphere.face_count(); ++f) {
      SegmentHit h;
      if (intersect_segment_triangle(sq, sphere.position(sphere.faces[3 * f]), sphere.position(sphere.faces[3 * f + 1]),
                                     sphere.position(sphere.faces[3 * f + 2]), h) &&
          h.front)
        ++brute;
    }
    EXPECT_EQ(o.count_front_crossings(p, q), brute) << k;
    total += brute;
  }
  EXPECT_GT(total, 100u);
}

}  // namespace
}  // namespace tangible
