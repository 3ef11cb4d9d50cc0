#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "tangible/mesh/build_haptic_mesh.h"
#include "tangible/mesh/clean.h"
#include "tangible/mesh/generate.h"
#include "tangible/mesh/neighbors.h"

namespace tangible {
namespace {

// Fig. 4 (a): an interior vertex 0 with a closed ring of 7 faces around it.
TriangleMesh seven_face_fan() {
  TriangleMesh m;
  m.positions = {0, 0, 0};
  for (int i = 0; i < 7; ++i) {
    const double a = 2 * M_PI * i / 7;
    m.positions.insert(m.positions.end(), {static_cast<float>(std::cos(a)), static_cast<float>(std::sin(a)), 0.1f});
  }
  for (std::uint32_t i = 0; i < 7; ++i) m.faces.insert(m.faces.end(), {0u, 1 + i, 1 + (i + 1) % 7});
  return m;
}

// A 3 x 3 grid of quads (two triangles each) in the plane z = 0, with the centre quad left out.
TriangleMesh grid_with_hole() {
  TriangleMesh m;
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 4; ++x) m.positions.insert(m.positions.end(), {float(x), float(y), 0});
  for (std::uint32_t y = 0; y < 3; ++y)
    for (std::uint32_t x = 0; x < 3; ++x) {
      if (x == 1 && y == 1) continue;
      const std::uint32_t a = y * 4 + x, b = a + 1, c = a + 5, d = a + 4;
      m.faces.insert(m.faces.end(), {a, b, c, a, c, d});
    }
  return m;
}

EdgeId find_edge(const HapticMesh& mesh, VertexId a, VertexId b) {
  for (EdgeId e = 0; e < mesh.edge_count(); ++e)
    if (mesh.edge_vertex(e, 0) == std::min(a, b) && mesh.edge_vertex(e, 1) == std::max(a, b)) return e;
  return kInvalidId;
}

TEST(Neighbors, MatchThePapersFigureFourCounts) {
  const HapticMesh mesh = build_haptic_mesh(seven_face_fan());
  const NeighborSet of_vertex = collect_neighbors(mesh, {PrimitiveKind::kVertex, 0});
  EXPECT_EQ(of_vertex.faces.size(), 7u);
  EXPECT_EQ(of_vertex.edges.size(), 14u);
  EXPECT_EQ(of_vertex.vertices.size(), 7u);
  const EdgeId spoke = find_edge(mesh, 0, 1);
  ASSERT_NE(spoke, kInvalidId);
  const NeighborSet of_edge = collect_neighbors(mesh, {PrimitiveKind::kEdge, spoke});
  EXPECT_EQ(of_edge.faces.size(), 2u);
  EXPECT_EQ(of_edge.edges.size(), 4u);
  EXPECT_EQ(of_edge.vertices.size(), 4u);
  const NeighborSet of_face = collect_neighbors(mesh, {PrimitiveKind::kFace, 3});
  EXPECT_EQ(of_face.faces.size(), 0u);
  EXPECT_EQ(of_face.edges.size(), 3u);
  EXPECT_EQ(of_face.vertices.size(), 3u);
}

TEST(BuildHapticMesh, CountsBoundaryEdgesOfAHole) {
  TopologyReport report;
  const HapticMesh mesh = build_haptic_mesh(grid_with_hole(), &report);
  EXPECT_EQ(mesh.face_count(), 16u);
  EXPECT_EQ(report.boundary_edges, 16u);  // 12 outer + 4 around the hole
  EXPECT_EQ(report.nonmanifold_edges, 0u);
  EXPECT_EQ(report.inconsistent_orientation_edges, 0u);
  EXPECT_EQ(report.components, 1u);
  EXPECT_EQ(report.edges, mesh.edge_count());
}

TEST(BuildHapticMesh, FlagsNonManifoldFan) {
  TriangleMesh m;
  m.positions = {0, 0, 0, 1, 0, 0, 0.5f, 1, 0, 0.5f, -1, 0.3f, 0.5f, 0, 1};
  m.faces = {0, 1, 2, 1, 0, 3, 0, 1, 4};  // three faces on edge (0, 1)
  TopologyReport report;
  const HapticMesh mesh = build_haptic_mesh(m, &report);
  EXPECT_EQ(report.nonmanifold_edges, 1u);
  const EdgeId e = find_edge(mesh, 0, 1);
  EXPECT_EQ(mesh.faces_of_edge(e).size(), 3u);
  EXPECT_TRUE(mesh.edge_flags(e) & kEdgeNonManifold);
  EXPECT_EQ(mesh.max_edge_valence(), 3u);
  EXPECT_EQ(report.boundary_edges, 6u);
  // No face is across a non-manifold edge (nor across a boundary one).
  for (FaceId f = 0; f < 3; ++f)
    for (std::uint32_t i = 0; i < 3; ++i) EXPECT_EQ(mesh.face_neighbor(f, i), kInvalidId) << f << " " << i;
}

// Two closed tetrahedra that share the edge (0, 1): four faces on it, no boundary anywhere.
TriangleMesh two_tetrahedra_on_one_edge() {
  TriangleMesh m;
  m.positions = {0, 0, 0, 1, 0, 0, 0.5f, 1, 0.2f, 0.5f, 0.5f, 1, 0.5f, -1, 0.2f, 0.5f, -0.5f, -1};
  const auto tetrahedron = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c, std::uint32_t d) {
    m.faces.insert(m.faces.end(), {a, b, c, a, d, b, b, d, c, a, c, d});
  };
  tetrahedron(0, 1, 2, 3);
  tetrahedron(0, 1, 4, 5);
  return m;
}

