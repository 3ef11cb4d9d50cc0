#include "tangible/scene/alignment.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "tangible/scene/camera.h"

namespace tangible {

ErrorStats error_stats(std::vector<double>& errors) {
  ErrorStats s;
  s.count = errors.size();
  if (errors.empty()) return s;
  std::sort(errors.begin(), errors.end());
  const auto rank = [&](double p) {
    const std::size_t r = static_cast<std::size_t>(std::ceil(p * static_cast<double>(errors.size())));
    return errors[std::clamp<std::size_t>(r, 1, errors.size()) - 1];
  };
  s.mean_px = std::accumulate(errors.begin(), errors.end(), 0.0) / static_cast<double>(errors.size());
  s.median_px = rank(0.5);
  s.p95_px = rank(0.95);
  s.max_px = errors.back();
  return s;
}

AlignmentReport compute_alignment(const Scene& scene) {
  AlignmentReport report;
  std::vector<ViewCamera> cameras;
  cameras.reserve(scene.views.size());
  for (const View& v : scene.views) cameras.push_back(ViewCamera::of_features(v));
  std::vector<std::vector<double>> per_view(scene.views.size());
  std::vector<double> all;
  all.reserve(scene.observations.size());
  double point_mean_sum = 0;
  for (const SparsePoint& p : scene.points) {
    double sum = 0;
    std::uint32_t n = 0;
    for (std::uint32_t i = 0; i < p.observation_count; ++i) {
      const Observation& o = scene.observations[p.first_observation + i];
      const Vec3d c = cameras[o.view].camera_from_world(p.position);
      if (!(c.z() > 0)) {
        ++report.behind_camera;
        continue;
      }
      const double e = (cameras[o.view].pixel_from_camera(c) - Eigen::Vector2d(o.x, o.y)).norm();
      per_view[o.view].push_back(e);
      all.push_back(e);
      sum += e;
      ++n;
    }
    if (n == 0) continue;
    ++report.points;
    point_mean_sum += sum / n;
  }
  report.observations = all.size();
  report.mean_px = report.points > 0 ? point_mean_sum / static_cast<double>(report.points) : 0;
  report.all = error_stats(all);
  for (std::uint32_t v = 0; v < scene.views.size(); ++v) {
    const View& view = scene.views[v];
    if (!view.registered) continue;
    ViewAlignment a;
    a.view = v;
    a.id = view.id;
    a.name = view.name;
    a.width = view.features_camera.width;
    a.height = view.features_camera.height;
    a.errors = error_stats(per_view[v]);
    report.views.push_back(std::move(a));
  }
  return report;
}

}  // namespace tangible
