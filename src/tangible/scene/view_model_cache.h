// A view's model for --haptics view with its relief, cached beside the scene, so a view seen
// before loads in milliseconds instead of being built again (issue 23). Two files per view,
// in SCENE/.tangible/: VIEW-KEY.tgc, the preprocessed model (prep/cache.h), and
// VIEW-KEY.relief, the model's face map and the relief's grid. KEY is a hash of what the model
// depends on besides files (the relief mode, the device box, the upright turn, the mesh's path,
// the preprocessing options, the formats' versions); the files it was built from are checked by
// size and time: a cache written when one of them had another size or modification time (newer
// or older: a copy that keeps times) is built again and written over.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "tangible/core/expected.h"
#include "tangible/io/scene_data.h"
#include "tangible/prep/haptic_model.h"
#include "tangible/scene/relief.h"
#include "tangible/scene/view_relief.h"
#include "tangible/scene/workspace.h"

namespace tangible {

struct ViewModelFiles {
  std::string model;                // the .tgc
  std::string relief;               // the .relief beside it
  std::vector<std::string> inputs;  // the files the cache must be no older than
};

// The cache files of scene.views[view_index] touched with `mode` in `box`, the session's
// model read from `model_path`. Inputs: that file, the view's depth map (MVE), its photo and
// its camera's file (MVE meta.ini; COLMAP cameras and images).
ViewModelFiles view_model_files(const Scene& scene, std::uint32_t view_index, ReliefMode mode, const DeviceBox& box,
                                const std::string& model_path, const PrepOptions& prep);

struct CachedViewModel {
  HapticModel model;
  std::vector<FaceId> full_face_of;  // per face of `model`: its face in the full model, or kInvalidId
  Relief relief;
};

// The cached model when both files are there, the inputs have the sizes and modification times
// they had when it was written, and both pass their checks (the .tgc's own;
// the .relief's sizes, checksum, finite numbers, face ids below `full_faces` and a face map as
// long as the model). Otherwise nullopt, and `why` says why (empty when there is no
// cache yet). `view` gives the relief's camera pose.
std::optional<CachedViewModel> load_view_model(const ViewModelFiles& files, const View& view, std::uint32_t full_faces,
                                               std::string& why);

// Writes both files (each to a temporary name, then renamed; the folder is made if needed). An
// error for a relief whose arrays are not its grid's size or a face map not the model's.
Status save_view_model(const ViewModelFiles& files, const HapticModel& model, const std::vector<FaceId>& full_face_of,
                       const Relief& relief);

}  // namespace tangible
