// Camera models against hand-computed values, and the matrices of eq. 2-6.
#include <random>

#include <gtest/gtest.h>

#include "scene_fixtures.h"
#include "tangible/io/colmap_model.h"
#include "tangible/io/mve_scene.h"
#include "tangible/scene/camera.h"
#include "tangible/scene/registration.h"

namespace tangible {
namespace {

// Camera-space point (0.2, -0.1, 2): ideal normalised coordinates (0.1, -0.05), r^2 = 0.0125.
const Vec3d kPoint(0.2, -0.1, 2);

Eigen::Vector2d project(CameraModel model, std::vector<double> params) {
  const Intrinsics k = colmap_intrinsics(model, 640, 480, params);
  return ViewCamera(k, Eigen::Matrix3d::Identity(), Vec3d::Zero()).pixel_from_camera(kPoint);
}

TEST(CameraModel, SimplePinholeMatchesHandValues) {
  const Eigen::Vector2d p = project(CameraModel::kSimplePinhole, {500, 320, 240});
  EXPECT_NEAR(p.x(), 370, 1e-12);  // 500 * 0.1 + 320
  EXPECT_NEAR(p.y(), 215, 1e-12);  // 500 * -0.05 + 240
}

TEST(CameraModel, PinholeMatchesHandValues) {
  const Eigen::Vector2d p = project(CameraModel::kPinhole, {500, 510, 321, 241});
  EXPECT_NEAR(p.x(), 371, 1e-12);
  EXPECT_NEAR(p.y(), 215.5, 1e-12);  // 510 * -0.05 + 241
}

TEST(CameraModel, SimpleRadialMatchesHandValues) {
  // factor 1 + 0.1 * 0.0125 = 1.00125
  const Eigen::Vector2d p = project(CameraModel::kSimpleRadial, {500, 320, 240, 0.1});
  EXPECT_NEAR(p.x(), 370.0625, 1e-12);
  EXPECT_NEAR(p.y(), 214.96875, 1e-12);
}

TEST(CameraModel, RadialMatchesHandValues) {
  // factor 1 + 0.1 * 0.0125 + 0.01 * 0.0125^2 = 1.0012515625
  const Eigen::Vector2d p = project(CameraModel::kRadial, {500, 320, 240, 0.1, 0.01});
  EXPECT_NEAR(p.x(), 370.062578125, 1e-12);
  EXPECT_NEAR(p.y(), 214.9687109375, 1e-12);
}

TEST(CameraModel, OpenCvMatchesHandValues) {
  // radial 1.0012421875; xd = 0.10012421875 - 0.00001 - 0.000065; yd = -0.050062109375 + 0.00002 + 0.0000175
  const Eigen::Vector2d p = project(CameraModel::kOpenCv, {500, 510, 320, 240, 0.1, -0.05, 0.001, -0.002});
  EXPECT_NEAR(p.x(), 370.024609375, 1e-12);
  EXPECT_NEAR(p.y(), 214.48744921875, 1e-12);
}

TEST(CameraModel, MveRadialIsBundlerOnIdealCoordinates) {
  // The MVE features camera: fx = f * W, the Bundler factor on x / z, y / z.
  MveViewMeta meta;
  meta.focal_length = 0.8;
  Intrinsics k = calibrate_mve_view(meta, 2016, 1512);
  k.model = CameraModel::kRadial;
  k.distortion = {0.05, -0.08, 0, 0};
  const Eigen::Vector2d p = ViewCamera(k, Eigen::Matrix3d::Identity(), Vec3d::Zero()).pixel_from_camera(kPoint);
  const double factor = 1 + 0.05 * 0.0125 - 0.08 * 0.0125 * 0.0125;
  EXPECT_NEAR(p.x(), 0.8 * 2016 * 0.1 * factor + 1008, 1e-12);
  EXPECT_NEAR(p.y(), 0.8 * 2016 * -0.05 * factor + 756, 1e-12);
}

TEST(CameraModel, UndistortInvertsDistort) {
  Intrinsics k = colmap_intrinsics(CameraModel::kOpenCv, 640, 480,
                                   std::vector<double>{500, 510, 320, 240, 0.1, -0.05, 0.001, -0.002});
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.6, 0.6);
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Vector2d ideal(u(rng), u(rng));
    EXPECT_LT((undistort_normalized(k, distort_normalized(k, ideal)) - ideal).norm(), 1e-12);
  }
}

TEST(CameraModel, PoseMapsWorldToCameraAndBack) {
  const Eigen::Matrix3d r = test::rotation_about({1, 2, 3}, 0.7);
  const ViewCamera cam(Intrinsics{}, r, Vec3d(1, 2, 3));
  const Vec3d x(0.3, -4, 2);
  EXPECT_LT((cam.camera_from_world(x) - (r * x + Vec3d(1, 2, 3))).norm(), 1e-14);
  EXPECT_LT((cam.world_from_camera(cam.camera_from_world(x)) - x).norm(), 1e-14);
  EXPECT_LT(cam.camera_from_world(cam.center()).norm(), 1e-14);
}

