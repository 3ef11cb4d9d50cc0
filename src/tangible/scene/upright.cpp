#include "tangible/scene/upright.h"

#include <string>
#include <utility>

#include <Eigen/Core>

#include "tangible/core/quarter_turns.h"
#include "tangible/io/exif.h"

namespace tangible {

Intrinsics turned_clockwise(const Intrinsics& k) {
  Intrinsics out = k;
  out.width = k.height;
  out.height = k.width;
  out.fx = k.fy;
  out.fy = k.fx;
  out.cx = static_cast<double>(k.height) - k.cy;
  out.cy = k.cx;
  out.distortion[2] = k.distortion[3];
  out.distortion[3] = -k.distortion[2];
  return out;
}

void turn_view_clockwise(View& view, int quarter_turns) {
  // (x, y, z) -> (-y, x, z): the camera frame after one clockwise turn of the image.
  Eigen::Matrix3d turn;
  turn << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  for (int i = 0; i < quarter_turns; ++i) {
    view.camera = turned_clockwise(view.camera);
    view.features_camera = turned_clockwise(view.features_camera);
    view.camera_R_world = turn * view.camera_R_world;
    view.camera_t_world = turn * view.camera_t_world;
  }
  view.upright_turns = static_cast<std::uint8_t>((view.upright_turns + quarter_turns) % 4);
}

Eigen::Vector2d turned_pixel_clockwise(const Eigen::Vector2d& pixel, std::uint32_t width, std::uint32_t height,
                                       int quarter_turns) {
  const double w = width, h = height, x = pixel.x(), y = pixel.y();
  switch (normalized_quarter_turns(quarter_turns)) {
    case 1: return {h - y, x};
    case 2: return {w - x, h - y};
    case 3: return {y, w - x};
    default: return pixel;
  }
}

void make_upright(Scene& scene) {
  std::vector<int> turns(scene.views.size(), 0);
  std::vector<Intrinsics> stored(scene.views.size());  // the features cameras before the turns
  for (std::size_t i = 0; i < scene.views.size(); ++i) {
    View& v = scene.views[i];
    const std::optional<int> t = upright_quarter_turns(v.exif_orientation);
    if (!t) {
      scene.warnings.push_back(scene.folder + ": view " + v.name + ": EXIF orientation " +
                               std::to_string(v.exif_orientation) + " is mirrored; the photo is shown as stored");
      continue;
    }
    if (!v.registered || *t == 0) continue;
    turns[i] = *t;
    stored[i] = v.features_camera;
    turn_view_clockwise(v, *t);
  }
  for (Observation& o : scene.observations) {
    if (o.view >= scene.views.size() || turns[o.view] == 0) continue;
    const Intrinsics& k = stored[o.view];
    const Eigen::Vector2d p = turned_pixel_clockwise({o.x, o.y}, k.width, k.height, turns[o.view]);
    o.x = p.x();
    o.y = p.y();
  }
}

Image turned_clockwise(const Image& image, int quarter_turns) {
  const bool swap = normalized_quarter_turns(quarter_turns) % 2 == 1;
  Image out{swap ? image.height : image.width, swap ? image.width : image.height, image.channels, {}};
  out.pixels = turned_grid_clockwise(std::span<const std::uint8_t>(image.pixels), image.width, image.height,
                                     image.channels, quarter_turns);
  return out;
}

Expected<Image> read_view_photo(const View& view) {
  Expected<Image> photo = read_image(view.image_path);
  if (!photo || view.upright_turns == 0) return photo;
  return turned_clockwise(*photo, view.upright_turns);
}

}  // namespace tangible
