// Per-view clipping by vertex outcodes against a brute-force face-by-face frustum test.
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "scene_fixtures.h"
#include "tangible/io/colmap_model.h"
#include "tangible/scene/view_subset.h"

namespace tangible {
namespace {

// A seeded soup of small triangles in [-1, 1]^3 plus a few long ones crossing everything.
void random_soup(std::uint32_t seed, std::uint32_t count, std::vector<float>& positions,
                 std::vector<std::uint32_t>& faces) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1, 1), small(-0.08f, 0.08f);
  for (std::uint32_t f = 0; f < count; ++f) {
    const bool long_one = f % 50 == 0;
    const float cx = u(rng), cy = u(rng), cz = u(rng);
    for (int c = 0; c < 3; ++c) {
      positions.push_back(long_one ? u(rng) : cx + small(rng));
      positions.push_back(long_one ? u(rng) : cy + small(rng));
      positions.push_back(long_one ? u(rng) : cz + small(rng));
      faces.push_back(static_cast<std::uint32_t>(faces.size()));
    }
  }
}

std::vector<FaceId> brute_force(const Frustum& frustum, const std::vector<float>& p,
                                const std::vector<std::uint32_t>& f) {
  std::vector<FaceId> out;
  const auto v = [&](std::uint32_t i) { return Vec3d(p[3 * i], p[3 * i + 1], p[3 * i + 2]); };
  for (std::uint32_t t = 0; t < f.size() / 3; ++t)
    if (triangle_intersects_frustum(frustum, v(f[3 * t]), v(f[3 * t + 1]), v(f[3 * t + 2]))) out.push_back(t);
  return out;
}

ViewCamera camera_looking_at_origin(double angle, double distance) {
  const Eigen::Matrix3d r = test::rotation_about({0.3, 1, 0.2}, angle);
  const Intrinsics k = colmap_intrinsics(CameraModel::kPinhole, 640, 480, std::vector<double>{400, 420, 300, 250});
  return ViewCamera(k, r, Vec3d(0.1, -0.05, distance));
}

TEST(ViewFrustum, ContainsExactlyThePointsThatProjectIntoTheImage) {
  const ViewCamera cam = camera_looking_at_origin(0.4, 1.5);
  const Frustum fr = view_frustum(cam, 0.2, 5);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-3, 3);
  for (int i = 0; i < 2000; ++i) {
    const Vec3d x(u(rng), u(rng), u(rng));
    const Vec3d c = cam.camera_from_world(x);
    const bool expected = c.z() >= 0.2 && c.z() <= 5 && cam.in_image(cam.ideal_pixel_from_camera(c));
    EXPECT_EQ(fr.contains(x), expected) << i;
  }
}

TEST(TriangleFrustum, DetectsATriangleSpanningTheFrustumWithAllCornersOutside) {
  const ViewCamera cam(colmap_intrinsics(CameraModel::kSimplePinhole, 100, 100, std::vector<double>{50, 50, 50}),
                       Eigen::Matrix3d::Identity(), Vec3d::Zero());
  const Frustum fr = view_frustum(cam, 0.1, 10);
  // A big triangle at z = 2 around the optical axis: no corner is inside, the middle is.
  EXPECT_TRUE(triangle_intersects_frustum(fr, {-50, -50, 2}, {50, -50, 2}, {0, 80, 2}));
  // Behind the camera, and beside the frustum.
  EXPECT_FALSE(triangle_intersects_frustum(fr, {-1, -1, -2}, {1, -1, -2}, {0, 1, -2}));
  EXPECT_FALSE(triangle_intersects_frustum(fr, {30, 0, 2}, {31, 0, 2}, {30, 1, 2}));
}

TEST(ClassifyBox, TellsOutsideCrossingAndInside) {
  const ViewCamera cam(colmap_intrinsics(CameraModel::kSimplePinhole, 100, 100, std::vector<double>{50, 50, 50}),
                       Eigen::Matrix3d::Identity(), Vec3d::Zero());
  const Frustum fr = view_frustum(cam, 0.1, 10);
  EXPECT_EQ(classify_box(fr, {-0.1, -0.1, 1}, {0.1, 0.1, 2}), BoxSide::kInside);
  EXPECT_EQ(classify_box(fr, {-0.1, -0.1, 9}, {0.1, 0.1, 11}), BoxSide::kCrossing);
  EXPECT_EQ(classify_box(fr, {5, 5, 1}, {6, 6, 2}), BoxSide::kOutside);
  EXPECT_EQ(classify_box(fr, {-1, -1, -3}, {1, 1, -2}), BoxSide::kOutside);
}

TEST(FacesInFrustum, EqualsBruteForceOnRandomSoups) {
  for (std::uint32_t seed = 1; seed <= 4; ++seed) {
    std::vector<float> positions;
    std::vector<std::uint32_t> faces;
    random_soup(seed, 4000, positions, faces);
    GridBuildOptions options;
    options.max_faces_per_cell = 16;
    const UniformGrid grid = build_uniform_grid(positions, faces, options);
    for (const auto& [angle, distance, z_far] :
         {std::tuple{0.0, 1.2, std::numeric_limits<double>::infinity()}, {0.8, 0.3, 1.5}, {2.5, 2.5, 3.0}}) {
      const ViewCamera cam = camera_looking_at_origin(angle, distance);
      const Frustum fr = view_frustum(cam, 0.05, z_far);
      ViewSubsetStats stats;
      const std::vector<FaceId> got = faces_in_frustum(positions, faces, fr, &stats);
      const std::vector<FaceId> want = brute_force(fr, positions, faces);
      EXPECT_EQ(got, want) << "seed " << seed << " angle " << angle;
      EXPECT_GT(want.size(), 0u);
      EXPECT_LT(stats.faces_tested, faces.size() / 3);  // exact clipping only for some
    }
  }
}

}  // namespace
}  // namespace tangible
