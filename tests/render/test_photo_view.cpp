// The composition of Sec. 3.1 in a real (headless) OpenGL context: the cursor shows where the
// projection puts it, surfaces hide it, the photo is untouched elsewhere.
#include <gtest/gtest.h>

#include "render_fixtures.h"
#include "tangible/render/photo_view.h"
#include "tangible/render/scene_frame.h"

namespace tangible::test {
namespace {

struct Drawn {
  Image frame;
  PhotoLayout layout;
};

class PhotoViewTest : public ::testing::Test {
 protected:
  void SetUp() override {
    offscreen_context();
    Expected<PhotoView> v = PhotoView::create();
    ASSERT_TRUE(v) << v.error().message();
    view_ = std::make_unique<PhotoView>(std::move(*v));
    load(make_plane_scene());
  }
  void load(PlaneScene scene) {
    scene_ = std::move(scene);
    ASSERT_TRUE(view_->set_mesh(scene_.positions, scene_.faces));
    ASSERT_TRUE(view_->set_view(scene_.photo, scene_.camera, scene_.depth, scene_.view_faces));
  }
  Image draw(const CursorDraw& cursor, std::uint32_t w = 320, std::uint32_t h = 240, const FrameStyle& style = {},
             std::span<const TraceMarker> trace = {}) {
    Status s = view_->compose(w, h, cursor, trace, style);
    EXPECT_TRUE(s) << s.error().message();
    return view_->target().read_color(3);
  }
  static CursorDraw cursor_at(const Vec3f& p, float radius = 0.1f) {
    CursorDraw c;
    c.proxy_world = p;
    c.radius_world = radius;
    return c;
  }
  static CursorDraw hidden() {
    CursorDraw c;
    c.visible = false;
    c.radius_world = 0.1f;  // the trace markers' size follows it
    return c;
  }
  // Pixels that differ from `base` by more than 12 in some channel.
  static RedBlob changed(const Image& frame, const Image& base) {
    RedBlob b;
    for (std::uint32_t y = 0; y < frame.height; ++y) {
      for (std::uint32_t x = 0; x < frame.width; ++x) {
        for (std::uint32_t c = 0; c < 3; ++c) {
          if (std::abs(frame.at(x, y)[c] - base.at(x, y)[c]) > 12) {
            ++b.count;
            b.centroid += Eigen::Vector2d(x + 0.5, y + 0.5);
            break;
          }
        }
      }
    }
    if (b.count > 0) b.centroid /= static_cast<double>(b.count);
    return b;
  }

