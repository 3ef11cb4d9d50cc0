// `tangible project SCENE --view N --points P.csv [--out Q.csv]`: world points (x,y,z) to the
// pixels of a view's photo and their depth (u,v,depth,visible), for tests and alignment checks.
#include <cmath>
#include <iostream>
#include <limits>

#include <fmt/format.h>

#include "cli_common.h"
#include "scene_info.h"
#include "tangible/core/file_io.h"
#include "tangible/io/text_scan.h"
#include "tangible/scene/camera.h"
#include "tangible/scene/scene.h"

namespace tangible::cli {
namespace {

// x,y,z rows; blank lines, '#' comments and a first line that is not numbers (a header) are
// skipped. Errors name the file and the line.
Expected<std::vector<Vec3d>> read_points_csv(const std::string& path) {
  Expected<MappedFile> file = MappedFile::open(path);
  if (!file) return file.error();
  const std::string_view text(reinterpret_cast<const char*>(file->bytes().data()), file->bytes().size());
  std::vector<Vec3d> points;
  std::size_t pos = 0;
  std::uint32_t line_number = 0;
  bool first = true;
  while (pos < text.size()) {
    const std::size_t end = std::min(text.find('\n', pos), text.size());
    std::string_view line = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_number;
    while (!line.empty() && io_detail::is_blank(line.back())) line.remove_suffix(1);
    while (!line.empty() && io_detail::is_blank(line.front())) line.remove_prefix(1);
    if (line.empty() || line.front() == '#') continue;
    std::vector<std::string_view> fields;
    for (std::size_t start = 0;;) {
      const std::size_t comma = line.find(',', start);
      std::string_view f = line.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start);
      while (!f.empty() && io_detail::is_blank(f.front())) f.remove_prefix(1);
      while (!f.empty() && io_detail::is_blank(f.back())) f.remove_suffix(1);
      fields.push_back(f);
      if (comma == std::string_view::npos) break;
      start = comma + 1;
    }
    Vec3d p;
    bool numeric = fields.size() == 3;
    for (std::size_t i = 0; numeric && i < 3; ++i)
      numeric = io_detail::parse_number(fields[i], p[static_cast<int>(i)]) && std::isfinite(p[static_cast<int>(i)]);
    const bool was_first = first;
    first = false;
    if (!numeric) {
      if (was_first && fields.size() == 3 && !io_detail::parse_number(fields[0], p[0])) continue;  // a header
      return Error{path, "line " + std::to_string(line_number),
                   "expected x,y,z (three finite numbers), found " + io_detail::quoted(line)};
    }
    points.push_back(p);
  }
  return points;
}

struct ProjectArgs {
  std::string scene, view, points, out, image_size;
  bool undistorted = false, no_upright = false, json = false;
};

// The projected rows (as CSV, and as JSON rows where --json prints them) and their view.
struct ProjectSummary {
  std::uint32_t view_id = 0;
  std::string view_name;
  std::uint32_t width = 0, height = 0;
  bool undistorted = false;  // pixels of the undistorted photo (asked for, or the lens has no distortion)
  std::size_t points = 0, visible = 0;
  std::string csv;  // u,v,depth,visible
  nlohmann::json rows = nlohmann::json::array();
  std::string out;  // --out, or empty: the CSV goes to stdout
  std::vector<std::string> warnings;
};

// The scene's registered view named by --view.
Expected<std::uint32_t> find_registered_view(const Scene& scene, const ProjectArgs& args) {
  const std::uint32_t index = find_view(scene, args.view);
  if (index == kInvalidId || !scene.views[index].registered) {
    return Error{args.scene,
                 {},
                 "no registered view with id or name " + io_detail::quoted(args.view) + " (tangible info lists them)"};
  }
  return index;
}

// Each point's pixel (distorted, unless --undistorted or behind the camera), depth and
// whether the photo shows it.
void project_points(const View& view, const std::vector<Vec3d>& points, const ProjectArgs& args, ProjectSummary& s) {
  const ViewCamera camera = ViewCamera::of_photo(view);
  s.csv = "u,v,depth,visible\n";
  for (const Vec3d& p : points) {
    const Vec3d c = camera.camera_from_world(p);
    Eigen::Vector2d px = Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN());
    if (c.z() != 0)
      px = args.undistorted || c.z() < 0 ? camera.ideal_pixel_from_camera(c) : camera.pixel_from_camera(c);
    const bool visible = c.z() > 0 && camera.in_image(px);
    s.visible += visible ? 1 : 0;
    s.csv += fmt::format("{:.4f},{:.4f},{:.9g},{}\n", px.x(), px.y(), c.z(), visible ? 1 : 0);
    if (args.json && args.out.empty()) s.rows.push_back({px.x(), px.y(), c.z(), visible});
  }
  s.points = points.size();
}

