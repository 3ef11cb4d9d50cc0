#include "tangible/spatial/uniform_grid.h"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <iostream>
#include <map>
#include <random>
#include <set>
#include <span>

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include "../support/test_support.h"
#include "spatial_test_meshes.h"
#include "tangible/io/mesh_file.h"
#include "tangible/spatial/aabb.h"

namespace tangible {
namespace {

using test::add_face;
using test::add_patch;
using test::add_triangle;
using test::add_vertex;
using test::brute_force_membership;
using test::build_grid;
using test::grid_membership;

std::uint32_t max_leaf_count(const UniformGrid& grid) {
  std::uint32_t m = 0;
  grid.for_each_leaf([&](const GridLeaf&, std::span<const FaceId> faces) {
    m = std::max(m, static_cast<std::uint32_t>(faces.size()));
  });
  return m;
}

// A sparse mesh with a dense patch: coarse squares of edge 1 over [0, 20]^2 and, just above
// them, a patch `fineness` times finer, so the top cells over the patch hold far more than
// the bound and get refined.
TriangleMesh uneven_mesh(int coarse, int fine_cells) {
  TriangleMesh mesh;
  add_patch(mesh, 0, 0, static_cast<float>(coarse), coarse, 0);
  add_patch(mesh, 5.3f, 5.2f, 1, fine_cells, 0.01f);
  return mesh;
}

// Two tiny triangles pinning the bounding box to [0, 1]^3. With cell size 1/8 the box then
// has 9 cells per axis from -1/16: every boundary plane is a float (checked where used).
void add_unit_box_anchors(TriangleMesh& mesh) {
  add_triangle(mesh, {0, 0, 0}, {0.01f, 0, 0}, {0, 0.01f, 0});
  add_triangle(mesh, {1, 1, 1}, {0.99f, 1, 1}, {1, 0.99f, 1});
}

TEST(UniformGridBuild, MembershipMatchesBruteForceOnRandomSoups) {
  for (std::uint32_t seed : {1u, 2u, 3u}) {
    const TriangleMesh mesh = test::random_soup(seed, 200, 1.0f);
    GridBuildOptions options;
    options.cell_size = 0.1f;
    const UniformGrid grid = build_grid(mesh, options);
    const auto dims = grid.dims();
    EXPECT_GE(std::uint64_t{dims[0]} * dims[1] * dims[2], 1000u);
    EXPECT_EQ(grid_membership(grid), brute_force_membership(grid, mesh)) << "seed " << seed;
  }
}

TEST(UniformGridBuild, MembershipMatchesBruteForceWithSearchedCellSize) {
  const TriangleMesh mesh = test::random_soup(11, 200, 1.0f);
  GridBuildOptions options;
  options.max_faces_per_cell = 16;
  GridBuildReport report;
  const UniformGrid grid = build_grid(mesh, options, &report);
  EXPECT_EQ(grid_membership(grid), brute_force_membership(grid, mesh));
  EXPECT_LE(grid.max_faces_per_cell(), 16u);
  EXPECT_TRUE(report.bound_reached);
}

TEST(UniformGridBuild, MembershipMatchesBruteForceInRefinedCells) {
  // A dense patch in a sparse mesh, a random soup over both, and a bound of 16: many top
  // cells are refined, at several levels.
  TriangleMesh mesh = uneven_mesh(8, 16);
  const TriangleMesh soup = test::random_soup(5, 60, 8.0f);
  const std::uint32_t base = mesh.vertex_count();
  mesh.positions.insert(mesh.positions.end(), soup.positions.begin(), soup.positions.end());
  for (std::uint32_t v : soup.faces) mesh.faces.push_back(base + v);
  GridBuildOptions options;
  options.max_faces_per_cell = 16;
  options.cell_size = 1.0f;  // a small top level, so the brute force over every leaf stays quick
  GridBuildReport report;
  const UniformGrid grid = build_grid(mesh, options, &report);
  const auto& a = grid.arrays();
  EXPECT_GT(a.refined_cells, 3u);
  EXPECT_GE(a.max_level, 2u);
  EXPECT_EQ(grid_membership(grid), brute_force_membership(grid, mesh));
  EXPECT_TRUE(report.bound_reached);
  EXPECT_LE(max_leaf_count(grid), 16u);
  EXPECT_EQ(grid.max_faces_per_cell(), max_leaf_count(grid));
}

TEST(UniformGridBuild, RefinesEachHeavyCellWithTheSmallestSufficientLevel) {
  const TriangleMesh mesh = uneven_mesh(8, 24);
  GridBuildOptions options;
  options.max_faces_per_cell = 24;
  options.cell_size = 1.0f;
  const UniformGrid grid = build_grid(mesh, options);
  ASSERT_GT(grid.arrays().refined_cells, 0u);
  // Every refined cell held more than the bound, and one level less would not have done.
  for (const GridSlot& s : grid.arrays().slots) {
    if (s.key == kEmptyCellKey || (s.count & kRefinedCell) == 0) continue;
    const std::uint32_t level = s.count & ~kRefinedCell;
    const CellCoord c{static_cast<std::uint32_t>(s.key % grid.dims()[0]),
                      static_cast<std::uint32_t>(s.key / grid.dims()[0] % grid.dims()[1]),
                      static_cast<std::uint32_t>(s.key / grid.dims()[0] / grid.dims()[1])};
    std::vector<std::uint32_t> in_cell;  // by brute force
    for (std::uint32_t f = 0; f < mesh.face_count(); ++f)
      if (test::face_overlaps_leaf(grid, {c, 0, {0, 0, 0}}, mesh, f)) in_cell.push_back(f);
    const auto fullest = [&](std::uint32_t l) {
      std::uint32_t most = 0;
      const std::uint32_t r = 1u << l;
      for (std::uint32_t z = 0; z < r; ++z)
        for (std::uint32_t y = 0; y < r; ++y)
          for (std::uint32_t x = 0; x < r; ++x) {
            std::uint32_t n = 0;
            for (std::uint32_t f : in_cell) n += test::face_overlaps_leaf(grid, {c, l, {x, y, z}}, mesh, f);
            most = std::max(most, n);
          }
      return most;
    };
    EXPECT_LE(fullest(level), 24u);
    EXPECT_GT(fullest(level - 1), 24u) << "level " << level << " is not the smallest";
  }
}

TEST(UniformGridBuild, MembershipMatchesBruteForceOnNoisySphere) {
  const TriangleMesh mesh = test::noisy_sphere(3, 0.05f, 5);
  GridBuildReport report;
  const UniformGrid grid = build_grid(mesh, {}, &report);
  EXPECT_EQ(grid_membership(grid), brute_force_membership(grid, mesh));
  EXPECT_LE(grid.max_faces_per_cell(), GridBuildOptions{}.max_faces_per_cell);
  EXPECT_GT(grid.arrays().nonempty_cells, 50u);
}

TEST(UniformGridBuild, MembershipMatchesBruteForceWithVerticesOnCellBoundaries) {
  TriangleMesh base = test::random_soup(21, 100, 1.0f);
  add_unit_box_anchors(base);
  GridBuildOptions options;
  options.cell_size = 0.125f;
  const UniformGrid first = build_grid(base, options);
  // Boundary planes strictly inside [0, 1], as floats.
  std::vector<float> planes[3];
  for (int axis = 0; axis < 3; ++axis)
    for (std::uint32_t k = 0; k <= first.dims()[axis]; ++k) {
      CellCoord c{0, 0, 0};
      (axis == 0 ? c.x : axis == 1 ? c.y : c.z) = k;
      Vec3d lo, hi;
      first.cell_bounds(c, lo, hi);
      const auto f = static_cast<float>(lo[axis]);
      if (lo[axis] > 0 && lo[axis] < 1 && static_cast<double>(f) == lo[axis]) planes[axis].push_back(f);
    }
  for (int axis = 0; axis < 3; ++axis) ASSERT_GE(planes[axis].size(), 6u) << "boundary planes are not floats";

  TriangleMesh mesh = base;
  std::mt19937 rng(4);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  const auto plane = [&](int axis) { return planes[axis][rng() % planes[axis].size()]; };
  for (int i = 0; i < 80; ++i) {
    Vec3f v[3];
    for (Vec3f& p : v)
      for (int axis = 0; axis < 3; ++axis) p[axis] = (rng() % 3 != 0) ? plane(axis) : unit(rng);
    add_triangle(mesh, v[0], v[1], v[2]);
  }
  // A triangle in a boundary plane, one with an edge along a cell edge, one with a vertex on a corner.
  const float x = planes[0][2], y = planes[1][3], z = planes[2][1];
  add_triangle(mesh, {x, 0.1f, 0.2f}, {x, 0.8f, 0.3f}, {x, 0.4f, 0.9f});
  add_triangle(mesh, {0.05f, y, z}, {0.95f, y, z}, {0.5f, 0.9f, 0.9f});
  add_triangle(mesh, {x, y, z}, {0.9f, 0.95f, 0.9f}, {0.95f, 0.9f, 0.99f});

  const UniformGrid grid = build_grid(mesh, options);
  ASSERT_EQ(grid.origin(), first.origin()) << "the added faces must not move the box";
  ASSERT_EQ(grid.dims(), first.dims());
  EXPECT_EQ(grid_membership(grid), brute_force_membership(grid, mesh));
}

// Long thin triangles (a relief's occlusion walls, a raw reconstruction's slivers) span boxes of
// thousands of cells but cross few of them: their cells are found by clipping, and must be the
// same as the exact test over the whole box would find.
TEST(UniformGridBuild, MembershipMatchesBruteForceForLongThinTriangles) {
  TriangleMesh mesh;
  add_unit_box_anchors(mesh);
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f), thin(-0.004f, 0.004f);
  for (int i = 0; i < 300; ++i) {
    const Vec3f a(unit(rng), unit(rng), unit(rng)), b(unit(rng), unit(rng), unit(rng));
    const Vec3f c = (i % 2 == 0) ? Vec3f(a + Vec3f(thin(rng), thin(rng), thin(rng)))       // a sliver
                                 : Vec3f(0.5f * (a + b) + Vec3f(0, 0, 0.3f * unit(rng)));  // a wall
    add_triangle(mesh, a, b, c);
  }
  GridBuildOptions options;
  options.cell_size = 1.0f / 32;
  const UniformGrid grid = build_grid(mesh, options);
  EXPECT_GE(grid.dims()[0], 16u);  // a wall across the box spans hundreds of cells of its box
  EXPECT_EQ(grid_membership(grid), brute_force_membership(grid, mesh));
}

TEST(UniformGridBuild, EveryVertexLiesStrictlyInsideTheBox) {
  for (const TriangleMesh& mesh : {test::random_soup(8, 300, 3.0f), test::noisy_sphere(2, 0.1f, 2)}) {
    const UniformGrid grid = build_grid(mesh);
    const auto dims = grid.dims();
    Vec3d lo, hi, unused;
    grid.cell_bounds({0, 0, 0}, lo, unused);
    grid.cell_bounds({dims[0] - 1, dims[1] - 1, dims[2] - 1}, unused, hi);
    for (std::uint32_t v = 0; v < mesh.vertex_count(); ++v) {
      const Vec3d p = mesh.position(v).cast<double>();
      EXPECT_TRUE((p.array() > lo.array()).all() && (p.array() < hi.array()).all()) << "vertex " << v;
    }
  }
}

TEST(UniformGridBuild, FlatMeshGetsOneCellAlongItsNormal) {
  TriangleMesh mesh;
  add_patch(mesh, 0, 0, 4, 16, 2.5f);  // z extent 0
  const UniformGrid grid = build_grid(mesh);
  EXPECT_EQ(grid.dims()[2], 1u);
  EXPECT_GT(grid.dims()[0], 1u);
  EXPECT_EQ(grid_membership(grid), brute_force_membership(grid, mesh));
  CellCoord c{};
  EXPECT_TRUE(grid.cell_of(Vec3f(2, 2, 2.5f), c));
}

TEST(UniformGridBuild, LeafBoundsTileTheirTopCellExactly) {
  const UniformGrid grid = build_grid(uneven_mesh(8, 24), GridBuildOptions{16, 0});
  std::size_t refined = 0;
  for (const GridSlot& s : grid.arrays().slots) {
    if (s.key == kEmptyCellKey || (s.count & kRefinedCell) == 0) continue;
    ++refined;
    const CellCoord c{static_cast<std::uint32_t>(s.key % grid.dims()[0]),
                      static_cast<std::uint32_t>(s.key / grid.dims()[0] % grid.dims()[1]),
                      static_cast<std::uint32_t>(s.key / grid.dims()[0] / grid.dims()[1])};
    const std::uint32_t level = s.count & ~kRefinedCell;
    const std::uint32_t r = 1u << level;
    Vec3d top_lo, top_hi, first_lo, unused, last_hi;
    grid.cell_bounds(c, top_lo, top_hi);
    grid.leaf_bounds({c, level, {0, 0, 0}}, first_lo, unused);
    grid.leaf_bounds({c, level, {r - 1, r - 1, r - 1}}, unused, last_hi);
    EXPECT_EQ(first_lo, top_lo);
    EXPECT_EQ(last_hi, top_hi);
    for (std::uint32_t i = 0; i + 1 < r; ++i) {
      Vec3d lo_a, hi_a, lo_b, hi_b;
      grid.leaf_bounds({c, level, {i, i, i}}, lo_a, hi_a);
      grid.leaf_bounds({c, level, {i + 1, i + 1, i + 1}}, lo_b, hi_b);
      EXPECT_EQ(hi_a, lo_b) << "neighbouring sub-cells share their plane";
    }
    // leaf_of agrees with leaf_bounds at the centre of a sub-cell.
    Vec3d lo, hi;
    grid.leaf_bounds({c, level, {r / 2, 0, r - 1}}, lo, hi);
    GridLeaf leaf;
    ASSERT_TRUE(grid.leaf_of(((lo + hi) / 2).cast<float>(), leaf));
    EXPECT_EQ(leaf, (GridLeaf{c, level, {r / 2, 0, r - 1}}));
  }
  EXPECT_GT(refined, 0u);
}

TEST(UniformGridBuild, SlotsFormAValidHashTable) {
  TriangleMesh mesh = test::noisy_sphere(4, 0.02f, 3);
  add_patch(mesh, -0.3f, -0.3f, 0.6f, 40, 1.01f);  // a dense cap: refined cells
  const UniformGrid grid = build_grid(mesh);
  const auto& a = grid.arrays();
  const std::size_t capacity = a.slots.size();
  ASSERT_GT(capacity, 0u);
  EXPECT_EQ(capacity & (capacity - 1), 0u) << "capacity is a power of two";
  ASSERT_GT(a.refined_cells, 0u);
  std::size_t used = 0, refined = 0, leaves = 0;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> ranges, offset_ranges;
  for (const GridSlot& s : a.slots) {
    if (s.key == kEmptyCellKey) continue;
    ++used;
    const auto x = static_cast<std::uint32_t>(s.key % a.dims[0]);
    const auto y = static_cast<std::uint32_t>(s.key / a.dims[0] % a.dims[1]);
    const auto z = static_cast<std::uint32_t>(s.key / a.dims[0] / a.dims[1]);
    ASSERT_LT(z, a.dims[2]);
    ASSERT_EQ(grid.find_slot({x, y, z}), &s) << "lookup finds the slot";
    const std::uint32_t level = (s.count & kRefinedCell) ? s.count & ~kRefinedCell : 0;
    EXPECT_EQ(grid.level_of({x, y, z}), level);
    if (level == 0) {
      ASSERT_GT(s.count, 0u);
      ranges.emplace_back(s.begin, s.count);
      ++leaves;
      const auto faces = grid.faces_in_leaf({{x, y, z}, 0, {0, 0, 0}});
      EXPECT_EQ(faces.data(), a.cell_faces.data() + s.begin);
      EXPECT_EQ(faces.size(), s.count);
      continue;
    }
    ++refined;
    ASSERT_GE(level, 1u);
    ASSERT_LE(level, kMaxRefinementLevel);
    const std::uint32_t n = (1u << (3 * level)) + 1;
    ASSERT_LE(s.begin + n, a.sub_offsets.size());
    offset_ranges.emplace_back(s.begin, n);
    const std::uint32_t* o = a.sub_offsets.data() + s.begin;
    ranges.emplace_back(o[0], o[n - 1] - o[0]);
    for (std::uint32_t i = 0; i + 1 < n; ++i) {
      ASSERT_LE(o[i], o[i + 1]);
      leaves += o[i + 1] > o[i];
    }
    EXPECT_TRUE(grid.faces_in_leaf({{x, y, z}, 0, {0, 0, 0}}).empty()) << "a refined cell is not a leaf";
  }
  EXPECT_LE(2 * used, capacity) << "load factor <= 0.5";
  EXPECT_EQ(used, a.nonempty_cells);
  EXPECT_EQ(refined, a.refined_cells);
  EXPECT_EQ(leaves, a.leaf_cells);
  // The refined cells' offsets tile sub_offsets.
  std::sort(offset_ranges.begin(), offset_ranges.end());
  std::uint32_t next_offset = 0;
  for (const auto& [begin, count] : offset_ranges) {
    EXPECT_EQ(begin, next_offset);
    next_offset = begin + count;
  }
  EXPECT_EQ(next_offset, a.sub_offsets.size());
  grid.for_each_leaf([&](const GridLeaf&, std::span<const FaceId> faces) {
    EXPECT_TRUE(std::is_sorted(faces.begin(), faces.end()));
    EXPECT_EQ(std::adjacent_find(faces.begin(), faces.end()), faces.end()) << "no face twice in a leaf";
  });
  EXPECT_EQ(grid.max_faces_per_cell(), max_leaf_count(grid));
  // The ranges (of a cell, or of all sub-cells of a refined one) tile cell_faces.
  std::sort(ranges.begin(), ranges.end());
  std::uint32_t next = 0;
  for (const auto& [begin, count] : ranges) {
    EXPECT_EQ(begin, next);
    next = begin + count;
  }
  EXPECT_EQ(next, a.cell_faces.size());
  EXPECT_EQ(grid.bytes(),
            capacity * sizeof(GridSlot) + (a.cell_faces.size() + a.sub_offsets.size()) * sizeof(std::uint32_t));
}

TEST(UniformGridBuild, FacesInEmptyOrOutOfRangeCellsAreEmpty) {
  TriangleMesh mesh;
  add_triangle(mesh, {0, 0, 0}, {1, 0, 0}, {0, 1, 0});
  add_triangle(mesh, {9, 9, 9}, {10, 9, 9}, {9, 10, 9});
  GridBuildOptions options;
  options.cell_size = 1.0f;
  const UniformGrid grid = build_grid(mesh, options);
  CellCoord middle{};
  ASSERT_TRUE(grid.cell_of(Vec3f(5, 5, 5), middle));
  EXPECT_TRUE(grid.faces_in_leaf({middle, 0, {0, 0, 0}}).empty());
  EXPECT_TRUE(grid.faces_in_leaf({{grid.dims()[0], 0, 0}, 0, {0, 0, 0}}).empty());
  CellCoord corner{};
  ASSERT_TRUE(grid.cell_of(Vec3f(0.1f, 0.1f, 0), corner));
  ASSERT_EQ(grid.faces_in_leaf({corner, 0, {0, 0, 0}}).size(), 1u);
  EXPECT_EQ(grid.faces_in_leaf({corner, 0, {0, 0, 0}})[0], 0u);
  EXPECT_TRUE(grid.faces_in_leaf({corner, 1, {0, 0, 0}}).empty()) << "not a leaf of this grid";
}

TEST(UniformGridBuild, UnevenDensityStaysUnderTheBound) {
  // 800 coarse faces of edge 1 and a patch 50 times finer (5000 faces) lying just above them.
  TriangleMesh mesh;
  add_patch(mesh, 0, 0, 20, 20, 0);
  add_patch(mesh, 5, 5, 1, 50, 0.01f);
  GridBuildReport report;
  const UniformGrid grid = build_grid(mesh, {}, &report);
  EXPECT_TRUE(report.bound_reached);
  EXPECT_GT(grid.arrays().refined_cells, 0u);
  EXPECT_LE(max_leaf_count(grid), GridBuildOptions{}.max_faces_per_cell);
  EXPECT_EQ(grid.max_faces_per_cell(), max_leaf_count(grid));
  EXPECT_LE(report.iterations, 4u);
  EXPECT_GT(report.mean_faces_per_nonempty_cell, 1.0);
  EXPECT_LE(static_cast<double>(grid.bytes()) / mesh.face_count(), 40.0);
}

TEST(UniformGridBuild, FanOnOneVertexStopsWithBoundNotReached) {
  TriangleMesh mesh;
  const std::uint32_t centre = add_vertex(mesh, {0, 0, 0});
  for (int i = 0; i < 100; ++i) {
    const float angle = 6.2831853f * static_cast<float>(i) / 100.0f;
    add_vertex(mesh, {std::cos(angle), std::sin(angle), 0.1f * static_cast<float>(i % 3)});
  }
  for (std::uint32_t i = 0; i < 100; ++i) add_face(mesh, centre, 1 + i, 1 + (i + 1) % 100);
  GridBuildReport report;
  const UniformGrid grid = build_grid(mesh, {}, &report);
  EXPECT_FALSE(report.bound_reached);
  EXPECT_LE(report.iterations, 4u);
  EXPECT_EQ(grid.max_faces_per_cell(), 100u);
  EXPECT_EQ(grid_membership(grid), brute_force_membership(grid, mesh));
}

TEST(UniformGridBuild, CoincidentUnweldedFanStopsWithBoundNotReached) {
  // The same fan with its own copy of the centre in every face: vertex valence says nothing,
  // the stall of the search must stop it.
  TriangleMesh mesh;
  for (int i = 0; i < 100; ++i) {
    const float a0 = 6.2831853f * static_cast<float>(i) / 100.0f;
    const float a1 = 6.2831853f * static_cast<float>(i + 1) / 100.0f;
    add_triangle(mesh, {0, 0, 0}, {std::cos(a0), std::sin(a0), 0}, {std::cos(a1), std::sin(a1), 0.05f});
  }
  GridBuildOptions options;
  options.max_faces_per_cell = 32;
  GridBuildReport report;
  const UniformGrid grid = build_grid(mesh, options, &report);
  EXPECT_FALSE(report.bound_reached);
  EXPECT_LE(report.iterations, 4u);
  EXPECT_EQ(grid.max_faces_per_cell(), 100u);
  EXPECT_EQ(grid.arrays().max_level, 0u) << "refining does not help: no sub-cells";
}

TEST(UniformGridBuild, TopCellsAimAtAQuarterOfTheBound) {
  const TriangleMesh mesh = test::noisy_sphere(5, 0.0f, 1);  // 20480 faces, edges about 0.035
  for (const std::uint32_t bound : {32u, 64u, 400u}) {
    GridBuildOptions options;
    options.max_faces_per_cell = bound;
    GridBuildReport report;
    const UniformGrid grid = build_grid(mesh, options, &report);
    EXPECT_LE(grid.max_faces_per_cell(), bound);
    EXPECT_GT(report.mean_faces_per_nonempty_top_cell, bound / 4.0 / 1.5) << "bound " << bound;
    EXPECT_LT(report.mean_faces_per_nonempty_top_cell, bound / 4.0 * 1.5) << "bound " << bound;
    EXPECT_LE(report.iterations, 3u);
  }
}

TEST(UniformGridBuild, UsesTheGivenCellSize) {
  const TriangleMesh mesh = test::noisy_sphere(2, 0.0f, 1);
  GridBuildOptions options;
  options.cell_size = 0.3f;
  GridBuildReport report;
  const UniformGrid grid = build_grid(mesh, options, &report);
  EXPECT_EQ(grid.cell_size(), 0.3f);
  EXPECT_EQ(report.iterations, 1u);
  // The box covers the mesh with less than two cells of slack per axis.
  float lo = 1e9f, hi = -1e9f;
  for (std::uint32_t v = 0; v < mesh.vertex_count(); ++v) {
    lo = std::min(lo, mesh.position(v).x());
    hi = std::max(hi, mesh.position(v).x());
  }
  EXPECT_GE(static_cast<float>(grid.dims()[0]) * 0.3f, hi - lo);
  EXPECT_LE(static_cast<float>(grid.dims()[0]) * 0.3f, hi - lo + 0.6f);
}

TEST(UniformGridBuild, EmptyMeshGivesAnEmptyGrid) {
  const UniformGrid grid = build_uniform_grid({}, {}, {});
  CellCoord c{};
  EXPECT_FALSE(grid.cell_of(Vec3f(0, 0, 0), c));
  GridLeaf leaf;
  EXPECT_FALSE(grid.leaf_of(Vec3f(0, 0, 0), leaf));
  EXPECT_TRUE(grid.faces_in_leaf({{0, 0, 0}, 0, {0, 0, 0}}).empty());
  EXPECT_EQ(grid.bytes(), 0u);
  int visits = 0;
  grid.walk_segment(Vec3f(0, 0, 0), Vec3f(1, 1, 1),
                    [&](const GridLeaf&, std::span<const FaceId>, float, float) { return ++visits, true; });
  EXPECT_EQ(visits, 0);
}

TEST(UniformGridBuild, SameResultForOneAndTwoThreads) {
  TriangleMesh mesh = test::noisy_sphere(5, 0.03f, 9);
  const TriangleMesh soup = test::random_soup(3, 2000, 1.0f);
  const std::uint32_t base = mesh.vertex_count();
  mesh.positions.insert(mesh.positions.end(), soup.positions.begin(), soup.positions.end());
  for (std::uint32_t v : soup.faces) mesh.faces.push_back(base + v);
  add_patch(mesh, -0.3f, -0.3f, 0.6f, 40, 1.01f);  // a dense cap: refined cells
  UniformGrid grids[2];
  GridBuildReport reports[2];
  for (int i = 0; i < 2; ++i) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(i + 1));
    grids[i] = build_grid(mesh, {}, &reports[i]);
  }
  const auto& a = grids[0].arrays();
  const auto& b = grids[1].arrays();
  EXPECT_EQ(a.origin, b.origin);
  EXPECT_EQ(a.cell_size, b.cell_size);
  EXPECT_EQ(a.dims, b.dims);
  EXPECT_EQ(reports[0].iterations, reports[1].iterations);
  ASSERT_EQ(a.slots.size(), b.slots.size());
  ASSERT_EQ(a.cell_faces.size(), b.cell_faces.size());
  EXPECT_EQ(std::memcmp(a.slots.data(), b.slots.data(), a.slots.size_bytes()), 0);
  EXPECT_EQ(std::memcmp(a.cell_faces.data(), b.cell_faces.data(), a.cell_faces.size_bytes()), 0);
  EXPECT_GT(a.refined_cells, 0u);
  ASSERT_EQ(a.sub_offsets.size(), b.sub_offsets.size());
  EXPECT_EQ(std::memcmp(a.sub_offsets.data(), b.sub_offsets.data(), a.sub_offsets.size_bytes()), 0);
  EXPECT_EQ(reports[0].mean_faces_per_nonempty_cell, reports[1].mean_faces_per_nonempty_cell);
}

