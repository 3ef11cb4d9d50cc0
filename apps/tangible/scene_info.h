// `tangible info SCENE`: what a scene folder holds (views and their cameras, walkthrough rows,
// unregistered views, the mesh and its counts, warnings), as JSON and as text for people.
#pragma once

#include <optional>
#include <ostream>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "tangible/core/expected.h"
#include "tangible/io/scene_data.h"
#include "tangible/scene/scene.h"

namespace tangible::cli {

// Keys: folder, format, views [{id, name, image, width, height, focal_px [fx, fy],
// principal_point [cx, cy], camera_model, distortion [k1 k2 p1 p2], center [x y z],
// exif_orientation, upright_turns (quarter turns clockwise the view is shown with), row}],
// unregistered [{id, name}], rows, up [x y z], mesh {path, vertices, faces} (null without a
// mesh; "error" instead of the counts when its header cannot be read), points, observations,
// warnings. Reads only the mesh's header (PLY) to count it.
nlohmann::json scene_info_json(const Scene& scene);

// The same, as a few lines of text (one per view).
void print_scene_info(const nlohmann::json& info, std::ostream& out);

// Loads a scene for a verb: `image_size` ("WxH", or empty) calibrates MVE views whose photo
// is absent; a malformed one is an error like any bad input.
Expected<Scene> load_scene_with_image_size(const std::string& folder, const std::string& image_size,
                                           SceneLoadOptions options);

// --no-upright, the same in every verb that loads a scene: sets `no_upright`.
void add_no_upright_flag(CLI::App& verb, bool& no_upright);

// --relief off|depth|fill: what is touched behind the mesh with --haptics view (view_relief.h).
void add_relief_option(CLI::App& verb, std::optional<std::string>& relief);

}  // namespace tangible::cli
