// COLMAP sparse models (Schoenberger and Frahm 2016), text (cameras.txt, images.txt,
// points3D.txt) and binary (*.bin), as COLMAP's model_converter writes them; and a binary writer.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "tangible/core/expected.h"
#include "tangible/io/scene_data.h"

namespace tangible {

// COLMAP's model ids (colmap/src/base/camera_models.h) and parameter counts:
// SIMPLE_PINHOLE 0 (f cx cy), PINHOLE 1 (fx fy cx cy), SIMPLE_RADIAL 2 (f cx cy k),
// RADIAL 3 (f cx cy k1 k2), OPENCV 4 (fx fy cx cy k1 k2 p1 p2). Other models are an error.
std::uint32_t colmap_model_id(CameraModel model);
std::size_t colmap_param_count(CameraModel model);
// The model of a name ("PINHOLE") or id; false for a model tangible does not read.
bool colmap_model_from_name(std::string_view name, CameraModel& out);
bool colmap_model_from_id(std::int32_t id, CameraModel& out);
// A camera's parameters as pixel intrinsics with distortion.
Intrinsics colmap_intrinsics(CameraModel model, std::uint64_t width, std::uint64_t height,
                             std::span<const double> params);

inline constexpr std::uint64_t kColmapNoPoint = ~std::uint64_t{0};  // POINT3D_ID -1

struct ColmapCamera {
  std::uint32_t id = 0;
  CameraModel model = CameraModel::kPinhole;
  std::uint64_t width = 0, height = 0;
  std::vector<double> params;  // colmap_param_count(model) values
};

struct ColmapKeypoint {
  double x = 0, y = 0;  // pixels, centre of the top-left pixel at (0.5, 0.5)
  std::uint64_t point3d_id = kColmapNoPoint;
};

struct ColmapImage {
  std::uint32_t id = 0;
  std::array<double, 4> q{1, 0, 0, 0};  // world-to-camera rotation quaternion qw qx qy qz
  Vec3d t = Vec3d::Zero();              // world-to-camera translation
  std::uint32_t camera_id = 0;
  std::string name;
  std::uint32_t first_keypoint = 0, keypoint_count = 0;  // range in ColmapModel::keypoints
};

struct ColmapTrackElement {
  std::uint32_t image_id = 0, point2d_idx = 0;
};

struct ColmapPoint {
  std::uint64_t id = 0;
  Vec3d xyz = Vec3d::Zero();
  std::array<std::uint8_t, 3> rgb{};
  double error = -1;                               // COLMAP's mean reprojection error of the point, pixels
  std::uint32_t first_track = 0, track_count = 0;  // range in ColmapModel::tracks
};

struct ColmapModel {
  std::vector<ColmapCamera> cameras;
  std::vector<ColmapImage> images;
  std::vector<ColmapKeypoint> keypoints;
  std::vector<ColmapPoint> points;
  std::vector<ColmapTrackElement> tracks;
};

// The rotation matrix of a (not necessarily unit) quaternion qw qx qy qz.
Eigen::Matrix3d colmap_rotation(const std::array<double, 4>& q);

// Parsers add to `model`; `path` only names the file in errors ("images.txt: line 7: ...").
// A line with too few fields, a non-number or an unknown camera model is an error.
Status parse_colmap_cameras_text(std::string_view text, const std::string& path, ColmapModel& model);
Status parse_colmap_images_text(std::string_view text, const std::string& path, ColmapModel& model);
Status parse_colmap_points_text(std::string_view text, const std::string& path, ColmapModel& model);
// Binary: counts are checked against the bytes left before anything is reserved.
Status parse_colmap_cameras_binary(std::span<const std::byte> bytes, const std::string& path, ColmapModel& model);
Status parse_colmap_images_binary(std::span<const std::byte> bytes, const std::string& path, ColmapModel& model);
Status parse_colmap_points_binary(std::span<const std::byte> bytes, const std::string& path, ColmapModel& model);

// The three binary files' bytes, in COLMAP's layout (little-endian).
std::string encode_colmap_cameras_binary(const ColmapModel& model);
std::string encode_colmap_images_binary(const ColmapModel& model);
std::string encode_colmap_points_binary(const ColmapModel& model);
// Writes cameras.bin, images.bin and points3D.bin into `folder` (each atomically).
Status write_colmap_binary(const std::string& folder, const ColmapModel& model);

// Reads a model folder: the *.bin files where cameras.bin is present, else the *.txt files.
// points3D is optional (a missing one is not an error; the scene then has no sparse points).
Expected<ColmapModel> read_colmap_model(const std::string& folder, bool* binary = nullptr, bool* has_points = nullptr);
bool is_colmap_model_folder(const std::string& folder);

// Turns a model into a Scene: views by image id, photos from options.image_dir (default: the
// first of images/ in, beside or two levels above the model folder that exists), the mesh by
// --mesh or MVE's rule in the model folder. With require_images, a view whose photo is missing
// or whose size differs from its camera's is skipped with a warning.
Expected<Scene> colmap_to_scene(const ColmapModel& model, const std::string& folder, const SceneLoadOptions& options);
Expected<Scene> load_colmap_scene(const std::string& folder, const SceneLoadOptions& options);

}  // namespace tangible
