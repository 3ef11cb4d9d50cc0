// `tangible info FILE`: counts and bounding box of a mesh or a .tgc cache.
#include <iostream>

#include <fmt/format.h>

#include "cli_common.h"
#include "scene_info.h"
#include "tangible/io/mesh_file.h"
#include "tangible/prep/cache.h"
#include "tangible/scene/scene.h"
#include "tangible/scene/view_relief.h"
#include "verbs.h"

namespace tangible::cli {
namespace {

nlohmann::json bbox_json(const Vec3f& p) { return {p.x(), p.y(), p.z()}; }

// A .tgc cache: its counts, bounding box and the report of the preprocessing that made it.
Expected<nlohmann::json> cache_info(const std::string& path) {
  Expected<HapticModel> model = load_cache(path);
  if (!model) return model.error();
  return nlohmann::json{{"file", path},
                        {"kind", "cache"},
                        {"vertices", model->mesh.vertex_count()},
                        {"faces", model->mesh.face_count()},
                        {"edges", model->mesh.edge_count()},
                        {"bbox_min", bbox_json(model->mesh.bbox_min())},
                        {"bbox_max", bbox_json(model->mesh.bbox_max())},
                        {"prep", prep_report_json(model->report, *model)}};
}

// A PLY or OBJ mesh as read: its counts and bounding box (zero for a mesh without vertices).
Expected<nlohmann::json> mesh_info(const std::string& path) {
  Expected<TriangleMesh> mesh = read_mesh(path);
  if (!mesh) return mesh.error();
  Vec3f lo = Vec3f::Constant(0), hi = lo;
  if (mesh->vertex_count() > 0) lo = hi = mesh->position(0);
  for (std::uint32_t v = 1; v < mesh->vertex_count(); ++v) {
    lo = lo.cwiseMin(mesh->position(v));
    hi = hi.cwiseMax(mesh->position(v));
  }
  return nlohmann::json{{"file", path},
                        {"kind", "mesh"},
                        {"vertices", mesh->vertex_count()},
                        {"faces", mesh->face_count()},
                        {"bbox_min", bbox_json(lo)},
                        {"bbox_max", bbox_json(hi)}};
}

// "FILE (mesh): V vertices, F faces[, E edges]" and the bounding box, on stdout.
void print_mesh_info(const nlohmann::json& out) {
  std::cout << fmt::format("{} ({}): {} vertices, {} faces", out["file"].get<std::string>(),
                           out["kind"].get<std::string>(), out["vertices"].get<std::uint32_t>(),
                           out["faces"].get<std::uint32_t>());
  if (out.contains("edges")) std::cout << fmt::format(", {} edges", out["edges"].get<std::uint32_t>());
  std::cout << fmt::format("\n  bbox [{}, {}, {}] .. [{}, {}, {}]\n", out["bbox_min"][0].get<float>(),
                           out["bbox_min"][1].get<float>(), out["bbox_min"][2].get<float>(),
                           out["bbox_max"][0].get<float>(), out["bbox_max"][1].get<float>(),
                           out["bbox_max"][2].get<float>());
}

// --tangible: per registered view (in the order of info["views"]), the share of the photo the
// mesh makes tangible alone, with the view's depth map, and with the relief (view_relief.h),
// over all the mesh's faces; null and the reason (tangible_error) for a view with no relief.
Status add_tangible_fractions(const Scene& scene, nlohmann::json& info) {
  if (scene.mesh_path.empty()) return Error{scene.folder, {}, "--tangible needs the scene's mesh, and it has none"};
  Expected<TriangleMesh> mesh = read_mesh(scene.mesh_path);
  if (!mesh) return mesh.error();
  std::vector<FaceId> all(mesh->face_count());
  for (FaceId f = 0; f < all.size(); ++f) all[f] = f;
  std::size_t j = 0;
  for (const View& view : scene.views) {
    if (!view.registered) continue;
    nlohmann::json& entry = info["views"][j++];
    // A view that sees none of the mesh and has no depth map has no relief: said for that view.
    Expected<Relief> fill = view_relief(view, scene.format, mesh->positions, mesh->faces, all, ReliefMode::kFill);
    if (!fill) {
      entry["tangible"] = nullptr;
      entry["tangible_error"] = fill.error().message();
      continue;
    }
    // With the depth map alone: the same relief without the fill's pixels (one render per view).
    Relief depth_only = *fill;
    for (ReliefSource& s : depth_only.source)
      if (s == ReliefSource::kFill || s == ReliefSource::kBackdrop) s = ReliefSource::kNone;
    entry["tangible"] = {{"mesh", mesh_tangible_fraction(*fill)},
                         {"with_depth_map", relief_tangible_fraction(depth_only)},
                         {"with_relief", relief_tangible_fraction(*fill)},
                         {"grid", {fill->width, fill->height}}};
  }
  return {};
}

// The summary, on stdout: one JSON object with --json, else text.
void print_info(const InfoSummary& summary, bool json) {
  if (json) {
    print_json(summary.info);
  } else if (summary.scene) {
    print_scene_info(summary.info, std::cout);
  } else {
    print_mesh_info(summary.info);
  }
}

}  // namespace

// A scene folder (its views, cameras and mesh), else a cache or a mesh by its contents.
Expected<InfoSummary> run_info(const InfoArgs& args) {
  if (is_scene_folder(args.input)) {
    SceneLoadOptions options;
    options.require_images = false;
    options.note_missing_photos = true;  // info is where a user learns where the photos were looked for
    options.image_dir = args.images;
    options.upright = !args.no_upright;
    Expected<Scene> scene = load_scene(args.input, options);
    if (!scene) return scene.error();
    InfoSummary summary{true, scene_info_json(*scene)};
    if (args.tangible) {
      if (Status s = add_tangible_fractions(*scene, summary.info); !s) return s.error();
    }
    return summary;
  }
  if (!args.images.empty()) return Error{args.input, {}, "--images needs a scene folder"};
  if (args.tangible) return Error{args.input, {}, "--tangible needs a scene folder: it is per view"};
  Expected<nlohmann::json> info = is_cache_file(args.input) ? cache_info(args.input) : mesh_info(args.input);
  if (!info) return info.error();
  return InfoSummary{false, std::move(*info)};
}

void register_info(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<InfoArgs>();
  CLI::App* verb = app.add_subcommand(
      "info", "Views of a scene (MVE folder or COLMAP model), or counts and bounding box of a mesh or .tgc cache");
  verb->footer("Example: tangible info sample && tangible info sample/surface-sample.ply --json");
  verb->add_option("FILE", args->input, "Scene folder, mesh or cache")->required();
  verb->add_option("--images", args->images,
                   "COLMAP: the folder of the photos (default: images/ in or above the model)");
  add_no_upright_flag(*verb, args->no_upright);
  verb->add_flag("--tangible", args->tangible,
                 "Scene: also read the mesh and give, per view, the share of the photo that is tangible with the "
                 "mesh alone, with the view's depth map and with the relief (--haptics view)");
  verb->add_flag("--json", args->json, "Print one JSON object on stdout");
  verb->callback([args, &exit_code] {
    exit_code = report(run_info(*args), [&args](const InfoSummary& s) { print_info(s, args->json); });
  });
}

}  // namespace tangible::cli
