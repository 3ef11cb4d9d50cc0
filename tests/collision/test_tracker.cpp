// Algorithm 1 on hand-made meshes (face, edge and vertex regions, boundary, non-manifold,
// ties, iteration bound) and against brute force on a noisy sphere.
#include "tangible/collision/active_primitive_tracker.h"

#include <algorithm>
#include <random>

#include <gtest/gtest.h>

#include "collision_fixtures.h"
#include "tangible/mesh/generate.h"

namespace tangible {
namespace {

using test::brute_force_closest;

PrimitiveRef face_under(const HapticMesh& m, const Vec3f& on_surface) {
  const test::ReferenceFeature r = brute_force_closest(m, on_surface.cast<double>());
  EXPECT_EQ(r.primitive.kind, PrimitiveKind::kFace);
  return r.primitive;
}

TEST(ActivePrimitiveTracker, FaceInteriorConvergesAtOnce) {
  const HapticModel model = test::make_model(test::make_sheet(4, 0, 0, 1, 0));
  ActivePrimitiveTracker tracker(model.mesh);
  const PrimitiveRef f = face_under(model.mesh, Vec3f(0.3f, 0.4f, 0));
  const TrackResult r = tracker.track(f, Vec3f(0.3f, 0.4f, -0.05f));
  EXPECT_EQ(r.primitive, f);
  EXPECT_TRUE(r.collision);
  EXPECT_TRUE(r.converged);
  EXPECT_EQ(r.iterations, 1u);
  EXPECT_NEAR(r.distance, 0.05, 1e-7);
  EXPECT_LT((r.projection - Vec3d(0.3f, 0.4f, 0)).norm(), 1e-7);
  EXPECT_NEAR(r.normal.z(), 1.0, 1e-6);
  double sum = 0;
  for (const double w : r.support_weights) sum += w;
  EXPECT_NEAR(sum, 1.0, 1e-12);
}

TEST(ActivePrimitiveTracker, HipAboveTheSurfaceIsNoCollision) {
  const HapticModel model = test::make_model(test::make_sheet(4, 0, 0, 1, 0));
  ActivePrimitiveTracker tracker(model.mesh);
  const PrimitiveRef f = face_under(model.mesh, Vec3f(0.3f, 0.4f, 0));
  const TrackResult r = tracker.track(f, Vec3f(0.3f, 0.4f, 0.05f));
  EXPECT_EQ(r.primitive, f);
  EXPECT_FALSE(r.collision);
}

TEST(ActivePrimitiveTracker, WalksAcrossTheSheetToTheFaceUnderTheHip) {
  const HapticModel model = test::make_model(test::make_sheet(8, 0, 0, 1, 0));
  ActivePrimitiveTracker tracker(model.mesh);
  const PrimitiveRef start = face_under(model.mesh, Vec3f(0.03f, 0.02f, 0));
  const Vec3f hip(0.91f, 0.83f, -0.01f);
  const TrackResult r = tracker.track(start, hip);
  EXPECT_EQ(r.primitive, face_under(model.mesh, Vec3f(0.91f, 0.83f, 0)));
  EXPECT_TRUE(r.collision);
  EXPECT_TRUE(r.converged);
  EXPECT_GT(r.iterations, 2u);
  EXPECT_LT((r.projection - Vec3d(0.91f, 0.83f, 0)).norm(), 1e-7);
}

TEST(ActivePrimitiveTracker, ConcaveCreaseGivesTheCreaseEdge) {
  const HapticModel model = test::make_model(test::make_hinge(4, 2, 1, 0.5f, -60));
  const HapticMesh& m = model.mesh;
  ActivePrimitiveTracker tracker(m);
  const Vec3f hip(0.4f, 0.02f, -0.05f);  // in the wedge under the crease: no face projection inside
  const TrackResult r = tracker.track(face_under(m, Vec3f(0.4f, -0.1f, 0)), hip);
  const EdgeId crease =
      test::edge_between(m, test::vertex_at(m, Vec3f(0.25f, 0, 0)), test::vertex_at(m, Vec3f(0.5f, 0, 0)));
  ASSERT_NE(crease, kInvalidId);
  EXPECT_EQ(r.primitive, (PrimitiveRef{PrimitiveKind::kEdge, crease}));
  EXPECT_TRUE(r.collision);
  EXPECT_LT((r.projection - Vec3d(0.4f, 0, 0)).norm(), 1e-7);
  EXPECT_NEAR(r.distance, std::hypot(0.02, 0.05), 1e-7);
  EXPECT_EQ(r.primitive, brute_force_closest(m, hip.cast<double>()).primitive);
}

TEST(ActivePrimitiveTracker, InsideCornerGivesTheCornerVertex) {
  const HapticModel model = test::make_model(test::make_inside_corner());
  const HapticMesh& m = model.mesh;
  ActivePrimitiveTracker tracker(m);
  const Vec3f hip(-0.05f, -0.04f, -0.03f);
  const TrackResult r = tracker.track(face_under(m, Vec3f(0.3f, 0.2f, 0)), hip);
  EXPECT_EQ(r.primitive, (PrimitiveRef{PrimitiveKind::kVertex, test::vertex_at(m, Vec3f(0, 0, 0))}));
  EXPECT_TRUE(r.collision);
  EXPECT_LT(r.projection.norm(), 1e-12);
  EXPECT_EQ(r.primitive, brute_force_closest(m, hip.cast<double>()).primitive);
}

TEST(ActivePrimitiveTracker, BoundaryEdgeHoldsAnHipBeyondTheRim) {
  const HapticModel model = test::make_model(test::make_sheet(4, 0, 0, 1, 0));
  const HapticMesh& m = model.mesh;
  ActivePrimitiveTracker tracker(m);
  const EdgeId rim =
      test::edge_between(m, test::vertex_at(m, Vec3f(1, 0.25f, 0)), test::vertex_at(m, Vec3f(1, 0.5f, 0)));
  ASSERT_NE(rim, kInvalidId);
  ASSERT_NE(m.edge_flags(rim) & kEdgeBoundary, 0);
  const PrimitiveRef start = face_under(m, Vec3f(0.8f, 0.4f, 0));
  TrackResult r = tracker.track(start, Vec3f(1.05f, 0.3f, -0.02f));
  EXPECT_EQ(r.primitive, (PrimitiveRef{PrimitiveKind::kEdge, rim}));
  EXPECT_TRUE(r.collision);  // below the sheet: the rim holds it
  EXPECT_LT((r.projection - Vec3d(1, 0.3f, 0)).norm(), 1e-7);
  r = tracker.track(start, Vec3f(1.05f, 0.3f, 0.02f));
  EXPECT_EQ(r.primitive.kind, PrimitiveKind::kEdge);
  EXPECT_FALSE(r.collision);  // above it: free
}

TEST(ActivePrimitiveTracker, NonManifoldEdgeWithThreeFacesReachesEachPage) {
  const HapticModel model = test::make_model(test::make_three_pages());
  const HapticMesh& m = model.mesh;
  ASSERT_EQ(m.face_count(), 3u);
  const EdgeId spine = test::edge_between(m, test::vertex_at(m, Vec3f(0, 0, 0)), test::vertex_at(m, Vec3f(1, 0, 0)));
  ASSERT_NE(spine, kInvalidId);
  ASSERT_EQ(m.faces_of_edge(spine).size(), 3u);
  ASSERT_NE(m.edge_flags(spine) & kEdgeNonManifold, 0);
  ActivePrimitiveTracker tracker(m);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.1, 0.45);
  std::uniform_real_distribution<double> off(-0.05, 0.05);
  for (FaceId page = 0; page < 3; ++page) {
    const Vec3d a = m.position(m.face_vertex(page, 0)).cast<double>(),
                b = m.position(m.face_vertex(page, 1)).cast<double>(),
                c = m.position(m.face_vertex(page, 2)).cast<double>();
    for (int k = 0; k < 50; ++k) {
      const double wb = u(rng), wc = u(rng);
      const Vec3d on_page = a + wb * (b - a) + wc * (c - a);
      const double o = off(rng);
      const Vec3f hip = (on_page + o * m.face_normal(page).cast<double>()).cast<float>();
      const TrackResult r = tracker.track({PrimitiveKind::kEdge, spine}, hip);
      EXPECT_EQ(r.primitive, (PrimitiveRef{PrimitiveKind::kFace, page})) << hip.transpose();
      EXPECT_NEAR(r.distance, std::abs(o), 1e-6);
      EXPECT_EQ(r.collision, o <= 0);
    }
  }
}

TEST(ActivePrimitiveTracker, IterationBoundStopsALongDescentAndKeepsTheBest) {
  const HapticModel model = test::make_model(test::make_strip(200), 32);
  const HapticMesh& m = model.mesh;
  const Vec3f hip(150.5f, 0.3f, -0.01f);
  const PrimitiveRef start = face_under(m, Vec3f(0.5f, 0.3f, 0));

  ActivePrimitiveTracker tracker(m);
  const TrackResult stopped = tracker.track(start, hip, 8);
  EXPECT_EQ(stopped.iterations, 8u);
  EXPECT_FALSE(stopped.converged);
  EXPECT_FALSE(stopped.repeated);
  EXPECT_LT(stopped.distance, (hip.cast<double>() - Vec3d(0.5, 0.3, 0)).norm());  // got closer than the start
  EXPECT_GT(stopped.distance, 100.0);                                             // but not there

  const TrackResult r = tracker.track(start, hip);
  EXPECT_TRUE(r.converged);
  EXPECT_EQ(r.primitive, face_under(m, Vec3f(150.5f, 0.3f, 0)));
  EXPECT_TRUE(r.collision);
  EXPECT_LE(r.iterations, ActivePrimitiveTracker::kMaxIterations);
  EXPECT_GT(r.iterations, 100u);  // about one vertex per unit square
}

TEST(ActivePrimitiveTracker, TiesGoToTheSmallerFaceId) {
  const HapticModel model = test::make_model(test::make_sheet(4, 0, 0, 1, 0));
  const HapticMesh& m = model.mesh;
  ActivePrimitiveTracker tracker(m);
  // Exactly under the diagonal of the first square: both of its triangles project inside.
  const Vec3f hip(0.125f, 0.125f, -0.1f);
  const TrackResult from_edge = tracker.track(
      {PrimitiveKind::kEdge,
       test::edge_between(m, test::vertex_at(m, Vec3f(0, 0, 0)), test::vertex_at(m, Vec3f(0.25f, 0.25f, 0)))},
      hip);
  ASSERT_EQ(from_edge.primitive.kind, PrimitiveKind::kFace);
  const auto faces = m.faces_of_edge(
      test::edge_between(m, test::vertex_at(m, Vec3f(0, 0, 0)), test::vertex_at(m, Vec3f(0.25f, 0.25f, 0))));
  ASSERT_EQ(faces.size(), 2u);
  EXPECT_EQ(from_edge.primitive.id, std::min(faces[0], faces[1]));
  // Deterministic: the same call gives the same answer.
  EXPECT_EQ(tracker.track({PrimitiveKind::kVertex, test::vertex_at(m, Vec3f(0, 0, 0))}, hip).primitive,
            from_edge.primitive);
}

TEST(ActivePrimitiveTracker, InvalidInputGivesNoPrimitive) {
  const HapticModel model = test::make_model(test::make_sheet(2, 0, 0, 1, 0));
  ActivePrimitiveTracker tracker(model.mesh);
  EXPECT_EQ(tracker.track({}, Vec3f(0.5f, 0.5f, -0.1f)).primitive.kind, PrimitiveKind::kNone);
  EXPECT_EQ(tracker.track({PrimitiveKind::kFace, 999}, Vec3f(0.5f, 0.5f, -0.1f)).primitive.kind, PrimitiveKind::kNone);
  EXPECT_EQ(tracker.track({PrimitiveKind::kEdge, 999}, Vec3f(0.5f, 0.5f, -0.1f)).iterations, 0u);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  EXPECT_FALSE(tracker.track({PrimitiveKind::kFace, 0}, Vec3f(nan, 0.5f, -0.1f)).collision);
}

// Shallow penetrations (2% of the median edge) under a noisy sphere, starting from the face
// the HIP entered through, as the detector does. Away from face borders the result is the
// brute-force closest feature exactly.
TEST(ActivePrimitiveTracker, ShallowPenetrationsMatchBruteForceOnNoisySphere) {
  const HapticModel model = test::make_model(make_noisy_sphere(3, 0.05f, 42));
  const HapticMesh& m = model.mesh;
  ActivePrimitiveTracker tracker(m);
  const double depth = 0.02 * m.median_edge_length();
  std::mt19937 rng(9);
  std::uniform_int_distribution<FaceId> pick(0, m.face_count() - 1);
  std::uniform_real_distribution<double> u(0, 1);
  for (int k = 0; k < 600; ++k) {
    const FaceId f = pick(rng);
    double b0 = u(rng), b1 = u(rng);
    if (b0 + b1 > 1) {
      b0 = 1 - b0;
      b1 = 1 - b1;
    }
    b0 = 0.15 + 0.55 * b0;  // keep >= 0.15 from every edge
    b1 = 0.15 + 0.55 * b1;
    const double b2 = 1 - b0 - b1;
    const Vec3d s = b0 * m.position(m.face_vertex(f, 0)).cast<double>() +
                    b1 * m.position(m.face_vertex(f, 1)).cast<double>() +
                    b2 * m.position(m.face_vertex(f, 2)).cast<double>();
    const Vec3f hip = (s - depth * m.face_normal(f).cast<double>()).cast<float>();
    const TrackResult r = tracker.track({PrimitiveKind::kFace, f}, hip);
    const test::ReferenceFeature ref = brute_force_closest(m, hip.cast<double>());
    EXPECT_EQ(r.primitive, ref.primitive) << "sample " << k;
    EXPECT_LT((r.projection - ref.point).norm(), 1e-6 * m.median_edge_length()) << "sample " << k;
    EXPECT_TRUE(r.collision);
  }
}

// Anywhere on the faces, edges and corners included. Where the result differs from brute
// force, it is Algorithm 1's documented local choice: a face whose plane projection is
// inside (a face's neighbourhood has no other face), adjacent to the brute-force feature,
// less than the depth farther (convex ridges: the band d tan(theta / 2) beside the edge,
// where the other face is d (1 - cos theta) nearer).
TEST(ActivePrimitiveTracker, AnywhereDiffersFromBruteForceOnlyInTheRidgeBand) {
  const HapticModel model = test::make_model(make_noisy_sphere(3, 0.05f, 43));
  const HapticMesh& m = model.mesh;
  ActivePrimitiveTracker tracker(m);
  const double depth = 0.02 * m.median_edge_length();
  std::mt19937 rng(10);
  std::uniform_int_distribution<FaceId> pick(0, m.face_count() - 1);
  std::uniform_real_distribution<double> u(0, 1);
  int same = 0, band = 0, edges = 0, vertices = 0;
  const int samples = 800;
  for (int k = 0; k < samples; ++k) {
    const FaceId f = pick(rng);
    double b0 = u(rng), b1 = u(rng);
    if (b0 + b1 > 1) {
      b0 = 1 - b0;
      b1 = 1 - b1;
    }
    // Half the samples within 5% of the border, so edges and corners are well covered.
    if (k % 2 == 0) {
      b0 = b0 < 0.5 ? 0.05 * b0 : b0;
      b1 = b1 < 0.5 ? 0.05 * b1 : b1;
      if (b0 + b1 > 1) b1 = 1 - b0;
    }
    const Vec3d s = b0 * m.position(m.face_vertex(f, 0)).cast<double>() +
                    b1 * m.position(m.face_vertex(f, 1)).cast<double>() +
                    (1 - b0 - b1) * m.position(m.face_vertex(f, 2)).cast<double>();
    const Vec3f hip = (s - depth * m.face_normal(f).cast<double>()).cast<float>();
    const TrackResult r = tracker.track({PrimitiveKind::kFace, f}, hip);
    const test::ReferenceFeature ref = brute_force_closest(m, hip.cast<double>());
    edges += ref.primitive.kind == PrimitiveKind::kEdge ? 1 : 0;
    vertices += ref.primitive.kind == PrimitiveKind::kVertex ? 1 : 0;
    if (r.primitive == ref.primitive) {
      ++same;
      EXPECT_LT((r.projection - ref.point).norm(), 1e-6 * m.median_edge_length());
      continue;
    }
    ++band;
    EXPECT_EQ(r.primitive.kind, PrimitiveKind::kFace) << "sample " << k;
    EXPECT_LT(r.distance - ref.distance, depth) << "sample " << k;
    EXPECT_LT((r.projection - ref.point).norm(), 2 * depth) << "sample " << k;
    // Adjacent: the brute-force feature touches a corner of the tracker's face.
    bool adjacent = false;
    for (std::uint32_t i = 0; i < 3; ++i)
      adjacent = adjacent || (ref.point - m.position(m.face_vertex(r.primitive.id, i)).cast<double>()).norm() <
                                 m.median_edge_length() * 4;
    EXPECT_TRUE(adjacent) << "sample " << k;
  }
  RecordProperty("same", same);
  RecordProperty("band", band);
  std::printf("[ tracker  ] %d of %d equal to brute force; %d in the ridge band; brute force: %d edges, %d vertices\n",
              same, samples, band, edges, vertices);
  EXPECT_GT(same, samples * 85 / 100);
}

}  // namespace
}  // namespace tangible

namespace tangible {
namespace {

TEST(VisitedSet, InsertsOnceAndClearsPerGeneration) {
  VisitedSet seen(256);
  for (int round = 0; round < 3; ++round) {
    seen.clear();
    for (std::uint32_t i = 0; i < 257; ++i) {
      ASSERT_TRUE(seen.insert({PrimitiveKind::kFace, i * 7919u})) << i;
      ASSERT_FALSE(seen.insert({PrimitiveKind::kFace, i * 7919u})) << i;
    }
    // The same id as another kind is another primitive.
    EXPECT_TRUE(seen.insert({PrimitiveKind::kEdge, 0}));
    EXPECT_TRUE(seen.insert({PrimitiveKind::kVertex, 0}));
    EXPECT_FALSE(seen.insert({PrimitiveKind::kVertex, 0}));
  }
}

}  // namespace
}  // namespace tangible
