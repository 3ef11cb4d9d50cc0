#include "tangible/scene/scene_session.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <utility>

#include "tangible/prep/cache.h"
#include "tangible/scene/scene.h"
#include "tangible/scene/view_model_cache.h"

namespace tangible {

const char* to_string(HapticsExtent extent) { return extent == HapticsExtent::kView ? "view" : "full"; }

std::optional<HapticsExtent> parse_haptics_extent(std::string_view text) {
  if (text == "full") return HapticsExtent::kFull;
  if (text == "view") return HapticsExtent::kView;
  return std::nullopt;
}

DeviceMapping device_mapping_of(const WorkspaceMap& map) {
  // world_T_device = [s R^T D | R^T (c - s D b - t)]: the rotation is its left block over s.
  const Eigen::Matrix4d world_T_device = map.world_T_device();
  DeviceMapping m;
  m.mm_per_world_unit = static_cast<float>(map.mm_per_world_unit());
  m.world_R_device = (world_T_device.topLeftCorner<3, 3>() * map.mm_per_world_unit()).cast<float>();
  m.world_t_device = world_T_device.topRightCorner<3, 1>().cast<float>();
  return m;
}

HapticModel submodel_of_faces(const HapticModel& model, std::span<const FaceId> faces, const PrepOptions& options,
                              std::vector<FaceId>* full_face_of, const TriangleMesh* extra) {
  const HapticMesh::Arrays& a = model.mesh.arrays();
  // Only the vertices the faces use, in first-use order.
  std::vector<std::uint32_t> new_from_old(model.mesh.vertex_count(), kInvalidId);
  TriangleMesh sub;
  const std::size_t extra_faces = extra != nullptr ? extra->face_count() : 0;
  sub.faces.reserve(3 * (faces.size() + extra_faces));
  for (const FaceId f : faces) {
    for (std::uint32_t c = 0; c < 3; ++c) {
      const std::uint32_t v = a.faces[3 * std::size_t{f} + c];
      if (new_from_old[v] == kInvalidId) {
        new_from_old[v] = sub.vertex_count();
        sub.positions.insert(sub.positions.end(), a.positions.begin() + 3 * static_cast<std::ptrdiff_t>(v),
                             a.positions.begin() + 3 * static_cast<std::ptrdiff_t>(v) + 3);
      }
      sub.faces.push_back(new_from_old[v]);
    }
  }
  std::vector<FaceId> source(faces.begin(), faces.end());  // per face of `sub`
  if (extra != nullptr) {
    const std::uint32_t first = sub.vertex_count();
    sub.positions.insert(sub.positions.end(), extra->positions.begin(), extra->positions.end());
    for (const std::uint32_t v : extra->faces) sub.faces.push_back(first + v);
    source.resize(source.size() + extra_faces, kInvalidId);
  }
  // Cleaned here first, to know which faces survive (a relief's degenerate faces, a cleaning
  // option); preprocess then keeps every face of the clean mesh, in order, and appends the
  // faces that close small holes, which belong to no face of either.
  CleanResult cleaned = clean_mesh(sub, options.clean);
  if (full_face_of != nullptr) {
    full_face_of->resize(cleaned.old_face_from_new.size());
    for (std::size_t i = 0; i < cleaned.old_face_from_new.size(); ++i)
      (*full_face_of)[i] = source[cleaned.old_face_from_new[i]];
  }
  const CleanReport report = cleaned.report;
  HapticModel out = preprocess(cleaned.mesh, options);
  const CleanReport& again = out.report.clean;
  CleanReport merged = report;
  merged.holes_filled = again.holes_filled;
  merged.faces_added_filling_holes = again.faces_added_filling_holes;
  merged.vertices_added_filling_holes = again.vertices_added_filling_holes;
  out.report.clean = merged;
  if (full_face_of != nullptr) full_face_of->resize(out.mesh.face_count(), kInvalidId);
  return out;
}

namespace {

// A view's own model (kView) and what goes with it.
struct ViewModel {
  HapticModel model;
  std::vector<FaceId> full_face_of;
  std::shared_ptr<const Relief> relief;  // null: none
  std::shared_ptr<const TriangleMesh> relief_mesh;
  std::uint32_t relief_faces = 0;
  std::string relief_cache;
};

// The faces of a view's model that are no face of the full model (the relief's, and those that
// closed small holes), over the model's vertices: what the depth pass draws besides the view's
// faces. Taken from the model, so a model loaded from the cache gives the same triangles.
TriangleMesh unmapped_faces(const HapticModel& model, const std::vector<FaceId>& full_face_of) {
  const HapticMesh::Arrays& a = model.mesh.arrays();
  TriangleMesh out;
  out.positions.assign(a.positions.begin(), a.positions.end());
  for (std::size_t f = 0; f < full_face_of.size(); ++f)
    if (full_face_of[f] == kInvalidId)
      out.faces.insert(out.faces.end(), a.faces.begin() + 3 * static_cast<std::ptrdiff_t>(f),
                       a.faces.begin() + 3 * static_cast<std::ptrdiff_t>(f) + 3);
  return out;
}

// The view's model with its relief: from the cache beside the scene when it is there and no
// older than its inputs, else built (the relief pressed into the reach, then the view's faces
// and the relief preprocessed together) and written there.
Status build_view_model(const Scene& scene, const HapticModel& full, const SceneSessionOptions& options,
                        const std::string& model_path, std::uint32_t view_index, const ViewSetup& setup,
                        ViewModel& vm) {
  const View& view = scene.views[view_index];
  const ViewModelFiles files =
      view_model_files(scene, view_index, options.relief, options.box, model_path, options.prep);
  std::string why;
  if (std::optional<CachedViewModel> cached = load_view_model(files, view, full.mesh.face_count(), why)) {
    vm.model = std::move(cached->model);
    vm.full_face_of = std::move(cached->full_face_of);
    vm.relief_mesh = std::make_shared<const TriangleMesh>(unmapped_faces(vm.model, vm.full_face_of));
    vm.relief = std::make_shared<const Relief>(std::move(cached->relief));
    vm.relief_cache = "loaded " + files.model;
    return {};
  }
  const HapticMesh::Arrays& a = full.mesh.arrays();
  Expected<Relief> relief = build_view_relief(view, scene.format, setup, a.positions, a.faces, options.relief);
  if (!relief) return relief.error();
  const TriangleMesh surface = relief_mesh(*relief);
  vm.relief = std::make_shared<const Relief>(std::move(*relief));
  vm.model = submodel_of_faces(full, setup.faces, options.prep, &vm.full_face_of, &surface);
  vm.relief_mesh = std::make_shared<const TriangleMesh>(unmapped_faces(vm.model, vm.full_face_of));
  const Status saved = save_view_model(files, vm.model, vm.full_face_of, *vm.relief);
  vm.relief_cache = saved ? (why.empty() ? "" : why + ": ") + "built and wrote " + files.model
                          : "built, not cached: " + saved.error().message();
  return {};
}

}  // namespace

// Per view, built on first use: its setup and (kView) its own model.
struct SceneSession::Cache {
  struct Entry {
    std::mutex mutex;  // held while this view's setup or model is built, so views build in parallel
    std::shared_ptr<const ViewSetup> setup;
    std::shared_ptr<const ViewModel> view_model;
  };
  std::vector<std::unique_ptr<Entry>> entries;
};

SceneSession::~SceneSession() = default;
SceneSession::SceneSession(SceneSession&&) noexcept = default;
SceneSession& SceneSession::operator=(SceneSession&&) noexcept = default;

Expected<SceneSession> SceneSession::open(const std::string& folder, const SceneSessionOptions& options) {
  Expected<Scene> scene = load_scene(folder, options.scene);
  if (!scene) return scene.error();
  return open(std::move(*scene), options);
}

namespace {

// The cache beside a mesh (same name, .tgc), and why it cannot be used when it cannot.
struct CacheBeside {
  std::string path;
  std::string unusable;  // empty: the cache is there and no older than the mesh
};

CacheBeside cache_beside(const std::string& mesh_path) {
  namespace fs = std::filesystem;
  fs::path cache = mesh_path;
  if (cache.extension() == ".tgc") return {};
  cache.replace_extension(".tgc");
  CacheBeside out{cache.string(), {}};
  std::error_code ec;
  const auto cache_time = fs::last_write_time(cache, ec);
  if (ec) {
    out.unusable = "no cache beside the mesh (" + out.path + ")";
    return out;
  }
  const auto mesh_time = fs::last_write_time(mesh_path, ec);
  if (ec || cache_time < mesh_time)
    out.unusable = "the cache " + out.path + " is older than the mesh";
  else if (!is_cache_file(out.path))
    out.unusable = out.path + " is not a tangible cache";
  return out;
}

}  // namespace

Expected<SceneSession> SceneSession::open(Scene scene, const SceneSessionOptions& options) {
  SceneSession s;
  s.options_ = options;
  s.scene_ = std::move(scene);
  const std::string& folder = s.scene_.folder;
  if (s.scene_.registered_view_count() == 0) return Error{folder, {}, "the scene has no registered view"};

  std::string path = options.model_path;
  std::string why_prep, cache_path;  // why the cache beside the mesh was not used, and its path
  if (path.empty()) {
    if (s.scene_.mesh_path.empty()) {
      return Error{folder, {}, "the scene has no mesh to touch (give one with its mesh option, e.g. --mesh)"};
    }
    const CacheBeside cache = cache_beside(s.scene_.mesh_path);
    why_prep = cache.unusable;
    cache_path = cache.path;
    if (!cache.path.empty() && cache.unusable.empty()) {
      Expected<HapticModel> cached = load_cache(cache.path);
      if (cached) {
        s.model_ = std::make_shared<const HapticModel>(std::move(*cached));
        s.model_path_ = cache.path;
      } else {
        why_prep = cached.error().message();
      }
    }
    path = s.scene_.mesh_path;
  }
  if (!s.model_) {
    const auto start = std::chrono::steady_clock::now();
    Expected<HapticModel> model = load_haptic_model(path, options.prep);
    if (!model) return model.error();
    s.model_ = std::make_shared<const HapticModel>(std::move(*model));
    s.model_path_ = path;
    if (!why_prep.empty()) {  // the mesh was preprocessed again: say why and how long it took
      const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      char took[32];
      std::snprintf(took, sizeof took, "%.2f", seconds);
      s.warnings_.push_back(why_prep + ": preprocessed " + path + " in " + took + " s (`tangible prep " + path +
                            " -o " + cache_path + "` writes the cache)");
    }
  }
  if (s.model_->mesh.face_count() == 0) return Error{s.model_path_, {}, "the mesh has no face left to touch"};

  s.walkthrough_ = Walkthrough::build(s.scene_, options.walkthrough);
  s.cache_ = std::make_unique<Cache>();
  s.cache_->entries.resize(s.scene_.views.size());
  for (auto& entry : s.cache_->entries) entry = std::make_unique<Cache::Entry>();
  return s;
}

void SceneSession::set_box(const DeviceBox& box) {
  options_.box = box;
  for (auto& entry : cache_->entries) {
    const std::lock_guard<std::mutex> lock(entry->mutex);
    entry->setup.reset();
    entry->view_model.reset();
  }
}

bool SceneSession::view_ready(std::uint32_t view_index) const {
  if (view_index >= cache_->entries.size()) return false;
  Cache::Entry& entry = *cache_->entries[view_index];
  const std::lock_guard<std::mutex> lock(entry.mutex);
  return entry.setup && (options_.haptics != HapticsExtent::kView || entry.view_model);
}

Expected<ViewState> SceneSession::select_view(std::uint32_t view_index, double zoom,
                                              std::optional<Eigen::Vector2d> zoom_pixel) {
  if (view_index >= scene_.views.size()) {
    return Error{scene_.folder,
                 {},
                 "no view with index " + std::to_string(view_index) + " (the scene has " +
                     std::to_string(scene_.views.size()) + ")"};
  }
  if (!(zoom > 0) || !std::isfinite(zoom)) return make_error("the zoom must be a positive number");
  const View& view = scene_.views[view_index];
  const HapticsExtent extent = options_.haptics;

  ViewState state;
  state.view_index = view_index;
  state.haptics = extent;
  {
    Cache::Entry& entry = *cache_->entries[view_index];
    const std::lock_guard<std::mutex> lock(entry.mutex);
    if (!entry.setup) {
      const HapticMesh::Arrays& a = model_->mesh.arrays();
      Expected<ViewSetup> setup = setup_view(view, a.positions, a.faces, model_->grid, options_.box);
      if (!setup) return Error{scene_.folder, {}, setup.error().message()};
      entry.setup = std::make_shared<const ViewSetup>(std::move(*setup));
    }
    state.setup = entry.setup;
    if (extent == HapticsExtent::kView) {
      if (!entry.view_model) {
        auto vm = std::make_shared<ViewModel>();
        if (options_.relief == ReliefMode::kOff) {
          vm->model = submodel_of_faces(*model_, entry.setup->faces, options_.prep, &vm->full_face_of);
        } else if (Status built =
                       build_view_model(scene_, *model_, options_, model_path_, view_index, *entry.setup, *vm);
                   !built) {
          return Error{scene_.folder, {}, built.error().message()};
        }
        vm->relief_faces =
            static_cast<std::uint32_t>(std::count(vm->full_face_of.begin(), vm->full_face_of.end(), kInvalidId));
        entry.view_model = std::move(vm);
      }
      // Aliasing: the model and the face map live as long as any holder of either.
      state.model = std::shared_ptr<const HapticModel>(entry.view_model, &entry.view_model->model);
      state.full_face_of_model_face =
          std::shared_ptr<const std::vector<FaceId>>(entry.view_model, &entry.view_model->full_face_of);
      state.relief = entry.view_model->relief;
      state.relief_mesh = entry.view_model->relief_mesh;
      state.relief_faces = entry.view_model->relief_faces;
      state.relief_cache = entry.view_model->relief_cache;
    } else {
      state.model = model_;
    }
  }
  const Intrinsics& k = state.setup->camera.intrinsics();
  const Eigen::Vector2d pixel = zoom_pixel.value_or(Eigen::Vector2d(0.5 * k.width, 0.5 * k.height));
  state.workspace = zoom == 1 ? state.setup->workspace : state.setup->workspace.zoomed(zoom, pixel);
  state.mapping = device_mapping_of(state.workspace);
  return state;
}

}  // namespace tangible
