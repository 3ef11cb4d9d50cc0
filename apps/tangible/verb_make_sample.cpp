// `tangible make-sample DIR [--triangles N] [--seed S] [--size WxH] [--views-per-row K]
// [--force] [--json]`: the sample scene (issue 7) as an MVE folder, its photos rendered headless
// by tangible's own renderer (render/mesh_photo.h through EGL), with its ground truth. The
// folder appears only when complete (write_mve_scene writes DIR.tmp-PID and swaps it in).
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <numeric>

#include <fmt/format.h>

#include "cli_common.h"
#include "tangible/io/text_scan.h"
#include "tangible/render/gl_context.h"
#include "tangible/render/mesh_photo.h"
#include "tangible/sample/make_sample.h"
#include "tangible/scene/registration.h"

namespace tangible::cli {
namespace {
namespace fs = std::filesystem;

// --force replaces DIR as a whole (write_mve_scene swaps the finished folder in), so it is
// refused for anything but an empty folder or an earlier sample (one with ground_truth.json).
Status check_replaceable(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    return Error{dir.string(), {}, "exists and is not a folder; --force replaces only an earlier sample scene"};
  if (fs::is_empty(dir, ec) || fs::exists(dir / kSampleTruthFile, ec)) return {};
  return Error{dir.string(),
               {},
               std::string("is not a sample scene (no ") + kSampleTruthFile +
                   "); --force replaces only an earlier sample: choose another folder"};
}

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

struct MakeSampleArgs {
  std::string dir, size = "1024x768";
  std::uint64_t triangles = 2'000'000, seed = 1;
  std::uint32_t views_per_row = 12;
  bool force = false, json = false;
};

// What was written: the ground truth (sample_truth_json's keys), the photo size, the renderer
// and the time the geometry and the photos took.
struct MakeSampleSummary {
  std::string dir;
  nlohmann::json truth;
  std::size_t views = 0;
  SampleTruth defects;
  std::uint32_t width = 0, height = 0;
  std::string renderer;
  double geometry_s = 0, photos_s = 0;
};

// DIR must not exist, unless --force and it holds an earlier sample (or nothing).
Status check_output_folder(const MakeSampleArgs& args) {
  std::error_code ec;
  if (!fs::exists(args.dir, ec)) return {};
  if (!args.force) return Error{args.dir, {}, "already exists; choose another folder or add --force to overwrite it"};
  return check_replaceable(args.dir);
}

// Renders each view's photo of the scene's mesh and writes the MVE folder; a progress count
// goes to stderr without --json (its line ended where the writing fails).
Status write_sample_photos(const MakeSampleArgs& args, const SampleScene& scene) {
  Expected<MeshPhotoRenderer> renderer = MeshPhotoRenderer::create();
  if (!renderer) return renderer.error();
  if (Status s = renderer->set_mesh(scene.mesh.positions, scene.mesh.faces, scene.vertex_rgb); !s) return s;
  std::vector<FaceId> all_faces(scene.mesh.face_count());
  std::iota(all_faces.begin(), all_faces.end(), FaceId{0});
  std::uint32_t rendered = 0;
  const auto render_photo = [&](const View& view) -> Expected<Image> {
    const ViewCamera camera = ViewCamera::of_photo(view);
    const std::optional<DepthRange> depth = fit_depth_range(camera, scene.mesh.positions, scene.mesh.faces, all_faces);
    if (!depth) return make_error("view " + view.name + " sees no vertex in front of the camera");
    Expected<Image> photo = renderer->render(camera, *depth);
    // Redrawn in place on a terminal; in a log, one line at the end.
    ++rendered;
    if (photo && !args.json && stderr_is_terminal())
      std::cerr << fmt::format("\rphotos: {}/{}", rendered, scene.views.size()) << std::flush;
    else if (photo && !args.json && rendered == scene.views.size())
      std::cerr << fmt::format("photos: {}/{}", rendered, scene.views.size());
    return photo;
  };
  if (Status s = write_mve_scene(args.dir, scene, render_photo); !s) {
    if (!args.json) std::cerr << "\n";
    return s;
  }
  return {};
}

// Makes the sculpture (its size on stderr without --json), photographs it and writes DIR.
Expected<MakeSampleSummary> run_make_sample(const MakeSampleArgs& args) {
  auto size = parse_frame_size(args.size, 16);
  if (!size) return size.error();
  if (Status s = check_output_folder(args); !s) return s.error();
  SampleOptions options;
  options.triangles = args.triangles;
  options.seed = args.seed;
  options.width = size->first;
  options.height = size->second;
  options.views_per_row = args.views_per_row;

  const auto t0 = std::chrono::steady_clock::now();
  const SampleScene scene = make_sample_scene(options);
  const double geometry_s = seconds_since(t0);
  if (!args.json)
    std::cerr << fmt::format("sample mesh: {} vertices, {} faces in {:.2f} s\n", scene.mesh.vertex_count(),
                             scene.mesh.face_count(), geometry_s);

  const auto t1 = std::chrono::steady_clock::now();
  Expected<OffscreenContext> context = OffscreenContext::create();
  if (!context) return Error{{}, {}, "cannot render the photos: " + context.error().message()};
  if (Status s = write_sample_photos(args, scene); !s) return s.error();
  MakeSampleSummary summary;
  summary.photos_s = seconds_since(t1);
  summary.geometry_s = geometry_s;
  summary.dir = args.dir;
  summary.truth = nlohmann::json::parse(sample_truth_json(scene));
  summary.views = scene.views.size();
  summary.defects = scene.truth;
  summary.width = options.width;
  summary.height = options.height;
  summary.renderer = context->description();
  return summary;
}

// The ground truth as one JSON object on stdout with --json, else two lines on stderr.
void print_make_sample(const MakeSampleSummary& s, bool json) {
  if (json) {
    nlohmann::json out = s.truth;
    out["folder"] = s.dir;
    out["width"] = s.width;
    out["height"] = s.height;
    out["renderer"] = s.renderer;
    out["seconds_geometry"] = s.geometry_s;
    out["seconds_photos"] = s.photos_s;
    print_json(out);
    return;
  }
  const SampleTruth& t = s.defects;
  std::cerr << fmt::format(
      "\nwrote {}: {} views ({}x{}, {}), {} in {:.1f} s\n"
      "defects: {} duplicate vertices, {} zero-area faces, {} holes ({} faces), {} flipped faces, "
      "{} dense-patch faces; see {}\n",
      s.dir, s.views, s.width, s.height, s.renderer, kSampleMeshFile, s.geometry_s + s.photos_s, t.duplicate_vertices,
      t.zero_area_faces, t.holes, t.hole_faces_removed, t.flipped_faces, t.dense_faces, kSampleTruthFile);
}

}  // namespace

void register_make_sample(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<MakeSampleArgs>();
  CLI::App* verb = app.add_subcommand(
      "make-sample", "Write the sample scene: a sculpture with known reconstruction defects, photographed from 3 rows");
  verb->footer("Example: tangible make-sample sample --triangles 200000");
  verb->add_option("DIR", args->dir, "Output MVE scene folder (must not exist, unless --force)")->required();
  verb->add_option("--triangles", args->triangles, "About this many faces in the mesh")
      ->check(CLI::Range(std::uint64_t{2000}, std::uint64_t{50'000'000}));
  verb->add_option("--seed", args->seed, "Random seed (the same seed gives the same files)");
  verb->add_option("--size", args->size, "Photo size WxH");
  verb->add_option("--views-per-row", args->views_per_row, "Cameras per elevation (3 elevations)")
      ->check(CLI::Range(1u, 360u));
  verb->add_flag("--force", args->force,
                 "Replace DIR if it holds an earlier sample (removed only once the new one is complete)");
  verb->add_flag("--json", args->json, "Print one JSON object on stdout");
  verb->callback([args, &exit_code] {
    exit_code =
        report(run_make_sample(*args), [&args](const MakeSampleSummary& s) { print_make_sample(s, args->json); });
  });
}

}  // namespace tangible::cli
