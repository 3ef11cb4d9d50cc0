#include "tangible/io/scene_checks.h"

#include <cmath>
#include <cstdio>
#include <filesystem>

#include <Eigen/LU>

#include "tangible/io/mve_scene.h"

namespace tangible::io_detail {

bool is_rotation(const Eigen::Matrix3d& r, std::string* why) {
  if (!r.allFinite()) {
    if (why) *why = "it has a non-finite entry";
    return false;
  }
  const double off = (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  const double det = r.determinant();
  if (off <= 1e-3 && det > 0) return true;
  if (why) {
    char text[120];
    std::snprintf(text, sizeof text, "R^T R differs from the identity by %.3g, det R = %.6g", off, det);
    *why = text;
  }
  return false;
}

std::string join_places(const std::vector<std::string>& places) {
  std::string out;
  for (std::size_t i = 0; i < places.size(); ++i) {
    if (i > 0) out += i + 1 == places.size() ? " and " : ", ";
    out += places[i];
  }
  return out;
}

Status resolve_mesh(const std::vector<std::string>& search, const SceneLoadOptions& options, Scene& scene) {
  if (!options.mesh_path.empty()) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(options.mesh_path, ec))
      return Error{options.mesh_path, {}, "the mesh given with --mesh does not exist"};
    scene.mesh_path = options.mesh_path;
    return {};
  }
  if (!options.find_mesh || search.empty()) return {};
  std::string why;
  for (const std::string& folder : search) {
    scene.mesh_path = find_mesh_in_folder(folder, search.size() == 1 ? &why : nullptr);
    if (!scene.mesh_path.empty()) return {};
  }
  if (search.size() > 1)
    why = search.front() + ": no mesh: looked in " + join_places(search) +
          " for a *-clean.ply, a surface-*.ply, a meshed-*.ply or a lone *.ply; give one with --mesh";
  scene.warnings.push_back(why);
  return {};
}

}  // namespace tangible::io_detail