TEST(UniformGridBuild, UniformMeshCostsUnderTwentyBytesPerFace) {
  const TriangleMesh mesh = test::noisy_sphere(6, 0.0f, 1);  // 81920 faces
  const UniformGrid grid = build_grid(mesh);
  EXPECT_LE(static_cast<double>(grid.bytes()) / mesh.face_count(), 20.0);
}

TEST(UniformGridCellOf, PointsOnTheFarFacesBelongToTheLastCell) {
  UniformGrid::Arrays arrays;
  arrays.origin = {0, 0, 0};
  arrays.cell_size = 0.5f;
  arrays.dims = {4, 3, 2};  // box [0, 2] x [0, 1.5] x [0, 1]
  const UniformGrid grid(arrays, nullptr);
  CellCoord c{};
  ASSERT_TRUE(grid.cell_of(Vec3f(2, 1.5f, 1), c));
  EXPECT_EQ(c, (CellCoord{3, 2, 1}));
  ASSERT_TRUE(grid.cell_of(Vec3f(0, 0, 0), c));
  EXPECT_EQ(c, (CellCoord{0, 0, 0}));
  ASSERT_TRUE(grid.cell_of(Vec3f(2, 0.75f, 0.5f), c));
  EXPECT_EQ(c, (CellCoord{3, 1, 1}));  // interior planes belong to the upper cell
  ASSERT_TRUE(grid.cell_of(Vec3f(1.25f, 1.5f, 0.25f), c));
  EXPECT_EQ(c, (CellCoord{2, 2, 0}));
  EXPECT_FALSE(grid.cell_of(Vec3f(std::nextafter(2.0f, 3.0f), 1, 0.5f), c));
  EXPECT_FALSE(grid.cell_of(Vec3f(1, 1, std::nextafter(0.0f, -1.0f)), c));
  EXPECT_FALSE(grid.cell_of(Vec3f(1, std::nanf(""), 0.5f), c));
  EXPECT_EQ(grid.cell_min({3, 2, 1}), Vec3f(1.5f, 1, 0.5f));
  EXPECT_EQ(grid.cell_max({3, 2, 1}), Vec3f(2, 1.5f, 1));
}

