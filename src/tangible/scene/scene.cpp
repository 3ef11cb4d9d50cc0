#include "tangible/scene/scene.h"

#include <filesystem>

#include "tangible/core/types.h"
#include "tangible/io/colmap_model.h"
#include "tangible/io/mve_scene.h"
#include "tangible/io/text_scan.h"
#include "tangible/scene/upright.h"

namespace tangible {
namespace fs = std::filesystem;

std::optional<SceneFormat> detect_scene_format(const std::string& folder, std::string* model_folder) {
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) return std::nullopt;
  if (model_folder) *model_folder = folder;
  if (fs::is_directory(fs::path(folder) / "views", ec)) return SceneFormat::kMve;
  for (const fs::path& candidate : {fs::path(folder), fs::path(folder) / "sparse" / "0", fs::path(folder) / "sparse"}) {
    if (is_colmap_model_folder(candidate.string())) {
      if (model_folder) *model_folder = candidate.string();
      return SceneFormat::kColmap;
    }
  }
  return std::nullopt;
}

Expected<Scene> load_scene(const std::string& folder, const SceneLoadOptions& options) {
  std::string model_folder;
  const std::optional<SceneFormat> format = detect_scene_format(folder, &model_folder);
  if (!format)
    return Error{folder,
                 {},
                 "not a scene folder: expected an MVE scene (with views/) or a COLMAP model "
                 "(with cameras.txt or cameras.bin)"};
  Expected<Scene> scene =
      *format == SceneFormat::kMve ? load_mve_scene(folder, options) : load_colmap_scene(model_folder, options);
  if (scene && options.upright) make_upright(*scene);
  return scene;
}

std::uint32_t find_view(const Scene& scene, const std::string& id_or_name) {
  std::uint32_t id = 0;
  if (io_detail::parse_number(id_or_name, id))
    for (std::uint32_t i = 0; i < scene.views.size(); ++i)
      if (scene.views[i].id == id) return i;
  for (std::uint32_t i = 0; i < scene.views.size(); ++i)
    if (scene.views[i].name == id_or_name) return i;
  return kInvalidId;
}

}  // namespace tangible
