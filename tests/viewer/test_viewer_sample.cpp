// The viewer in a real window on the project's own sample scene (no shared data needed, so CI
// always runs these): the cursor shows in front of the sculpture and is hidden behind it, the
// arrow keys walk the three rows of photos with the mapping following, screenshots are the photo.
#define GLFW_INCLUDE_NONE  // the GL declarations come from epoxy
#include <GLFW/glfw3.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <limits>
#include <thread>

#include "../support/test_support.h"
#include "tangible/devices/sim_device.h"
#include "tangible/io/image.h"
#include "tangible/render/gl_context.h"
#include "tangible/render/mesh_photo.h"
#include "tangible/render/scene_frame.h"
#include "tangible/sample/make_sample.h"
#include "tangible/scene/upright.h"
#include "tangible/viewer/viewer.h"

namespace tangible::test {
namespace {

constexpr std::uint32_t kPhotoWidth = 640, kPhotoHeight = 480;
constexpr std::uint32_t kWidth = kPhotoWidth / 2, kHeight = kPhotoHeight / 2;

struct Sample {
  std::string folder;
  SampleScene scene;
};

// Made once per test binary with tangible's own renderer (headless EGL, before any window).
const Sample& sample() {
  static TempDir* dir = new TempDir();  // lives as long as the binary
  static const Sample made = [] {
    Sample s;
    SampleOptions options;
    options.triangles = 80'000;
    options.views_per_row = 4;
    options.width = kPhotoWidth;
    options.height = kPhotoHeight;
    s.scene = make_sample_scene(options);
    s.folder = (dir->path() / "sample").string();
    Expected<OffscreenContext> context = OffscreenContext::create();
    if (!context) return s;
    Expected<MeshPhotoRenderer> renderer = MeshPhotoRenderer::create();
    if (!renderer || !renderer->set_mesh(s.scene.mesh.positions, s.scene.mesh.faces, s.scene.vertex_rgb)) return s;
    std::vector<FaceId> all(s.scene.mesh.face_count());
    for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<FaceId>(i);
    const Status written = write_mve_scene(s.folder, s.scene, [&](const View& v) {
      const ViewCamera camera = ViewCamera::of_photo(v);
      return renderer->render(camera, *fit_depth_range(camera, s.scene.mesh.positions, s.scene.mesh.faces, all));
    });
    if (!written) s.folder.clear();
    return s;
  }();
  return made;
}

// The nearest hit of the ray from `origin` along unit `direction` with the sample's mesh
// (Moller-Trumbore over every face: a reference independent of tangible's collision code).
double nearest_hit(const Vec3d& origin, const Vec3d& direction) {
  const TriangleMesh& m = sample().scene.mesh;
  double best = std::numeric_limits<double>::infinity();
  for (std::uint32_t f = 0; f < m.face_count(); ++f) {
    const Vec3d a = m.position(m.faces[3 * f]).cast<double>(), b = m.position(m.faces[3 * f + 1]).cast<double>(),
                c = m.position(m.faces[3 * f + 2]).cast<double>();
    const Vec3d e1 = b - a, e2 = c - a, p = direction.cross(e2);
    const double det = e1.dot(p);
    if (std::abs(det) < 1e-14) continue;
    const Vec3d s = origin - a;
    const double u = s.dot(p) / det;
    if (u < 0 || u > 1) continue;
    const Vec3d q = s.cross(e1);
    const double v = direction.dot(q) / det;
    if (v < 0 || u + v > 1) continue;
    const double t = e2.dot(q) / det;
    if (t > 0 && t < best) best = t;
  }
  return best;
}

class SampleViewerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (std::getenv("DISPLAY") == nullptr) GTEST_SKIP() << "no display: the viewer tests run under xvfb-run";
    ASSERT_FALSE(sample().folder.empty()) << "the sample scene could not be made";
  }
  static Expected<SceneSession> session() { return SceneSession::open(sample().folder); }
  void open(const Vec3f& device_mm) {
    Expected<SceneSession> s = session();
    ASSERT_TRUE(s) << s.error().message();
    SimDeviceOptions sim;
    sim.script = make_press_script(device_mm, device_mm, 1, 600'000);
    sim.kinematic = true;
    ViewerOptions options;
    options.window_width = kWidth;
    options.window_height = kHeight;
    options.vsync = false;
    options.realtime = false;
    options.panel = false;
    options.output_dir = dir_.path().string();
    Expected<std::unique_ptr<Viewer>> v = Viewer::open(std::move(*s), std::make_unique<SimDevice>(sim), options);
    ASSERT_TRUE(v) << v.error().message();
    viewer_ = std::move(*v);
    settle();
  }
  void settle() {
    const std::uint64_t start_tick = viewer_->servo_state().tick;
    for (int i = 0; i < 400; ++i) {
      ASSERT_TRUE(viewer_->frame());
      if (viewer_->servo_state().tick > start_tick + 100) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    ASSERT_TRUE(viewer_->frame());
  }
  Image shot(bool cursor, const std::string& name) {
    viewer_->set_cursor_shown(cursor);
    EXPECT_TRUE(viewer_->frame());
    EXPECT_TRUE(viewer_->save_screenshot(dir_.file(name)));
    Expected<Image> image = read_image(dir_.file(name));
    return image ? *image : Image{};
  }
  Vec3d proxy() const {
    const ServoSnapshot s = viewer_->servo_state();
    return {s.proxy[0], s.proxy[1], s.proxy[2]};
  }
  // A device point (on a grid over the box) whose whole cursor ball, seen from the first view's
  // camera, is in front of the mesh (`behind` false) or hidden behind it (`behind` true).
  static std::optional<Vec3f> find_device_point(bool behind) {
    Expected<SceneSession> s = session();
    if (!s) return std::nullopt;
    Expected<ViewState> state = s->select_view(s->first_view());
    if (!state) return std::nullopt;
    const WorkspaceMap& w = state->workspace;
    const ViewCamera& camera = state->setup->camera;
    const double radius = kCursorRadiusMm * w.world_units_per_mm();
    const Vec3d eye = camera.center();
    const Vec3d right = camera.camera_R_world().transpose() * Vec3d::UnitX();
    const Vec3d down = camera.camera_R_world().transpose() * Vec3d::UnitY();
    const float z = behind ? -34.0f : 34.0f;
    for (float y = -40; y <= 40; y += 10) {
      for (float x = -60; x <= 60; x += 10) {
        const Vec3d p = w.world_from_device(Vec3d(x, y, z));
        bool ok = camera.in_image(camera.ideal_pixel_from_camera(camera.camera_from_world(p)));
        for (int k = 0; k < 9 && ok; ++k) {
          const double a = k * 0.785398;
          const Vec3d q = k == 8 ? p : p + 1.2 * radius * (std::cos(a) * right + std::sin(a) * down);
          const double distance = (q - eye).norm();
          const double hit = nearest_hit(eye, (q - eye) / distance);
          ok = behind ? hit < distance - 2 * radius : hit > distance + 2 * radius;
        }
        if (ok) return Vec3f(x, y, z);
      }
    }
    return std::nullopt;
  }

  TempDir dir_;
  std::unique_ptr<Viewer> viewer_;
};

int changed_pixels(const Image& a, const Image& b, Eigen::Vector2d* centroid = nullptr) {
  int n = 0;
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  for (std::uint32_t y = 0; y < a.height; ++y)
    for (std::uint32_t x = 0; x < a.width; ++x)
      for (int c = 0; c < 3; ++c)
        if (std::abs(a.at(x, y)[c] - b.at(x, y)[c]) > 12) {
          ++n;
          sum += Eigen::Vector2d(x + 0.5, y + 0.5);
          break;
        }
  if (centroid != nullptr && n > 0) *centroid = sum / n;
  return n;
}

TEST_F(SampleViewerTest, CursorInFrontOfTheSculptureShowsWhereTheProjectionPutsIt) {
  const std::optional<Vec3f> point = find_device_point(false);
  ASSERT_TRUE(point) << "no device point with the cursor in front of the mesh";
  open(*point);
  const Image shown = shot(true, "shown.png"), hidden = shot(false, "hidden.png");
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
  ASSERT_GT(changed_pixels(shown, hidden, &centroid), 10);
  const std::optional<Eigen::Vector2d> expected = viewer_->frame_pixel_of(proxy());
  ASSERT_TRUE(expected);
  EXPECT_LT((centroid - *expected).norm(), 1.5);
}

TEST_F(SampleViewerTest, CursorBehindTheSculptureLeavesThePhotoUnchanged) {
  const std::optional<Vec3f> point = find_device_point(true);
  ASSERT_TRUE(point) << "no device point with the cursor behind the mesh";
  open(*point);
  const Image shown = shot(true, "shown.png"), hidden = shot(false, "hidden.png");
  EXPECT_EQ(changed_pixels(shown, hidden), 0);
  EXPECT_EQ(shown.pixels, hidden.pixels);
}

TEST_F(SampleViewerTest, ScreenshotIsThePhotoWhereNoCursorIs) {
  open({0, 0, 34});
  const Image frame = shot(false, "photo.png");
  Expected<Image> photo = read_view_photo(viewer_->session().scene().views[viewer_->status().view]);
  ASSERT_TRUE(photo);
  double total = 0;
  int worst = 0;
  for (std::uint32_t y = 0; y < kHeight; ++y)
    for (std::uint32_t x = 0; x < kWidth; ++x)
      for (int k = 0; k < 3; ++k) {
        const int mean = (photo->at(2 * x, 2 * y)[k] + photo->at(2 * x + 1, 2 * y)[k] + photo->at(2 * x, 2 * y + 1)[k] +
                          photo->at(2 * x + 1, 2 * y + 1)[k] + 2) /
                         4;
        const int d = std::abs(frame.at(x, y)[k] - mean);
        total += d;
        worst = std::max(worst, d);
      }
  EXPECT_LT(total / (3.0 * kWidth * kHeight), 1.0);
  EXPECT_LE(worst, 8);
}

TEST_F(SampleViewerTest, ArrowKeysWalkTheThreeRowsAndTheMappingFollows) {
  open({0, 0, 34});
  const Walkthrough& walk = viewer_->session().walkthrough();
  ASSERT_EQ(walk.row_count(), 3u);
  const std::uint32_t first = viewer_->status().view;
  const DeviceMapping before = viewer_->view_state().mapping;
  viewer_->on_key(GLFW_KEY_RIGHT, GLFW_PRESS, 0);
  EXPECT_EQ(viewer_->status().view, walk.next(first));
  EXPECT_GT((viewer_->view_state().mapping.world_t_device - before.world_t_device).norm(), 1e-4f);
  settle();
  const Vec3d expected = viewer_->view_state().mapping.world_from_device(Vec3f(0, 0, 34)).cast<double>();
  EXPECT_LT((proxy() - expected).norm(), 1e-4);
  viewer_->on_key(GLFW_KEY_DOWN, GLFW_PRESS, 0);
  EXPECT_EQ(viewer_->status().view, walk.row_below(walk.next(first)));
  EXPECT_EQ(walk.row_of(viewer_->status().view), walk.row_of(first) + 1);
  viewer_->on_key(GLFW_KEY_UP, GLFW_PRESS, 0);
  EXPECT_EQ(walk.row_of(viewer_->status().view), walk.row_of(first));
  viewer_->on_key(GLFW_KEY_LEFT, GLFW_PRESS, 0);
  settle();
  EXPECT_EQ(viewer_->status().view_switches, 5u);
}

}  // namespace
}  // namespace tangible::test
