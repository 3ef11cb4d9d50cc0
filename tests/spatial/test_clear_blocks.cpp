#include "tangible/spatial/clear_blocks.h"

#include <limits>
#include <random>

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
  EXPECT_FALSE(clear.segment_is_clear(Vec3f(-3, 0, 0), Vec3f(3, 0, 0)));  // through the sphere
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

}  // namespace
}  // namespace tangible