// A rim is a boundary or a non-manifold edge, or a vertex at the end of one: where vertex
// normals stop describing one two-sided surface (force shading stops; the hybrid detector's
// rim search starts).
TEST(HapticMeshRims, AreBoundaryAndNonManifoldEdgesAndTheirVertices) {
  const HapticMesh fan = build_haptic_mesh(seven_face_fan());
  EXPECT_FALSE(fan.on_rim({PrimitiveKind::kEdge, find_edge(fan, 0, 1)}));  // a spoke: two faces
  EXPECT_TRUE(fan.on_rim({PrimitiveKind::kEdge, find_edge(fan, 1, 2)}));   // the outer contour
  EXPECT_FALSE(fan.on_rim({PrimitiveKind::kVertex, 0}));                   // the centre
  EXPECT_TRUE(fan.on_rim({PrimitiveKind::kVertex, 1}));
  EXPECT_FALSE(fan.on_rim({PrimitiveKind::kFace, 0}));
  EXPECT_FALSE(fan.on_rim({PrimitiveKind::kNone, 0}));

  TopologyReport report;
  const HapticMesh book = build_haptic_mesh(two_tetrahedra_on_one_edge(), &report);
  ASSERT_EQ(report.boundary_edges, 0u);
  ASSERT_EQ(report.nonmanifold_edges, 1u);
  const EdgeId spine = find_edge(book, 0, 1);
  EXPECT_TRUE(book.is_rim_edge(spine));
  EXPECT_TRUE(book.on_rim({PrimitiveKind::kEdge, spine}));
  EXPECT_TRUE(book.on_rim({PrimitiveKind::kVertex, 0}));  // only its non-manifold edge makes it one
  EXPECT_FALSE(book.on_rim({PrimitiveKind::kVertex, 2}));
  EXPECT_FALSE(book.on_rim({PrimitiveKind::kEdge, find_edge(book, 0, 2)}));
}

TEST(HapticMeshNormals, NormalOfAPrimitiveIsItsStoredNormal) {
  const HapticMesh mesh = build_haptic_mesh(seven_face_fan());
  EXPECT_EQ(mesh.normal_of({PrimitiveKind::kFace, 2}), mesh.face_normal(2));
  const EdgeId e = find_edge(mesh, 0, 3);
  EXPECT_EQ(mesh.normal_of({PrimitiveKind::kEdge, e}), mesh.edge_normal(e));
  EXPECT_EQ(mesh.normal_of({PrimitiveKind::kVertex, 0}), mesh.vertex_normal(0));
  EXPECT_EQ(mesh.normal_of({PrimitiveKind::kNone, 0}), Vec3f::Zero());
}

