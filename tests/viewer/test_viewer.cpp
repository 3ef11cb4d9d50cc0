// The viewer in a real window (under xvfb-run in CI, Mesa's software renderer): the cursor
// where the projection puts it, hidden behind the trunk, arrow keys switching the view and the
// workspace mapping, zoom, screenshots that are the photo where no cursor is, trace recording.
#define GLFW_INCLUDE_NONE  // the GL declarations come from epoxy
#include <GLFW/glfw3.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <thread>

#include "../support/test_support.h"
#include "tangible/devices/sim_device.h"
#include "tangible/io/csv.h"
#include "tangible/io/image.h"
#include "tangible/render/scene_frame.h"
#include "tangible/scene/upright.h"
#include "tangible/scene/view_relief.h"
#include "tangible/viewer/viewer.h"

namespace tangible::test {
namespace {

constexpr std::uint32_t kWidth = 1008, kHeight = 756;  // half the monstree photos: no letterbox

#define TANGIBLE_REQUIRE_DISPLAY()                                                                    \
  do {                                                                                                \
    if (std::getenv("DISPLAY") == nullptr)                                                            \
      GTEST_SKIP() << "no display: the viewer tests run under xvfb-run (ctest does it when xvfb-run " \
                      "is installed)";                                                                \
  } while (0)

class ViewerTest : public ::testing::Test {
 protected:
  // The viewer on monstree's first view, the sim device held still at `device_mm`.
  void open(const Vec3f& device_mm) {
    open_scene({}, [&](const ViewState&) { return make_press_script(device_mm, device_mm, 1, 600'000); });
  }
  // The same with these session options; `pick` makes the device script from the first view's
  // state (its relief and workspace) before the session moves into the viewer.
  template <typename Pick>
  void open_scene(SceneSessionOptions session_options, Pick&& pick) {
    // The photos as stored (landscape): the window is half their size, with no letterbox.
    session_options.scene.upright = false;
    Expected<SceneSession> session = SceneSession::open((shared_data() / "monstree").string(), session_options);
    ASSERT_TRUE(session) << session.error().message();
    Expected<ViewState> first = session->select_view(session->first_view());
    ASSERT_TRUE(first) << first.error().message();
    SimDeviceOptions sim;
    sim.script = pick(*first);
    ASSERT_GT(sim.script.size(), 0u);
    sim.kinematic = true;
    ViewerOptions options;
    options.window_width = kWidth;
    options.window_height = kHeight;
    options.vsync = false;
    options.realtime = false;
    options.output_dir = dir_.path().string();
    Expected<std::unique_ptr<Viewer>> v = Viewer::open(std::move(*session), std::make_unique<SimDevice>(sim), options);
    ASSERT_TRUE(v) << v.error().message();
    viewer_ = std::move(*v);
    settle();
  }
  // Frames until the servo loop has run a while in the current world.
  void settle() {
    const std::uint64_t start_tick = viewer_->servo_state().tick;
    for (int i = 0; i < 400; ++i) {
      ASSERT_TRUE(viewer_->frame());
      const ServoSnapshot s = viewer_->servo_state();
      if (s.tick > start_tick + 100 && s.generation != 0) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    ASSERT_TRUE(viewer_->frame());
  }
  Image screenshot(const std::string& name) {
    const std::string path = dir_.file(name);
    EXPECT_TRUE(viewer_->save_screenshot(path));
    Expected<Image> image = read_image(path);
    EXPECT_TRUE(image) << image.error().message();
    return image ? *image : Image{};
  }
  Image frame_with_cursor(bool shown, const std::string& name) {
    viewer_->set_cursor_shown(shown);
    EXPECT_TRUE(viewer_->frame());
    return screenshot(name);
  }
  // The cursor ball's radius on screen at a world point (pixels).
  double projected_radius_px(const Vec3d& p) const {
    const ViewState& v = viewer_->view_state();
    const Vec3d right = v.setup->camera.camera_R_world().transpose() * Vec3d::UnitX();
    const double radius_world = kCursorRadiusMm * v.workspace.world_units_per_mm();
    return (*viewer_->frame_pixel_of(p + radius_world * right) - *viewer_->frame_pixel_of(p)).norm();
  }
  Vec3d proxy() const {
    const ServoSnapshot s = viewer_->servo_state();
    return {s.proxy[0], s.proxy[1], s.proxy[2]};
  }

  // TANGIBLE_TEST_KEEP=DIR keeps a failed test's screenshots there, to look at.
  void TearDown() override {
    const char* keep = std::getenv("TANGIBLE_TEST_KEEP");
    if (keep == nullptr || !HasFailure()) return;
    for (const auto& entry : std::filesystem::directory_iterator(dir_.path())) {
      std::filesystem::copy_file(entry.path(), std::filesystem::path(keep) / entry.path().filename(),
                                 std::filesystem::copy_options::overwrite_existing);
    }
  }

  // The viewer with --haptics view and the relief.
  template <typename Pick>
  void open_with_relief(Pick&& pick) {
    SceneSessionOptions options;
    options.haptics = HapticsExtent::kView;
    options.relief = ReliefMode::kFill;
    open_scene(options, std::forward<Pick>(pick));
  }

  TempDir dir_;
  std::unique_ptr<Viewer> viewer_;
};

// A grid pixel of the relief that the mesh does not cover (a background tree, the ground, the
// inside of the hollow: depth from the depth map or the fill), at least `margin` pixels from the
// mesh, whose surface point lies inside the device box; the one nearest `near` (grid pixels),
// or without it the one nearest the box's centre line. Its device point goes to `device_mm`.
bool background_pixel(const ViewState& state, std::uint32_t margin, Eigen::Vector2i& pixel, Vec3d& device_mm,
                      std::optional<Eigen::Vector2d> near = std::nullopt) {
  const Relief& r = *state.relief;
  double best = 1e9;
  for (std::uint32_t y = margin; y + margin < r.height; ++y)
    for (std::uint32_t x = margin; x + margin < r.width; ++x) {
      bool near_mesh = false;
      for (std::uint32_t v = y - margin; v <= y + margin && !near_mesh; ++v)
        for (std::uint32_t u = x - margin; u <= x + margin && !near_mesh; ++u)
          near_mesh = r.source[r.index(u, v)] == ReliefSource::kMesh || r.source[r.index(u, v)] == ReliefSource::kNone;
      if (near_mesh) continue;
      const Vec3d d = state.workspace.device_from_camera(r.camera_point(x, y));
      const Vec3d half = 0.5 * state.workspace.device_box().size_mm;
      if (std::abs(d.x()) > half.x() - 10 || std::abs(d.y()) > half.y() - 10 || std::abs(d.z()) > half.z()) continue;
      const double off = near ? (Eigen::Vector2d(x, y) - *near).norm() : std::hypot(d.x(), d.y());
      if (off < best) best = off, pixel = Eigen::Vector2i(x, y), device_mm = d;
    }
  return best < 1e9;
}

struct Changed {
  std::size_t count = 0, red = 0;
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
  int max_difference = 0;
};
// Pixels that differ by more than 12, within `radius` of `center` (all of them by default).
Changed compare(const Image& a, const Image& b, const Eigen::Vector2d& center = Eigen::Vector2d::Zero(),
                double radius = 1e9) {
  Changed c;
  for (std::uint32_t y = 0; y < a.height; ++y) {
    for (std::uint32_t x = 0; x < a.width; ++x) {
      if ((Eigen::Vector2d(x + 0.5, y + 0.5) - center).norm() > radius) continue;
      int d = 0;
      for (int k = 0; k < 3; ++k) d = std::max(d, std::abs(a.at(x, y)[k] - b.at(x, y)[k]));
      c.max_difference = std::max(c.max_difference, d);
      if (d > 12) {
        ++c.count;
        c.centroid += Eigen::Vector2d(x + 0.5, y + 0.5);
        const std::uint8_t* p = a.at(x, y);
        if (p[0] > 120 && p[1] < 70 && p[2] < 70) ++c.red;
      }
    }
  }
  if (c.count > 0) c.centroid /= static_cast<double>(c.count);
  return c;
}

TEST_F(ViewerTest, CursorInFrontOfTheSurfaceIsDrawnWhereTheProjectionPutsIt) {
  TANGIBLE_REQUIRE_DISPLAY();
  TANGIBLE_REQUIRE_SHARED("monstree/views");
  open({0, 0, 30});  // in front of the trunk (its surface is at device z = 26 mm on this axis)
  ASSERT_FALSE(viewer_->servo_state().contact);
  const Image shown = frame_with_cursor(true, "shown.png");
  const Image hidden = frame_with_cursor(false, "hidden.png");
  ASSERT_EQ(shown.width, kWidth);
  const std::optional<Eigen::Vector2d> expected = viewer_->frame_pixel_of(proxy());
  ASSERT_TRUE(expected);
  const Changed c = compare(shown, hidden);
  ASSERT_GT(c.count, 50u);
  EXPECT_GT(c.red, c.count / 3) << "the free cursor is red";
  EXPECT_LT((c.centroid - *expected).norm(), 1.5)
      << "drawn at " << c.centroid.transpose() << ", projected at " << expected->transpose();
}

TEST_F(ViewerTest, CursorBehindTheSurfaceLeavesThePhotoUnchanged) {
  TANGIBLE_REQUIRE_DISPLAY();
  TANGIBLE_REQUIRE_SHARED("monstree/views");
  open({-40, -25, -30});  // starts behind the trunk's surface: no segment crossed it, so the cursor is there
  const Vec3d p = proxy();
  const std::optional<Eigen::Vector2d> pixel = viewer_->frame_pixel_of(p);
  ASSERT_TRUE(pixel);
  const std::optional<double> surface = viewer_->mesh_depth_at(*pixel);
  ASSERT_TRUE(surface);
  const double cursor_depth = viewer_->view_state().setup->camera.camera_from_world(p).z();
  ASSERT_GT(cursor_depth, *surface + 0.5) << "the test needs the cursor well behind the surface";
  const Image shown = frame_with_cursor(true, "shown.png");
  const Image hidden = frame_with_cursor(false, "hidden.png");
  // The whole ball is behind the trunk here: not one pixel of the photo changes.
  ASSERT_GT(projected_radius_px(p), 3.0);
  EXPECT_EQ(compare(shown, hidden).max_difference, 0);
}

TEST_F(ViewerTest, ScreenshotIsThePhotoWhereNoCursorIs) {
  TANGIBLE_REQUIRE_DISPLAY();
  TANGIBLE_REQUIRE_SHARED("monstree/views");
  open({0, 0, 45});
  const Image frame = frame_with_cursor(false, "photo.png");
  const View& v = viewer_->session().scene().views[viewer_->status().view];
  Expected<Image> photo = read_view_photo(v);
  ASSERT_TRUE(photo);
  ASSERT_EQ(photo->width, 2 * kWidth);
  // At half size each frame pixel is the mean of a 2 x 2 block of the photo (mipmap level 1).
  double total = 0;
  int worst = 0;
  for (std::uint32_t y = 0; y < kHeight; ++y) {
    for (std::uint32_t x = 0; x < kWidth; ++x) {
      for (int k = 0; k < 3; ++k) {
        const int mean = (photo->at(2 * x, 2 * y)[k] + photo->at(2 * x + 1, 2 * y)[k] + photo->at(2 * x, 2 * y + 1)[k] +
                          photo->at(2 * x + 1, 2 * y + 1)[k] + 2) /
                         4;
        const int d = std::abs(frame.at(x, y)[k] - mean);
        total += d;
        worst = std::max(worst, d);
      }
    }
  }
  EXPECT_LT(total / (3.0 * kWidth * kHeight), 1.0);
  EXPECT_LE(worst, 8);
}

TEST_F(ViewerTest, ArrowKeysSwitchTheViewAndTheMapping) {
  TANGIBLE_REQUIRE_DISPLAY();
  TANGIBLE_REQUIRE_SHARED("monstree/views");
  open({0, 0, 45});
  const Walkthrough& walk = viewer_->session().walkthrough();
  const std::uint32_t first = viewer_->status().view;
  const DeviceMapping before = viewer_->view_state().mapping;
  const Vec3d proxy_before = proxy();

  viewer_->on_key(GLFW_KEY_RIGHT, GLFW_PRESS, 0);
  EXPECT_EQ(viewer_->status().view, walk.next(first));
  const DeviceMapping after = viewer_->view_state().mapping;
  EXPECT_GT((after.world_t_device - before.world_t_device).norm(), 1e-3f);
  settle();
  // The loop runs in the new view's mapping: the same device position is another world point.
  const Vec3d expected = after.world_from_device(Vec3f(0, 0, 45)).cast<double>();
  EXPECT_LT((proxy() - expected).norm(), 1e-3);
  EXPECT_GT((proxy() - proxy_before).norm(), 1e-3);

  viewer_->on_key(GLFW_KEY_LEFT, GLFW_PRESS, 0);
  EXPECT_EQ(viewer_->status().view, first);
  viewer_->on_key(GLFW_KEY_UP, GLFW_PRESS, 0);
  EXPECT_EQ(viewer_->status().view, walk.row_above(first));
  viewer_->on_key(GLFW_KEY_DOWN, GLFW_PRESS, 0);
  EXPECT_EQ(viewer_->status().view, walk.row_below(walk.row_above(first)));
  settle();
  EXPECT_GE(viewer_->status().view_switches, 3u);
  EXPECT_GT(viewer_->status().view_switch_ms, 0.0);
}

TEST_F(ViewerTest, ZoomKeysScaleTheWorkspaceAboutTheCursor) {
  TANGIBLE_REQUIRE_DISPLAY();
  TANGIBLE_REQUIRE_SHARED("monstree/views");
  open({0, 0, 45});
  const double scale = viewer_->view_state().mapping.mm_per_world_unit;
  const std::optional<Eigen::Vector2d> pixel_before = viewer_->frame_pixel_of(proxy());
  viewer_->on_key(GLFW_KEY_EQUAL, GLFW_PRESS, 0);
  EXPECT_DOUBLE_EQ(viewer_->status().zoom, 1.25);
  EXPECT_NEAR(viewer_->view_state().mapping.mm_per_world_unit, 1.25 * scale, 1e-4 * scale);
  settle();
  // Zooming about the cursor keeps it where it was on screen.
  const std::optional<Eigen::Vector2d> pixel_after = viewer_->frame_pixel_of(proxy());
  ASSERT_TRUE(pixel_before && pixel_after);
  EXPECT_LT((*pixel_after - *pixel_before).norm(), 1.0);
  viewer_->on_key(GLFW_KEY_0, GLFW_PRESS, 0);
  EXPECT_DOUBLE_EQ(viewer_->status().zoom, 1.0);
}

TEST_F(ViewerTest, RecordKeyWritesATraceAndScreenshotKeyAPng) {
  TANGIBLE_REQUIRE_DISPLAY();
  TANGIBLE_REQUIRE_SHARED("monstree/views");
  open({0, 0, 45});
  viewer_->on_key(GLFW_KEY_R, GLFW_PRESS, 0);
  ASSERT_TRUE(viewer_->status().recording);
  for (int i = 0; i < 30; ++i) {
    ASSERT_TRUE(viewer_->frame());
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  viewer_->on_key(GLFW_KEY_R, GLFW_PRESS, 0);
  ASSERT_FALSE(viewer_->status().recording);
  Expected<std::vector<TraceRow>> rows = read_trace_csv(viewer_->status().last_trace);
  ASSERT_TRUE(rows) << rows.error().message();
  EXPECT_GT(rows->size(), 200u);
  viewer_->on_key(GLFW_KEY_P, GLFW_PRESS, 0);
  Expected<Image> shot = read_image(viewer_->status().last_screenshot);
  ASSERT_TRUE(shot) << shot.error().message();
  EXPECT_EQ(shot->width, kWidth);
}

// The whole photo is tangible with the relief: a press where the mesh is not (the background,
// the hollow) stops on the relief there, and the cursor shows at that spot of the photo.
TEST_F(ViewerTest, APressOnTheBackgroundStopsOnTheRelief) {
  TANGIBLE_REQUIRE_DISPLAY();
  TANGIBLE_REQUIRE_SHARED("monstree/views/view_0000.mve/depth-L2.mvei");
  Eigen::Vector2i pixel;
  Vec3d target_mm, target_world;
  open_with_relief([&](const ViewState& state) {
    // Near the fallen trunk behind the standing one (top left of the stored photo).
    if (!background_pixel(state, 6, pixel, target_mm, Eigen::Vector2d(125, 40))) return Trajectory{};
    target_world = state.relief->camera.world_from_camera(state.relief->camera_point(pixel.x(), pixel.y()));
    // Along the pixel's own ray in device space, from 25 mm in front of the surface to 4 mm behind it.
    const Vec3d toward_camera = (state.workspace.device_from_camera(Vec3d::Zero()) - target_mm).normalized();
    return make_press_script((target_mm + 25 * toward_camera).cast<float>(),
                             (target_mm - 4 * toward_camera).cast<float>(), 800, 600'000);
  });
  ASSERT_TRUE(viewer_);
  for (int i = 0; i < 600 && !viewer_->servo_state().contact; ++i) {
    ASSERT_TRUE(viewer_->frame());
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  for (int i = 0; i < 100; ++i) ASSERT_TRUE(viewer_->frame());  // the press ends and holds
  const ServoSnapshot s = viewer_->servo_state();
  ASSERT_TRUE(s.contact) << "the press on the background found no surface";
  const ViewState& v = viewer_->view_state();
  ASSERT_EQ(s.primitive_kind, PrimitiveKind::kFace);
  EXPECT_EQ((*v.full_face_of_model_face)[s.primitive_id], kInvalidId) << "the contact is on a face of the mesh";
  // The proxy is on the relief at the picked pixel: within the press's hold depth of its point.
  const Vec3d p = proxy();
  EXPECT_LT((p - target_world).norm(), 6 * v.workspace.world_units_per_mm());
  const std::optional<Eigen::Vector2d> at = viewer_->frame_pixel_of(p);
  const std::optional<Eigen::Vector2d> target = viewer_->frame_pixel_of(target_world);
  ASSERT_TRUE(at && target);
  // The proxy rests where the surface is nearest the HIP, 4 mm behind it: on a slope that is
  // beside the ray, by at most those 4 mm across the photo.
  const Vec3d right = v.setup->camera.camera_R_world().transpose() * Vec3d::UnitX();
  const double px_per_4mm =
      (*viewer_->frame_pixel_of(target_world + 4 * v.workspace.world_units_per_mm() * right) - *target).norm();
  EXPECT_LT((*at - *target).norm(), std::max(2.0, px_per_4mm))
      << "the cursor is not where the photo shows the touched spot";

  // The cursor on the relief is drawn (amber, in contact); with T the mesh and the relief are
  // tinted in their two colours.
  const Image shown = frame_with_cursor(true, "relief-touch.png");
  const Image hidden = frame_with_cursor(false, "relief-hidden.png");
  const Changed c = compare(shown, hidden, *at, 40);
  EXPECT_GT(c.count, 20u);
  viewer_->on_key(GLFW_KEY_T, GLFW_PRESS, 0);
  ASSERT_TRUE(viewer_->frame());
  const Image tinted = screenshot("relief-tint-hidden.png");
  const Image tinted_touch = frame_with_cursor(true, "relief-touch-tint.png");
  (void)tinted_touch;
  // Tint moves a relief pixel toward orange and a mesh pixel toward blue.
  const Relief& r = *v.relief;
  const auto shift = [&](std::uint32_t x, std::uint32_t y) {  // (red - blue) gained by the tint
    const std::optional<Eigen::Vector2d> f = viewer_->frame_pixel_of(r.camera.world_from_camera(r.camera_point(x, y)));
    const auto fx = static_cast<std::uint32_t>(f->x()), fy = static_cast<std::uint32_t>(f->y());
    return (tinted.at(fx, fy)[0] - hidden.at(fx, fy)[0]) - (tinted.at(fx, fy)[2] - hidden.at(fx, fy)[2]);
  };
  EXPECT_GT(shift(static_cast<std::uint32_t>(pixel.x()), static_cast<std::uint32_t>(pixel.y())), 20)
      << "relief: orange";
  std::uint32_t mesh_x = r.width / 2, mesh_y = r.height / 2;
  while (r.source[r.index(mesh_x, mesh_y)] != ReliefSource::kMesh && mesh_x > 0) --mesh_x;
  ASSERT_EQ(r.source[r.index(mesh_x, mesh_y)], ReliefSource::kMesh);
  EXPECT_LT(shift(mesh_x, mesh_y), -20) << "mesh: blue";
  // TANGIBLE_TEST_KEEP=DIR keeps this test's screenshots in any case (the README's picture).
  if (const char* keep = std::getenv("TANGIBLE_TEST_KEEP"); keep != nullptr && !HasFailure()) {
    for (const char* name : {"relief-touch.png", "relief-touch-tint.png", "relief-tint-hidden.png"})
      std::filesystem::copy_file(dir_.file(name), std::filesystem::path(keep) / name,
                                 std::filesystem::copy_options::overwrite_existing);
  }
}

// The relief is in the depth pass: a cursor behind the background is hidden by it.
TEST_F(ViewerTest, ACursorBehindTheBackgroundIsHidden) {
  TANGIBLE_REQUIRE_DISPLAY();
  TANGIBLE_REQUIRE_SHARED("monstree/views/view_0000.mve/depth-L2.mvei");
  Eigen::Vector2i pixel;
  Vec3d target_mm;
  open_with_relief([&](const ViewState& state) {
    if (!background_pixel(state, 10, pixel, target_mm)) return Trajectory{};
    // Held 8 mm behind the background along the pixel's ray: no segment crossed it to get there.
    const Vec3d toward_camera = (state.workspace.device_from_camera(Vec3d::Zero()) - target_mm).normalized();
    const Vec3f behind = (target_mm - 8 * toward_camera).cast<float>();
    return make_press_script(behind, behind, 1, 600'000);
  });
  ASSERT_TRUE(viewer_);
  const Vec3d p = proxy();
  const std::optional<Eigen::Vector2d> at = viewer_->frame_pixel_of(p);
  ASSERT_TRUE(at);
  const std::optional<double> surface = viewer_->mesh_depth_at(*at);
  ASSERT_TRUE(surface) << "no depth at the background: the relief is not in the depth pass";
  const double cursor_depth = viewer_->view_state().setup->camera.camera_from_world(p).z();
  ASSERT_GT(cursor_depth, *surface) << "the test needs the cursor behind the background";
  const Image shown = frame_with_cursor(true, "shown.png");
  const Image hidden = frame_with_cursor(false, "hidden.png");
  EXPECT_EQ(compare(shown, hidden, *at, 40).max_difference, 0);
}

}  // namespace
}  // namespace tangible::test
