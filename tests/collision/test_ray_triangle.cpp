// Watertight segment-triangle test: exact cases, orientation, agreement with the oracle's
// exact predicates, and no leaks through shared edges and vertices of a fan.
#include "tangible/collision/ray_triangle.h"

#include <random>

#include <gtest/gtest.h>

#include "collision_fixtures.h"

namespace tangible {
namespace {

TEST(SegmentTriangle, HitsInteriorWithParameterAndBarycentrics) {
  const Vec3f a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  const SegmentQuery q = make_segment_query(Vec3f(0.25f, 0.5f, 1), Vec3f(0.25f, 0.5f, -3));
  SegmentHit h;
  ASSERT_TRUE(intersect_segment_triangle(q, a, b, c, h));
  EXPECT_DOUBLE_EQ(h.t, 0.25);
  EXPECT_NEAR(h.b0, 0.25, 1e-15);
  EXPECT_NEAR(h.b1, 0.25, 1e-15);
  EXPECT_NEAR(h.b2, 0.5, 1e-15);
  EXPECT_TRUE(h.front);  // going down against the +z normal
}

TEST(SegmentTriangle, BackSideWhenMovingAlongTheNormal) {
  const SegmentQuery q = make_segment_query(Vec3f(0.2f, 0.2f, -1), Vec3f(0.2f, 0.2f, 1));
  SegmentHit h;
  ASSERT_TRUE(intersect_segment_triangle(q, Vec3f(0, 0, 0), Vec3f(1, 0, 0), Vec3f(0, 1, 0), h));
  EXPECT_FALSE(h.front);
  EXPECT_DOUBLE_EQ(h.t, 0.5);
}

TEST(SegmentTriangle, MissesOutsideTheParameterRange) {
  const Vec3f a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  SegmentHit h;
  EXPECT_FALSE(intersect_segment_triangle(make_segment_query(Vec3f(0.2f, 0.2f, 2), Vec3f(0.2f, 0.2f, 1)), a, b, c, h));
  EXPECT_FALSE(
      intersect_segment_triangle(make_segment_query(Vec3f(0.2f, 0.2f, -1), Vec3f(0.2f, 0.2f, -2)), a, b, c, h));
  EXPECT_FALSE(intersect_segment_triangle(make_segment_query(Vec3f(0.8f, 0.8f, 1), Vec3f(0.8f, 0.8f, -1)), a, b, c, h));
  // Starting exactly on the plane counts; starting a hair behind it counts only with t_min < 0.
  EXPECT_TRUE(intersect_segment_triangle(make_segment_query(Vec3f(0.2f, 0.2f, 0), Vec3f(0.2f, 0.2f, -1)), a, b, c, h));
  const SegmentQuery behind = make_segment_query(Vec3f(0.2f, 0.2f, -1e-7f), Vec3f(0.2f, 0.2f, -1));
  EXPECT_FALSE(intersect_segment_triangle(behind, a, b, c, h, 0.0));
  EXPECT_TRUE(intersect_segment_triangle(behind, a, b, c, h, -1e-6));
  const SegmentQuery short_of = make_segment_query(Vec3f(0.2f, 0.2f, 1), Vec3f(0.2f, 0.2f, 1e-7f));
  EXPECT_FALSE(intersect_segment_triangle(short_of, a, b, c, h));
  EXPECT_TRUE(intersect_segment_triangle(short_of, a, b, c, h, 0.0, 1 + 1e-6));
}

TEST(SegmentTriangle, DegenerateSegmentNeverHits) {
  SegmentHit h;
  const SegmentQuery q = make_segment_query(Vec3f(0.2f, 0.2f, 0), Vec3f(0.2f, 0.2f, 0));
  EXPECT_FALSE(q.valid);
  EXPECT_FALSE(intersect_segment_triangle(q, Vec3f(0, 0, 0), Vec3f(1, 0, 0), Vec3f(0, 1, 0), h));
  const float nan = std::numeric_limits<float>::quiet_NaN();
  EXPECT_FALSE(make_segment_query(Vec3f(nan, 0, 0), Vec3f(0, 0, 1)).valid);
}

TEST(SegmentTriangle, AgreesWithExactOracleAndGeometricNormalOnRandomCases) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-1, 1);
  int hits = 0;
  for (int k = 0; k < 4000; ++k) {
    const Vec3f a(u(rng), u(rng), u(rng)), b(u(rng), u(rng), u(rng)), c(u(rng), u(rng), u(rng));
    const Vec3f p0(u(rng), u(rng), u(rng)), p1(u(rng), u(rng), u(rng));
    const std::vector<float> pos{a.x(), a.y(), a.z(), b.x(), b.y(), b.z(), c.x(), c.y(), c.z()};
    const std::vector<std::uint32_t> faces{0, 1, 2};
    const PopThroughOracle exact(pos, faces);
    SegmentHit h;
    const bool hit = intersect_segment_triangle(make_segment_query(p0, p1), a, b, c, h);
    const Vec3d n = (b.cast<double>() - a.cast<double>()).cross(c.cast<double>() - a.cast<double>());
    const Vec3d d = p1.cast<double>() - p0.cast<double>();
    const double dn = d.dot(n);
    // Front crossings per the oracle's exact predicates: equal to front hits here.
    EXPECT_EQ(hit && h.front, exact.count_front_crossings(p0, p1) == 1) << "case " << k;
    EXPECT_EQ(hit && !h.front, exact.count_front_crossings(p1, p0) == 1) << "case " << k;
    if (hit) {
      ++hits;
      EXPECT_EQ(h.front, dn < 0);
      const Vec3d x = p0.cast<double>() + h.t * d;
      const Vec3d y = h.b0 * a.cast<double>() + h.b1 * b.cast<double>() + h.b2 * c.cast<double>();
      EXPECT_LT((x - y).norm(), 1e-9);
    }
  }
  EXPECT_GT(hits, 200);
}