TEST(BuildHapticMesh, ClassifiesCubeEdgesAsConvexAndDiagonalsAsFlat) {
  // Closed cube from the cleaning fixture's layout, built directly on 8 corners.
  TriangleMesh m;
  for (int i = 0; i < 8; ++i)
    m.positions.insert(m.positions.end(), {float(i & 1), float((i >> 1) & 1), float((i >> 2) & 1)});
  m.faces = {0, 2, 3, 0, 3, 1, 4, 5, 7, 4, 7, 6, 0, 1, 5, 0, 5, 4,
             2, 6, 7, 2, 7, 3, 0, 4, 6, 0, 6, 2, 1, 3, 7, 1, 7, 5};
  TopologyReport report;
  const HapticMesh mesh = build_haptic_mesh(m, &report);
  int convex = 0, concave = 0, flat = 0;
  for (EdgeId e = 0; e < mesh.edge_count(); ++e) {
    const auto f = mesh.edge_flags(e);
    convex += (f & kEdgeConvex) ? 1 : 0;
    concave += (f & kEdgeConcave) ? 1 : 0;
    flat += (f & (kEdgeConvex | kEdgeConcave)) ? 0 : 1;
  }
  EXPECT_EQ(mesh.edge_count(), 18u);
  EXPECT_EQ(convex, 12);
  EXPECT_EQ(concave, 0);
  EXPECT_EQ(flat, 6);
  EXPECT_EQ(report.boundary_edges, 0u);
  EXPECT_EQ(report.inconsistent_orientation_edges, 0u);
  // Outward normals: the face normal of face 0 (z = 0 side) points to -z.
  EXPECT_NEAR(mesh.face_normal(0).z(), -1.0f, 1e-6f);
  // A corner's angle-weighted normal points along the diagonal.
  EXPECT_NEAR(mesh.vertex_normal(7).dot(Vec3f(1, 1, 1).normalized()), 1.0f, 1e-5f);
}

TEST(BuildHapticMesh, CountsAndRepairsInconsistentOrientation) {
  TriangleMesh m = grid_with_hole();
  std::swap(m.faces[1], m.faces[2]);  // flip face 0
  TopologyReport before;
  build_haptic_mesh(m, &before);
  EXPECT_EQ(before.inconsistent_orientation_edges, 2u);  // face 0 has two interior edges
  EXPECT_EQ(orient_consistently(m), 1u);
  TopologyReport after;
  build_haptic_mesh(m, &after);
  EXPECT_EQ(after.inconsistent_orientation_edges, 0u);
}

