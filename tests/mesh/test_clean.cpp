#include "tangible/mesh/clean.h"

#include <random>

#include <gtest/gtest.h>

#include "tangible/mesh/generate.h"

namespace tangible {
namespace {

// A unit cube whose 6 sides each have their own 4 corners, as mesh exporters write it.
TriangleMesh cube_with_duplicated_corners() {
  TriangleMesh m;
  const int sides[6][4][3] = {
      {{0, 0, 0}, {0, 1, 0}, {1, 1, 0}, {1, 0, 0}}, {{0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}},
      {{0, 0, 0}, {1, 0, 0}, {1, 0, 1}, {0, 0, 1}}, {{0, 1, 0}, {0, 1, 1}, {1, 1, 1}, {1, 1, 0}},
      {{0, 0, 0}, {0, 0, 1}, {0, 1, 1}, {0, 1, 0}}, {{1, 0, 0}, {1, 1, 0}, {1, 1, 1}, {1, 0, 1}}};
  for (const auto& side : sides) {
    const auto base = m.vertex_count();
    for (const auto& c : side)
      for (int i = 0; i < 3; ++i) m.positions.push_back(static_cast<float>(c[i]));
    for (std::uint32_t v : {0u, 1u, 2u, 0u, 2u, 3u}) m.faces.push_back(base + v);
  }
  return m;
}

TEST(CleanMesh, WeldsDuplicatedCubeCorners) {
  const CleanResult r = clean_mesh(cube_with_duplicated_corners());
  EXPECT_EQ(r.report.vertices_in, 24u);
  EXPECT_EQ(r.report.duplicate_groups, 8u);
  EXPECT_EQ(r.report.duplicate_vertices, 16u);
  EXPECT_EQ(r.report.vertices, 8u);
  EXPECT_EQ(r.report.faces, 12u);
  EXPECT_EQ(
      r.report.faces_removed_duplicate_vertices + r.report.faces_removed_zero_area + r.report.faces_removed_duplicate,
      0u);
}

TEST(CleanMesh, SmallestIndexIsEffectiveAndRemapsGoBothWays) {
  const TriangleMesh cube = cube_with_duplicated_corners();
  const CleanResult r = clean_mesh(cube);
  ASSERT_EQ(r.new_vertex_from_old.size(), 24u);
  ASSERT_EQ(r.old_vertex_from_new.size(), 8u);
  for (std::uint32_t old = 0; old < 24; ++old) {
    const std::uint32_t nv = r.new_vertex_from_old[old];
    ASSERT_LT(nv, 8u);
    EXPECT_EQ(r.mesh.position(nv), cube.position(old));
    // The survivor of each group is its smallest index.
    EXPECT_LE(r.old_vertex_from_new[nv], old);
  }
  for (std::uint32_t nv = 0; nv < 8; ++nv) EXPECT_EQ(r.new_vertex_from_old[r.old_vertex_from_new[nv]], nv);
}

TEST(CleanMesh, RemovesFacesCollapsedByWelding) {
  TriangleMesh m;
  m.positions = {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 0, 0, /* 4: */ 1, 1, 0};
  m.faces = {0, 1, 2, /* 1 and 3 weld: */ 0, 1, 3, /* index repeated: */ 2, 2, 4, 1, 4, 2};
  const CleanResult r = clean_mesh(m);
  EXPECT_EQ(r.report.duplicate_groups, 1u);
  EXPECT_EQ(r.report.duplicate_vertices, 1u);
  EXPECT_EQ(r.report.faces_removed_duplicate_vertices, 2u);
  EXPECT_EQ(r.report.faces, 2u);
}

TEST(CleanMesh, RemovesZeroAreaFacesExactly) {
  TriangleMesh m;
  // 0,1,2 collinear (exactly: 2 is the midpoint); 0,1,3 is a sliver of tiny but non-zero area.
  m.positions = {0, 0, 0, 2, 2, 2, 1, 1, 1, 1, 1, 1.0000001f};
  m.faces = {0, 1, 2, 0, 1, 3};
  const CleanResult r = clean_mesh(m);
  EXPECT_EQ(r.report.faces_removed_zero_area, 1u);
  EXPECT_EQ(r.report.faces, 1u);
  EXPECT_EQ(r.report.vertices_removed_unreferenced, 1u);  // vertex 2 only served the zero face
}

TEST(CleanMesh, RemovesDuplicateFacesInAnyOrderKeepingTheFirst) {
  TriangleMesh m;
  m.positions = {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0};
  m.faces = {0, 1, 2, 1, 3, 2, /* opposite winding: */ 2, 1, 0, /* rotated: */ 3, 2, 1};
  const CleanResult r = clean_mesh(m);
  EXPECT_EQ(r.report.faces_removed_duplicate, 2u);
  ASSERT_EQ(r.report.faces, 2u);
  EXPECT_EQ(r.old_face_from_new[0], 0u);
  EXPECT_EQ(r.old_face_from_new[1], 1u);
}

TEST(CleanMesh, FoldsNegativeZeroIntoPositiveZero) {
  TriangleMesh m;
  m.positions = {0.0f, 0, 0, 1, 0, 0, 0, 1, 0, -0.0f, 0, -0.0f};
  m.faces = {0, 1, 2, 3, 2, 1};
  const CleanResult r = clean_mesh(m);
  EXPECT_EQ(r.report.duplicate_vertices, 1u);
  EXPECT_EQ(r.report.faces_removed_duplicate, 1u);
}

TEST(CleanMesh, WeldEpsMergesNearDuplicates) {
  TriangleMesh m;
  m.positions = {0, 0, 0, 1, 0, 0, 0, 1, 0, 1.000001f, 0, 0, 1, 1, 0};
  m.faces = {0, 1, 2, 3, 4, 2};
  EXPECT_EQ(clean_mesh(m).report.duplicate_vertices, 0u);
  CleanOptions options;
  options.weld_eps = 1e-5;
  const CleanResult r = clean_mesh(m, options);
  EXPECT_EQ(r.report.duplicate_vertices, 1u);
  EXPECT_EQ(r.report.vertices, 4u);
}

// Reference: O(n^2) search for the smallest index at exactly the same position.
std::vector<std::uint32_t> brute_force_effective(const TriangleMesh& m) {
  std::vector<std::uint32_t> eff(m.vertex_count());
  for (std::uint32_t v = 0; v < m.vertex_count(); ++v) {
    eff[v] = v;
    for (std::uint32_t w = 0; w < v; ++w)
      if (m.position(w) == m.position(v)) {
        eff[v] = w;
        break;
      }
  }
  return eff;
}

TEST(FindDuplicateVertices, EqualsBruteForceOnRandomMeshes) {
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    TriangleMesh m = make_noisy_sphere(2, 0.05f, seed);
    split_into_duplicates(m, 0.2, seed);
    // Also quantise some positions so that unrelated vertices coincide.
    std::mt19937_64 rng(seed);
    for (std::size_t i = 0; i < m.positions.size(); i += 7) m.positions[i] = std::round(m.positions[i] * 4) / 4;
    EXPECT_EQ(find_duplicate_vertices(m, 0), brute_force_effective(m)) << "seed " << seed;
  }
}

TEST(SplitIntoDuplicates, IsUndoneByCleaning) {
  const TriangleMesh sphere = make_noisy_sphere(3, 0.02f, 7);
  TriangleMesh seamed = sphere;
  const std::uint32_t made = split_into_duplicates(seamed, 0.05, 3);
  ASSERT_GT(made, 10u);
  const CleanResult r = clean_mesh(seamed);
  EXPECT_EQ(r.report.duplicate_vertices, made);
  EXPECT_EQ(r.report.duplicate_groups, made);
  EXPECT_EQ(r.mesh.positions, sphere.positions);
  EXPECT_EQ(r.mesh.faces, sphere.faces);
}

}  // namespace
}  // namespace tangible