TEST(UniformGridCellOf, AgreesWithCellBounds) {
  const TriangleMesh mesh = test::random_soup(5, 100, 2.0f);
  GridBuildOptions options;
  options.cell_size = 0.3f;
  const UniformGrid grid = build_grid(mesh, options);
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> unit(-0.5f, 2.5f);
  int inside = 0;
  for (int i = 0; i < 5000; ++i) {
    const Vec3f p(unit(rng), unit(rng), unit(rng));
    CellCoord c{};
    Vec3d first_lo, last_hi, unused;
    grid.cell_bounds({0, 0, 0}, first_lo, unused);
    const auto dims = grid.dims();
    grid.cell_bounds({dims[0] - 1, dims[1] - 1, dims[2] - 1}, unused, last_hi);
    const Vec3d q = p.cast<double>();
    const bool in_box = (q.array() >= first_lo.array()).all() && (q.array() <= last_hi.array()).all();
    ASSERT_EQ(grid.cell_of(p, c), in_box);
    if (!in_box) continue;
    ++inside;
    Vec3d lo, hi;
    grid.cell_bounds(c, lo, hi);
    EXPECT_TRUE((q.array() >= lo.array()).all() && (q.array() <= hi.array()).all());
    const std::uint32_t index[3] = {c.x, c.y, c.z};
    for (int axis = 0; axis < 3; ++axis)
      if (index[axis] + 1 < dims[axis]) {
        EXPECT_LT(q[axis], hi[axis]);
      }
  }
  EXPECT_GT(inside, 1000);
}

