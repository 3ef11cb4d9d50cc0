// A scene made in code for the rendering tests: a camera at the origin looking down +z, a
// 4 x 2.5 plane at z = 5 in front of it (pixels u 40..280, v 30..180: not symmetric, so a flip shows), and a photo with
// no red in it.
#pragma once

#include <vector>

#include "tangible/io/image.h"
#include "tangible/render/gl_context.h"
#include "tangible/render/photo_view.h"
#include "tangible/scene/camera.h"

namespace tangible::test {

// The one headless context of the test binary (created on first use; a failure fails the test).
OffscreenContext& offscreen_context();

struct PlaneScene {
  std::vector<float> positions;
  std::vector<std::uint32_t> faces;
  std::vector<FaceId> view_faces;
  ViewCamera camera;
  DepthRange depth{1.0, 20.0};
  Image photo;  // 320 x 240, r = 40 + x / 4, g = 30 + y / 3, b = 128: never red
};
PlaneScene make_plane_scene(std::array<double, 4> distortion = {});

// Pixels that are clearly the red cursor (r > 120, g < 70, b < 70).
struct RedBlob {
  std::size_t count = 0;
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();  // pixel centres, top-left origin
};
RedBlob find_red(const Image& frame);

// Largest absolute channel difference between two images of the same size.
int max_difference(const Image& a, const Image& b);

}  // namespace tangible::test
