// Checks shared by the scene readers (MVE, COLMAP), internal to io/: rotations, the mesh path.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "tangible/core/expected.h"
#include "tangible/io/scene_data.h"

namespace tangible::io_detail {

// True when R is a rotation: |R^T R - I| <= 1e-3 per entry and det R > 0 (the files keep
// about 7 to 10 digits). Otherwise `why` says what is wrong.
bool is_rotation(const Eigen::Matrix3d& r, std::string* why);

// Sets scene.mesh_path: options.mesh_path if given (an error if it does not exist), else the
// first of `search` (in order) where find_mesh_in_folder finds one, unless options.find_mesh
// is false. No mesh found is a warning that names every folder searched and --mesh.
Status resolve_mesh(const std::vector<std::string>& search, const SceneLoadOptions& options, Scene& scene);

// "a, b and c": the places a diagnostic says it looked in.
std::string join_places(const std::vector<std::string>& places);

}  // namespace tangible::io_detail
