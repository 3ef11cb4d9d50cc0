// Opening a scene by its folder, whatever wrote it: an MVE scene folder or a COLMAP model
// folder (text or binary). The one entry point the CLI and the viewer use.
#pragma once

#include <optional>
#include <string>

#include "tangible/core/expected.h"
#include "tangible/io/scene_data.h"

namespace tangible {

// kMve for a folder with views/, kColmap for one with cameras.txt or cameras.bin (also in its
// sparse/0 or sparse subfolder, as COLMAP's project layout has it); nullopt otherwise.
std::optional<SceneFormat> detect_scene_format(const std::string& folder, std::string* model_folder = nullptr);
inline bool is_scene_folder(const std::string& folder) { return detect_scene_format(folder).has_value(); }

// Loads the scene in `folder` (see load_mve_scene and load_colmap_scene for the rules), each
// view turned upright by its EXIF orientation unless options.upright is false (scene/upright.h).
Expected<Scene> load_scene(const std::string& folder, const SceneLoadOptions& options = {});

// The index in scene.views of the view with this id, else of the one with this name; kInvalidId
// when none. (The CLI's --view takes either.)
std::uint32_t find_view(const Scene& scene, const std::string& id_or_name);

}  // namespace tangible
