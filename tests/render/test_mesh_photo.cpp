// Sample photos rendered by tangible itself: the mesh where the camera sees it, the sky elsewhere.
#include <gtest/gtest.h>

#include "render_fixtures.h"
#include "tangible/render/mesh_photo.h"

namespace tangible::test {
namespace {

TEST(MeshPhotoRenderer, DrawsTheMeshWhereItProjectsAndTheSkyElsewhere) {
  offscreen_context();
  const PlaneScene s = make_plane_scene();
  Expected<MeshPhotoRenderer> r = MeshPhotoRenderer::create();
  ASSERT_TRUE(r) << r.error().message();
  std::vector<std::uint8_t> albedo = {200, 40, 40, 200, 40, 40, 200, 40, 40, 200, 40, 40};
  ASSERT_TRUE(r->set_mesh(s.positions, s.faces, albedo));
  Expected<Image> photo = r->render(s.camera, s.depth);
  ASSERT_TRUE(photo) << photo.error().message();
  ASSERT_EQ(photo->width, 320u);
  ASSERT_EQ(photo->height, 240u);
  ASSERT_EQ(photo->channels, 3u);
  // The plane covers u in [40, 280], v in [30, 180]; its albedo is red.
  const std::uint8_t* on = photo->at(160, 120);
  EXPECT_GT(on[0], on[2] + 60);
  const std::uint8_t* off = photo->at(10, 10);
  EXPECT_GT(off[2], off[0]) << "sky: bluish";
  EXPECT_GT(photo->at(35, 120)[1], photo->at(45, 120)[1] + 60) << "the plane's left edge is at u = 40";
}

TEST(MeshPhotoRenderer, RefusesColoursOfTheWrongLength) {
  offscreen_context();
  const PlaneScene s = make_plane_scene();
  Expected<MeshPhotoRenderer> r = MeshPhotoRenderer::create();
  ASSERT_TRUE(r);
  const std::vector<std::uint8_t> three(3, 0);
  EXPECT_FALSE(r->set_mesh(s.positions, s.faces, three));
  const std::vector<std::uint32_t> bad_faces = {0, 1, 7};
  EXPECT_FALSE(r->set_mesh(s.positions, bad_faces));
}

}  // namespace
}  // namespace tangible::test
