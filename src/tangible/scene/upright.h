// Showing each photo upright (issue: phone photos carry EXIF orientation 6 and MVE and COLMAP
// keep the stored layout). A view is turned by quarter turns clockwise as a whole: its photo's
// pixels, both cameras (size, focal lengths, principal point, distortion), the world-to-camera
// rotation and its sparse observations. A world point then projects to the same photo pixel
// as before, turned; registration stays exact, and the camera's x and y (the device's) follow
// the screen.
#pragma once

#include <cstdint>

#include <Eigen/Core>

#include "tangible/core/expected.h"
#include "tangible/io/image.h"
#include "tangible/io/scene_data.h"

namespace tangible {

// One quarter turn clockwise of a W x H image's calibration: a continuous pixel (u, v) moves
// to (H - v, u), so W' = H, H' = W, fx' = fy, fy' = fx, cx' = H - cy, cy' = cx; the camera
// frame turns by (x, y, z) -> (-y, x, z), under which radial distortion is unchanged and the
// tangential terms become (p1', p2') = (p2, -p1).
Intrinsics turned_clockwise(const Intrinsics& k);

// Turns the view's cameras and pose by `quarter_turns` (0 to 3) clockwise and adds them to
// view.upright_turns (its observations: turned_pixel_clockwise).
void turn_view_clockwise(View& view, int quarter_turns);

// Where a continuous pixel of a `width` x `height` image lies after the turns.
Eigen::Vector2d turned_pixel_clockwise(const Eigen::Vector2d& pixel, std::uint32_t width, std::uint32_t height,
                                       int quarter_turns);

// Turns every view upright by its EXIF orientation; a mirrored orientation (2, 4, 5, 7) stays
// as stored, with a warning.
void make_upright(Scene& scene);

// The image turned by `quarter_turns` clockwise (0 to 3).
Image turned_clockwise(const Image& image, int quarter_turns);

// Decodes the view's photo and turns it as the view was (View::upright_turns), so that it
// matches view.camera.
Expected<Image> read_view_photo(const View& view);

}  // namespace tangible
