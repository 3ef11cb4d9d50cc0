// MVE scene folders (Fuhrmann et al., as makescene, sfmrecon, dmrecon, fssrecon and meshclean
// leave them): views/view_NNNN.mve/meta.ini + photo, the bundle synth_0.out, prebundle.sfm, mesh.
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

// One view's meta.ini ([camera] and [view]). MVE normalises the focal length by the larger
// image side and the principal point by width and height (calibrate_mve_view turns them into
// pixels). focal_length == 0 marks a view without a camera (not registered).
struct MveViewMeta {
  std::uint32_t id = 0;
  std::string name;
  double focal_length = 0;
  double pixel_aspect = 1;
  double principal_x = 0.5, principal_y = 0.5;
  double k1 = 0, k2 = 0;                                   // radial_distortion of the ORIGINAL photo (Bundler model)
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  // world to camera, row-major in the file
  Vec3d translation = Vec3d::Zero();
};

// Errors name the file and line: "meta.ini: line 8: [camera] rotation: expected 9 numbers,
// found 8"; a rotation that is not one (R^T R != I or det R < 0, tolerance 1e-3) is an error.
Expected<MveViewMeta> parse_mve_meta(std::string_view text, const std::string& path);

// MVE's calibration rule (mve::CameraInfo::fill_calibration) for a W x H image: landscape
// (W * a >= H) fx = f W, fy = f W a; portrait fy = f H, fx = f H / a; cx = px W, cy = py H.
Intrinsics calibrate_mve_view(const MveViewMeta& meta, std::uint32_t width, std::uint32_t height);

// sfmrecon's bundle, MVE "drews 1.0" (Photosynther) text (libs/mve/bundle_io.cc): a header
// line, "<cameras> <points>", per camera "f k1 k2", three rotation rows and "t" (all zero for an
// unregistered camera), per point its position, colour and "n  view feature quality ...".
struct MveBundle {
  struct Camera {
    double focal_length = 0, k1 = 0, k2 = 0;
    Eigen::Matrix3d rotation = Eigen::Matrix3d::Zero();
    Vec3d translation = Vec3d::Zero();
  };
  struct Reference {
    std::uint32_t view = 0;     // camera index = MVE view id
    std::uint32_t feature = 0;  // index into that view's features in prebundle.sfm
  };
  std::vector<Camera> cameras;
  std::vector<Vec3d> positions;
  std::vector<std::array<std::uint8_t, 3>> colors;
  std::vector<std::uint32_t> reference_offsets;  // points + 1 entries
  std::vector<Reference> references;

  std::uint32_t point_count() const { return static_cast<std::uint32_t>(positions.size()); }
};
Expected<MveBundle> parse_mve_bundle(std::string_view text, const std::string& path);

// sfmrecon's prebundle.sfm (binary, little-endian): "MVE_PREBUNDLE\n", int32 view count, per
// view int32 n + n float32 pairs (feature positions) and int32 m + m uchar triples (colours),
// then the pairwise matches (not read). Positions are centred on the image and divided by its
// larger side, in the ORIGINAL photo: pixel = position * max(W, H) + (W / 2, H / 2).
struct MvePrebundle {
  std::vector<std::uint32_t> offsets;  // views + 1 entries, into positions / 2
  std::vector<float> positions;        // 2 floats per feature

  std::uint32_t view_count() const { return offsets.empty() ? 0 : static_cast<std::uint32_t>(offsets.size() - 1); }
  std::uint32_t feature_count(std::uint32_t view) const { return offsets[view + 1] - offsets[view]; }
};
Expected<MvePrebundle> parse_mve_prebundle(std::span<const std::byte> bytes, const std::string& path);

// The mesh of a scene folder, MVE's rule: the newest *-clean.ply, else the newest surface-*.ply,
// else the newest meshed-*.ply (COLMAP's mesher), else the only *.ply. Empty (and `why` says so)
// when none fits.
std::string find_mesh_in_folder(const std::string& folder, std::string* why);

// Loads an MVE scene folder. Bad views (a missing key, a non-number, a rotation that is not
// one, a missing or unreadable photo) are skipped with a warning each in Scene::warnings;
// views with focal_length 0 are kept as unregistered. No registered view is an error.
// Sparse points come from synth_0.out with positions from prebundle.sfm.
Expected<Scene> load_mve_scene(const std::string& folder, const SceneLoadOptions& options);

}  // namespace tangible