// Loads the scene's cameras and the points, projects them and writes --out.
Expected<ProjectSummary> run_project(const ProjectArgs& args) {
  SceneLoadOptions options;
  options.require_images = false;
  options.find_mesh = false;
  options.load_points = false;
  options.upright = !args.no_upright;
  Expected<Scene> scene = load_scene_with_image_size(args.scene, args.image_size, options);
  if (!scene) return scene.error();
  Expected<std::uint32_t> index = find_registered_view(*scene, args);
  if (!index) return index.error();
  Expected<std::vector<Vec3d>> points = read_points_csv(args.points);
  if (!points) return points.error();
  const View& view = scene->views[*index];
  ProjectSummary s;
  project_points(view, *points, args, s);
  if (!args.out.empty()) {
    Status written = write_file_atomic(args.out, [&s](FileWriter& w) {
      w.write(s.csv);
      return Status{};
    });
    if (!written) return written.error();
  }
  s.view_id = view.id;
  s.view_name = view.name;
  s.width = view.camera.width;
  s.height = view.camera.height;
  s.undistorted = args.undistorted || !view.camera.has_distortion();
  s.out = args.out;
  s.warnings = scene->warnings;
  return s;
}

// The scene's warnings, then one JSON object on stdout with --json, else the CSV on stdout
// (without --out) and a line on stderr.
void print_project(const ProjectSummary& s, bool json) {
  for (const std::string& w : s.warnings) std::cerr << "tangible: warning: " << w << "\n";
  if (json) {
    nlohmann::json out = {{"view", {{"id", s.view_id}, {"name", s.view_name}}},
                          {"width", s.width},
                          {"height", s.height},
                          {"points", s.points},
                          {"visible", s.visible},
                          {"undistorted", s.undistorted},
                          {"out", s.out.empty() ? nlohmann::json() : nlohmann::json(s.out)}};
    if (s.out.empty()) out["rows"] = s.rows;
    print_json(out);
    return;
  }
  if (s.out.empty()) std::cout << s.csv;
  std::cerr << fmt::format("view {} ({}): {} points, {} visible in the {}x{} photo{}\n", s.view_id, s.view_name,
                           s.points, s.visible, s.width, s.height, s.out.empty() ? "" : "; wrote " + s.out);
}

}  // namespace

void register_project(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<ProjectArgs>();
  CLI::App* verb =
      app.add_subcommand("project", "Project world points (x,y,z CSV) into a view's photo: u,v,depth,visible");
  verb->footer("Example: tangible project sample --view 0 --points points.csv --out pixels.csv");
  verb->add_option("SCENE", args->scene, "MVE scene folder or COLMAP model folder")->required();
  verb->add_option("--view", args->view, "View id or photo name")->required();
  verb->add_option("--points", args->points, "CSV of world points x,y,z")->required();
  verb->add_option("--out", args->out, "Write u,v,depth,visible here (default: stdout)");
  verb->add_flag(
      "--undistorted", args->undistorted,
      "Pixels of the undistorted photo (as shown) instead of the photo file, for lens models with distortion");
  verb->add_option("--image-size", args->image_size, "WxH to calibrate MVE views whose photo is absent");
  add_no_upright_flag(*verb, args->no_upright);
  verb->add_flag("--json", args->json,
                 "Print a summary as one JSON object on stdout (with the rows when there is no --out)");
  verb->callback([args, &exit_code] {
    exit_code = report(run_project(*args), [&args](const ProjectSummary& s) { print_project(s, args->json); });
  });
}

}  // namespace tangible::cli
