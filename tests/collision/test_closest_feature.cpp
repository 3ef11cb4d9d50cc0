// Closest points on triangles and segments, plane projections: regions and distances against
// references computed here a different way.
#include "tangible/collision/closest_feature.h"

#include <algorithm>
#include <random>

#include <gtest/gtest.h>

namespace tangible {
namespace {

const Vec3d kA(0, 0, 0), kB(2, 0, 0), kC(0, 2, 0);

TEST(ClosestPointOnTriangle, ReportsEachRegion) {
  struct Case {
    Vec3d p;
    TriangleRegion region;
    int index;
    Vec3d expect;
  };
  const Case cases[] = {
      {{0.5, 0.5, 3}, TriangleRegion::kInterior, 0, {0.5, 0.5, 0}},
      {{-1, -1, 1}, TriangleRegion::kVertex, 0, kA},
      {{3, -1, 0}, TriangleRegion::kVertex, 1, kB},
      {{-1, 3, 0}, TriangleRegion::kVertex, 2, kC},
      {{1, -1, 0}, TriangleRegion::kEdge, 0, {1, 0, 0}},  // ab
      {{2, 2, -1}, TriangleRegion::kEdge, 1, {1, 1, 0}},  // bc
      {{-1, 1, 0}, TriangleRegion::kEdge, 2, {0, 1, 0}},  // ca
  };
  for (const Case& c : cases) {
    const TrianglePoint r = closest_point_on_triangle(c.p, kA, kB, kC);
    EXPECT_EQ(r.region, c.region) << c.p.transpose();
    EXPECT_EQ(r.index, c.index) << c.p.transpose();
    EXPECT_LT((r.point - c.expect).norm(), 1e-15);
    const Vec3d from_bary = r.barycentric[0] * kA + r.barycentric[1] * kB + r.barycentric[2] * kC;
    EXPECT_LT((from_bary - r.point).norm(), 1e-15);
  }
}

TEST(ClosestPointOnTriangle, MatchesDenseReferenceOnRandomPoints) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-2, 2);
  for (int k = 0; k < 2000; ++k) {
    const Vec3d a(u(rng), u(rng), u(rng)), b(u(rng), u(rng), u(rng)), c(u(rng), u(rng), u(rng)),
        p(u(rng), u(rng), u(rng));
    const TrianglePoint r = closest_point_on_triangle(p, a, b, c);
    // Reference: minimum over the plane foot (if inside, by the Gram system) and the edges.
    double ref = std::numeric_limits<double>::infinity();
    const Vec3d e0 = b - a, e1 = c - a, w = p - a;
    const double d00 = e0.dot(e0), d01 = e0.dot(e1), d11 = e1.dot(e1), den = d00 * d11 - d01 * d01;
    const double v = (d11 * w.dot(e0) - d01 * w.dot(e1)) / den, t = (d00 * w.dot(e1) - d01 * w.dot(e0)) / den;
    if (v >= 0 && t >= 0 && v + t <= 1) ref = (p - (a + v * e0 + t * e1)).norm();
    for (const auto& [s, e] : {std::pair{a, b}, std::pair{b, c}, std::pair{c, a}}) {
      const double tt = std::clamp((p - s).dot(e - s) / (e - s).squaredNorm(), 0.0, 1.0);
      ref = std::min(ref, (p - (s + tt * (e - s))).norm());
    }
    EXPECT_NEAR(std::sqrt(r.distance_squared), ref, 1e-12) << "case " << k;
    EXPECT_NEAR((r.point - p).norm(), ref, 1e-12);
  }
}

TEST(ClosestPointOnTriangle, DegenerateTriangleGivesAnEdgePoint) {
  const TrianglePoint r = closest_point_on_triangle(Vec3d(1, 1, 0), Vec3d(0, 0, 0), Vec3d(1, 0, 0), Vec3d(2, 0, 0));
  EXPECT_NEAR(std::sqrt(r.distance_squared), 1.0, 1e-15);
  EXPECT_NE(r.region, TriangleRegion::kInterior);
}

TEST(ClosestPointOnSegment, ProjectionInsideOnlyBetweenTheEnds) {
  const Vec3d a(0, 0, 0), b(2, 0, 0);
  SegmentPoint s = closest_point_on_segment(Vec3d(1, 1, 0), a, b);
  EXPECT_TRUE(s.inside);
  EXPECT_DOUBLE_EQ(s.t, 0.5);
  EXPECT_DOUBLE_EQ(s.distance_squared, 1.0);
  s = closest_point_on_segment(Vec3d(3, 1, 0), a, b);
  EXPECT_FALSE(s.inside);
  EXPECT_DOUBLE_EQ(s.t, 1.0);
  EXPECT_DOUBLE_EQ(s.distance_squared, 2.0);
  s = closest_point_on_segment(Vec3d(0, 1, 0), a, b);  // projection exactly on an end
  EXPECT_TRUE(s.inside);
  EXPECT_FALSE(closest_point_on_segment(Vec3d(0, 1, 0), a, a).inside);
}

TEST(SignedDistanceToPlane, PositiveOnTheNormalSide) {
  EXPECT_DOUBLE_EQ(signed_distance_to_plane(Vec3d(0, 0, 2), Vec3d(5, 5, 0), Vec3d(0, 0, 1)), 2.0);
  EXPECT_DOUBLE_EQ(signed_distance_to_plane(Vec3d(0, 0, -2), Vec3d(5, 5, 0), Vec3d(0, 0, 1)), -2.0);
}

TEST(ProjectOntoTrianglePlane, FootBarycentricsAndInsideTest) {
  const PlaneProjection in = project_onto_triangle_plane(Vec3d(0.5, 0.5, -3), kA, kB, kC);
  ASSERT_TRUE(in.valid);
  EXPECT_TRUE(in.inside);
  EXPECT_DOUBLE_EQ(in.signed_distance, -3.0);
  EXPECT_LT((in.point - Vec3d(0.5, 0.5, 0)).norm(), 1e-15);
  EXPECT_NEAR(in.barycentric[0], 0.5, 1e-15);
  EXPECT_NEAR(in.barycentric[1], 0.25, 1e-15);
  EXPECT_NEAR(in.barycentric[2], 0.25, 1e-15);
  EXPECT_FALSE(project_onto_triangle_plane(Vec3d(1.5, 1.5, 1), kA, kB, kC).inside);
  EXPECT_TRUE(project_onto_triangle_plane(Vec3d(1, 1, 1), kA, kB, kC).inside);              // on edge bc
  EXPECT_FALSE(project_onto_triangle_plane(Vec3d(1, 1, 1), kA, kB, Vec3d(4, 0, 0)).valid);  // zero area
}

}  // namespace
}  // namespace tangible
