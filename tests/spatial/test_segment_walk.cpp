#include "tangible/spatial/uniform_grid.h"

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <new>
#include <random>
#include <set>
#include <span>
#include <tuple>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "../support/counting_allocator.h"
#include "spatial_test_meshes.h"
#include "tangible/spatial/aabb.h"

namespace tangible {
namespace {

struct Visit {
  GridLeaf leaf;
  float t_enter, t_exit;
};

// A grid made by hand: no faces, and the listed top cells refined at the given levels (their
// sub-cells empty), so walks can be checked through refined and unrefined cells alike.
struct HandGrid {
  std::vector<GridSlot> slots;
  std::vector<std::uint32_t> sub_offsets;
};

UniformGrid make_grid(std::array<float, 3> origin, float cell_size, std::array<std::uint32_t, 3> dims,
                      const std::vector<std::pair<CellCoord, std::uint32_t>>& refined = {}) {
  auto storage = std::make_shared<HandGrid>();
  UniformGrid::Arrays arrays;
  arrays.origin = origin;
  arrays.cell_size = cell_size;
  arrays.dims = dims;
  if (!refined.empty()) {
    std::size_t capacity = 4;
    while (capacity < 2 * refined.size()) capacity *= 2;
    storage->slots.assign(capacity, GridSlot{kEmptyCellKey, 0, 0});
    for (const auto& [c, level] : refined) {
      const std::uint64_t key = c.x + std::uint64_t{dims[0]} * (c.y + std::uint64_t{dims[1]} * c.z);
      std::uint64_t h = grid_cell_hash(key) & (capacity - 1);
      while (storage->slots[h].key != kEmptyCellKey) h = (h + 1) & (capacity - 1);
      storage->slots[h] = GridSlot{key, static_cast<std::uint32_t>(storage->sub_offsets.size()), kRefinedCell | level};
      storage->sub_offsets.resize(storage->sub_offsets.size() + (std::size_t{1} << (3 * level)) + 1, 0);
      arrays.max_level = std::max(arrays.max_level, level);
    }
    arrays.slots = storage->slots;
    arrays.sub_offsets = storage->sub_offsets;
    arrays.nonempty_cells = static_cast<std::uint32_t>(refined.size());
    arrays.refined_cells = arrays.nonempty_cells;
  }
  return UniformGrid(arrays, storage);
}

std::vector<Visit> walk(const UniformGrid& grid, const Vec3f& p0, const Vec3f& p1) {
  std::vector<Visit> visits;
  const bool finished =
      grid.walk_segment(p0, p1, [&](const GridLeaf& leaf, std::span<const FaceId>, float t0, float t1) {
        visits.push_back({leaf, t0, t1});
        return true;
      });
  EXPECT_TRUE(finished);
  return visits;
}

std::tuple<std::uint32_t, std::uint32_t, std::uint32_t, std::uint32_t, std::uint32_t, std::uint32_t, std::uint32_t>
as_tuple(const GridLeaf& l) {
  return {l.cell.x, l.cell.y, l.cell.z, l.level, l.sub.x, l.sub.y, l.sub.z};
}

// Two leaves share part of a face: their closed boxes touch on exactly one axis and overlap
// with positive length on the other two.
bool share_a_face(const UniformGrid& grid, const GridLeaf& a, const GridLeaf& b) {
  Vec3d alo, ahi, blo, bhi;
  grid.leaf_bounds(a, alo, ahi);
  grid.leaf_bounds(b, blo, bhi);
  int touching = 0;
  for (int axis = 0; axis < 3; ++axis) {
    const double lo = std::max(alo[axis], blo[axis]), hi = std::min(ahi[axis], bhi[axis]);
    if (hi < lo) return false;
    if (hi == lo) ++touching;
  }
  return touching == 1;
}

// Checks a walk against brute force over every leaf: the leaves the segment passes by more
// than eps must be visited, and a visited leaf must be within eps of the segment; visits are in
// order, contiguous in t, share a face, each leaf once, and cover the segment's part in the box.
void check_walk(const UniformGrid& grid, const Vec3f& p0, const Vec3f& p1, double eps = 1e-5) {
  SCOPED_TRACE(testing::Message() << "segment (" << p0.transpose() << ") -> (" << p1.transpose() << ")");
  const std::vector<Visit> visits = walk(grid, p0, p1);
  const Vec3d a = p0.cast<double>();
  const Vec3d d = p1.cast<double>() - a;
  const auto dims = grid.dims();
  Vec3d box_lo, box_hi, unused;
  grid.cell_bounds({0, 0, 0}, box_lo, unused);
  grid.cell_bounds({dims[0] - 1, dims[1] - 1, dims[2] - 1}, unused, box_hi);
  double t0 = 0, t1 = 1;
  if (!clip_segment_to_box(a, d, box_lo, box_hi, t0, t1)) {
    EXPECT_TRUE(visits.empty());
    return;
  }
  ASSERT_FALSE(visits.empty());
  EXPECT_NEAR(visits.front().t_enter, t0, 1e-6);
  EXPECT_NEAR(visits.back().t_exit, t1, 1e-6);
  std::set<std::tuple<std::uint32_t, std::uint32_t, std::uint32_t, std::uint32_t, std::uint32_t, std::uint32_t,
                      std::uint32_t>>
      visited;
  for (std::size_t k = 0; k < visits.size(); ++k) {
    const Visit& v = visits[k];
    EXPECT_LE(v.t_enter, v.t_exit);
    EXPECT_EQ(v.leaf.level, grid.level_of(v.leaf.cell)) << "a leaf of this grid";
    EXPECT_TRUE(visited.insert(as_tuple(v.leaf)).second) << "leaf visited twice";
    if (k == 0) continue;
    EXPECT_EQ(v.t_enter, visits[k - 1].t_exit) << "t ranges are contiguous";
    EXPECT_TRUE(share_a_face(grid, visits[k - 1].leaf, v.leaf)) << "consecutive leaves share a face, at visit " << k;
  }
  for (const GridLeaf& leaf : test::leaves_of(grid)) {
    Vec3d lo, hi;
    grid.leaf_bounds(leaf, lo, hi);
    const Vec3d e = Vec3d::Constant(eps);
    double s0 = 0, s1 = 1, u0 = 0, u1 = 1;
    const bool required = clip_segment_to_box(a, d, lo + e, hi - e, s0, s1);
    const bool allowed = clip_segment_to_box(a, d, lo - e, hi + e, u0, u1);
    const bool was_visited = visited.count(as_tuple(leaf)) != 0;
    if (required) {
      EXPECT_TRUE(was_visited) << "missed leaf " << testing::PrintToString(as_tuple(leaf));
    }
    if (was_visited) {
      EXPECT_TRUE(allowed) << "leaf " << testing::PrintToString(as_tuple(leaf)) << " is not on the segment";
    }
  }
  // Each visit's t range is where the segment is inside that leaf.
  for (const Visit& v : visits) {
    Vec3d lo, hi;
    grid.leaf_bounds(v.leaf, lo, hi);
    double c0 = 0, c1 = 1;
    if (!clip_segment_to_box(a, d, lo, hi, c0, c1)) continue;  // only grazed, checked above
    if (c1 - c0 < 1e-6) continue;
    EXPECT_NEAR(v.t_enter, c0, 1e-5);
    EXPECT_NEAR(v.t_exit, c1, 1e-5);
  }
}

// A grid whose boundary planes are all floats (origin and size are multiples of 1/4).
UniformGrid exact_grid() { return make_grid({-1.0f, 0.5f, 2.0f}, 0.25f, {12, 8, 6}); }

// The same with refined cells (levels 1 to 3) next to each other and to unrefined ones: along
// the row y = 2, z = 2 and around the corner (0, 1, 2.5), on the diagonals used below.
UniformGrid refined_grid() {
  return make_grid({-1.0f, 0.5f, 2.0f}, 0.25f, {12, 8, 6},
                   {{{3, 2, 2}, 1},
                    {{4, 2, 2}, 2},
                    {{6, 2, 2}, 3},
                    {{7, 2, 2}, 1},
                    {{3, 1, 1}, 2},
                    {{4, 3, 3}, 1},
                    {{5, 3, 3}, 2},
                    {{5, 4, 4}, 3},
                    {{6, 4, 4}, 1},
                    {{2, 4, 3}, 2},
                    {{8, 5, 2}, 3}});
}

TEST(UniformGridWalk, RandomSegmentsVisitExactlyTheLeavesTheyPass) {
  const UniformGrid grids[4] = {exact_grid(), make_grid({-0.37f, 0.113f, 1.7f}, 0.173f, {9, 7, 5}), refined_grid(),
                                make_grid({-0.37f, 0.113f, 1.7f}, 0.173f, {9, 7, 5},
                                          {{{4, 3, 2}, 2}, {{5, 3, 2}, 1}, {{4, 4, 2}, 3}, {{1, 1, 1}, 1}})};
  std::mt19937 rng(3);
  for (const UniformGrid& grid : grids) {
    const Vec3f lo = grid.origin() - Vec3f::Constant(0.5f);
    const Vec3f span = Vec3f(static_cast<float>(grid.dims()[0]), static_cast<float>(grid.dims()[1]),
                             static_cast<float>(grid.dims()[2])) *
                           grid.cell_size() +
                       Vec3f::Constant(1.0f);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    for (int i = 0; i < 300; ++i) {
      const Vec3f p0 = lo + span.cwiseProduct(Vec3f(unit(rng), unit(rng), unit(rng)));
      const Vec3f p1 = lo + span.cwiseProduct(Vec3f(unit(rng), unit(rng), unit(rng)));
      check_walk(grid, p0, p1);
      if (HasFailure()) return;
    }
  }
}

TEST(UniformGridWalk, AxisParallelSegmentsCrossEveryCellInTheirRow) {
  const UniformGrid grid = exact_grid();  // box [-1, 2] x [0.5, 2.5] x [2, 3.5]
  const std::vector<Visit> along_x = walk(grid, Vec3f(-3, 1.1f, 2.6f), Vec3f(5, 1.1f, 2.6f));
  ASSERT_EQ(along_x.size(), 12u);
  for (std::uint32_t i = 0; i < 12; ++i) EXPECT_EQ(along_x[i].leaf.cell, (CellCoord{i, 2, 2}));
  const std::vector<Visit> along_z = walk(grid, Vec3f(0.1f, 2.4f, 9), Vec3f(0.1f, 2.4f, 0));
  ASSERT_EQ(along_z.size(), 6u);
  for (std::uint32_t i = 0; i < 6; ++i) EXPECT_EQ(along_z[i].leaf.cell, (CellCoord{4, 7, 5 - i}));
  check_walk(grid, Vec3f(-3, 1.1f, 2.6f), Vec3f(5, 1.1f, 2.6f));
  check_walk(grid, Vec3f(0.3f, -1, 3.1f), Vec3f(0.3f, 2.2f, 3.1f));
  check_walk(grid, Vec3f(0.1f, 2.4f, 9), Vec3f(0.1f, 2.4f, 0));
  // Along a boundary plane (y = 1) and along a cell edge (y = 1, z = 2.5).
  check_walk(grid, Vec3f(-2, 1, 2.6f), Vec3f(3, 1, 2.6f));
  check_walk(grid, Vec3f(2, 1, 2.5f), Vec3f(-2, 1, 2.5f));
  EXPECT_EQ(walk(grid, Vec3f(2, 1, 2.5f), Vec3f(-2, 1, 2.5f)).size(), 12u);
}

TEST(UniformGridWalk, CrossesTheSubCellsOfRefinedCellsInTheirRow) {
  const UniformGrid grid = refined_grid();
  // y = 1.1, z = 2.6 lies in row (y 2, z 2) of top cells 0..11; cells 3, 4, 6, 7 are refined
  // at levels 1, 2, 3, 1: 1 sub-cell row each, so 2, 4, 8, 2 leaves instead of 1.
  const std::vector<Visit> along_x = walk(grid, Vec3f(-3, 1.1f, 2.6f), Vec3f(5, 1.1f, 2.6f));
  ASSERT_EQ(along_x.size(), 12u - 4u + 2u + 4u + 8u + 2u);
  std::uint32_t sub_in_6 = 0;
  for (const Visit& v : along_x)
    if (v.leaf.cell == CellCoord{6, 2, 2}) {
      EXPECT_EQ(v.leaf.level, 3u);
      EXPECT_EQ(v.leaf.sub.x, sub_in_6++);
    }
  EXPECT_EQ(sub_in_6, 8u);
  check_walk(grid, Vec3f(-3, 1.1f, 2.6f), Vec3f(5, 1.1f, 2.6f));
  check_walk(grid, Vec3f(5, 1.1f, 2.6f), Vec3f(-3, 1.1f, 2.6f));
  // Along sub-cell planes: y = 1.125 is a plane of levels 1 to 3 inside cell row y 2; x = 0.0625
  // one of level 2 and 3 only.
  check_walk(grid, Vec3f(-2, 1.125f, 2.625f), Vec3f(3, 1.125f, 2.625f));
  check_walk(grid, Vec3f(0.0625f, 0, 2.5625f), Vec3f(0.0625f, 3, 2.5625f));
  check_walk(grid, Vec3f(0.5625f, 1.125f, 0), Vec3f(0.5625f, 1.125f, 4));
}

TEST(UniformGridWalk, DiagonalsThroughRefinedCornersShareAFaceAtEveryStep) {
  const UniformGrid grid = refined_grid();
  // Through top-cell corners that are also sub-cell corners of different levels.
  check_walk(grid, Vec3f(0, 1, 2.5f), Vec3f(1, 2, 3.5f));
  check_walk(grid, Vec3f(1, 2, 3.5f), Vec3f(0, 1, 2.5f));
  check_walk(grid, Vec3f(-0.25f, 0.75f, 2.25f), Vec3f(0.75f, 1.75f, 3.25f));
  check_walk(grid, Vec3f(-0.25f, 0.75f, 2.25f), Vec3f(0.5f, 2.25f, 2.75f));  // slopes 1, 2, 2/3
  check_walk(grid, Vec3f(0.125f, 0.875f, 2.375f), Vec3f(0.625f, 1.375f, 2.875f));
  check_walk(grid, Vec3f(0.03125f, 1.03125f, 2.53125f), Vec3f(0.53125f, 1.53125f, 3.03125f));
  check_walk(grid, Vec3f(-1, 0.5f, 2), Vec3f(2, 2.5f, 3.5f));  // the box's diagonal
}

TEST(UniformGridWalk, ZeroLengthSegmentInARefinedCellVisitsItsSubCell) {
  const UniformGrid grid = refined_grid();
  const Vec3f p(0.1f, 1.1f, 2.6f);  // top cell (4, 2, 2), level 2, sub-cells of 1/16
  const std::vector<Visit> visits = walk(grid, p, p);
  ASSERT_EQ(visits.size(), 1u);
  GridLeaf leaf;
  ASSERT_TRUE(grid.leaf_of(p, leaf));
  EXPECT_EQ(visits[0].leaf, leaf);
  EXPECT_EQ(leaf.level, 2u);
  EXPECT_EQ(leaf.sub, (CellCoord{1, 1, 1}));
  EXPECT_EQ(visits[0].t_enter, 0.0f);
  EXPECT_EQ(visits[0].t_exit, 1.0f);
  EXPECT_EQ(walk(grid, Vec3f(0.0625f, 1.0625f, 2.5625f), Vec3f(0.0625f, 1.0625f, 2.5625f)).size(), 1u);  // sub corner
}

TEST(UniformGridWalk, ZeroLengthSegmentVisitsTheCellItIsIn) {
  const UniformGrid grid = exact_grid();
  const Vec3f p(0.3f, 1.3f, 3.3f);
  const std::vector<Visit> visits = walk(grid, p, p);
  ASSERT_EQ(visits.size(), 1u);
  CellCoord c{};
  ASSERT_TRUE(grid.cell_of(p, c));
  EXPECT_EQ(visits[0].leaf.cell, c);
  EXPECT_EQ(visits[0].t_enter, 0.0f);
  EXPECT_EQ(visits[0].t_exit, 1.0f);
  EXPECT_TRUE(walk(grid, Vec3f(5, 1, 3), Vec3f(5, 1, 3)).empty());
  EXPECT_EQ(walk(grid, Vec3f(0, 1, 3), Vec3f(0, 1, 3)).size(), 1u);              // on a cell corner
  EXPECT_EQ(walk(grid, Vec3f(2, 2.5f, 3.5f), Vec3f(2, 2.5f, 3.5f)).size(), 1u);  // the box's far corner
}

TEST(UniformGridWalk, SegmentsStartingOrEndingOutsideAreClippedToTheBox) {
  const UniformGrid grid = exact_grid();
  const Vec3f inside(0.3f, 1.3f, 3.3f);
  const Vec3f outside(-4, 1.6f, 2.1f);
  const std::vector<Visit> in_out = walk(grid, inside, outside);
  const std::vector<Visit> out_in = walk(grid, outside, inside);
  ASSERT_FALSE(in_out.empty());
  ASSERT_EQ(in_out.size(), out_in.size());
  EXPECT_EQ(in_out.front().t_enter, 0.0f);
  EXPECT_LT(in_out.back().t_exit, 1.0f);
  EXPECT_GT(out_in.front().t_enter, 0.0f);
  EXPECT_EQ(out_in.back().t_exit, 1.0f);
  for (std::size_t k = 0; k < in_out.size(); ++k) EXPECT_EQ(in_out[k].leaf, out_in[out_in.size() - 1 - k].leaf);
  check_walk(grid, inside, outside);
  check_walk(grid, outside, inside);
  check_walk(grid, Vec3f(-4, 0, 1), Vec3f(4, 3, 4));  // both ends outside, crossing
}

TEST(UniformGridWalk, SegmentMissingTheBoxVisitsNothing) {
  const UniformGrid grid = exact_grid();
  EXPECT_TRUE(walk(grid, Vec3f(-4, 0, 1), Vec3f(-3, 3, 4)).empty());
  EXPECT_TRUE(walk(grid, Vec3f(-4, 3, 2.5f), Vec3f(4, 3, 2.5f)).empty());  // parallel, above the box
  check_walk(grid, Vec3f(-2, 3.0f, 2.0f), Vec3f(3, 2.6f, 2.0f));
}

TEST(UniformGridWalk, DiagonalThroughCellCornersStepsOneAxisAtATime) {
  const UniformGrid grid = exact_grid();
  // Corner (0, 1, 2.5) to corner (1, 2, 3.5): four cells on the diagonal, through three
  // interior corners, where the walk steps x, y, z in turn with zero-length visits.
  for (const bool reverse : {false, true}) {
    Vec3f p0(0, 1, 2.5f), p1(1, 2, 3.5f);
    if (reverse) std::swap(p0, p1);
    const std::vector<Visit> visits = walk(grid, p0, p1);
    ASSERT_EQ(visits.size(), 10u);
    int with_length = 0;
    for (const Visit& v : visits) with_length += v.t_exit > v.t_enter;
    EXPECT_EQ(with_length, 4);
    EXPECT_EQ(visits.front().leaf.cell, reverse ? (CellCoord{7, 5, 5}) : (CellCoord{4, 2, 2}));
    EXPECT_EQ(visits.back().leaf.cell, reverse ? (CellCoord{4, 2, 2}) : (CellCoord{7, 5, 5}));
    check_walk(grid, p0, p1);
  }
  check_walk(grid, Vec3f(-1, 0.5f, 2), Vec3f(0.5f, 2, 3.5f));  // from the box's min corner
  check_walk(grid, Vec3f(0.5f, 1, -1), Vec3f(0.5f, 1, 5));     // along a cell edge, along z
  check_walk(grid, Vec3f(-2, 1.5f, 1.5f), Vec3f(3, 1.5f, 4));  // in the plane y = 1.5
}

TEST(UniformGridWalk, StartOrEndExactlyOnABoundaryAddsNoEmptyVisit) {
  const UniformGrid grid = exact_grid();
  // Starts on the plane x = 0 (between cells 3 and 4) going -x: the first cell is 3.
  std::vector<Visit> visits = walk(grid, Vec3f(0, 1.1f, 2.6f), Vec3f(-0.6f, 1.1f, 2.6f));
  ASSERT_EQ(visits.size(), 3u);
  EXPECT_EQ(visits.front().leaf.cell.x, 3u);
  EXPECT_GT(visits.front().t_exit, visits.front().t_enter);
  // Ends on the plane x = 0.5 going +x: the last cell is 5 and has length.
  visits = walk(grid, Vec3f(0.1f, 1.1f, 2.6f), Vec3f(0.5f, 1.1f, 2.6f));
  ASSERT_EQ(visits.size(), 2u);
  EXPECT_EQ(visits.back().leaf.cell.x, 5u);
  EXPECT_GT(visits.back().t_exit, visits.back().t_enter);
  // The same on sub-cell planes inside refined cells: x = 0.0625 inside top cell (4, 2, 2).
  const UniformGrid refined = refined_grid();
  visits = walk(refined, Vec3f(0.0625f, 1.1f, 2.6f), Vec3f(-0.1f, 1.1f, 2.6f));
  ASSERT_FALSE(visits.empty());
  EXPECT_EQ(visits.front().leaf, (GridLeaf{{4, 2, 2}, 2, {0, 1, 1}}));
  EXPECT_GT(visits.front().t_exit, visits.front().t_enter);
  visits = walk(refined, Vec3f(0.01f, 1.1f, 2.6f), Vec3f(0.0625f, 1.1f, 2.6f));
  ASSERT_EQ(visits.size(), 1u);
  EXPECT_GT(visits.back().t_exit, visits.back().t_enter);
}

TEST(UniformGridWalk, VisitorCanStopTheWalk) {
  const UniformGrid grid = exact_grid();
  int visits = 0;
  const bool finished =
      grid.walk_segment(Vec3f(-3, 1.1f, 2.6f), Vec3f(5, 1.1f, 2.6f),
                        [&](const GridLeaf&, std::span<const FaceId>, float, float) { return ++visits < 2; });
  EXPECT_FALSE(finished);
  EXPECT_EQ(visits, 2);
  visits = 0;  // inside a refined cell too
  EXPECT_FALSE(refined_grid().walk_segment(Vec3f(-3, 1.1f, 2.6f), Vec3f(5, 1.1f, 2.6f),
                                           [&](const GridLeaf& leaf, std::span<const FaceId>, float, float) {
                                             ++visits;
                                             return leaf.level != 3;
                                           }));
  EXPECT_EQ(visits, 3 + 2 + 4 + 1 + 1);
}

TEST(UniformGridWalk, LongDiagonalOnAHugeGridEndsAtTheFarCorner) {
  const UniformGrid grid = make_grid({0, 0, 0}, 0.001f, {1000, 1000, 1000});
  std::size_t count = 0;
  float last_exit = 0;
  CellCoord last{};
  grid.walk_segment(Vec3f(0.0001f, 0.0002f, 0.0003f), Vec3f(0.9999f, 0.9997f, 0.9995f),
                    [&](const GridLeaf& leaf, std::span<const FaceId>, float, float t1) {
                      ++count;
                      last_exit = t1;
                      last = leaf.cell;
                      return true;
                    });
  EXPECT_EQ(last, (CellCoord{999, 999, 999}));
  EXPECT_EQ(last_exit, 1.0f);
  EXPECT_EQ(count, 2998u);  // 1 + 999 steps on each axis
}

TEST(UniformGridWalk, AllocatesNothing) {
  const UniformGrid grid = refined_grid();
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> unit(-2.0f, 4.0f);
  std::vector<Vec3f> ends(2000);
  for (Vec3f& p : ends) p = Vec3f(unit(rng), unit(rng), unit(rng));
  double sum = 0;
  test::CountAllocations counting;
  for (std::size_t i = 0; i + 1 < ends.size(); ++i)
    grid.walk_segment(ends[i], ends[i + 1], [&](const GridLeaf& leaf, std::span<const FaceId>, float t0, float t1) {
      sum += static_cast<double>(leaf.cell.x + leaf.sub.x) + t1 - t0;
      return true;
    });
  EXPECT_EQ(counting.stop().news, 0u);
  EXPECT_GT(sum, 0.0);
}

}  // namespace
}  // namespace tangible
