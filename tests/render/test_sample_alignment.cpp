// The sample scene to the pixel: its photos, written as an MVE folder and read back by
// tangible's own scene loader, line up with the mesh drawn through the loaded cameras.
#include <gtest/gtest.h>

#include <numeric>

#include "../support/test_support.h"
#include "render_fixtures.h"
#include "tangible/io/image.h"
#include "tangible/render/mesh_photo.h"
#include "tangible/render/photo_view.h"
#include "tangible/sample/make_sample.h"
#include "tangible/scene/scene.h"
#include "tangible/scene/upright.h"

namespace tangible::test {
namespace {

struct Mask {
  std::vector<bool> on;
  std::size_t count = 0;
};
// Pixels where two images differ at all.
Mask differing(const Image& a, const Image& b) {
  Mask m;
  m.on.assign(std::size_t{a.width} * a.height, false);
  for (std::uint32_t y = 0; y < a.height; ++y)
    for (std::uint32_t x = 0; x < a.width; ++x)
      for (std::uint32_t c = 0; c < 3; ++c)
        if (a.at(x, y)[c] != b.at(x, y)[c]) {
          m.on[std::size_t{y} * a.width + x] = true;
          ++m.count;
          break;
        }
  return m;
}
double intersection_over_union(const Mask& a, const Mask& b) {
  std::size_t both = 0, either = 0;
  for (std::size_t i = 0; i < a.on.size(); ++i) {
    both += a.on[i] && b.on[i];
    either += a.on[i] || b.on[i];
  }
  return either == 0 ? 1.0 : static_cast<double>(both) / static_cast<double>(either);
}

TEST(SampleAlignment, PhotosLineUpWithTheMeshThroughTheCamerasReadBack) {
  offscreen_context();
  SampleOptions options;
  options.triangles = 60'000;
  options.views_per_row = 4;
  options.width = 320;
  options.height = 240;
  const SampleScene sample = make_sample_scene(options);
  Expected<MeshPhotoRenderer> renderer = MeshPhotoRenderer::create();
  ASSERT_TRUE(renderer) << renderer.error().message();
  ASSERT_TRUE(renderer->set_mesh(sample.mesh.positions, sample.mesh.faces, sample.vertex_rgb));
  std::vector<FaceId> all(sample.mesh.face_count());
  std::iota(all.begin(), all.end(), FaceId{0});
  const auto depth_of = [&](const ViewCamera& camera) {
    return *fit_depth_range(camera, sample.mesh.positions, sample.mesh.faces, all);
  };
  TempDir dir;
  ASSERT_TRUE(write_mve_scene(dir.path().string(), sample, [&](const View& v) {
    const ViewCamera camera = ViewCamera::of_photo(v);
    return renderer->render(camera, depth_of(camera));
  }));

  Expected<Scene> scene = load_scene(dir.path().string());
  ASSERT_TRUE(scene) << scene.error().message();
  ASSERT_EQ(scene->views.size(), sample.views.size());
  Expected<MeshPhotoRenderer> sky_only = MeshPhotoRenderer::create();
  ASSERT_TRUE(sky_only);
  const std::vector<float> no_positions;
  const std::vector<std::uint32_t> no_faces;
  ASSERT_TRUE(sky_only->set_mesh(no_positions, no_faces));
  Expected<PhotoView> view = PhotoView::create();
  ASSERT_TRUE(view);
  ASSERT_TRUE(view->set_mesh(sample.mesh.positions, sample.mesh.faces));
  CursorDraw none;
  none.visible = false;
  FrameStyle tint;
  tint.tint_tangible = true;
  for (const View& v : scene->views) {
    const ViewCamera camera = ViewCamera::of_photo(v);
    Expected<Image> photo = read_view_photo(v);
    ASSERT_TRUE(photo) << photo.error().message();
    // The photo again, through the camera as read back from meta.ini: the same pixels.
    Expected<Image> again = renderer->render(camera, depth_of(camera));
    ASSERT_TRUE(again);
    Image photo_rgb = Image::filled(photo->width, photo->height, 3);
    for (std::uint32_t y = 0; y < photo->height; ++y)
      for (std::uint32_t x = 0; x < photo->width; ++x)
        for (int c = 0; c < 3; ++c) photo_rgb.at(x, y)[c] = photo->at(x, y)[c];
    EXPECT_LE(differing(*again, photo_rgb).count, photo_rgb.pixels.size() / 3 / 1000) << v.name;

    // Where the photo shows the object, and where the viewer's depth pass puts the mesh.
    const Mask object = differing(photo_rgb, *sky_only->render(camera, depth_of(camera)));
    ASSERT_TRUE(view->set_view(*photo, camera, depth_of(camera), all));
    ASSERT_TRUE(view->compose(options.width, options.height, none, {}));
    const Image plain = view->target().read_color(3);
    ASSERT_TRUE(view->compose(options.width, options.height, none, {}, tint));
    const Mask tangible = differing(view->target().read_color(3), plain);
    EXPECT_GT(object.count, 2000u) << v.name;
    EXPECT_GT(intersection_over_union(object, tangible), 0.99) << v.name;
  }
}

}  // namespace
}  // namespace tangible::test
