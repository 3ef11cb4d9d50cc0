// Preprocessing the real MVE reconstruction: every count equals a brute-force reference
// computed here with sorting, sharing no code with the library's hashing.
#include <algorithm>
#include <array>
#include <map>

#include <gtest/gtest.h>

#include "../support/test_support.h"
#include "tangible/io/mesh_file.h"
#include "tangible/prep/haptic_model.h"

namespace tangible {
namespace {

struct ReferenceCounts {
  std::uint32_t duplicate_vertices = 0, duplicate_groups = 0, zero_area = 0, duplicate_faces = 0;
  std::uint32_t edges = 0, boundary = 0, nonmanifold = 0, unreferenced = 0;
};

ReferenceCounts reference_counts(const TriangleMesh& m) {
  ReferenceCounts r;
  // Duplicates: sort vertex ids by position (with -0 == +0 via float compare).
  std::vector<std::uint32_t> order(m.vertex_count());
  for (std::uint32_t i = 0; i < order.size(); ++i) order[i] = i;
  auto key = [&](std::uint32_t v) {
    return std::array<float, 3>{m.positions[3 * v] + 0.0f, m.positions[3 * v + 1] + 0.0f,
                                m.positions[3 * v + 2] + 0.0f};
  };
  std::sort(order.begin(), order.end(),
            [&](auto a, auto b) { return std::make_pair(key(a), a) < std::make_pair(key(b), b); });
  std::vector<std::uint32_t> effective(m.vertex_count());
  for (std::size_t i = 0; i < order.size(); ++i) {
    if (i > 0 && key(order[i]) == key(order[i - 1])) {
      effective[order[i]] = effective[order[i - 1]];
      ++r.duplicate_vertices;
      if (i == 1 || key(order[i - 2]) != key(order[i])) ++r.duplicate_groups;
    } else {
      effective[order[i]] = order[i];
    }
  }
  // Faces: degenerate after welding, zero-area in float64, duplicates by sorted triple.
  std::vector<std::array<std::uint32_t, 3>> kept;
  std::map<std::array<std::uint32_t, 3>, int> seen;
  for (std::uint32_t f = 0; f < m.face_count(); ++f) {
    std::array<std::uint32_t, 3> t{effective[m.faces[3 * f]], effective[m.faces[3 * f + 1]],
                                   effective[m.faces[3 * f + 2]]};
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) continue;
    const Vec3d a = m.position(t[0]).cast<double>(), b = m.position(t[1]).cast<double>(),
                c = m.position(t[2]).cast<double>();
    if ((b - a).cross(c - a).norm() == 0.0) {
      ++r.zero_area;
      continue;
    }
    auto s = t;
    std::sort(s.begin(), s.end());
    if (seen[s]++ > 0) {
      ++r.duplicate_faces;
      continue;
    }
    kept.push_back(t);
  }
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> edge_valence;
  std::vector<bool> used(m.vertex_count(), false);
  for (const auto& t : kept)
    for (int i = 0; i < 3; ++i) {
      used[t[i]] = true;
      edge_valence[{std::min(t[i], t[(i + 1) % 3]), std::max(t[i], t[(i + 1) % 3])}]++;
    }
  r.edges = static_cast<std::uint32_t>(edge_valence.size());
  for (const auto& [e, n] : edge_valence) {
    r.boundary += n == 1 ? 1 : 0;
    r.nonmanifold += n >= 3 ? 1 : 0;
  }
  for (std::uint32_t v = 0; v < m.vertex_count(); ++v) r.unreferenced += (effective[v] == v && !used[v]) ? 1 : 0;
  return r;
}

PrepReport expect_counts_match(const std::string& relative) {
  const std::string path = (test::shared_data() / relative).string();
  Expected<TriangleMesh> raw = read_ply(path);
  EXPECT_TRUE(raw.has_value()) << raw.error().message();
  if (!raw) return {};
  const ReferenceCounts ref = reference_counts(*raw);
  PrepOptions options;
  options.max_hole_edges = 0;  // the reference counts the mesh as it is
  const HapticModel model = preprocess(*raw, options);
  const PrepReport& r = model.report;
  EXPECT_EQ(r.clean.duplicate_vertices, ref.duplicate_vertices);
  EXPECT_EQ(r.clean.duplicate_groups, ref.duplicate_groups);
  EXPECT_EQ(r.clean.faces_removed_zero_area, ref.zero_area);
  EXPECT_EQ(r.clean.faces_removed_duplicate, ref.duplicate_faces);
  EXPECT_EQ(r.clean.vertices_removed_unreferenced, ref.unreferenced);
  EXPECT_EQ(r.topology.edges, ref.edges);
  EXPECT_EQ(r.topology.boundary_edges, ref.boundary);
  EXPECT_EQ(r.topology.nonmanifold_edges, ref.nonmanifold);
  std::cout << relative << ": " << r.clean.duplicate_vertices << " duplicate vertices, "
            << r.clean.faces_removed_zero_area << " zero-area, " << r.clean.faces_removed_duplicate
            << " duplicate faces, " << r.topology.edges << " edges, " << r.topology.boundary_edges << " boundary, "
            << r.topology.nonmanifold_edges << " non-manifold, " << r.topology.inconsistent_orientation_edges
            << " inconsistent\n";
  return r;
}

TEST(RealMesh, CleanMeshCountsEqualBruteForce) {
  TANGIBLE_REQUIRE_SHARED("monstree/surface-L3-clean.ply");
  expect_counts_match("monstree/surface-L3-clean.ply");
}

TEST(RealMesh, RawFssreconMeshCountsEqualBruteForce) {
  TANGIBLE_REQUIRE_SHARED("monstree/surface-L3.ply");
  const PrepReport r = expect_counts_match("monstree/surface-L3.ply");
  // The data set's README: 1 duplicate vertex, 2 faces of zero area (both through the
  // duplicate pair, so welding removes them), 5 unreferenced vertices.
  EXPECT_EQ(r.clean.duplicate_vertices, 1u);
  EXPECT_EQ(r.clean.faces_removed_duplicate_vertices + r.clean.faces_removed_zero_area, 2u);
  EXPECT_EQ(r.clean.vertices_removed_unreferenced, 5u);
}

// The reconstruction's small holes closed: each filled loop takes its edges off the boundary
// and adds no non-manifold or inconsistent edge.
TEST(RealMesh, SmallHolesOfTheReconstructionAreClosed) {
  TANGIBLE_REQUIRE_SHARED("monstree/surface-L3-clean.ply");
  Expected<TriangleMesh> raw = read_ply((test::shared_data() / "monstree/surface-L3-clean.ply").string());
  ASSERT_TRUE(raw.has_value());
  PrepOptions open;
  open.max_hole_edges = 0;
  const PrepReport before = preprocess(*raw, open).report;
  const HapticModel model = preprocess(*raw, {});
  const PrepReport& after = model.report;
  const std::uint32_t holes = after.clean.holes_filled;
  ASSERT_GT(holes, 0u);
  const std::uint32_t closed_edges = before.topology.boundary_edges - after.topology.boundary_edges;
  EXPECT_GE(closed_edges, 3 * holes);
  EXPECT_LE(closed_edges, 32 * holes);
  EXPECT_EQ(after.topology.nonmanifold_edges, before.topology.nonmanifold_edges);
  EXPECT_LE(after.topology.inconsistent_orientation_edges, before.topology.inconsistent_orientation_edges);
  EXPECT_EQ(model.mesh.face_count(), before.clean.faces + after.clean.faces_added_filling_holes);
  std::cout << "monstree: " << holes << " holes closed with " << after.clean.faces_added_filling_holes << " faces, "
            << closed_edges << " boundary edges fewer (" << after.topology.boundary_edges << " left)\n";
}

TEST(RealMesh, CleanMeshHasNineDuplicateFacesOfOppositeWinding) {
  TANGIBLE_REQUIRE_SHARED("monstree/surface-L3-clean.ply");
  Expected<TriangleMesh> raw = read_ply((test::shared_data() / "monstree/surface-L3-clean.ply").string());
  ASSERT_TRUE(raw.has_value());
  const CleanResult cleaned = clean_mesh(*raw);
  EXPECT_EQ(cleaned.report.faces_removed_duplicate, 9u);
  // Each removed face repeats a kept one with the opposite winding (a folded sheet).
  std::map<std::array<std::uint32_t, 3>, std::uint32_t> first;
  int opposite = 0;
  for (std::uint32_t f = 0; f < raw->face_count(); ++f) {
    std::array<std::uint32_t, 3> t{raw->faces[3 * f], raw->faces[3 * f + 1], raw->faces[3 * f + 2]};
    auto s = t;
    std::sort(s.begin(), s.end());
    auto [it, inserted] = first.try_emplace(s, f);
    if (inserted) continue;
    const std::uint32_t g = it->second;
    // Same winding iff t is a rotation of face g.
    bool same_winding = false;
    for (int r = 0; r < 3; ++r)
      same_winding |= raw->faces[3 * g + r] == t[0] && raw->faces[3 * g + (r + 1) % 3] == t[1];
    opposite += same_winding ? 0 : 1;
  }
  EXPECT_EQ(opposite, 9);
}

}  // namespace
}  // namespace tangible