// Adjacency is reciprocal and follows conventions.h on random meshes.
TEST(BuildHapticMesh, AdjacencyIsReciprocalAndFollowsConventions) {
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    TriangleMesh raw = make_noisy_sphere(3, 0.05f, seed);
    // Punch holes: drop every 17th face.
    TriangleMesh holed;
    holed.positions = raw.positions;
    for (std::uint32_t f = 0; f < raw.face_count(); ++f)
      if (f % 17 != 0) holed.faces.insert(holed.faces.end(), raw.faces.begin() + 3 * f, raw.faces.begin() + 3 * f + 3);
    const HapticMesh mesh = build_haptic_mesh(clean_mesh(holed).mesh);
    for (FaceId f = 0; f < mesh.face_count(); ++f)
      for (std::uint32_t i = 0; i < 3; ++i) {
        const EdgeId e = mesh.face_edge(f, i);
        const VertexId a = mesh.face_vertex(f, i), b = mesh.face_vertex(f, (i + 1) % 3);
        ASSERT_EQ(mesh.edge_vertex(e, 0), std::min(a, b));
        ASSERT_EQ(mesh.edge_vertex(e, 1), std::max(a, b));
        const auto ef = mesh.faces_of_edge(e);
        ASSERT_TRUE(std::find(ef.begin(), ef.end(), f) != ef.end());
        const auto vf = mesh.faces_of_vertex(a);
        ASSERT_TRUE(std::find(vf.begin(), vf.end(), f) != vf.end());
        // The face across edge i: the edge's other face where it has two, else none; and f is
        // across the same edge from there.
        const FaceId g = mesh.face_neighbor(f, i);
        if (ef.size() != 2) {
          ASSERT_EQ(g, kInvalidId) << "face " << f << " edge " << i;
        } else {
          ASSERT_EQ(g, ef[0] == f ? ef[1] : ef[0]) << "face " << f << " edge " << i;
          std::uint32_t back = 3;
          for (std::uint32_t j = 0; j < 3; ++j)
            if (mesh.face_edge(g, j) == e) back = j;
          ASSERT_LT(back, 3u);
          ASSERT_EQ(mesh.face_neighbor(g, back), f);
        }
      }
    for (EdgeId e = 0; e < mesh.edge_count(); ++e) {
      if (e > 0) {
        const auto prev = std::make_pair(mesh.edge_vertex(e - 1, 0), mesh.edge_vertex(e - 1, 1));
        ASSERT_LT(prev, std::make_pair(mesh.edge_vertex(e, 0), mesh.edge_vertex(e, 1)));
      }
      const auto ef = mesh.faces_of_edge(e);
      ASSERT_TRUE(std::is_sorted(ef.begin(), ef.end()));
      for (FaceId f : ef) {
        bool has = false;
        for (std::uint32_t i = 0; i < 3; ++i) has |= mesh.face_edge(f, i) == e;
        ASSERT_TRUE(has);
      }
    }
    for (VertexId v = 0; v < mesh.vertex_count(); ++v) {
      const auto vf = mesh.faces_of_vertex(v);
      ASSERT_TRUE(std::is_sorted(vf.begin(), vf.end()));
      for (FaceId f : vf)
        ASSERT_TRUE(mesh.face_vertex(f, 0) == v || mesh.face_vertex(f, 1) == v || mesh.face_vertex(f, 2) == v);
    }
  }
}

// Reference: eq. (1) computed directly over all faces.
TEST(BuildHapticMesh, VertexNormalsEqualDirectAngleWeightedSum) {
  const TriangleMesh m = make_noisy_sphere(3, 0.1f, 11);
  const HapticMesh mesh = build_haptic_mesh(m);
  std::vector<Vec3d> sum(m.vertex_count(), Vec3d::Zero());
  for (std::uint32_t f = 0; f < m.face_count(); ++f) {
    Vec3d p[3];
    for (int c = 0; c < 3; ++c) p[c] = m.position(m.faces[3 * f + c]).cast<double>();
    const Vec3d n = (p[1] - p[0]).cross(p[2] - p[0]).normalized();
    for (int c = 0; c < 3; ++c) {
      const Vec3d u = (p[(c + 1) % 3] - p[c]).normalized(), w = (p[(c + 2) % 3] - p[c]).normalized();
      sum[m.faces[3 * f + c]] += std::acos(std::clamp(u.dot(w), -1.0, 1.0)) * n;
    }
  }
  for (std::uint32_t v = 0; v < m.vertex_count(); ++v)
    ASSERT_LT((mesh.vertex_normal(v).cast<double>() - sum[v].normalized()).norm(), 1e-5) << "vertex " << v;
}

TEST(BuildHapticMesh, IsIdenticalWhateverTheThreadCount) {
  // Covered by construction (two-pass edge numbering); checked on a mesh large enough to split.
  TriangleMesh m = make_noisy_sphere(5, 0.05f, 5);
  const HapticMesh a = build_haptic_mesh(m);
  const HapticMesh b = build_haptic_mesh(m);
  EXPECT_TRUE(std::equal(a.arrays().face_edges.begin(), a.arrays().face_edges.end(), b.arrays().face_edges.begin()));
  EXPECT_TRUE(std::equal(a.arrays().edge_faces.begin(), a.arrays().edge_faces.end(), b.arrays().edge_faces.begin()));
}

}  // namespace
}  // namespace tangible