TEST(Registration, ModelviewIsEquation2) {
  const Eigen::Matrix3d r = test::rotation_about({1, 0, 1}, -0.4);
  const ViewCamera cam(Intrinsics{}, r, Vec3d(0.5, 0, 2));
  const Eigen::Matrix4d m = modelview_matrix(cam);
  const Eigen::Vector4d x(1, -2, 3, 1);
  EXPECT_LT(((m * x).head<3>() - cam.camera_from_world(x.head<3>())).norm(), 1e-14);
  EXPECT_EQ(m.row(3), Eigen::RowVector4d(0, 0, 0, 1));
}

TEST(Registration, PixelFormEqualsEquation3ForMveCalibration) {
  for (const auto& [w, h] : {std::pair<std::uint32_t, std::uint32_t>{2016, 1512}, {1512, 2016}, {800, 800}}) {
    MveViewMeta meta;
    meta.focal_length = 0.82;
    meta.principal_x = 0.47;
    meta.principal_y = 0.53;
    const Eigen::Matrix4d eq3 = projection_matrix_eq3(0.82, 0.47, 0.53, w, h, 0.5, 20);
    const Eigen::Matrix4d pixel = projection_matrix(calibrate_mve_view(meta, w, h), 0.5, 20);
    EXPECT_LT((eq3 - pixel).cwiseAbs().maxCoeff(), 1e-12) << w << "x" << h;
  }
  // Hand values for 2016x1512, f = 0.8, centred: 2f = 1.6, 2f * 4/3.
  const Eigen::Matrix4d p = projection_matrix_eq3(0.8, 0.5, 0.5, 2016, 1512, 1, 3);
  EXPECT_DOUBLE_EQ(p(0, 0), 1.6);
  EXPECT_DOUBLE_EQ(p(1, 1), 1.6 * 2016.0 / 1512.0);
  EXPECT_DOUBLE_EQ(p(2, 2), 2.0);   // (3 + 1) / (3 - 1)
  EXPECT_DOUBLE_EQ(p(2, 3), -3.0);  // -2 * 3 * 1 / 2
  EXPECT_DOUBLE_EQ(p(3, 2), 1.0);
}

TEST(Registration, ProjectionLandsOnThePixelAndOpenGlFlipsY) {
  const Intrinsics k = colmap_intrinsics(CameraModel::kPinhole, 640, 480, std::vector<double>{500, 510, 300, 250});
  const ViewCamera cam(k, test::rotation_about({0, 1, 0}, 0.3), Vec3d(0, 0, 4));
  const Vec3d world(0.3, -0.2, 0.5);
  const Eigen::Vector2d pixel = cam.pixel_from_camera(cam.camera_from_world(world));
  Eigen::Vector4d h = projection_matrix(k, 1, 10) * modelview_matrix(cam) * world.homogeneous();
  EXPECT_NEAR((h.x() / h.w() + 1) / 2 * 640, pixel.x(), 1e-9);
  EXPECT_NEAR((h.y() / h.w() + 1) / 2 * 480, pixel.y(), 1e-9);
  h = opengl_projection_matrix(k, 1, 10) * modelview_matrix(cam) * world.homogeneous();
  EXPECT_NEAR((h.x() / h.w() + 1) / 2 * 640, pixel.x(), 1e-9);
  EXPECT_NEAR((1 - h.y() / h.w()) / 2 * 480, pixel.y(), 1e-9);  // OpenGL y up: row 0 of the photo on top
}

TEST(Registration, NearAndFarMapToMinusOneAndOne) {
  const Intrinsics k = colmap_intrinsics(CameraModel::kSimplePinhole, 640, 480, std::vector<double>{500, 320, 240});
  const Eigen::Matrix4d p = projection_matrix(k, 2, 7);
  for (const auto& [z, ndc] : {std::pair{2.0, -1.0}, {7.0, 1.0}}) {
    const Eigen::Vector4d h = p * Eigen::Vector4d(0.1, 0.2, z, 1);
    EXPECT_NEAR(h.z() / h.w(), ndc, 1e-12);
    EXPECT_NEAR(ndc_depth(z, DepthRange{2, 7}), ndc, 1e-12);
  }
}

TEST(Registration, DepthRangeFitsTheSubsetInFront) {
  const ViewCamera cam(Intrinsics{}, Eigen::Matrix3d::Identity(), Vec3d::Zero());
  const std::vector<float> positions = {0, 0, 2, 1, 0, 3, 0, 1, 5, 0, 0, -1, 0, 0, 50};
  const std::vector<std::uint32_t> faces = {0, 1, 2, 0, 1, 3, 2, 3, 4};
  const std::vector<FaceId> subset = {0, 1};  // face 2 (depth 50) is not in view
  const std::optional<DepthRange> r = fit_depth_range(cam, positions, faces, subset, 0.0);
  ASSERT_TRUE(r);
  EXPECT_NEAR(r->z_near, 2, 1e-5);  // the vertex at z = -1 is behind the camera
  EXPECT_NEAR(r->z_far, 5, 1e-5);
  const std::optional<DepthRange> padded = fit_depth_range(cam, positions, faces, subset, 0.1);
  EXPECT_NEAR(padded->z_near, 1.7, 1e-9);
  EXPECT_NEAR(padded->z_far, 5.3, 1e-9);
  EXPECT_FALSE(fit_depth_range(cam, positions, faces, std::vector<FaceId>{}, 0.0));
}

}  // namespace
}  // namespace tangible