// Segments through the fan's shared spokes and its centre, exactly and a few ulps off, from
// many directions: at least one face is hit, and never more than two off the centre.
TEST(SegmentTriangle, WatertightThroughSharedEdgesAndVertexOfAFan) {
  const TriangleMesh fan = test::make_fan();
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> k(-48, 48);
  auto count_hits = [&](const Vec3f& p0, const Vec3f& p1) {
    const SegmentQuery q = make_segment_query(p0, p1);
    int n = 0;
    for (std::uint32_t f = 0; f < fan.face_count(); ++f) {
      SegmentHit h;
      n += intersect_segment_triangle(q, fan.position(fan.faces[3 * f]), fan.position(fan.faces[3 * f + 1]),
                                      fan.position(fan.faces[3 * f + 2]), h)
               ? 1
               : 0;
    }
    return n;
  };
  int cases = 0;
  for (int spoke = 0; spoke < 8; ++spoke) {
    const Vec3f rim = fan.position(static_cast<VertexId>(spoke + 1));
    for (int s = 1; s < 16; ++s) {
      const Vec3f on_edge = rim * (static_cast<float>(s) / 16.0f);  // exactly on the spoke
      for (int trial = 0; trial < 40; ++trial) {
        const Vec3f d(static_cast<float>(k(rng)) / 64.0f, static_cast<float>(k(rng)) / 64.0f, 1.0f);
        const int n = count_hits(on_edge + d, on_edge - d);  // passes exactly through on_edge
        EXPECT_GE(n, 1) << "spoke " << spoke << " s " << s;
        EXPECT_LE(n, 2);
        // A few ulps either side of the edge: still no leak.
        for (const float eps : {1e-7f, -1e-7f, 3e-8f, -3e-8f}) {
          const Vec3f off = on_edge + Vec3f(-rim.y(), rim.x(), 0) * eps;
          EXPECT_GE(count_hits(off + d, off - d), 1);
        }
        ++cases;
      }
    }
  }
  for (int trial = 0; trial < 200; ++trial) {
    const Vec3f d(static_cast<float>(k(rng)) / 64.0f, static_cast<float>(k(rng)) / 64.0f, 1.0f);
    EXPECT_GE(count_hits(d, -d), 1) << "through the centre vertex";
  }
  EXPECT_EQ(cases, 8 * 15 * 40);
}

}  // namespace
}  // namespace tangible
