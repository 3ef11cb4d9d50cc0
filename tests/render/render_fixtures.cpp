#include "render_fixtures.h"

#include <cstdlib>
#include <iostream>

namespace tangible::test {

OffscreenContext& offscreen_context() {
  static Expected<OffscreenContext> context = OffscreenContext::create();
  if (!context) {
    std::cerr << "rendering tests need headless OpenGL: " << context.error().message() << "\n";
    std::abort();
  }
  context->make_current();
  return *context;
}

PlaneScene make_plane_scene(std::array<double, 4> distortion) {
  PlaneScene s;
  s.positions = {-2, -1.5f, 5, 2, -1.5f, 5, 2, 1.0f, 5, -2, 1.0f, 5};  // pixels u 40..280, v 30..180
  s.faces = {0, 1, 2, 0, 2, 3};
  s.view_faces = {0, 1};
  Intrinsics k;
  k.width = 320;
  k.height = 240;
  k.fx = k.fy = 300;
  k.cx = 160;
  k.cy = 120;
  k.distortion = distortion;
  s.camera = ViewCamera(k, Eigen::Matrix3d::Identity(), Vec3d::Zero());
  s.photo = Image::filled(320, 240, 4, 255);
  for (std::uint32_t y = 0; y < 240; ++y) {
    for (std::uint32_t x = 0; x < 320; ++x) {
      std::uint8_t* p = s.photo.at(x, y);
      p[0] = static_cast<std::uint8_t>(40 + x / 4);
      p[1] = static_cast<std::uint8_t>(30 + y / 3);
      p[2] = 128;
    }
  }
  return s;
}

RedBlob find_red(const Image& frame) {
  RedBlob blob;
  for (std::uint32_t y = 0; y < frame.height; ++y) {
    for (std::uint32_t x = 0; x < frame.width; ++x) {
      const std::uint8_t* p = frame.at(x, y);
      if (p[0] > 120 && p[1] < 70 && p[2] < 70) {
        ++blob.count;
        blob.centroid += Eigen::Vector2d(x + 0.5, y + 0.5);
      }
    }
  }
  if (blob.count > 0) blob.centroid /= static_cast<double>(blob.count);
  return blob;
}

int max_difference(const Image& a, const Image& b) {
  if (a.width != b.width || a.height != b.height || a.channels != b.channels) return 256;
  int worst = 0;
  for (std::size_t i = 0; i < a.pixels.size(); ++i) worst = std::max(worst, std::abs(a.pixels[i] - b.pixels[i]));
  return worst;
}

}  // namespace tangible::test
