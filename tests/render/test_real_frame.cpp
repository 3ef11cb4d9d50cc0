// The composition on the real MVE reconstruction: a cursor just behind the trunk's surface is
// hidden, one just in front of it shows where view 0's projection puts it.
#include <cmath>

#include <gtest/gtest.h>

#include "../support/test_support.h"
#include "render_fixtures.h"
#include "tangible/io/image.h"
#include "tangible/scene/scene_session.h"
#include "tangible/scene/upright.h"

namespace tangible::test {
namespace {

TEST(RealFrame, CursorBehindTheTrunkIsHiddenAndInFrontShows) {
  TANGIBLE_REQUIRE_SHARED("monstree/views");
  offscreen_context();
  Expected<SceneSession> session = SceneSession::open((shared_data() / "monstree").string());
  ASSERT_TRUE(session) << session.error().message();
  const std::uint32_t view = session->first_view();
  Expected<ViewState> state = session->select_view(view);
  ASSERT_TRUE(state) << state.error().message();
  Expected<Image> photo = read_view_photo(session->scene().views[view]);
  ASSERT_TRUE(photo) << photo.error().message();
  Expected<PhotoView> pv = PhotoView::create();
  ASSERT_TRUE(pv);
  const HapticMesh& mesh = session->model()->mesh;
  ASSERT_TRUE(pv->set_mesh(mesh.arrays().positions, mesh.arrays().faces));
  const ViewSetup& setup = *state->setup;
  ASSERT_TRUE(pv->set_view(*photo, setup.camera, setup.depth, setup.faces));
  CursorDraw none;
  none.visible = false;
  // A quarter of the photo's sides (portrait where the photo is turned upright).
  const std::uint32_t w = setup.camera.intrinsics().width / 4, h = setup.camera.intrinsics().height / 4;
  ASSERT_TRUE(pv->compose(w, h, none, {}));
  const Image base = pv->target().read_color(3);

  // The surface under a frame pixel on the trunk, from the depth pass.
  const Eigen::Vector2d frame_px(std::floor(w * 0.3) + 0.5, std::floor(h * 0.2) + 0.5);  // on the trunk
  const std::optional<double> z = pv->mesh_depth_at(frame_px);
  ASSERT_TRUE(z);
  const Eigen::Vector2d photo_px =
      pv->layout().photo_from_frame(frame_px, setup.camera.intrinsics().width, setup.camera.intrinsics().height);
  auto cursor_at_depth = [&](double depth) {
    CursorDraw c;
    c.proxy_world = setup.camera.world_from_camera(setup.camera.camera_from_ideal_pixel(photo_px, depth)).cast<float>();
    c.radius_world = static_cast<float>(0.01 * *z);
    return c;
  };
  ASSERT_TRUE(pv->compose(w, h, cursor_at_depth(*z * 1.05), {}));
  EXPECT_EQ(max_difference(pv->target().read_color(3), base), 0) << "behind the surface: the photo, unchanged";

  ASSERT_TRUE(pv->compose(w, h, cursor_at_depth(*z * 0.9), {}));
  const Image front = pv->target().read_color(3);
  const RedBlob red = find_red(front);
  EXPECT_GT(red.count, 10u);
  EXPECT_LT((red.centroid - frame_px).norm(), 4.0);
}

}  // namespace
}  // namespace tangible::test
