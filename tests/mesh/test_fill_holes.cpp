// Closing small boundary loops: which loops, with which faces, in which orientation.
#include "tangible/mesh/fill_holes.h"

#include <gtest/gtest.h>

#include "tangible/mesh/build_haptic_mesh.h"

namespace tangible {
namespace {

// An n x n grid of unit squares in z = 0 (front +z), squares (i, j) with `skip(i, j)` left out.
template <typename Skip>
TriangleMesh grid_sheet(std::uint32_t n, Skip&& skip) {
  TriangleMesh m;
  for (std::uint32_t j = 0; j <= n; ++j)
    for (std::uint32_t i = 0; i <= n; ++i) m.positions.insert(m.positions.end(), {float(i), float(j), 0.0f});
  const auto id = [n](std::uint32_t i, std::uint32_t j) { return j * (n + 1) + i; };
  for (std::uint32_t j = 0; j < n; ++j)
    for (std::uint32_t i = 0; i < n; ++i) {
      if (skip(i, j)) continue;
      m.faces.insert(m.faces.end(),
                     {id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  // Drop vertices no face uses (the inside of a hole), so the mesh is clean.
  std::vector<std::uint32_t> remap(m.vertex_count(), kInvalidId);
  TriangleMesh out;
  for (std::uint32_t& v : m.faces) {
    if (remap[v] == kInvalidId) {
      remap[v] = out.vertex_count();
      out.positions.insert(out.positions.end(), {m.positions[3 * v], m.positions[3 * v + 1], m.positions[3 * v + 2]});
    }
    out.faces.push_back(remap[v]);
  }
  return out;
}

TopologyReport topology_of(const TriangleMesh& m) {
  TopologyReport r;
  (void)build_haptic_mesh(m, &r);
  return r;
}

TEST(FillHoles, ASquareHoleBecomesAFanFacingLikeTheSheet) {
  const HapticMesh mesh = build_haptic_mesh(grid_sheet(6, [](auto i, auto j) { return i == 2 && j == 3; }));
  const HoleFill fill = find_small_holes(mesh, 32);
  EXPECT_EQ(fill.holes, 1u);  // the outer rim (24 edges) is not a hole: its cap would face -z
  ASSERT_EQ(fill.new_faces.size(), 4u * 3u);
  ASSERT_EQ(fill.new_positions.size(), 3u);
  EXPECT_FLOAT_EQ(fill.new_positions[0], 2.5f);
  EXPECT_FLOAT_EQ(fill.new_positions[1], 3.5f);
  const TriangleMesh filled = with_holes_filled(mesh, fill);
  for (std::size_t f = mesh.face_count(); f < filled.face_count(); ++f) {
    const Vec3f a = filled.position(filled.faces[3 * f]), b = filled.position(filled.faces[3 * f + 1]),
                c = filled.position(filled.faces[3 * f + 2]);
    EXPECT_GT((b - a).cross(c - a).z(), 0.0f) << f;
  }
  const TopologyReport r = topology_of(filled);
  EXPECT_EQ(r.boundary_edges, 24u);
  EXPECT_EQ(r.inconsistent_orientation_edges, 0u);
  EXPECT_EQ(r.nonmanifold_edges, 0u);
}

TEST(FillHoles, LoopsLongerThanTheBoundStayOpen) {
  const auto two_by_two = [](auto i, auto j) { return i >= 2 && i < 4 && j >= 2 && j < 4; };  // an 8-edge loop
  const HapticMesh mesh = build_haptic_mesh(grid_sheet(6, two_by_two));
  EXPECT_EQ(find_small_holes(mesh, 7).holes, 0u);
  EXPECT_EQ(find_small_holes(mesh, 8).holes, 1u);
  EXPECT_EQ(find_small_holes(mesh, 0).holes, 0u);
}

TEST(FillHoles, HolesThatTouchAtACornerStayOpen) {
  // Two square holes sharing the vertex (3, 3): two hole half-edges leave it, the loops are
  // ambiguous there.
  const HapticMesh mesh =
      build_haptic_mesh(grid_sheet(6, [](auto i, auto j) { return (i == 2 && j == 2) || (i == 3 && j == 3); }));
  EXPECT_EQ(find_small_holes(mesh, 32).holes, 0u);
}

TEST(FillHoles, AMissingTriangleBecomesThatTriangle) {
  TriangleMesh m = grid_sheet(4, [](auto, auto) { return false; });
  m.faces.erase(m.faces.begin() + 3 * 10, m.faces.begin() + 3 * 11);  // one triangle of square 5
  const HapticMesh mesh = build_haptic_mesh(m);
  const HoleFill fill = find_small_holes(mesh, 32);
  EXPECT_EQ(fill.holes, 1u);
  EXPECT_EQ(fill.new_faces.size(), 3u);
  EXPECT_TRUE(fill.new_positions.empty());
  EXPECT_EQ(topology_of(with_holes_filled(mesh, fill)).boundary_edges, 16u);
}

TEST(FillHoles, ASmallIslandIsNotCapped) {
  TriangleMesh m;
  m.positions = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
  m.faces = {0, 1, 2, 0, 2, 3};
  EXPECT_EQ(find_small_holes(build_haptic_mesh(m), 32).holes, 0u);
}

}  // namespace
}  // namespace tangible
