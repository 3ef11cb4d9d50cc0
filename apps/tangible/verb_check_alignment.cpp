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
namespace {

// The verdict: median under 1 px and 95th percentile under 3 px at 2000 px of the larger image
// side (the acceptance test on the shared 2016x1512 scene), scaled with the image size, since
// the same angular accuracy gives twice the pixels in a photo twice as large.
inline constexpr double kUsableMedianPx = 1.0;
inline constexpr double kUsableP95Px = 3.0;
inline constexpr double kUsableReferenceSide = 2000.0;

struct CheckAlignmentArgs {
  std::string scene, image_size;
  std::uint32_t worst = 5;
  bool no_upright = false, json = false;
};

// The reprojection errors, the worst views and the verdict, with the thresholds it used.
struct CheckAlignmentSummary {
  std::string scene;
  SceneFormat format{};
  std::vector<std::string> warnings;
  AlignmentReport report;
  std::vector<std::size_t> worst;  // into report.views, worst median first
  std::uint32_t side = 0;          // the largest image side, which scales the thresholds
  double usable_median = 0, usable_p95 = 0;
  bool usable = false;
};

// The views with observations, by median error, worst first (ties in view order), at most `count`.
std::vector<std::size_t> worst_views(const AlignmentReport& r, std::uint32_t count) {
  std::vector<std::size_t> worst;
  for (std::size_t i = 0; i < r.views.size(); ++i)
    if (r.views[i].errors.count > 0) worst.push_back(i);
  std::stable_sort(worst.begin(), worst.end(), [&r](std::size_t a, std::size_t b) {
    return r.views[a].errors.median_px > r.views[b].errors.median_px;
  });
  worst.resize(std::min<std::size_t>(worst.size(), count));
  return worst;
}

// Loads the cameras and sparse points (warnings on stderr at once), measures and judges them.
Expected<CheckAlignmentSummary> run_check_alignment(const CheckAlignmentArgs& args) {
  SceneLoadOptions options;
  options.require_images = false;
  options.find_mesh = false;
  options.upright = !args.no_upright;
  Expected<Scene> scene = load_scene_with_image_size(args.scene, args.image_size, options);
  if (!scene) return scene.error();
  for (const std::string& w : scene->warnings) std::cerr << "tangible: warning: " << w << "\n";
  CheckAlignmentSummary s;
  s.report = compute_alignment(*scene);
  const AlignmentReport& r = s.report;
  if (r.observations == 0) {
    return Error{args.scene,
                 {},
                 "no sparse observations to measure (MVE needs synth_0.out and prebundle.sfm, COLMAP "
                 "points3D and the keypoints in images)"};
  }
  s.scene = args.scene;
  s.format = scene->format;
  s.warnings = scene->warnings;
  s.worst = worst_views(r, args.worst);
  for (const ViewAlignment& v : r.views) s.side = std::max({s.side, v.width, v.height});
  const double scale = s.side > 0 ? s.side / kUsableReferenceSide : 1.0;
  s.usable_median = kUsableMedianPx * scale;
  s.usable_p95 = kUsableP95Px * scale;
  s.usable = r.all.median_px < s.usable_median && r.all.p95_px < s.usable_p95;
  return s;
}

void print_check_alignment_json(const CheckAlignmentSummary& s) {
  const AlignmentReport& r = s.report;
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
  for (std::size_t i : s.worst) worst_ids.push_back(r.views[i].id);
  print_json({{"scene", s.scene},
              {"format", to_string(s.format)},
              {"mean_px", r.mean_px},
              {"median_px", r.all.median_px},
              {"p95_px", r.all.p95_px},
              {"max_px", r.all.max_px},
              {"observation_mean_px", r.all.mean_px},
              {"points", r.points},
              {"observations", r.observations},
              {"behind_camera", r.behind_camera},
              {"usable", s.usable},
              {"usable_below_px", {s.usable_median, s.usable_p95}},
              {"views", views},
              {"worst_views", worst_ids},
              {"warnings", s.warnings}});
}

// The errors, the worst views and the verdict: a few lines on stderr, or JSON with --json.
void print_check_alignment(const CheckAlignmentSummary& s, bool json) {
  if (json) {
    print_check_alignment_json(s);
    return;
  }
  const AlignmentReport& r = s.report;
  std::cerr << fmt::format(
      "{} ({}): {} points, {} observations in {} views\n"
      "  reprojection error: mean {:.3f} px (per point, as COLMAP reports it), median {:.3f} px, p95 {:.3f} px, "
      "max {:.2f} px\n",
      s.scene, to_string(s.format), r.points, r.observations, r.views.size(), r.mean_px, r.all.median_px, r.all.p95_px,
      r.all.max_px);
  if (r.behind_camera > 0)
    std::cerr << fmt::format("  {} observations lie behind their camera (left out)\n", r.behind_camera);
  if (!s.worst.empty()) std::cerr << "  worst views (by median):\n";
  for (std::size_t i : s.worst) {
    const ViewAlignment& v = r.views[i];
    std::cerr << fmt::format("    view {:>4} {:<16} {:>6} points  median {:.3f} px  p95 {:.3f} px  ({}x{})\n", v.id,
                             v.name, v.errors.count, v.errors.median_px, v.errors.p95_px, v.width, v.height);
  }
  std::cerr << (s.usable ? fmt::format("  usable: median under {:.2f} px and p95 under {:.2f} px at {} px\n",
                                       s.usable_median, s.usable_p95, s.side)
                         : fmt::format(
                               "  NOT well aligned: median {:.2f} px, p95 {:.2f} px (want under {:.2f} and {:.2f} px "
                               "at {} px)\n",
                               r.all.median_px, r.all.p95_px, s.usable_median, s.usable_p95, s.side));
}

}  // namespace

void register_check_alignment(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<CheckAlignmentArgs>();
  CLI::App* verb = app.add_subcommand(
      "check-alignment", "Reprojection error of the sparse points per view (needs neither the photos nor the mesh)");
  verb->footer("Example: tangible check-alignment sample --worst 3");
  verb->add_option("SCENE", args->scene, "MVE scene folder or COLMAP model folder (text or binary)")->required();
  verb->add_option("--image-size", args->image_size,
                   "WxH of the photos, for MVE views whose photo is absent (errors are in pixels of that size)");
  verb->add_option("--worst", args->worst, "How many worst views to list")->check(CLI::Range(0u, 1000u));
  add_no_upright_flag(*verb, args->no_upright);
  verb->add_flag("--json", args->json, "Print one JSON object on stdout");
  verb->callback([args, &exit_code] {
    exit_code = report(run_check_alignment(*args),
                       [&args](const CheckAlignmentSummary& s) { print_check_alignment(s, args->json); });
  });
}

}  // namespace tangible::cli
