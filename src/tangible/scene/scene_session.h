// One open scene, ready to touch: the scene, its preprocessed mesh and walkthrough, and per
// view the workspace map (Fig. 3), the device mapping and the model the servo loop renders.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "tangible/core/expected.h"
#include "tangible/haptics/device_mapping.h"
#include "tangible/io/scene_data.h"
#include "tangible/prep/haptic_model.h"
#include "tangible/scene/relief.h"
#include "tangible/scene/view_relief.h"
#include "tangible/scene/view_setup.h"
#include "tangible/scene/walkthrough.h"
#include "tangible/scene/workspace.h"

namespace tangible {

// Which part of the mesh the device touches in a view. kView: only the faces seen in the view
// (Sec. 3.1, Fig. 9b: "only the part of the mesh seen in the view is haptically rendered").
enum class HapticsExtent : std::uint8_t { kFull, kView };
const char* to_string(HapticsExtent extent);                               // "full", "view"
std::optional<HapticsExtent> parse_haptics_extent(std::string_view text);  // the same names

// The WorkspaceMap's device -> world map as the servo loop's DeviceMapping. With R =
// camera_R_world, t = camera_t_world, D = diag(1, -1, -1), s world units per mm, c the box
// centre in the camera and b the device box centre: p_world = R^T (c + s D (p_mm - b) - t), so
// world_R_device = R^T D (det D = +1: a rotation), mm_per_world_unit = 1 / s and
// world_t_device = R^T (c - s D b - t). Exact up to float rounding.
DeviceMapping device_mapping_of(const WorkspaceMap& map);

struct SceneSessionOptions {
  SceneLoadOptions scene;
  PrepOptions prep;
  WalkthroughOptions walkthrough;
  DeviceBox box;  // the device's usable box (default: the Geomagic Touch's)
  HapticsExtent haptics = HapticsExtent::kFull;
  // kView: the relief each view's model adds behind its faces (view_relief.h); kFull keeps
  // the mesh alone.
  ReliefMode relief = ReliefMode::kOff;
  // A mesh or .tgc cache to touch instead of the scene's mesh (same world frame). Empty: the
  // scene's mesh, or the cache beside it (same name, extension .tgc) when that is a cache
  // file no older than the mesh (a cache that fails to load is skipped with a warning).
  std::string model_path;
};

// What one view gives the device. Shared pieces are immutable and stay alive as long as the
// state (the servo loop holds `model`; the viewer draws `setup->faces`).
struct ViewState {
  std::uint32_t view_index = kInvalidId;   // into Scene::views
  std::shared_ptr<const ViewSetup> setup;  // faces of the full model in the frustum, matrices, zoom-1 map
  WorkspaceMap workspace;                  // setup->workspace zoomed
  DeviceMapping mapping;                   // device_mapping_of(workspace)
  HapticsExtent haptics = HapticsExtent::kFull;
  // The model to touch: the session's full model (shared, no copy) or, for kView, one built
  // from setup->faces alone.
  std::shared_ptr<const HapticModel> model;
  // kView: for each face of `model`, its face in the full model (so traces and highlights
  // can be told in either), kInvalidId for a face of the relief; empty for kFull, where the
  // ids are the same.
  std::shared_ptr<const std::vector<FaceId>> full_face_of_model_face;
  // kView with a relief: the relief (pressed into the device's reach), the faces of `model` that
  // are no face of the full model (the relief's, and those that closed small holes) over
  // `model`'s vertices in world coordinates (what the depth pass draws besides the view's
  // faces), and how many of `model`'s faces those are; null and 0 otherwise.
  std::shared_ptr<const Relief> relief;
  std::shared_ptr<const TriangleMesh> relief_mesh;
  std::uint32_t relief_faces = 0;
  // kView with a relief: where the model came from: "loaded PATH" (the per-view cache beside
  // the scene, view_model_cache.h), "built and wrote PATH", or why it was built and not cached.
  std::string relief_cache;
};

// select_view() may run on several threads at once (a per-view cache, each view under its own
// mutex: building a view's model takes a while the first time, and two views build in
// parallel); set_box() may not run beside it.
class SceneSession {
 public:
  // load_scene, then the mesh through load_haptic_model (see model_path above), then the
  // walkthrough. An error when the scene has no mesh or no registered view.
  static Expected<SceneSession> open(const std::string& folder, const SceneSessionOptions& options = {});
  // The same for a scene already loaded (a caller that validated --view before the slow part).
  static Expected<SceneSession> open(Scene scene, const SceneSessionOptions& options = {});

  ~SceneSession();
  SceneSession(SceneSession&&) noexcept;
  SceneSession& operator=(SceneSession&&) noexcept;

  const Scene& scene() const { return scene_; }
  const std::shared_ptr<const HapticModel>& model() const { return model_; }
  const Walkthrough& walkthrough() const { return walkthrough_; }
  // The first view of the walkthrough's order (an index into Scene::views).
  std::uint32_t first_view() const { return walkthrough_.order().front(); }
  // The path the model came from (the mesh, or the cache used instead).
  const std::string& model_path() const { return model_path_; }
  // Things that did not stop the open (a stale or broken cache), "PATH: reason".
  const std::vector<std::string>& warnings() const { return warnings_; }
  const SceneSessionOptions& options() const { return options_; }
  HapticsExtent haptics() const { return options_.haptics; }
  void set_haptics(HapticsExtent extent) { options_.haptics = extent; }
  // The device box the views are fitted to. set_box() replaces it (the verbs learn the
  // device's own workspace once it is open) and drops the views already set up, so the next
  // select_view() fits the new box.
  const DeviceBox& box() const { return options_.box; }
  void set_box(const DeviceBox& box);

  // setup_view for the view (cached), its map zoomed by `zoom` (> 0) about `zoom_pixel` (an
  // ideal pixel; default the image centre), the device mapping, and the model to touch
  // (kView: built from the view's faces and its relief by the usual preprocessing, once per
  // view). An error for an unknown or unregistered view, a view that shows no mesh, a relief
  // that cannot be built (its depth map unreadable), or a bad zoom.
  Expected<ViewState> select_view(std::uint32_t view_index, double zoom = 1,
                                  std::optional<Eigen::Vector2d> zoom_pixel = std::nullopt);
  // Whether select_view(view_index) would find everything built (its setup, and for kView its
  // model); false for an index out of range.
  bool view_ready(std::uint32_t view_index) const;

 private:
  struct Cache;
  SceneSession() = default;
  Scene scene_;
  std::shared_ptr<const HapticModel> model_;
  Walkthrough walkthrough_;
  SceneSessionOptions options_;
  std::string model_path_;
  std::vector<std::string> warnings_;
  std::unique_ptr<Cache> cache_;
};

// The HapticModel of a subset of a model's faces (ids into model.mesh): those faces and the
// vertices they use, and the faces of `extra` (a mesh in the same frame, e.g. a relief), through
// preprocess(). `full_face_of` receives, per face of the result, its face in `model`, or
// kInvalidId for a face of `extra`.
HapticModel submodel_of_faces(const HapticModel& model, std::span<const FaceId> faces, const PrepOptions& options,
                              std::vector<FaceId>* full_face_of = nullptr, const TriangleMesh* extra = nullptr);

}  // namespace tangible
