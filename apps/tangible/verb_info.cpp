// `tangible info FILE`: counts and bounding box of a mesh or a .tgc cache.
#include <iostream>

#include <fmt/format.h>

#include "cli_common.h"
#include "scene_info.h"
#include "tangible/io/mesh_file.h"
#include "tangible/prep/cache.h"
#include "tangible/scene/scene.h"

namespace tangible::cli {

void register_info(CLI::App& app, int& exit_code) {
  struct Args {
    std::string input;
    bool json = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* verb = app.add_subcommand("info", "Views of a scene (MVE folder or COLMAP model), or counts and bounding box of a mesh or .tgc cache");
  verb->add_option("FILE", args->input, "Scene folder, mesh or cache")->required();
  verb->add_flag("--json", args->json, "Print one JSON object on stdout");
  verb->callback([args, &exit_code] {
    if (is_scene_folder(args->input)) {
      SceneLoadOptions options;
      options.require_images = false;
      Expected<Scene> scene = load_scene(args->input, options);
      if (!scene) {
        exit_code = fail(scene.error());
        return;
      }
      const nlohmann::json info = scene_info_json(*scene);
      if (args->json) {
        print_json(info);
      } else {
        print_scene_info(info, std::cerr);
      }
      return;
    }
    nlohmann::json out;
    if (is_cache_file(args->input)) {
      Expected<HapticModel> model = load_cache(args->input);
      if (!model) {
        exit_code = fail(model.error());
        return;
      }
      const Vec3f lo = model->mesh.bbox_min(), hi = model->mesh.bbox_max();
      out = {{"file", args->input},
             {"kind", "cache"},
             {"vertices", model->mesh.vertex_count()},
             {"faces", model->mesh.face_count()},
             {"edges", model->mesh.edge_count()},
             {"bbox_min", {lo.x(), lo.y(), lo.z()}},
             {"bbox_max", {hi.x(), hi.y(), hi.z()}},
             {"prep", prep_report_json(model->report, *model)}};
    } else {
      Expected<TriangleMesh> mesh = read_mesh(args->input);
      if (!mesh) {
        exit_code = fail(mesh.error());
        return;
      }
      Vec3f lo = Vec3f::Constant(0), hi = lo;
      if (mesh->vertex_count() > 0) lo = hi = mesh->position(0);
      for (std::uint32_t v = 1; v < mesh->vertex_count(); ++v) {
        lo = lo.cwiseMin(mesh->position(v));
        hi = hi.cwiseMax(mesh->position(v));
      }
      out = {{"file", args->input},
             {"kind", "mesh"},
             {"vertices", mesh->vertex_count()},
             {"faces", mesh->face_count()},
             {"bbox_min", {lo.x(), lo.y(), lo.z()}},
             {"bbox_max", {hi.x(), hi.y(), hi.z()}}};
    }
    if (args->json) {
      print_json(out);
    } else {
      std::cerr << fmt::format("{} ({}): {} vertices, {} faces", args->input, out["kind"].get<std::string>(),
                               out["vertices"].get<std::uint32_t>(), out["faces"].get<std::uint32_t>());
      if (out.contains("edges")) std::cerr << fmt::format(", {} edges", out["edges"].get<std::uint32_t>());
      std::cerr << fmt::format("\n  bbox [{}, {}, {}] .. [{}, {}, {}]\n", out["bbox_min"][0].get<float>(),
                               out["bbox_min"][1].get<float>(), out["bbox_min"][2].get<float>(),
                               out["bbox_max"][0].get<float>(), out["bbox_max"][1].get<float>(),
                               out["bbox_max"][2].get<float>());
    }
  });
}

}  // namespace tangible::cli
