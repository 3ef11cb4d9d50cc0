#include "tangible/spatial/clear_blocks.h"

#include <algorithm>
#include <limits>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "spatial_test_meshes.h"
#include "tangible/mesh/generate.h"
#include "tangible/spatial/tri_box_overlap.h"

namespace tangible {
namespace {

// Whether any face overlaps the closed box around the segment (brute force).
bool any_face_in_box(const TriangleMesh& m, const Vec3f& p, const Vec3f& q) {
  const Vec3d lo = p.cwiseMin(q).cast<double>(), hi = p.cwiseMax(q).cast<double>();
  for (std::uint32_t f = 0; f < m.face_count(); ++f)
    if (triangle_overlaps_box(lo, hi, m.position(m.faces[3 * f]), m.position(m.faces[3 * f + 1]),
                              m.position(m.faces[3 * f + 2])))
      return true;
  return false;
}

TEST(ClearBlocks, ASegmentCalledClearTouchesNoFaceAndFarSegmentsAreClear) {
  const TriangleMesh m = make_noisy_sphere(3, 0.02f, 9);  // radius 1
  const UniformGrid grid = test::build_grid(m);
  const ClearBlocks clear(grid, 16);
  ASSERT_GT(clear.occupied_blocks(), 0u);
  ASSERT_LT(clear.occupied_blocks(), std::size_t{clear.dims()[0]} * clear.dims()[1] * clear.dims()[2]);

  std::mt19937 rng(5);
  std::uniform_real_distribution<float> coord(-1.6f, 1.6f), step(-0.2f, 0.2f);
  int said_clear = 0, far = 0, far_clear = 0;
  for (int i = 0; i < 4000; ++i) {
    const Vec3f p(coord(rng), coord(rng), coord(rng));
    const Vec3f q = p + Vec3f(step(rng), step(rng), step(rng));
    if (!clear.segment_is_clear(p, q)) continue;
    ++said_clear;
    ASSERT_FALSE(any_face_in_box(m, p, q)) << "segment " << i << " called clear touches a face";
  }
  // Segments in the middle of the sphere or well outside it.
  for (int i = 0; i < 400; ++i) {
    Vec3f p(coord(rng), coord(rng), coord(rng));
    if (p.norm() > 0.5f && p.norm() < 1.5f) continue;
    const Vec3f q = p + 0.2f * Vec3f(step(rng), step(rng), step(rng));
    if (q.norm() > 0.5f && q.norm() < 1.5f) continue;
    ++far;
    far_clear += clear.segment_is_clear(p, q) ? 1 : 0;
  }
  EXPECT_GT(said_clear, 400);
  EXPECT_GT(far_clear, far / 2) << far_clear << " of " << far;
}

TEST(ClearBlocks, OutsideTheGridIsClearAndALongOrNonFiniteSegmentIsLeftToTheWalk) {
  const TriangleMesh m = make_noisy_sphere(3, 0.02f, 2);
  const UniformGrid grid = test::build_grid(m);
  const ClearBlocks clear(grid, 16);
  EXPECT_TRUE(clear.segment_is_clear(Vec3f(5, 5, 5), Vec3f(6, 5, 5)));
  EXPECT_TRUE(clear.segment_is_clear(Vec3f(-3, 0, 0), Vec3f(-3, 0.5f, 0)));
  EXPECT_FALSE(clear.segment_is_clear(Vec3f(-3, 0, 0), Vec3f(3, 0, 0)));         // through the sphere
  EXPECT_FALSE(clear.segment_is_clear(Vec3f(0.99f, 0, 0), Vec3f(1.01f, 0, 0)));  // across the surface
  const float nan = std::numeric_limits<float>::quiet_NaN();
  EXPECT_FALSE(clear.segment_is_clear(Vec3f(nan, 0, 0), Vec3f(0, 0, 0)));
  EXPECT_FALSE(ClearBlocks().segment_is_clear(Vec3f(0, 0, 0), Vec3f(1, 0, 0)));  // no grid: no claim
}

TEST(ClearBlocks, AGridFrameThatIsNotFiniteGivesNoMap) {
  const TriangleMesh m = make_noisy_sphere(2, 0.02f, 2);
  const UniformGrid grid = test::build_grid(m);
  for (const int field : {0, 1}) {
    UniformGrid::Arrays a = grid.arrays();
    if (field == 0) a.origin[0] = std::numeric_limits<float>::quiet_NaN();
    if (field == 1) a.cell_size = std::numeric_limits<float>::infinity();
    const ClearBlocks clear(UniformGrid(a, nullptr));
    EXPECT_FALSE(clear.segment_is_clear(Vec3f(5, 5, 5), Vec3f(6, 5, 5))) << field;
    EXPECT_EQ(clear.occupied_blocks(), 0u);
  }
}

// The walk over the map: a top cell it calls clear has no slot, and a walk with the map
// visits the same leaves with the same faces and times as one without, less empty leaves of
// clear blocks.
TEST(ClearBlocks, TheWalkSkipsOnlyEmptyLeavesOfClearBlocks) {
  const TriangleMesh m = make_noisy_sphere(3, 0.02f, 4);
  GridBuildOptions fine;
  fine.cell_size = 0.1f;
  // The default grid (6 cells per axis, refined cells) and one of 0.1-unit cells.
  for (const UniformGrid& grid : {test::build_grid(m), test::build_grid(m, fine)})
    for (const std::uint32_t most : {4u, 8u, 1000u}) {
      const ClearBlocks clear(grid, most);
      const auto dims = grid.dims();
      ASSERT_LE(std::max({clear.dims()[0], clear.dims()[1], clear.dims()[2]}), most);
      std::size_t clear_cells = 0;
      for (std::uint32_t z = 0; z < dims[2]; ++z)
        for (std::uint32_t y = 0; y < dims[1]; ++y)
          for (std::uint32_t x = 0; x < dims[0]; ++x) {
            const int shift = clear.clear_block_shift({x, y, z});
            if (shift < 0) continue;
            ASSERT_EQ(1u << shift, clear.cells_per_block());
            ++clear_cells;
            ASSERT_EQ(grid.find_slot({x, y, z}), nullptr) << x << " " << y << " " << z;
          }
      EXPECT_GT(clear_cells, 0u) << most << ": the map clears nothing";

      struct Visit {
        GridLeaf leaf;
        const FaceId* faces;
        std::size_t count;
        float t0, t1;
      };
      std::mt19937 rng(8);
      std::uniform_real_distribution<float> coord(-1.5f, 1.5f);
      std::size_t skipped = 0;
      for (int i = 0; i < 400; ++i) {
        Vec3f p(coord(rng), coord(rng), coord(rng)), q(coord(rng), coord(rng), coord(rng));
        if (i % 4 == 1) q = Vec3f(p.x(), p.y(), q.z());  // along an axis, and on cell planes
        if (i % 4 == 2) p = Vec3f(0, 0, 0), q = Vec3f(1.25f, 1.25f, 1.25f * (i % 8 == 2 ? 1 : -1));
        std::vector<Visit> plain, walked;
        const bool plain_end =
            grid.walk_segment(p, q, [&](const GridLeaf& l, std::span<const FaceId> f, float a, float b) {
              plain.push_back({l, f.data(), f.size(), a, b});
            });
        const bool walked_end = grid.walk_segment(
            p, q,
            [&](const GridLeaf& l, std::span<const FaceId> f, float a, float b) {
              walked.push_back({l, f.data(), f.size(), a, b});
            },
            [&](const CellCoord& c) { return clear.clear_block_shift(c); });
        EXPECT_EQ(walked_end, plain_end);
        std::size_t k = 0;
        for (const Visit& v : plain) {
          if (k < walked.size() && walked[k].leaf == v.leaf) {
            ASSERT_EQ(walked[k].count, v.count) << "segment " << i;
            if (v.count > 0) {
              ASSERT_EQ(walked[k].faces, v.faces);
            }
            ASSERT_EQ(walked[k].t0, v.t0) << "segment " << i;
            ASSERT_EQ(walked[k].t1, v.t1) << "segment " << i;
            ++k;
            continue;
          }
          ASSERT_EQ(v.count, 0u) << "segment " << i << ": a leaf with faces was skipped";
          ASSERT_GE(clear.clear_block_shift(v.leaf.cell), 0)
              << "segment " << i << ": a leaf outside the clear blocks was skipped";
          ++skipped;
        }
        ASSERT_EQ(k, walked.size()) << "segment " << i
                                    << ": the walk visited a leaf the plain walk did not, or out of order";
      }
      if (most < 1000) {
        EXPECT_GT(skipped, 50u) << most;
      }
    }
  EXPECT_EQ(ClearBlocks().clear_block_shift({0, 0, 0}), -1);
}

}  // namespace
}  // namespace tangible
