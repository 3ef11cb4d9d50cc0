// The in-memory scene that every scene reader fills (MVE folder, COLMAP model): the views with
// their cameras and photos, the mesh path, and the sparse SfM points with their observations.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "tangible/core/types.h"

namespace tangible {

// The lens models tangible reads, with COLMAP's names and parameter formulas. kRadial is also
// MVE's and Bundler's model (factor 1 + k1 r^2 + k2 r^4 on the ideal normalised coordinates).
enum class CameraModel : std::uint8_t { kSimplePinhole, kPinhole, kSimpleRadial, kRadial, kOpenCv };

// "SIMPLE_PINHOLE", "PINHOLE", "SIMPLE_RADIAL", "RADIAL", "OPENCV".
const char* to_string(CameraModel model);

// The calibration of one image, in pixels. Pixel coordinates are continuous with pixel (i, j)
// centred at (i + 0.5, j + 0.5) (MVE and COLMAP both use this). A camera-space point
// (x, y, z), z > 0, is seen at u = fx * xd + cx, v = fy * yd + cy, where (xd, yd) is the ideal
// (x / z, y / z) distorted by the model (scene/camera.h has the formulas).
struct Intrinsics {
  std::uint32_t width = 0, height = 0;  // image size in pixels (0: unknown)
  double fx = 0, fy = 0, cx = 0, cy = 0;
  CameraModel model = CameraModel::kPinhole;
  std::array<double, 4> distortion{};  // k1 k2 p1 p2; zeros the model does not use

  bool has_distortion() const {
    return distortion[0] != 0 || distortion[1] != 0 || distortion[2] != 0 || distortion[3] != 0;
  }
  // The same camera without distortion: the photo as shown, undistorted.
  Intrinsics pinhole() const {
    Intrinsics out = *this;
    out.model = CameraModel::kPinhole;
    out.distortion = {};
    return out;
  }
};

struct View {
  std::uint32_t id = 0;     // MVE view id or COLMAP image id
  std::string name;         // photo name (MVE: without extension; COLMAP: as in images.txt)
  std::string image_path;   // the photo this view shows; empty when it was not found
  bool registered = false;  // false: no valid camera (MVE focal_length 0); nothing below is valid

  Intrinsics camera;           // the photo at image_path
  Intrinsics features_camera;  // the photo the sparse observations were measured in (MVE: the
                               // original, distorted photo at this image size; COLMAP: camera)

  // World to camera: x_camera = camera_R_world * x_world + camera_t_world. The camera looks
  // along +z, with x to the right and y down in the image.
  Eigen::Matrix3d camera_R_world = Eigen::Matrix3d::Identity();
  Vec3d camera_t_world = Vec3d::Zero();

  // The photo's EXIF orientation (io/exif.h; 1: upright as stored).
  std::uint8_t exif_orientation = 1;
  // Quarter turns clockwise by which the stored photo, both cameras, the pose and the
  // observations were turned to show the photo upright (scene/upright.h; 0: as stored).
  std::uint8_t upright_turns = 0;

  Vec3d center() const { return -(camera_R_world.transpose() * camera_t_world); }
};

// One observation of a sparse point: where a photo shows it.
struct Observation {
  std::uint32_t view = kInvalidId;  // index into Scene::views
  double x = 0, y = 0;              // pixels in that view's features_camera
};

struct SparsePoint {
  Vec3d position = Vec3d::Zero();
  std::array<std::uint8_t, 3> color{};
  double reported_error_px = -1;                               // COLMAP's own mean reprojection error; -1 where unknown
  std::uint32_t first_observation = 0, observation_count = 0;  // range in Scene::observations
};

enum class SceneFormat : std::uint8_t { kMve, kColmap };
const char* to_string(SceneFormat format);  // "mve", "colmap"

struct Scene {
  std::string folder;  // the scene or model folder as given
  SceneFormat format = SceneFormat::kMve;
  std::vector<View> views;  // in file order (MVE: by view folder; COLMAP: by image id)
  std::string mesh_path;    // empty when no mesh was found (a warning says why)
  std::vector<SparsePoint> points;
  std::vector<Observation> observations;  // grouped by point (SparsePoint's range)
  // One line per problem that did not stop the load (a bad view, a missing photo, ...),
  // "PATH: line 7: reason". The library never prints them; the caller does.
  std::vector<std::string> warnings;

  std::uint32_t registered_view_count() const {
    std::uint32_t n = 0;
    for (const View& v : views) n += v.registered ? 1u : 0u;
    return n;
  }
};

struct SceneLoadOptions {
  std::string mesh_path;             // --mesh: overrides the search; must exist
  std::string image_dir;             // COLMAP: folder of the photos (default: images/ beside the model)
  bool require_images = true;        // false: a view whose photo is missing still loads, with an
                                     // empty image_path and no warning (check-alignment, info and
                                     // project need no pixels)
  bool note_missing_photos = false;  // with require_images false: still say where the photos
                                     // were looked for when none is found (info)
  // MVE without photos: the image size to calibrate with (0: take it from the photo).
  std::uint32_t fallback_width = 0, fallback_height = 0;
  bool load_points = true;  // the sparse points and their observations
  bool find_mesh = true;    // false: no mesh search (check-alignment needs no mesh)
  bool upright = true;      // turn each view upright by its EXIF orientation (--no-upright: false)
};

}  // namespace tangible
