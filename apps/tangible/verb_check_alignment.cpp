// `tangible check-alignment SCENE [--json]`: reprojection error of the sparse points per view,
// and the worst views, so a user sees at once whether the reconstruction is usable.
#include <algorithm>
#include <cstdio>
#include <iostream>

#include <fmt/format.h>

#include "cli_common.h"
#include "scene_info.h"
#include "tangible/io/text_scan.h"
#include "tangible/scene/alignment.h"
#include "tangible/scene/scene.h"

namespace tangible::cli {

// The verdict: median under 1 px and 95th percentile under 3 px at 2000 px of the larger image
// side (the acceptance test on the shared 2016x1512 scene), scaled with the image size, since
// the same angular accuracy gives twice the pixels in a photo twice as large.
inline constexpr double kUsableMedianPx = 1.0;
inline constexpr double kUsableP95Px = 3.0;
inline constexpr double kUsableReferenceSide = 2000.0;

void register_check_alignment(CLI::App& app, int& exit_code) {
  struct Args {
    std::string scene, image_size;
    std::uint32_t worst = 5;
    bool json = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* verb = app.add_subcommand(
      "check-alignment", "Reprojection error of the sparse points per view (needs neither the photos nor the mesh)");
  verb->add_option("SCENE", args->scene, "MVE scene folder or COLMAP model folder (text or binary)")->required();
  verb->add_option("--image-size", args->image_size,
                   "WxH of the photos, for MVE views whose photo is absent (errors are in pixels of that size)");
  verb->add_option("--worst", args->worst, "How many worst views to list")->check(CLI::Range(0u, 1000u));
  verb->add_flag("--json", args->json, "Print one JSON object on stdout");
  verb->callback([args, &exit_code] {
    SceneLoadOptions options;
    options.require_images = false;
    options.find_mesh = false;
    Expected<Scene> scene = load_scene_with_image_size(args->scene, args->image_size, options);
    if (!scene) {
      exit_code = fail(scene.error());
      return;
    }
    for (const std::string& w : scene->warnings) std::cerr << "tangible: warning: " << w << "\n";
    const AlignmentReport r = compute_alignment(*scene);
    if (r.observations == 0) {
      exit_code = fail(Error{args->scene, {},
                             "no sparse observations to measure (MVE needs synth_0.out and prebundle.sfm, COLMAP "
                             "points3D and the keypoints in images)"});
      return;
    }
    std::vector<const ViewAlignment*> worst;
    for (const ViewAlignment& v : r.views)
      if (v.errors.count > 0) worst.push_back(&v);
    std::stable_sort(worst.begin(), worst.end(),
                     [](const ViewAlignment* a, const ViewAlignment* b) { return a->errors.median_px > b->errors.median_px; });
    worst.resize(std::min<std::size_t>(worst.size(), args->worst));
    std::uint32_t side = 0;
    for (const ViewAlignment& v : r.views) side = std::max({side, v.width, v.height});
    const double scale = side > 0 ? side / kUsableReferenceSide : 1.0;
    const double usable_median = kUsableMedianPx * scale, usable_p95 = kUsableP95Px * scale;
    const bool usable = r.all.median_px < usable_median && r.all.p95_px < usable_p95;

    if (args->json) {
      nlohmann::json views = nlohmann::json::array(), worst_ids = nlohmann::json::array();
      for (const ViewAlignment& v : r.views)
        views.push_back({{"id", v.id},
                         {"name", v.name},
                         {"points", v.errors.count},
                         {"median_px", v.errors.median_px},
                         {"p95_px", v.errors.p95_px},
                         {"mean_px", v.errors.mean_px},
                         {"max_px", v.errors.max_px},
                         {"width", v.width},
                         {"height", v.height}});
      for (const ViewAlignment* v : worst) worst_ids.push_back(v->id);
      print_json({{"scene", args->scene},
                  {"format", to_string(scene->format)},
                  {"mean_px", r.mean_px},
                  {"median_px", r.all.median_px},
                  {"p95_px", r.all.p95_px},
                  {"max_px", r.all.max_px},
                  {"observation_mean_px", r.all.mean_px},
                  {"points", r.points},
                  {"observations", r.observations},
                  {"behind_camera", r.behind_camera},
                  {"usable", usable},
                  {"usable_below_px", {usable_median, usable_p95}},
                  {"views", views},
                  {"worst_views", worst_ids},
                  {"warnings", scene->warnings}});
      return;
    }
    std::cerr << fmt::format(
        "{} ({}): {} points, {} observations in {} views\n"
        "  reprojection error: mean {:.3f} px (per point, as COLMAP reports it), median {:.3f} px, p95 {:.3f} px, "
        "max {:.2f} px\n",
        args->scene, to_string(scene->format), r.points, r.observations, r.views.size(), r.mean_px, r.all.median_px,
        r.all.p95_px, r.all.max_px);
    if (r.behind_camera > 0) std::cerr << fmt::format("  {} observations lie behind their camera (left out)\n", r.behind_camera);
    if (!worst.empty()) std::cerr << "  worst views (by median):\n";
    for (const ViewAlignment* v : worst)
      std::cerr << fmt::format("    view {:>4} {:<16} {:>6} points  median {:.3f} px  p95 {:.3f} px  ({}x{})\n", v->id,
                               v->name, v->errors.count, v->errors.median_px, v->errors.p95_px, v->width, v->height);
    std::cerr << (usable ? fmt::format("  usable: median under {:.2f} px and p95 under {:.2f} px at {} px\n", usable_median,
                                       usable_p95, side)
                         : fmt::format("  NOT well aligned: median {:.2f} px, p95 {:.2f} px (want under {:.2f} and {:.2f} px "
                                       "at {} px)\n",
                                       r.all.median_px, r.all.p95_px, usable_median, usable_p95, side));
  });
}

}  // namespace tangible::cli