  PlaneScene scene_;
  std::unique_ptr<PhotoView> view_;
};

TEST_F(PhotoViewTest, FrameWithoutCursorIsThePhoto) {
  const Image frame = draw(hidden());
  Image photo_rgb = Image::filled(320, 240, 3);
  for (std::uint32_t y = 0; y < 240; ++y)
    for (std::uint32_t x = 0; x < 320; ++x)
      for (int c = 0; c < 3; ++c) photo_rgb.at(x, y)[c] = scene_.photo.at(x, y)[c];
  EXPECT_LE(max_difference(frame, photo_rgb), 1);
}

TEST_F(PhotoViewTest, CursorInFrontOfTheSurfaceIsDrawnWhereTheProjectionPutsIt) {
  const Image base = draw(hidden());
  const Vec3f proxy(0.5f, 0.3f, 4.0f);  // in front of the plane at z = 5
  const Image frame = draw(cursor_at(proxy));
  const Eigen::Vector2d expected = scene_.camera.ideal_pixel_from_camera(proxy.cast<double>());  // (197.5, 142.5)
  const RedBlob red = find_red(frame);
  const RedBlob disk = changed(frame, base);
  const double radius_px = 300 * 0.1 / 4.0;
  EXPECT_NEAR(disk.centroid.x(), expected.x(), 0.5);
  EXPECT_NEAR(disk.centroid.y(), expected.y(), 0.5);
  EXPECT_NEAR(static_cast<double>(disk.count), 3.14159 * radius_px * radius_px, 0.15 * 3.14159 * radius_px * radius_px);
  ASSERT_GT(red.count, disk.count / 3);
  EXPECT_LT((red.centroid - expected).norm(), radius_px);
  EXPECT_EQ(view_->frame_pixel_of(proxy.cast<double>())->x(), expected.x());
}

TEST_F(PhotoViewTest, CursorBehindTheSurfaceLeavesThePhotoUnchanged) {
  const Image base = draw(hidden());
  const Image frame = draw(cursor_at({0.5f, 0.3f, 6.0f}));
  EXPECT_EQ(max_difference(frame, base), 0);
}

TEST_F(PhotoViewTest, CursorBehindTheDepthOfTheSurfaceButBesideItShows) {
  const Image base = draw(hidden());
  // Pixel u = 20 is left of the plane (it covers u in [40, 280]).
  const Vec3f proxy(static_cast<float>((20 - 160) / 300.0 * 6), 0.0f, 6.0f);
  const RedBlob disk = changed(draw(cursor_at(proxy)), base);
  EXPECT_GT(disk.count, 30u);
  EXPECT_NEAR(disk.centroid.x(), 20.0, 0.5);
}

TEST_F(PhotoViewTest, CursorNearerThanTheNearPlaneStillShows) {
  const Image base = draw(hidden());
  const RedBlob disk = changed(draw(cursor_at({0.05f, 0.0f, 0.5f}, 0.01f)), base);  // z_near is 1
  EXPECT_GT(disk.count, 30u);
}

TEST_F(PhotoViewTest, ContactCueChangesTheCursorColourAndDrawsTheForceLine) {
  CursorDraw free = cursor_at({0.0f, 0.0f, 4.0f});
  CursorDraw touching = free;
  touching.contact = true;
  touching.force_world_N = {2.0f, 0.0f, 0.0f};  // toward +x: the line goes right of the cursor
  touching.line_world_per_N = 0.2f;
  const Image a = draw(free), b = draw(touching);
  EXPECT_GT(find_red(a).count, 100u);
  const std::uint8_t* centre = b.at(160, 120);
  EXPECT_GT(centre[1], 120) << "the contact colour is amber, not red";
  // The line from x = 0 to x = 0.4 at z = 4: pixels 160..190 on row 120, right of the ball.
  EXPECT_GT(b.at(185, 120)[0], 150);
  EXPECT_LT(b.at(185, 120)[1], 70);
  EXPECT_NE(a.at(185, 120)[0], b.at(185, 120)[0]);
}

TEST_F(PhotoViewTest, LetterboxKeepsThePhotoAspectAndFillsTheRestWithTheBorder) {
  FrameStyle style;
  const Image frame = draw(hidden(), 480, 240, style);
  const PhotoLayout& l = view_->layout();
  EXPECT_EQ(l.x, 80);
  EXPECT_EQ(l.width, 320);
  EXPECT_EQ(l.height, 240);
  EXPECT_EQ(frame.at(10, 100)[0], static_cast<int>(std::lround(style.border_rgb.x() * 255)));
  EXPECT_NEAR(frame.at(80 + 200, 100)[0], scene_.photo.at(200, 100)[0], 1);
  // Half size: the photo pixel (200, 100) at frame (100, 50) + offset.
  draw(hidden(), 160, 200);
  const Eigen::Vector2d f = view_->layout().frame_from_photo({200, 100}, 320, 240);
  EXPECT_NEAR(f.x(), 100, 1e-9);
  EXPECT_NEAR(f.y(), 40 + 50, 1e-9);
}

TEST_F(PhotoViewTest, ZoomKeepsTheCentrePixelAndMagnifiesAboutIt) {
  const Eigen::Vector2d centre(100, 80);
  view_->set_zoom(2.0, centre);
  const Image base = draw(hidden());
  // The photo pixel under the zoom centre is still at (100, 80); one 10 px away is 20 px away.
  EXPECT_NEAR(base.at(100, 80)[0], scene_.photo.at(100, 80)[0], 1);
  EXPECT_NEAR(base.at(120, 80)[0], scene_.photo.at(110, 80)[0], 1);
  const Vec3f proxy(0.3f, -0.2f, 4.0f);
  const RedBlob disk = changed(draw(cursor_at(proxy)), base);
  const Eigen::Vector2d photo_px = scene_.camera.ideal_pixel_from_camera(proxy.cast<double>());
  const Eigen::Vector2d expected = view_->layout().frame_from_photo(photo_px, 320, 240);
  EXPECT_NEAR(disk.centroid.x(), expected.x(), 0.5);
  EXPECT_NEAR(disk.centroid.y(), expected.y(), 0.5);
  const double radius_px = 2 * 300 * 0.1 / 4.0;
  EXPECT_NEAR(static_cast<double>(disk.count), 3.14159 * radius_px * radius_px, 0.15 * 3.14159 * radius_px * radius_px);
  EXPECT_EQ(view_->depth_passes(), 1u) << "the depth pass runs once per view, zoom or size, not per frame";
}

TEST_F(PhotoViewTest, TintMarksOnlyThePixelsWithMeshDepth) {
  FrameStyle tint;
  tint.tint_tangible = true;
  const Image plain = draw(hidden());
  const Image tinted = draw(hidden(), 320, 240, tint);
  EXPECT_GT(max_difference(Image{1, 1, 3, {tinted.at(160, 120)[0], tinted.at(160, 120)[1], tinted.at(160, 120)[2]}},
                           Image{1, 1, 3, {plain.at(160, 120)[0], plain.at(160, 120)[1], plain.at(160, 120)[2]}}),
            20);
  for (int c = 0; c < 3; ++c) EXPECT_EQ(tinted.at(10, 10)[c], plain.at(10, 10)[c]);  // off the plane
}

TEST_F(PhotoViewTest, MeshDepthAtAPixelIsTheSurfaceDepth) {
  draw(hidden());
  const std::optional<double> z = view_->mesh_depth_at({160, 120});
  ASSERT_TRUE(z);
  EXPECT_NEAR(*z, 5.0, 1e-3);
  EXPECT_FALSE(view_->mesh_depth_at({10, 10}));
  EXPECT_TRUE(view_->mesh_depth_at({160, 40}));    // near the plane's top edge (v = 30)
  EXPECT_FALSE(view_->mesh_depth_at({160, 200}));  // below its bottom edge (v = 180)
}

TEST_F(PhotoViewTest, OnlyTheViewsFacesHideTheCursor) {
  // Face 0 of the plane is its upper-right half (corners (-2,-1.5), (2,-1.5), (2,1) at z = 5).
  PlaneScene s = make_plane_scene();
  s.view_faces = {0};
  load(std::move(s));
  draw(hidden());
  EXPECT_TRUE(view_->mesh_depth_at({250, 60}));   // inside face 0
  EXPECT_FALSE(view_->mesh_depth_at({70, 160}));  // inside face 1, which this view leaves out
}

TEST_F(PhotoViewTest, DistortedPhotoIsShownUndistorted) {
  const std::array<double, 4> lens{-0.25, 0.02, 0.001, -0.002};
  PlaneScene s = make_plane_scene(lens);
  // A white 3 x 3 mark in the photo file where the lens puts the ideal pixel (290, 215).
  const Eigen::Vector2d ideal(290, 215);
  const Vec3d ray = s.camera.camera_from_ideal_pixel(ideal, 1.0);
  const Eigen::Vector2d file_px = s.camera.pixel_from_camera(ray);
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx) {
      std::uint8_t* p =
          s.photo.at(static_cast<std::uint32_t>(file_px.x() + dx), static_cast<std::uint32_t>(file_px.y() + dy));
      p[0] = p[1] = p[2] = 255;
    }
  load(std::move(s));
  const Image frame = draw(hidden());
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  double n = 0;
  for (std::uint32_t y = 0; y < 240; ++y)
    for (std::uint32_t x = 0; x < 320; ++x)
      if (frame.at(x, y)[2] > 200) {
        sum += Eigen::Vector2d(x + 0.5, y + 0.5);
        ++n;
      }
  ASSERT_GT(n, 0);
  EXPECT_LT((sum / n - ideal).norm(), 1.0) << "file pixel " << file_px.transpose();
  EXPECT_GT((file_px - ideal).norm(), 3.0) << "the lens must move the mark for this test to mean anything";
}

TEST_F(PhotoViewTest, TraceMarkersAreDrawnAndHiddenLikeTheCursor) {
  const Image base = draw(hidden());
  const std::vector<TraceMarker> trace = {{Vec3f(-0.6f, 0.0f, 4.0f), Vec3f::Zero()},
                                          {Vec3f(0.6f, 0.0f, 6.0f), Vec3f::Zero()}};  // in front, behind
  const Image frame = draw(hidden(), 320, 240, {}, trace);
  const RedBlob disk = changed(frame, base);
  EXPECT_GT(disk.count, 20u);
  EXPECT_LT(disk.centroid.x(), 160) << "only the marker in front shows";
}

TEST(TraceMarkers, OnePerFiftyMilliseconds) {
  std::vector<TraceRow> rows(1000);
  for (std::size_t i = 0; i < rows.size(); ++i) rows[i].t_ms = static_cast<double>(i);
  EXPECT_EQ(trace_markers(rows).size(), 20u);
}

}  // namespace
}  // namespace tangible::test
