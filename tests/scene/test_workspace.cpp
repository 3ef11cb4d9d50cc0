// The three workspaces (Fig. 3): device box <-> world <-> camera, forces, zoom.
#include <random>

#include <gtest/gtest.h>

#include "scene_fixtures.h"
#include "tangible/io/colmap_model.h"
#include "tangible/scene/workspace.h"

namespace tangible {
namespace {

ViewCamera test_camera() {
  const Intrinsics k = colmap_intrinsics(CameraModel::kPinhole, 640, 480, std::vector<double>{500, 500, 330, 235});
  return ViewCamera(k, test::rotation_about({0.4, 1, -0.3}, 0.9), Vec3d(0.2, -0.1, 0.7));
}

WorkspaceMap test_map() {
  // A visible box 4 wide, 2 high, 1 deep at depth 10: x decides the scale (4 / 160).
  return WorkspaceMap::fit(test_camera(), Vec3d(-2, -1, 9.5), Vec3d(2, 1, 10.5));
}

TEST(Workspace, DeviceWorldDeviceRoundTripIsExact) {
  const WorkspaceMap m = test_map().zoomed(2.5, {200, 300});
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-100, 100);
  for (int i = 0; i < 1000; ++i) {
    const Vec3d p(u(rng), u(rng), u(rng));
    EXPECT_LT((m.device_from_world(m.world_from_device(p)) - p).norm(), 1e-9);
    const Eigen::Vector4d w = m.world_T_device() * p.homogeneous();
    EXPECT_LT((w.head<3>() - m.world_from_device(p)).norm(), 1e-9);
    EXPECT_LT(((m.device_T_world() * w).head<3>() - p).norm(), 1e-9);
  }
}

TEST(Workspace, BoxCoversTheVisibleBoxWithOneScale) {
  const WorkspaceMap m = test_map();
  EXPECT_NEAR(m.world_units_per_mm(), 4.0 / 160.0, 1e-15);
  EXPECT_NEAR(m.mm_per_world_unit(), 40.0, 1e-12);
  const Vec3d half = m.box_half_extent_camera();
  EXPECT_NEAR(half.x(), 2, 1e-12);
  EXPECT_NEAR(half.y(), 1.5, 1e-12);    // 120 mm: more than the 2 needed
  EXPECT_NEAR(half.z(), 0.875, 1e-12);  // 70 mm
  EXPECT_LT((m.box_center_camera() - Vec3d(0, 0, 10)).norm(), 1e-12);
  // Equal lengths along device axes give equal lengths in the world: no distortion.
  const Vec3d o = m.world_from_device(Vec3d::Zero());
  for (const Vec3d& axis : {Vec3d(1, 0, 0), Vec3d(0, 1, 0), Vec3d(0, 0, 1)})
    EXPECT_NEAR((m.world_from_device(10 * axis) - o).norm(), 10 * m.world_units_per_mm(), 1e-12);
}

TEST(Workspace, DeviceAxesAreImageRightUpAndTowardTheViewer) {
  const WorkspaceMap m = test_map();
  const Vec3d c0 = m.camera_from_device(Vec3d::Zero());
  const Vec3d dx = m.camera_from_device(Vec3d::UnitX()) - c0;
  const Vec3d dy = m.camera_from_device(Vec3d::UnitY()) - c0;
  const Vec3d dz = m.camera_from_device(Vec3d::UnitZ()) - c0;
  EXPECT_GT(dx.x(), 0);  // image right
  EXPECT_LT(dy.y(), 0);  // image up (camera y points down)
  EXPECT_LT(dz.z(), 0);  // toward the camera
  const Eigen::Vector2d p0 = m.ideal_pixel_from_device(Vec3d::Zero());
  EXPECT_GT(m.ideal_pixel_from_device(Vec3d(5, 0, 0)).x(), p0.x());
  EXPECT_LT(m.ideal_pixel_from_device(Vec3d(0, 5, 0)).y(), p0.y());
}

TEST(Workspace, BoxStaysInFrontOfTheCamera) {
  // A wide, shallow visible region near the camera: the x scale would put the box behind it.
  const WorkspaceMap m = WorkspaceMap::fit(test_camera(), Vec3d(-10, -1, 1), Vec3d(10, 1, 1.2));
  const double near_face = m.box_center_camera().z() - m.box_half_extent_camera().z();
  EXPECT_NEAR(near_face, 0.5, 1e-12);  // half the nearest visible depth
  EXPECT_GE(m.box_center_camera().z() + m.box_half_extent_camera().z(), 1.2);
}

TEST(Workspace, SpringForceKeepsNewtonsPerMillimetreAtTheDevice) {
  const WorkspaceMap m = test_map().zoomed(3, {320, 240});
  // A displacement of 2 mm along device y, expressed in the world.
  const Vec3d world_disp = m.world_from_device(Vec3d(0, 2, 0)) - m.world_from_device(Vec3d::Zero());
  const Vec3d f = m.device_spring_force_N(world_disp, 0.5);
  EXPECT_LT((f - Vec3d(0, 1.0, 0)).norm(), 1e-12);  // 0.5 N/mm * 2 mm
  const Vec3d dir = m.world_from_device_direction(Vec3d(0.3, -0.4, 1.2));
  EXPECT_LT((m.device_from_world_direction(dir) - Vec3d(0.3, -0.4, 1.2)).norm(), 1e-14);
}

TEST(Workspace, ZoomShrinksTheBoxAboutTheChosenPixel) {
  const WorkspaceMap base = test_map();
  const Eigen::Vector2d pixel(400, 150);
  const WorkspaceMap zoomed = base.zoomed(4, pixel);
  EXPECT_NEAR(zoomed.world_units_per_mm(), base.world_units_per_mm() / 4, 1e-15);
  // The point on the pixel's ray at the box centre's depth keeps its device position.
  const Vec3d fixed = base.camera().camera_from_ideal_pixel(pixel, base.box_center_camera().z());
  EXPECT_LT((zoomed.device_from_camera(fixed) - base.device_from_camera(fixed)).norm(), 1e-9);
  EXPECT_LT((zoomed.ideal_pixel_from_device(zoomed.device_from_camera(fixed)) - pixel).norm(), 1e-9);
  // Zooms are absolute: zooming the zoomed map back to 1 gives the fit.
  EXPECT_LT((zoomed.zoomed(1, {0, 0}).box_center_camera() - base.box_center_camera()).norm(), 1e-12);
}

TEST(Workspace, VisibleBoxTakesOnlyVerticesInTheImageAndDepthRange) {
  const ViewCamera cam(colmap_intrinsics(CameraModel::kSimplePinhole, 100, 100, std::vector<double>{50, 50, 50}),
                       Eigen::Matrix3d::Identity(), Vec3d::Zero());
  const std::vector<float> positions = {0, 0, 2, 0.5f, 0.5f, 3, -0.2f, 0.1f, 4, 100, 0, 2, 0, 0, 30};
  const std::vector<std::uint32_t> faces = {0, 1, 2, 0, 3, 4};
  const std::vector<FaceId> subset = {0, 1};
  Vec3d lo, hi;
  ASSERT_TRUE(visible_box_in_camera(cam, positions, faces, subset, DepthRange{1, 10}, lo, hi));
  EXPECT_LT((lo - Vec3d(-0.2, 0, 2)).norm(), 1e-6);
  EXPECT_LT((hi - Vec3d(0.5, 0.5, 4)).norm(), 1e-6);
}

}  // namespace
}  // namespace tangible
