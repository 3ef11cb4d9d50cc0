#include "tangible/spatial/tri_box_overlap.h"

#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "tangible/spatial/aabb.h"

namespace tangible {
namespace {

const Vec3d kLo(0, 0, 0);
const Vec3d kHi(1, 1, 1);

bool overlaps(const Vec3d& a, const Vec3d& b, const Vec3d& c) { return triangle_overlaps_box(kLo, kHi, a, b, c); }

bool inside_unit_box(const Vec3d& p) { return (p.array() >= 0.0).all() && (p.array() <= 1.0).all(); }

// Independent reference: Sutherland-Hodgman clipping of the triangle by the box's six
// half-spaces; a polygon left over means they share a point.
bool clipped_polygon_nonempty(const Vec3d& a, const Vec3d& b, const Vec3d& c, const Vec3d& lo, const Vec3d& hi) {
  std::vector<Vec3d> poly = {a, b, c};
  for (int axis = 0; axis < 3; ++axis) {
    for (int side = 0; side < 2; ++side) {
      // Keep sign * (p[axis] - plane) >= 0.
      const double plane = side == 0 ? lo[axis] : hi[axis];
      const double sign = side == 0 ? 1.0 : -1.0;
      std::vector<Vec3d> out;
      for (std::size_t i = 0; i < poly.size(); ++i) {
        const Vec3d& p = poly[i];
        const Vec3d& q = poly[(i + 1) % poly.size()];
        const double dp = sign * (p[axis] - plane);
        const double dq = sign * (q[axis] - plane);
        if (dp >= 0) out.push_back(p);
        if ((dp >= 0) != (dq >= 0)) out.push_back(p + (q - p) * (dp / (dp - dq)));
      }
      poly = std::move(out);
      if (poly.empty()) return false;
    }
  }
  return true;
}

TEST(TriBoxOverlap, VertexInsideOverlaps) {
  EXPECT_TRUE(overlaps({0.5, 0.5, 0.5}, {5, 5, 5}, {5, 6, 5}));
  EXPECT_TRUE(overlaps({0.1, 0.2, 0.3}, {0.4, 0.2, 0.3}, {0.1, 0.9, 0.3}));  // wholly inside
}

TEST(TriBoxOverlap, EdgeCrossingWithNoVertexInsideOverlaps) {
  const Vec3d a(-1, 0.5, 0.5), b(2, 0.5, 0.5), c(0.5, 10, 10);
  ASSERT_FALSE(inside_unit_box(a) || inside_unit_box(b) || inside_unit_box(c));
  EXPECT_TRUE(overlaps(a, b, c));
}

TEST(TriBoxOverlap, TriangleCuttingThroughBoxWithNoVertexOrEdgeInsideOverlaps) {
  // The plane z = 0.5 through the box; the edges are far outside (their lines never come
  // closer than y = -10 or the slanted sides at distance > 5 from the box).
  const Vec3d a(-20, -10, 0.5), b(20, -10, 0.5), c(0.5, 30, 0.5);
  for (const auto& [p, q] : {std::pair{a, b}, std::pair{b, c}, std::pair{c, a}}) {
    double t0 = 0, t1 = 1;
    ASSERT_FALSE(clip_segment_to_box(p, q - p, kLo, kHi, t0, t1)) << "an edge of the case crosses the box";
  }
  EXPECT_TRUE(overlaps(a, b, c));
}

TEST(TriBoxOverlap, NearMissOnBoxAxisIsSeparated) {
  const double gap = 1e-6;
  EXPECT_FALSE(overlaps({1 + gap, 0.5, 0.5}, {2, 2, -1}, {2, -1, 2}));
  EXPECT_TRUE(overlaps({1, 0.5, 0.5}, {2, 2, -1}, {2, -1, 2}));  // touching the face x = 1
  EXPECT_FALSE(overlaps({0.5, -gap, 0.5}, {2, -3, -1}, {-1, -2, 2}));
  EXPECT_FALSE(overlaps({0.5, 0.5, 1 + gap}, {2, -1, 3}, {-1, 2, 3}));
}

TEST(TriBoxOverlap, NearMissOnTriangleNormalIsSeparated) {
  // A big triangle in the plane x + y + z = c, centroid (c/3, c/3, c/3): its bounding box
  // covers the box, so only the normal can separate it from the corner (1, 1, 1).
  const auto tri = [](double c, Vec3d v[3]) {
    v[0] = {c + 10, -5, -5};
    v[1] = {-5, c + 10, -5};
    v[2] = {-5, -5, c + 10};
  };
  Vec3d v[3];
  tri(3.0 + 1e-6, v);
  EXPECT_FALSE(overlaps(v[0], v[1], v[2]));
  tri(3.0, v);
  EXPECT_TRUE(overlaps(v[0], v[1], v[2]));  // touches the corner (1, 1, 1)
  tri(3.0 - 1e-6, v);
  EXPECT_TRUE(overlaps(v[0], v[1], v[2]));
}

TEST(TriBoxOverlap, NearMissOnEdgeCrossAxisIsSeparated) {
  // The edge a-b runs along x + y = 2 + gap at z = 0.5, just past the box edge x = y = 1; the
  // triangle goes away from the box. The axis (1, 1, 0) = edge x Z separates it.
  const auto make = [](double gap, Vec3d v[3]) {
    v[0] = {2 + gap / 2, gap / 2, 0.5};
    v[1] = {gap / 2, 2 + gap / 2, 0.5};
    v[2] = {3, 3, -5};
  };
  Vec3d v[3];
  make(1e-6, v);
  // Neither the box axes nor the normal separate this case.
  const Vec3d tri_lo = v[0].cwiseMin(v[1]).cwiseMin(v[2]), tri_hi = v[0].cwiseMax(v[1]).cwiseMax(v[2]);
  ASSERT_TRUE((tri_lo.array() <= 1.0).all() && (tri_hi.array() >= 0.0).all());
  const Vec3d n = (v[1] - v[0]).cross(v[2] - v[0]);
  double below = 0, above = 0;
  for (int corner = 0; corner < 8; ++corner) {
    const Vec3d p(corner & 1, (corner >> 1) & 1, (corner >> 2) & 1);
    const double s = n.dot(p - v[0]);
    below = std::min(below, s);
    above = std::max(above, s);
  }
  ASSERT_TRUE(below < 0 && above > 0) << "the plane must cut the box in this case";
  EXPECT_FALSE(overlaps(v[0], v[1], v[2]));
  make(0.0, v);
  EXPECT_TRUE(overlaps(v[0], v[1], v[2]));  // the edge touches the box edge at (1, 1, 0.5)
}

TEST(TriBoxOverlap, TouchingCountsAsOverlap) {
  EXPECT_TRUE(overlaps({1, 1, 1}, {2, 1, 1}, {2, 2, 3}));                // a vertex on the corner
  EXPECT_TRUE(overlaps({-1, 1, 1}, {2, 1, 1}, {0.5, 2, 3}));             // an edge along the box edge
  EXPECT_TRUE(overlaps({-1, -1, 1}, {3, -1, 1}, {0.5, 3, 1}));           // coplanar with the face z = 1
  EXPECT_TRUE(overlaps({0.5, 0.5, 0}, {0.7, 0.5, -2}, {0.5, 0.8, -2}));  // a vertex on a face
  EXPECT_FALSE(overlaps({-1, -1, 1.0000001}, {3, -1, 1.0000001}, {0.5, 3, 1.0000001}));
}

TEST(TriBoxOverlap, DegenerateTrianglesActAsSegmentsAndPoints) {
  EXPECT_TRUE(overlaps({-1, 0.5, 0.5}, {2, 0.5, 0.5}, {0.5, 0.5, 0.5}));  // collinear, crossing
  // Collinear along x + y = 2.5 (misses the corner region x + y <= 2).
  EXPECT_FALSE(overlaps({2.5, 0, 0.5}, {0, 2.5, 0.5}, {1.25, 1.25, 0.5}));
  EXPECT_TRUE(overlaps({0.3, 0.3, 0.3}, {0.3, 0.3, 0.3}, {0.3, 0.3, 0.3}));   // a point inside
  EXPECT_FALSE(overlaps({1.5, 0.3, 0.3}, {1.5, 0.3, 0.3}, {1.5, 0.3, 0.3}));  // a point outside
}

TEST(TriBoxOverlap, AgreesWithPolygonClippingOnRandomTriangles) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double eps = 1e-9;
  int hits = 0, misses = 0;
  for (int i = 0; i < 20000; ++i) {
    const Vec3d centre(3 * unit(rng) - 1, 3 * unit(rng) - 1, 3 * unit(rng) - 1);
    const double size = 3 * unit(rng) * unit(rng);
    Vec3d v[3];
    for (Vec3d& p : v) p = centre + size * Vec3d(unit(rng) - 0.5, unit(rng) - 0.5, unit(rng) - 0.5);
    const bool surely_in =
        clipped_polygon_nonempty(v[0], v[1], v[2], kLo + Vec3d::Constant(eps), kHi - Vec3d::Constant(eps));
    const bool maybe_in =
        clipped_polygon_nonempty(v[0], v[1], v[2], kLo - Vec3d::Constant(eps), kHi + Vec3d::Constant(eps));
    if (surely_in != maybe_in) continue;  // within eps of touching: the reference cannot say
    EXPECT_EQ(overlaps(v[0], v[1], v[2]), surely_in) << "case " << i;
    (surely_in ? hits : misses)++;
  }
  EXPECT_GT(hits, 1000);
  EXPECT_GT(misses, 1000);
}

TEST(TriBoxOverlap, FloatOverloadMatchesDouble) {
  const Vec3f a(0.25f, -1.0f, 0.5f), b(0.25f, 2.0f, 0.5f), c(3.0f, 0.5f, 0.5f);
  const Vec3d lo(0, 0, 0), hi(0.25, 1, 1);
  EXPECT_TRUE(triangle_overlaps_box(lo, hi, a, b, c));  // the edge a-b lies on the face x = 0.25
  EXPECT_FALSE(triangle_overlaps_box(lo, Vec3d(0.2499999, 1, 1), a, b, c));
}

TEST(Aabb, ExtendsContainsAndClipsSegments) {
  Aabb box;
  EXPECT_TRUE(box.empty());
  box.extend(Vec3f(0, 0, 0));
  box.extend(Vec3f(1, 2, 3));
  EXPECT_FALSE(box.empty());
  EXPECT_TRUE(box.contains(Vec3f(1, 2, 3)));  // closed
  EXPECT_FALSE(box.contains(Vec3f(1, 2, 3.0001f)));
  float t0 = -1, t1 = -1;
  ASSERT_TRUE(box.clip_segment(Vec3f(-1, 1, 1), Vec3f(3, 1, 1), t0, t1));
  EXPECT_FLOAT_EQ(t0, 0.25f);
  EXPECT_FLOAT_EQ(t1, 0.5f);
  EXPECT_FALSE(box.clip_segment(Vec3f(-1, 3, 1), Vec3f(3, 3, 1), t0, t1));      // parallel, outside the y slab
  ASSERT_TRUE(box.clip_segment(Vec3f(0.5f, 1, 1), Vec3f(0.5f, 1, 1), t0, t1));  // a point inside
  EXPECT_EQ(t0, 0.0f);
  EXPECT_EQ(t1, 1.0f);
  Aabb other;
  other.extend(Vec3f(-2, 5, 1));
  box.extend(other);
  EXPECT_EQ(box.min, Vec3f(-2, 0, 0));
  EXPECT_EQ(box.max, Vec3f(1, 5, 3));
}

}  // namespace
}  // namespace tangible
