// Turning a view upright (scene/upright.h): a world point projects to the turned pixel of
// where it projected before, for every quarter turn and every lens term; the photo's pixels
// turn the same way; observations keep their reprojection error; and on the shared scene the
// portrait views come out portrait with check-alignment's figures unchanged.
#include <cmath>

#include <gtest/gtest.h>

#include "../support/test_support.h"
#include "tangible/io/exif.h"
#include "tangible/scene/alignment.h"
#include "tangible/scene/camera.h"
#include "tangible/scene/scene.h"
#include "tangible/scene/upright.h"

namespace tangible {
namespace {

View distorted_view() {
  View v;
  v.registered = true;
  v.camera.width = 640;
  v.camera.height = 480;
  v.camera.fx = 520;
  v.camera.fy = 500;
  v.camera.cx = 300;
  v.camera.cy = 260;
  v.camera.model = CameraModel::kOpenCv;
  v.camera.distortion = {0.05, -0.02, 0.003, -0.002};
  v.features_camera = v.camera;
  v.camera_R_world = Eigen::AngleAxisd(0.3, Eigen::Vector3d(0.2, 1, 0.4).normalized()).toRotationMatrix();
  v.camera_t_world = Vec3d(0.1, -0.2, 3);
  return v;
}

TEST(Upright, ProjectsToTheTurnedPixelForEveryTurnAndLensTerm) {
  const View stored = distorted_view();
  const ViewCamera before = ViewCamera::of_photo(stored);
  for (int turns = 0; turns < 4; ++turns) {
    View turned = stored;
    turn_view_clockwise(turned, turns);
    EXPECT_EQ(turned.upright_turns, turns);
    EXPECT_EQ(turned.camera.width, turns % 2 ? 480u : 640u);
    const ViewCamera after = ViewCamera::of_photo(turned);
    EXPECT_NEAR((after.center() - before.center()).norm(), 0, 1e-12);
    for (double x : {-0.6, 0.0, 0.35})
      for (double y : {-0.4, 0.1, 0.5}) {
        const Vec3d world = before.world_from_camera(Vec3d(x, y, 1) * 2.5);
        const Eigen::Vector2d expected =
            turned_pixel_clockwise(before.pixel_from_camera(before.camera_from_world(world)), stored.camera.width,
                                   stored.camera.height, turns);
        const Eigen::Vector2d got = after.pixel_from_camera(after.camera_from_world(world));
        EXPECT_NEAR((got - expected).norm(), 0, 1e-9) << "turns " << turns << " at " << x << "," << y;
        const Eigen::Vector2d ideal =
            turned_pixel_clockwise(before.ideal_pixel_from_camera(before.camera_from_world(world)), stored.camera.width,
                                   stored.camera.height, turns);
        EXPECT_NEAR((after.ideal_pixel_from_camera(after.camera_from_world(world)) - ideal).norm(), 0, 1e-9);
      }
  }
}

TEST(Upright, TurnsPixelsAsTheCameraTurns) {
  Image image = Image::filled(3, 2, 1);
  for (std::uint32_t y = 0; y < 2; ++y)
    for (std::uint32_t x = 0; x < 3; ++x) image.at(x, y)[0] = static_cast<std::uint8_t>(10 * y + x);
  for (int turns = 0; turns < 4; ++turns) {
    const Image out = turned_clockwise(image, turns);
    ASSERT_EQ(out.width, turns % 2 ? 2u : 3u);
    for (std::uint32_t y = 0; y < 2; ++y)
      for (std::uint32_t x = 0; x < 3; ++x) {
        const Eigen::Vector2d c = turned_pixel_clockwise({x + 0.5, y + 0.5}, 3, 2, turns);
        EXPECT_EQ(out.at(static_cast<std::uint32_t>(c.x()), static_cast<std::uint32_t>(c.y()))[0], image.at(x, y)[0])
            << "turns " << turns;
      }
  }
}

TEST(Upright, KeepsEachObservationsReprojectionError) {
  Scene scene;
  scene.folder = "scene";
  for (int orientation : {1, 6, 3, 8}) {
    View v = distorted_view();
    v.exif_orientation = static_cast<std::uint8_t>(orientation);
    scene.views.push_back(v);
  }
  const ViewCamera stored = ViewCamera::of_features(scene.views[0]);
  SparsePoint point;
  point.position = stored.world_from_camera(Vec3d(0.2, -0.1, 2));
  point.observation_count = 4;
  scene.points.push_back(point);
  for (std::uint32_t view = 0; view < 4; ++view) {
    const Eigen::Vector2d p = stored.pixel_from_camera(stored.camera_from_world(point.position));
    scene.observations.push_back({view, p.x() + 0.7, p.y() - 0.4});  // 0.806 px off
  }
  const AlignmentReport before = compute_alignment(scene);
  make_upright(scene);
  EXPECT_EQ(scene.views[1].upright_turns, 1);
  EXPECT_EQ(scene.views[2].upright_turns, 2);
  EXPECT_EQ(scene.views[3].upright_turns, 3);
  const AlignmentReport after = compute_alignment(scene);
  ASSERT_EQ(after.views.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i)
    EXPECT_NEAR(after.views[i].errors.mean_px, before.views[i].errors.mean_px, 1e-9) << "view " << i;
  EXPECT_NEAR(before.all.max_px, std::hypot(0.7, 0.4), 1e-9);
  EXPECT_TRUE(scene.warnings.empty());
}

TEST(Upright, LeavesAMirroredPhotoAsStoredWithAWarning) {
  Scene scene;
  scene.folder = "scene";
  View v = distorted_view();
  v.name = "IMG_1";
  v.exif_orientation = 5;
  scene.views.push_back(v);
  make_upright(scene);
  EXPECT_EQ(scene.views[0].upright_turns, 0);
  EXPECT_EQ(scene.views[0].camera.width, 640u);
  ASSERT_EQ(scene.warnings.size(), 1u);
  EXPECT_EQ(scene.warnings[0], "scene: view IMG_1: EXIF orientation 5 is mirrored; the photo is shown as stored");
}

TEST(SharedUpright, PortraitViewsLoadPortraitWithTheSameAlignment) {
  TANGIBLE_REQUIRE_SHARED("monstree/views");
  const std::string folder = (test::shared_data() / "monstree").string();
  SceneLoadOptions stored_options;
  stored_options.upright = false;
  Expected<Scene> stored = load_scene(folder, stored_options);
  Expected<Scene> upright = load_scene(folder);
  ASSERT_TRUE(stored) << stored.error().message();
  ASSERT_TRUE(upright) << upright.error().message();
  ASSERT_EQ(stored->views.size(), upright->views.size());
  std::uint32_t portrait = 0;
  for (std::size_t i = 0; i < upright->views.size(); ++i) {
    const View& u = upright->views[i];
    const bool turned = u.exif_orientation == 6;
    EXPECT_EQ(u.upright_turns, turned ? 1 : 0) << u.name;
    EXPECT_EQ(u.camera.width, turned ? 1512u : 2016u) << u.name;
    portrait += u.camera.height > u.camera.width ? 1 : 0;
  }
  EXPECT_EQ(portrait, 19u);  // the shared README: 19 of 23 photos carry orientation 6
  const AlignmentReport a = compute_alignment(*stored), b = compute_alignment(*upright);
  EXPECT_EQ(a.observations, b.observations);
  EXPECT_NEAR(a.mean_px, b.mean_px, 1e-9);
  EXPECT_NEAR(a.all.median_px, b.all.median_px, 1e-9);
  EXPECT_NEAR(a.all.max_px, b.all.max_px, 1e-9);
}

}  // namespace
}  // namespace tangible