TEST(UniformGridRealData, MonstreeSurfaceHasEveryFaceInSortedCells) {
  TANGIBLE_REQUIRE_SHARED("monstree/surface-L3-clean.ply");
  auto read = read_ply((test::shared_data() / "monstree/surface-L3-clean.ply").string());
  ASSERT_TRUE(read) << read.error().message();
  const TriangleMesh& mesh = *read;
  ASSERT_EQ(mesh.face_count(), 412332u);
  GridBuildReport report;
  const auto start = std::chrono::steady_clock::now();
  const UniformGrid grid = build_grid(mesh, {}, &report);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();

  const auto& a = grid.arrays();
  // Every face's leaves, read from the grid; for every 61st face compared with a brute-force
  // test against every leaf of the top cells around its bounding box.
  std::vector<char> seen(mesh.face_count(), 0);
  std::map<std::uint32_t, std::set<test::LeafKey>> listed;
  grid.for_each_leaf([&](const GridLeaf& leaf, std::span<const FaceId> faces) {
    ASSERT_TRUE(std::is_sorted(faces.begin(), faces.end()));
    for (std::uint32_t f : faces) {
      seen[f] = 1;
      if (f % 61 == 0) listed[f].insert(test::leaf_key(leaf));
    }
  });
  EXPECT_EQ(std::count(seen.begin(), seen.end(), 0), 0) << "faces in no leaf";
  for (std::uint32_t f = 0; f < mesh.face_count(); f += 61) {
    Aabb box;
    for (int k = 0; k < 3; ++k) box.extend(mesh.position(mesh.faces[3 * f + k]));
    std::array<std::uint32_t, 3> lo{}, hi{};
    for (int axis = 0; axis < 3; ++axis) {
      const double u0 = std::floor((box.min[axis] - grid.origin()[axis]) / grid.cell_size()) - 1;
      const double u1 = std::floor((box.max[axis] - grid.origin()[axis]) / grid.cell_size()) + 1;
      lo[axis] = static_cast<std::uint32_t>(std::max(0.0, u0));
      hi[axis] = static_cast<std::uint32_t>(std::max(0.0, u1));
    }
    std::set<test::LeafKey> expected;
    for (const GridLeaf& leaf : test::leaves_of(grid, lo, hi))
      if (test::face_overlaps_leaf(grid, leaf, mesh, f)) expected.insert(test::leaf_key(leaf));
    ASSERT_EQ(listed[f], expected) << "face " << f;
  }
  EXPECT_GT(a.refined_cells, 0u);
  EXPECT_EQ(grid.max_faces_per_cell(), max_leaf_count(grid));
  EXPECT_LE(grid.max_faces_per_cell(), GridBuildOptions{}.max_faces_per_cell);
  EXPECT_TRUE(report.bound_reached);
  const auto dims = grid.dims();
  std::cout << "monstree grid: dims " << dims[0] << "x" << dims[1] << "x" << dims[2] << ", cell size "
            << grid.cell_size() << ", max faces per cell " << grid.max_faces_per_cell() << ", mean per non-empty cell "
            << report.mean_faces_per_nonempty_cell << ", non-empty top cells " << a.nonempty_cells << ", refined "
            << a.refined_cells << ", leaves " << a.leaf_cells << ", finest " << grid.finest_cell_size() << ", bytes "
            << grid.bytes() << " (" << static_cast<double>(grid.bytes()) / mesh.face_count() << " per face), "
            << report.iterations << " sizes tried, bound reached " << report.bound_reached << ", build " << ms << " ms"
            << std::endl;
}

}  // namespace
}  // namespace tangible
