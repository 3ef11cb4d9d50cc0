#include "scene_info.h"

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <string_view>

#include <fmt/format.h>

#include "tangible/core/file_io.h"
#include "tangible/io/mesh_file.h"
#include "tangible/io/text_scan.h"
#include "tangible/scene/walkthrough.h"

namespace tangible::cli {
namespace {

// Vertex and face counts from a PLY header ("element vertex N", "element face N"), so that
// `info` does not read a 20M-face mesh; other formats are read whole.
nlohmann::json mesh_json(const std::string& path) {
  nlohmann::json out = {{"path", path}};
  Expected<MappedFile> file = MappedFile::open(path);
  if (!file) {
    out["error"] = file.error().message();
    return out;
  }
  const auto bytes = file->bytes();
  const std::string_view text(reinterpret_cast<const char*>(bytes.data()),
                              std::min<std::size_t>(bytes.size(), 1 << 16));
  if (text.rfind("ply", 0) == 0) {
    const std::size_t end = text.find("end_header");
    if (end == std::string_view::npos) {
      out["error"] = path + ": the PLY header has no end_header in its first 64 KiB";
      return out;
    }
    for (const auto& [key, name] : {std::pair{"element vertex ", "vertices"}, {"element face ", "faces"}}) {
      const std::size_t at = text.find(key);
      if (at == std::string_view::npos || at > end) continue;
      const std::string_view digits = text.substr(at + std::string_view(key).size(), 20);
      std::uint64_t count = 0;
      if (std::from_chars(digits.data(), digits.data() + digits.size(), count).ec == std::errc()) out[name] = count;
    }
    return out;
  }
  Expected<TriangleMesh> mesh = read_mesh(path);
  if (!mesh) {
    out["error"] = mesh.error().message();
    return out;
  }
  out["vertices"] = mesh->vertex_count();
  out["faces"] = mesh->face_count();
  return out;
}

}  // namespace

nlohmann::json scene_info_json(const Scene& scene) {
  const Walkthrough walk = Walkthrough::build(scene);
  nlohmann::json views = nlohmann::json::array(), unregistered = nlohmann::json::array();
  for (std::uint32_t i = 0; i < scene.views.size(); ++i) {
    const View& v = scene.views[i];
    if (!v.registered) {
      unregistered.push_back({{"id", v.id}, {"name", v.name}});
      continue;
    }
    const Intrinsics& k = v.camera;
    const Vec3d c = v.center();
    views.push_back({{"id", v.id},
                     {"name", v.name},
                     {"image", v.image_path.empty() ? nlohmann::json() : nlohmann::json(v.image_path)},
                     {"width", k.width},
                     {"height", k.height},
                     {"focal_px", {k.fx, k.fy}},
                     {"principal_point", {k.cx, k.cy}},
                     {"camera_model", to_string(k.model)},
                     {"distortion", k.distortion},
                     {"center", {c.x(), c.y(), c.z()}},
                     {"exif_orientation", v.exif_orientation},
                     {"upright_turns", v.upright_turns},
                     {"row", walk.row_of(i)}});
  }
  const Vec3d up = walk.up();
  return {{"folder", scene.folder},
          {"format", to_string(scene.format)},
          {"views", views},
          {"unregistered", unregistered},
          {"rows", walk.row_count()},
          {"up", {up.x(), up.y(), up.z()}},
          {"mesh", scene.mesh_path.empty() ? nlohmann::json() : mesh_json(scene.mesh_path)},
          {"points", scene.points.size()},
          {"observations", scene.observations.size()},
          {"warnings", scene.warnings}};
}

void print_scene_info(const nlohmann::json& info, std::ostream& out) {
  const std::uint32_t rows = info["rows"].get<std::uint32_t>();
  out << fmt::format("{} ({} scene): {} views in {} row{}, {} unregistered; {} sparse points, {} observations\n",
                     info["folder"].get<std::string>(), info["format"].get<std::string>(), info["views"].size(), rows,
                     rows == 1 ? "" : "s", info["unregistered"].size(), info["points"].get<std::size_t>(),
                     info["observations"].get<std::size_t>());
  for (const auto& v : info["views"]) {
    out << fmt::format(
        "  view {:>4} {:<16} row {}  {}x{}  f {:.1f} {:.1f} px  pp {:.1f} {:.1f}  {}  centre {:.3f} {:.3f} {:.3f}{}\n",
        v["id"].get<std::uint32_t>(), v["name"].get<std::string>(), v["row"].get<std::uint32_t>(),
        v["width"].get<std::uint32_t>(), v["height"].get<std::uint32_t>(), v["focal_px"][0].get<double>(),
        v["focal_px"][1].get<double>(), v["principal_point"][0].get<double>(), v["principal_point"][1].get<double>(),
        v["camera_model"].get<std::string>(), v["center"][0].get<double>(), v["center"][1].get<double>(),
        v["center"][2].get<double>(), v["image"].is_null() ? "  (no photo)" : "");
    if (const int o = v["exif_orientation"].get<int>(); o != 1) {
      const int turns = v["upright_turns"].get<int>();
      out << fmt::format("           EXIF orientation {}: {}\n", o,
                         turns == 1                             ? "shown turned 90 degrees clockwise (upright)"
                         : turns == 2                           ? "shown turned 180 degrees (upright)"
                         : turns == 3                           ? "shown turned 90 degrees counter-clockwise (upright)"
                         : o == 2 || o == 4 || o == 5 || o == 7 ? "mirrored, shown as stored"
                                                                : "shown as stored (--no-upright)");
    }
    if (v.contains("tangible_error")) {
      out << "           tangible: " << v["tangible_error"].get<std::string>() << "\n";
    } else if (v.contains("tangible")) {
      const auto& t = v["tangible"];
      out << fmt::format(
          "           tangible: {:.1f} % of the photo by the mesh, {:.1f} % with the depth map, {:.1f} % "
          "with the relief\n",
          100 * t["mesh"].get<double>(), 100 * t["with_depth_map"].get<double>(), 100 * t["with_relief"].get<double>());
    }
  }
  for (const auto& v : info["unregistered"])
    out << fmt::format("  view {:>4} {:<16} unregistered (no camera)\n", v["id"].get<std::uint32_t>(),
                       v["name"].get<std::string>());
  const auto& mesh = info["mesh"];
  if (mesh.is_null())
    out << "  mesh: none\n";
  else if (mesh.contains("error"))
    out << fmt::format("  mesh: {} ({})\n", mesh["path"].get<std::string>(), mesh["error"].get<std::string>());
  else
    out << fmt::format("  mesh: {} ({} vertices, {} faces)\n", mesh["path"].get<std::string>(),
                       mesh.value("vertices", std::uint64_t{0}), mesh.value("faces", std::uint64_t{0}));
  for (const auto& w : info["warnings"]) out << "  warning: " << w.get<std::string>() << "\n";
}

void add_no_upright_flag(CLI::App& verb, bool& no_upright) {
  verb.add_flag("--no-upright", no_upright,
                "Keep each photo and its camera as stored, not turned upright by the photo's EXIF orientation");
}

void add_relief_option(CLI::App& verb, std::optional<std::string>& relief) {
  verb.add_option("--relief", relief,
                  "With --haptics view: the relief touched behind the mesh, from the view's depth map and a fill "
                  "(fill, the default), from the depth map alone (depth), or none (off)")
      ->check(CLI::IsMember({"off", "depth", "fill"}));
}

Expected<Scene> load_scene_with_image_size(const std::string& folder, const std::string& image_size,
                                           SceneLoadOptions options) {
  if (!image_size.empty() &&
      std::sscanf(image_size.c_str(), "%ux%u", &options.fallback_width, &options.fallback_height) != 2)
    return make_error("--image-size " + io_detail::quoted(image_size) + ": expected WxH, e.g. 2016x1512");
  return load_scene(folder, options);
}

}  // namespace tangible::cli
